#include "vsep/io/scan_dataset.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace vsep::io {
namespace {

/// Reads one YAML file, turning every problem into a ScanDatasetError that names the file,
/// the key path and the line.
class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const YAML::Node& at,
                         const std::string& what) const {
    std::string where = file_ + ": key '" + key + "'";
    if (at.IsDefined() && at.Mark().line >= 0)
      where += " (line " + std::to_string(at.Mark().line + 1) + ")";
    throw ScanDatasetError(where + ": " + what);
  }

  [[nodiscard]] YAML::Node child(const YAML::Node& parent, const std::string& parent_key,
                                 const std::string& k) const {
    const std::string key = parent_key.empty() ? k : parent_key + "." + k;
    if (!parent.IsMap()) fail(parent_key.empty() ? k : parent_key, parent, "expected a mapping");
    const YAML::Node n = parent[k];
    if (!n.IsDefined() || n.IsNull()) fail(key, parent, "missing (required)");
    return n;
  }

  [[nodiscard]] double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, n, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, n, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(key, n, "expected a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  [[nodiscard]] double positive(const YAML::Node& parent, const std::string& parent_key,
                                const std::string& k) const {
    const YAML::Node n = child(parent, parent_key, k);
    const std::string key = parent_key.empty() ? k : parent_key + "." + k;
    const double v = number(n, key);
    if (!(v > 0.0)) fail(key, n, "expected a positive number, got " + n.Scalar());
    return v;
  }

  [[nodiscard]] int positive_int(const YAML::Node& parent, const std::string& parent_key,
                                 const std::string& k) const {
    const YAML::Node n = child(parent, parent_key, k);
    const std::string key = parent_key + "." + k;
    int v = 0;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, n,
           "expected an integer, got '" +
               (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'");
    }
    if (v <= 0 || v > 100000)
      fail(key, n, "expected an integer in [1, 100000], got " + std::to_string(v));
    return v;
  }

  [[nodiscard]] Vec3d vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(key, n, "expected a list of 3 numbers [x, y, z]");
    return {number(n[0], key + "[0]"), number(n[1], key + "[1]"), number(n[2], key + "[2]")};
  }

  [[nodiscard]] Pose pose(const YAML::Node& n, const std::string& key) const {
    constexpr double kRigidTolerance = 1e-6;
    if (!n.IsSequence() || n.size() != 4) fail(key, n, "expected a 4x4 matrix as a list of 4 rows");
    Eigen::Matrix4d M;
    for (std::size_t i = 0; i < 4; ++i) {
      const std::string row_key = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsSequence() || n[i].size() != 4)
        fail(row_key, n[i], "expected a row of 4 numbers");
      for (std::size_t j = 0; j < 4; ++j)
        M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            number(n[i][j], row_key + "[" + std::to_string(j) + "]");
    }
    if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12))
      fail(key, n, "last row must be [0, 0, 0, 1]");
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (err > kRigidTolerance || R.determinant() <= 0.0) {
      std::ostringstream os;
      os << "rotation is not orthonormal with det +1 (max |R^T R - I| = " << err
         << ", det = " << R.determinant() << ")";
      fail(key, n, os.str());
    }
    Pose T = Pose::Identity();
    T.matrix() = M;
    return T;
  }

 private:
  std::string file_;
};

std::string num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, res.ptr);
}

}  // namespace

