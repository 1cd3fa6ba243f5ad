#pragma once
// A scan dataset: depth images with intrinsics and camera poses, plus the map parameters to
// integrate them with (the demo data in data/scans/room is one), and optionally the colour
// image and time stamp of each frame (version 2: a camera-frame sequence for the perception
// pipeline, e.g. data/scans/arena_flight).
//
// Directory layout: DIR/scans.yaml and the 16-bit PNG depth images it names (relative to
// DIR). A PNG pixel holds the z-depth along the optical axis in units of depth_scale_m
// (0.001: millimetres); 0 means no return. scans.yaml, version 1:
//
//   format: vsep-scans
//   version: 1
//   resolution_m: 0.2                      # r
//   max_range_m: 5.0                       # d_max^sensor
//   depth_scale_m: 0.001                   # metres per PNG unit
//   bounds: {min: [0, 0, 0], max: [8, 6, 3]}   # V^E, metres, world frame (z up)
//   intrinsics: {fx: 230, fy: 230, cx: 187.5, cy: 119.5, width: 376, height: 240}
//   scans:
//     - depth: depth_000.png
//       T_W_C: [[r00, r01, r02, tx], [r10, r11, r12, ty], [r20, r21, r22, tz], [0, 0, 0, 1]]
//
// Version 2 adds two optional keys per scan, each given for every scan or for none:
//     colour: colour_000.png    # 8-bit 3-channel PNG of the intrinsics' size (RGB in the
//                               # file; load_colour returns OpenCV's BGR order)
//     stamp_s: 0.25             # time stamp, seconds, strictly increasing
// save_scan_dataset writes version 1 when no scan has them (so version-1 data stays
// byte-identical) and version 2 otherwise; load_scan_dataset reads both (the keys are
// errors in a version-1 file).
//
// T_W_C maps the optical camera frame (x right, y down, z forward) to the world. Errors
// throw ScanDatasetError naming the file, the key (e.g. "scans[3].T_W_C") with its line,
// and what was expected. Thread safety: the functions share no state.

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep::io {

inline constexpr int kScanDatasetVersion = 2;  // the newest version read and written

class ScanDatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScanRecord {
  std::filesystem::path depth_file;  // relative to the dataset directory
  Pose T_W_C = Pose::Identity();
  std::filesystem::path colour_file;  // version 2: relative to the directory; empty: none
  std::optional<double> stamp_s;      // version 2: time stamp, seconds
};

struct ScanDataset {
  std::filesystem::path dir;  // set by load_scan_dataset
  double resolution_m = 0.2;
  double max_range_m = 5.0;
  double depth_scale_m = 0.001;
  Aabb bounds;
  PinholeIntrinsics K;
  std::vector<ScanRecord> scans;
};

/// Reads DIR/scans.yaml (or the YAML file itself when given a file). Checks every key, the
/// intrinsics, that each pose is rigid, and that each depth file exists.
[[nodiscard]] ScanDataset load_scan_dataset(const std::filesystem::path& dir_or_yaml);

/// Depth image i of a dataset as CV_32FC1 metres (0 = no return). Throws ScanDatasetError if
/// the file is unreadable, not a single-channel 16-bit PNG, or not of the intrinsics' size.
[[nodiscard]] cv::Mat load_depth(const ScanDataset& dataset, std::size_t i);

/// Colour image i as CV_8UC3 in OpenCV's BGR order. Throws ScanDatasetError if the scan has
/// no colour file, or the file is unreadable, not an 8-bit 3-channel PNG, or of another size.
[[nodiscard]] cv::Mat load_colour(const ScanDataset& dataset, std::size_t i);

/// Writes DIR/scans.yaml and one 16-bit PNG per depth image (CV_32FC1 metres, rounded to
/// depth_scale_m; 0, NaN or depths beyond the 16-bit range are written as 0 = no return).
/// `dataset.scans[i].depth_file` names the file of `depth_m[i]`. `colour_bgr` is empty or
/// holds one CV_8UC3 BGR image per scan, written losslessly as PNG to
/// `dataset.scans[i].colour_file`. Throws std::invalid_argument for inconsistent input
/// (counts, types, sizes, missing file names, stamps not all given or not increasing).
void save_scan_dataset(const std::filesystem::path& dir, const ScanDataset& dataset,
                       std::span<const cv::Mat> depth_m, std::span<const cv::Mat> colour_bgr = {});

}  // namespace vsep::io
