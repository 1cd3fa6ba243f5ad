#pragma once
// The transforms of a recording (/tf and /tf_static), for looking up a frame's pose at a stamp
// offline: what tf2's BufferCore does for a bag, without its cache window, and with poses
// built by pose_from() (kernels/geometry.hpp) and composed in the order root to leaf, so that
// a chain world -> base_link -> camera recorded from the simulator gives the simulator's
// T_W_C bit for bit (body_pose(xi) * camera_mount(pitch)).
//
// Each frame has one parent (the first one a transform names; a later transform that gives it
// another parent is counted in conflicts() and ignored, as tf2 refuses it). A static link
// holds at every time; a dynamic link at the stamps between its first and last sample:
// exactly a sample's pose at its stamp, linear interpolation of the translation and slerp of
// the rotation between two samples, and nothing outside them or across a gap longer than
// max_gap_s (no extrapolation). Stamps are nanoseconds.
//
// Threading: add() and lookup() must not run concurrently; lookup() is const.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vsep/kernels/geometry.hpp"
#include "vsep/ros1/bag_io.hpp"

namespace vsep::ros1 {

class TfTree {
 public:
  /// Throws MessageError (messages.hpp) for a non-finite or non-unit transform, or one with
  /// an empty frame id.
  void add(const TransformMsg& t, bool is_static);

  struct Lookup {
    std::optional<Pose> pose;  // T_target_source
    std::string error;         // why not, naming the link and the stamps around
  };
  /// The pose of `source` in `target` at `stamp_ns`.
  [[nodiscard]] Lookup lookup(const std::string& target, const std::string& source,
                              int64_t stamp_ns, double max_gap_s = 1.0) const;

  [[nodiscard]] bool has_frame(const std::string& frame) const;
  /// "child <- parent" per link, for error messages.
  [[nodiscard]] std::string describe() const;
  [[nodiscard]] std::size_t links() const { return links_.size(); }
  [[nodiscard]] std::size_t conflicts() const { return conflicts_; }

 private:
  struct Sample {
    int64_t t_ns = 0;
    Vec3d translation;
    Eigen::Quaterniond rotation;
  };
  struct Link {
    std::string parent;
    bool is_static = false;
    std::vector<Sample> samples;  // by time, one per stamp; one for a static link
  };
  /// T_parent_child of `link` at `stamp_ns`, or the error.
  [[nodiscard]] Lookup at(const std::string& child, const Link& link, int64_t stamp_ns,
                          double max_gap_s) const;
  /// The frames from `frame` up to its root, `frame` first.
  [[nodiscard]] std::vector<std::string> ancestors(const std::string& frame) const;

  std::map<std::string, Link> links_;  // by child frame
  std::size_t conflicts_ = 0;
};

}  // namespace vsep::ros1
