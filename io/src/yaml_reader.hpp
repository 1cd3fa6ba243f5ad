#pragma once
// Strict YAML reading shared by the io/ parsers (scene files, mission configs): every error
// names the file, line and column (the source alone for documents not read from a file, such
// as the command line's --set), the dotted key path, and what was expected; unknown and
// duplicate keys are errors. Private to vsep::io.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "vsep/kernels/geometry.hpp"

namespace vsep::io::detail {

inline std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ", ";
    out += items[i];
  }
  return out;
}

/// `Error` is the exception type thrown (constructible from a std::string).
template <class Error>
class YamlReader {
 public:
  /// `with_marks` false: errors name `file` without line and column (for documents that were
  /// not read from a file, such as the command line's overrides).
  explicit YamlReader(std::filesystem::path file, bool with_marks = true)
      : file_(std::move(file)), with_marks_(with_marks) {}

  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& path,
                         const std::string& what) const {
    std::string where = file_.string();
    if (with_marks_ && mark.line >= 0)
      where += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    throw Error(where + ": " + (path.empty() ? "" : path + ": ") + what);
  }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& path,
                         const std::string& what) const {
    fail(at.Mark(), path, what);
  }

  // ---- structure -------------------------------------------------------------------------

  /// Checks that `node` is a map whose keys are all in `allowed`, each at most once.
  void expect_map(const YAML::Node& node, const std::string& path,
                  const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, path, "expected a map with keys " + join(allowed));
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) fail(key, path, "keys must be plain names");
      const std::string k = key.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        fail(key, path, "unknown key '" + k + "' (expected one of: " + join(allowed) + ")");
      if (!seen.insert(k).second) fail(key, path, "duplicate key '" + k + "'");
    }
  }

  static std::string sub(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  YAML::Node require(const YAML::Node& map, const std::string& path, const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, path, "missing key '" + key + "'");
    return n;
  }

  // ---- scalars ---------------------------------------------------------------------------

  double number(const YAML::Node& n, const std::string& path) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(n, path, "expected a number");
    if (!std::isfinite(v)) fail(n, path, "must be finite (got " + n.Scalar() + ")");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (!(v > 0.0)) fail(n, path, "must be > 0 (got " + n.Scalar() + ")");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& path, int lo, int hi) const {
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v))
      fail(n, path, "expected an integer");
    if (v < lo || v > hi)
      fail(n, path,
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
               n.Scalar() + ")");
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& n, const std::string& path) const {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
      fail(n, path, "expected true or false");
    return v;
  }
  std::string string(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected a string");
    return n.Scalar();
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& path,
                              std::size_t count) const {
    if (!n.IsSequence() || n.size() != count)
      fail(n, path, "expected a list of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i)
      out.push_back(number(n[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }
  Vec3d vec3(const YAML::Node& n, const std::string& path) const {
    const auto v = numbers(n, path, 3);
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector2d vec2(const YAML::Node& n, const std::string& path) const {
    const auto v = numbers(n, path, 2);
    return {v[0], v[1]};
  }

 private:
  std::filesystem::path file_;
  bool with_marks_ = true;
};

}  // namespace vsep::io::detail
