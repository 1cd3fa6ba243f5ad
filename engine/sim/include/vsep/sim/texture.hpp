#pragma once
// Procedural textures for simulated scenes: plain, lightly textured surfaces for walls and
// floors, and visually distinct ones for salient objects (paintings, portraits, signs).
//
// Every texture is a deterministic function of its PatternSpec (the seed included): the same
// spec gives the same pixels on every run and machine, so scenes need no image files.
//
// Patterns and the colours they use (`colours`, red-green-blue in [0, 1]; defaults if empty):
//   noise       colours[0] modulated by smooth value noise of relative `amplitude` and
//               feature size `feature_px` (walls, floors: low contrast)
//   checker     cells of `feature_px` alternating colours[0], colours[1]
//   stripes     bands of width `feature_px` cycling through all colours, at `angle_deg`
//               (0: vertical bands; 45: hazard tape)
//   gradient    colours[0] -> colours[1] along `angle_deg` (0: left to right, 90: bottom to top)
//   painting    an abstract composition of saturated shapes, chosen by `seed`, in a frame
//   landscape   sky, sun, hills and a lake, chosen by `seed`, in a frame
//   portrait    a stylised face and shoulders (skin, hair, clothing chosen by `seed`), framed
//   warning     yellow plate with a black-edged triangle and an exclamation mark
//   prohibition white plate with a red ring and bar
//   fire        red plate with a white extinguisher pictogram
//
// Threading: make_pattern is a pure function, safe to call concurrently.

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep::sim {

enum class Pattern : uint8_t {
  kNoise,
  kChecker,
  kStripes,
  kGradient,
  kPainting,
  kLandscape,
  kPortrait,
  kWarning,
  kProhibition,
  kFire,
};

[[nodiscard]] const char* to_string(Pattern p);
/// Parses the names above ("noise", "checker", ...).
[[nodiscard]] std::optional<Pattern> pattern_from_string(std::string_view name);

struct PatternSpec {
  Pattern pattern = Pattern::kNoise;
  int width_px = 256;
  int height_px = 256;
  std::vector<Vec3f> colours;
  double amplitude = 0.06;   // noise: relative brightness variation
  double feature_px = 16.0;  // noise feature size, checker cell, stripe width
  double angle_deg = 0.0;    // stripes, gradient
  uint64_t seed = 0;

  /// Throws std::invalid_argument naming the field (sizes 1..4096, finite positive
  /// feature_px, amplitude in [0, 1], colours in [0, 1] and enough of them).
  void validate() const;
};

/// The texture image, CV_8UC3 BGR, width_px x height_px. Validates the spec first.
[[nodiscard]] cv::Mat make_pattern(const PatternSpec& spec);

}  // namespace vsep::sim