ScanDataset load_scan_dataset(const std::filesystem::path& dir_or_yaml) {
  // The error_code overloads: the throwing ones throw filesystem_error for a name too long
  // or a component that is not a directory (found by fuzzing), not only report "no".
  std::error_code ec;
  const bool is_dir = std::filesystem::is_directory(dir_or_yaml, ec);
  const std::filesystem::path yaml_path = is_dir ? dir_or_yaml / "scans.yaml" : dir_or_yaml;
  const std::string file = yaml_path.string();
  if (!std::filesystem::exists(yaml_path, ec))
    throw ScanDatasetError(file + ": no such file (a scan dataset is a directory with scans.yaml)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::ParserException& e) {
    throw ScanDatasetError(file + ": line " + std::to_string(e.mark.line + 1) +
                           ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ScanDatasetError(file + ": cannot read: " + e.what());
  }
  const YamlReader y(file);
  if (!root.IsMap())
    y.fail("(top level)", root, "expected a mapping with keys format, version, ...");

  const YAML::Node format = y.child(root, "", "format");
  if (!format.IsScalar() || format.Scalar() != "vsep-scans")
    y.fail("format", format,
           "expected 'vsep-scans', got '" + (format.IsScalar() ? format.Scalar() : "?") + "'");
  const YAML::Node version = y.child(root, "", "version");
  if (!version.IsScalar() || (version.Scalar() != "1" && version.Scalar() != "2"))
    y.fail("version", version,
           "unsupported version '" + (version.IsScalar() ? version.Scalar() : "?") +
               "' (this build reads 1 and 2)");
  const bool v2 = version.Scalar() == "2";

  ScanDataset d;
  d.dir = is_dir ? dir_or_yaml : yaml_path.parent_path();
  d.resolution_m = y.positive(root, "", "resolution_m");
  d.max_range_m = y.positive(root, "", "max_range_m");
  d.depth_scale_m = y.positive(root, "", "depth_scale_m");

  const YAML::Node bounds = y.child(root, "", "bounds");
  d.bounds.min = y.vec3(y.child(bounds, "bounds", "min"), "bounds.min");
  d.bounds.max = y.vec3(y.child(bounds, "bounds", "max"), "bounds.max");
  if (!d.bounds.valid()) y.fail("bounds", bounds, "expected max > min on every axis");

  const YAML::Node K = y.child(root, "", "intrinsics");
  d.K.fx = y.positive(K, "intrinsics", "fx");
  d.K.fy = y.positive(K, "intrinsics", "fy");
  d.K.cx = y.number(y.child(K, "intrinsics", "cx"), "intrinsics.cx");
  d.K.cy = y.number(y.child(K, "intrinsics", "cy"), "intrinsics.cy");
  d.K.width = y.positive_int(K, "intrinsics", "width");
  d.K.height = y.positive_int(K, "intrinsics", "height");

  const YAML::Node scans = y.child(root, "", "scans");
  if (!scans.IsSequence() || scans.size() == 0)
    y.fail("scans", scans, "expected a non-empty list of scans");
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const std::string key = "scans[" + std::to_string(i) + "]";
    const YAML::Node s = scans[i];
    ScanRecord rec;
    const YAML::Node depth = y.child(s, key, "depth");
    if (!depth.IsScalar() || depth.Scalar().empty())
      y.fail(key + ".depth", depth, "expected a file name");
    rec.depth_file = depth.Scalar();
    if (!std::filesystem::is_regular_file(d.dir / rec.depth_file, ec))
      y.fail(key + ".depth", depth,
             "file " + (d.dir / rec.depth_file).string() + " does not exist");
    rec.T_W_C = y.pose(y.child(s, key, "T_W_C"), key + ".T_W_C");
    const YAML::Node colour = s["colour"];
    const YAML::Node stamp = s["stamp_s"];
    if (!v2 && (colour.IsDefined() || stamp.IsDefined()))
      y.fail(key, s, "keys 'colour' and 'stamp_s' need version 2");
    if (colour.IsDefined()) {
      if (!colour.IsScalar() || colour.Scalar().empty())
        y.fail(key + ".colour", colour, "expected a file name");
      rec.colour_file = colour.Scalar();
      if (!std::filesystem::is_regular_file(d.dir / rec.colour_file, ec))
        y.fail(key + ".colour", colour,
               "file " + (d.dir / rec.colour_file).string() + " does not exist");
    }
    if (stamp.IsDefined()) {
      rec.stamp_s = y.number(stamp, key + ".stamp_s");
      if (!d.scans.empty() && d.scans.back().stamp_s && *rec.stamp_s <= *d.scans.back().stamp_s)
        y.fail(key + ".stamp_s", stamp, "stamps must be strictly increasing");
    }
    if (!d.scans.empty() && (colour.IsDefined() != !d.scans.front().colour_file.empty() ||
                             stamp.IsDefined() != d.scans.front().stamp_s.has_value()))
      y.fail(key, s, "'colour' and 'stamp_s' must be given for every scan or for none");
    d.scans.push_back(std::move(rec));
  }
  return d;
}

