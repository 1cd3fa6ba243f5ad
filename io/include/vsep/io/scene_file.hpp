#pragma once
// Scene files: YAML descriptions of simulated worlds (format: data/scenes/README.md).
//
// A scene has a format version, the exploration bounds V^E, the start state
// [x, y, z, yaw] and a list of objects built from boxes, quads (posters), cylinders, spheres
// and OBJ triangle meshes, each with a colour and/or a texture (a PNG image or a procedural
// pattern) and a `salient` flag (ground truth for evaluation; the planner never reads it).
// Texture and mesh files are found relative to the scene file.
//
// Everything is checked while loading: unknown or duplicate keys, wrong types, missing or
// unreadable files, degenerate geometry (zero or negative sizes, NaN or infinite numbers,
// meshes without area), objects outside the bounds (grown by sim::kBoundsSlack_m), a start
// state outside the bounds or whose collision box touches an object. Every failure throws
// SceneFileError with a message "FILE:LINE:COLUMN: KEY.PATH: what is wrong".
//
// Threading: the functions are reentrant.

#include <filesystem>
#include <stdexcept>
#include <string>

#include "vsep/sim/scene_spec.hpp"

namespace vsep::io {

inline constexpr int kSceneFormatVersion = 1;

class SceneFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads and validates a scene file.
[[nodiscard]] sim::SceneSpec load_scene(const std::filesystem::path& file);

/// Parses scene text as if it were the contents of `file` (used in messages and to resolve
/// relative texture and mesh paths; the file itself is not read).
[[nodiscard]] sim::SceneSpec parse_scene(const std::string& yaml_text,
                                         const std::filesystem::path& file);

}  // namespace vsep::io