cv::Mat load_colour(const ScanDataset& dataset, std::size_t i) {
  if (i >= dataset.scans.size())
    throw ScanDatasetError("scan index " + std::to_string(i) + " out of range (" +
                           std::to_string(dataset.scans.size()) + " scans)");
  if (dataset.scans[i].colour_file.empty())
    throw ScanDatasetError("scan " + std::to_string(i) + " has no colour image");
  const std::filesystem::path path = dataset.dir / dataset.scans[i].colour_file;
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (bgr.empty())
    throw ScanDatasetError(path.string() + ": cannot read the image (missing or not a PNG)");
  if (bgr.type() != CV_8UC3)
    throw ScanDatasetError(path.string() + ": expected an 8-bit 3-channel PNG, got OpenCV type " +
                           std::to_string(bgr.type()));
  if (bgr.cols != dataset.K.width || bgr.rows != dataset.K.height)
    throw ScanDatasetError(path.string() + ": image is " + std::to_string(bgr.cols) + "x" +
                           std::to_string(bgr.rows) + " but intrinsics.width/height say " +
                           std::to_string(dataset.K.width) + "x" +
                           std::to_string(dataset.K.height));
  return bgr;
}

cv::Mat load_depth(const ScanDataset& dataset, std::size_t i) {
  if (i >= dataset.scans.size())
    throw ScanDatasetError("scan index " + std::to_string(i) + " out of range (" +
                           std::to_string(dataset.scans.size()) + " scans)");
  const std::filesystem::path path = dataset.dir / dataset.scans[i].depth_file;
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty())
    throw ScanDatasetError(path.string() + ": cannot read the image (missing or not a PNG)");
  if (raw.type() != CV_16UC1)
    throw ScanDatasetError(path.string() +
                           ": expected a single-channel 16-bit depth PNG, got OpenCV type " +
                           std::to_string(raw.type()));
  if (raw.cols != dataset.K.width || raw.rows != dataset.K.height)
    throw ScanDatasetError(path.string() + ": image is " + std::to_string(raw.cols) + "x" +
                           std::to_string(raw.rows) + " but intrinsics.width/height say " +
                           std::to_string(dataset.K.width) + "x" +
                           std::to_string(dataset.K.height));
  cv::Mat depth;
  raw.convertTo(depth, CV_32FC1, dataset.depth_scale_m);
  return depth;
}

void save_scan_dataset(const std::filesystem::path& dir, const ScanDataset& d,
                       std::span<const cv::Mat> depth_m, std::span<const cv::Mat> colour_bgr) {
  if (depth_m.size() != d.scans.size())
    throw std::invalid_argument("save_scan_dataset: " + std::to_string(depth_m.size()) +
                                " images for " + std::to_string(d.scans.size()) + " scans");
  if (!colour_bgr.empty() && colour_bgr.size() != d.scans.size())
    throw std::invalid_argument("save_scan_dataset: " + std::to_string(colour_bgr.size()) +
                                " colour images for " + std::to_string(d.scans.size()) + " scans");
  const bool stamps = !d.scans.empty() && d.scans.front().stamp_s.has_value();
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const ScanRecord& s = d.scans[i];
    const std::string at = "save_scan_dataset: scan " + std::to_string(i) + ": ";
    if (s.stamp_s.has_value() != stamps)
      throw std::invalid_argument(at + "stamp_s must be given for every scan or for none");
    if (stamps && (!std::isfinite(*s.stamp_s) || (i > 0 && *s.stamp_s <= *d.scans[i - 1].stamp_s)))
      throw std::invalid_argument(at + "stamp_s must be finite and strictly increasing");
    if (!colour_bgr.empty()) {
      const cv::Mat& c = colour_bgr[i];
      if (s.colour_file.empty()) throw std::invalid_argument(at + "colour_file is empty");
      if (c.type() != CV_8UC3 || c.cols != d.K.width || c.rows != d.K.height)
        throw std::invalid_argument(at + "colour image must be CV_8UC3 of the intrinsics' size");
    }
  }
  const bool v2 = stamps || !colour_bgr.empty();
  std::filesystem::create_directories(dir);
  std::ostringstream y;
  y << "# vsep scan dataset; format described in io/include/vsep/io/scan_dataset.hpp\n"
    << "format: vsep-scans\n"
    << "version: " << (v2 ? 2 : 1) << "\n"
    << "resolution_m: " << num(d.resolution_m) << "\n"
    << "max_range_m: " << num(d.max_range_m) << "\n"
    << "depth_scale_m: " << num(d.depth_scale_m) << "\n"
    << "bounds: {min: [" << num(d.bounds.min.x()) << ", " << num(d.bounds.min.y()) << ", "
    << num(d.bounds.min.z()) << "], max: [" << num(d.bounds.max.x()) << ", "
    << num(d.bounds.max.y()) << ", " << num(d.bounds.max.z()) << "]}\n"
    << "intrinsics: {fx: " << num(d.K.fx) << ", fy: " << num(d.K.fy) << ", cx: " << num(d.K.cx)
    << ", cy: " << num(d.K.cy) << ", width: " << d.K.width << ", height: " << d.K.height << "}\n"
    << "scans:\n";
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const cv::Mat& z = depth_m[i];
    if (z.type() != CV_32FC1 || z.cols != d.K.width || z.rows != d.K.height)
      throw std::invalid_argument("save_scan_dataset: image " + std::to_string(i) +
                                  " must be CV_32FC1 of the intrinsics' size");
    cv::Mat png(z.rows, z.cols, CV_16UC1);
    for (int v = 0; v < z.rows; ++v)
      for (int u = 0; u < z.cols; ++u) {
        const double units = std::round(static_cast<double>(z.at<float>(v, u)) / d.depth_scale_m);
        png.at<uint16_t>(v, u) =
            (units > 0.0 && units <= 65535.0) ? static_cast<uint16_t>(units) : uint16_t{0};
      }
    const std::filesystem::path path = dir / d.scans[i].depth_file;
    if (!cv::imwrite(path.string(), png, {cv::IMWRITE_PNG_COMPRESSION, 9}))
      throw ScanDatasetError(path.string() + ": cannot write the image");
    const Eigen::Matrix4d& M = d.scans[i].T_W_C.matrix();
    y << "  - depth: " << d.scans[i].depth_file.string() << "\n";
    if (!colour_bgr.empty()) {
      const std::filesystem::path cpath = dir / d.scans[i].colour_file;
      if (!cv::imwrite(cpath.string(), colour_bgr[i], {cv::IMWRITE_PNG_COMPRESSION, 9}))
        throw ScanDatasetError(cpath.string() + ": cannot write the image");
      y << "    colour: " << d.scans[i].colour_file.string() << "\n";
    }
    if (stamps) y << "    stamp_s: " << num(*d.scans[i].stamp_s) << "\n";
    y << "    T_W_C: [";
    for (int r = 0; r < 4; ++r) {
      y << (r ? ", [" : "[");
      for (int c = 0; c < 4; ++c)
        y << (c ? ", " : "") << num(M(r, c));
      y << "]";
    }
    y << "]\n";
  }
  const std::filesystem::path yaml_path = dir / "scans.yaml";
  std::ofstream out(yaml_path);
  out << y.str();
  if (!out.flush()) throw ScanDatasetError(yaml_path.string() + ": cannot write");
}

}  // namespace vsep::io
