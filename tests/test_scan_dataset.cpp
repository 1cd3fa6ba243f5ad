// Scan datasets: the committed demo data matches its generator; the loader names the file,
// key and line of every problem.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "support/demo_scans.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/scan_dataset.hpp"

namespace vsep {
namespace {

// Sanity bound on the farthest depth in the first frame (catches a wrong depth scale).
constexpr double kMaxDepth_m = 12.0;

using ::testing::HasSubstr;

constexpr double kPoseTolerance = 1e-12;       // libm may differ in the last bit across machines
constexpr double kMaxOffByOneFraction = 1e-4;  // depth pixels allowed to differ by 1 mm (rounding)

TEST(DemoScans, CommittedDataMatchesTheGenerator) {
  const io::ScanDataset committed = io::load_scan_dataset(test::data_path("scans/room"));
  const io::ScanDataset meta = test::demo_scan_metadata();
  const auto dir = test::temp_dir("regen");
  io::save_scan_dataset(dir, meta, test::render_demo_scans(meta));
  const io::ScanDataset fresh = io::load_scan_dataset(dir);

  ASSERT_EQ(committed.scans.size(), fresh.scans.size());
  EXPECT_EQ(committed.resolution_m, fresh.resolution_m);
  EXPECT_EQ(committed.max_range_m, fresh.max_range_m);
  EXPECT_EQ(committed.K.width, fresh.K.width);
  EXPECT_EQ(committed.K.fx, fresh.K.fx);
  EXPECT_TRUE(committed.bounds.min.isApprox(fresh.bounds.min) &&
              committed.bounds.max.isApprox(fresh.bounds.max));
  std::size_t pixels = 0, off_by_one = 0, worse = 0;
  for (std::size_t i = 0; i < fresh.scans.size(); ++i) {
    EXPECT_LT(
        (committed.scans[i].T_W_C.matrix() - fresh.scans[i].T_W_C.matrix()).cwiseAbs().maxCoeff(),
        kPoseTolerance);
    const cv::Mat a =
        cv::imread((committed.dir / committed.scans[i].depth_file).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat b =
        cv::imread((fresh.dir / fresh.scans[i].depth_file).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(a.size(), b.size());
    for (int v = 0; v < a.rows; ++v)
      for (int u = 0; u < a.cols; ++u) {
        const int d = std::abs(int{a.at<uint16_t>(v, u)} - int{b.at<uint16_t>(v, u)});
        off_by_one += d == 1;
        worse += d > 1;
        ++pixels;
      }
  }
  EXPECT_EQ(worse, 0u);
  EXPECT_LE(static_cast<double>(off_by_one), kMaxOffByOneFraction * static_cast<double>(pixels));
  std::printf("[ regen    ] %zu pixels, %zu differ by 1 mm, %zu by more\n", pixels, off_by_one,
              worse);
  std::filesystem::remove_all(dir);
}

TEST(ScanDataset, LoadsTheDemoData) {
  const io::ScanDataset d = io::load_scan_dataset(test::data_path("scans/room"));
  EXPECT_EQ(d.scans.size(), 8u);
  EXPECT_EQ(d.K.width, 376);
  EXPECT_EQ(d.K.height, 240);
  EXPECT_DOUBLE_EQ(d.resolution_m, 0.2);
  EXPECT_DOUBLE_EQ(d.max_range_m, 5.0);
  const cv::Mat depth = io::load_depth(d, 0);
  EXPECT_EQ(depth.type(), CV_32FC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi);
  EXPECT_EQ(lo, 0.0);  // the window: no return
  EXPECT_GT(hi, 5.0);  // beyond the range
  EXPECT_LT(hi, kMaxDepth_m);
}

class BadDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_dir("bad_dataset");
    const io::ScanDataset meta = test::demo_scan_metadata();
    std::vector<io::ScanRecord> one(meta.scans.begin(), meta.scans.begin() + 1);
    io::ScanDataset d = meta;
    d.scans = one;
    io::save_scan_dataset(dir_, d, std::vector<cv::Mat>(test::render_demo_scans(d)));
    std::ifstream in(dir_ / "scans.yaml");
    yaml_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Replaces `from` by `to` in scans.yaml and returns the loader's error.
  std::string error_after(const std::string& from, const std::string& to) {
    std::string y = yaml_;
    const auto at = y.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) y.replace(at, from.size(), to);
    std::ofstream(dir_ / "scans.yaml") << y;
    try {
      (void)io::load_scan_dataset(dir_);
    } catch (const io::ScanDatasetError& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::filesystem::path dir_;
  std::string yaml_;
};

TEST_F(BadDataset, MissingKey) {
  const std::string e = error_after("max_range_m: 5\n", "");
  EXPECT_THAT(e, HasSubstr("scans.yaml: key 'max_range_m'"));
  EXPECT_THAT(e, HasSubstr("missing"));
}

TEST_F(BadDataset, NotANumber) {
  const std::string e = error_after("resolution_m: 0.2", "resolution_m: fine");
  EXPECT_THAT(e, HasSubstr("key 'resolution_m' (line 4): expected a number, got 'fine'"));
}

TEST_F(BadDataset, NonPositiveResolution) {
  EXPECT_THAT(error_after("resolution_m: 0.2", "resolution_m: -0.2"),
              HasSubstr("key 'resolution_m' (line 4): expected a positive"));
}

TEST_F(BadDataset, BadIntrinsics) {
  EXPECT_THAT(error_after("fx: 230", "fx: 0"), HasSubstr("key 'intrinsics.fx'"));
  EXPECT_THAT(error_after("width: 376", "width: 37.5"), HasSubstr("key 'intrinsics.width'"));
}

TEST_F(BadDataset, BadBounds) {
  EXPECT_THAT(error_after("max: [8, 6, 3]", "max: [8, 6]"), HasSubstr("key 'bounds.max'"));
  EXPECT_THAT(error_after("max: [8, 6, 3]", "max: [8, 6, -3]"), HasSubstr("key 'bounds'"));
}

TEST_F(BadDataset, WrongFormatOrVersion) {
  EXPECT_THAT(error_after("format: vsep-scans", "format: other"), HasSubstr("key 'format'"));
  EXPECT_THAT(error_after("version: 1", "version: 7"),
              HasSubstr("key 'version' (line 3): unsupported version '7'"));
}

TEST_F(BadDataset, MissingDepthFile) {
  EXPECT_THAT(error_after("depth: depth_000.png", "depth: nothere.png"),
              HasSubstr("key 'scans[0].depth' (line 10): file "));
}

TEST_F(BadDataset, NonRigidPose) {
  const auto at = yaml_.find("T_W_C: [[");
  ASSERT_NE(at, std::string::npos);
  const std::string from = yaml_.substr(at, 10);  // "T_W_C: [[" + first digit
  const std::string e = error_after(from, "T_W_C: [[3");
  EXPECT_THAT(e, HasSubstr("key 'scans[0].T_W_C' (line 11): rotation is not orthonormal"));
}

TEST_F(BadDataset, MalformedPose) {
  EXPECT_THAT(error_after("T_W_C: [[", "T_W_C: [1, 2]\n    unused: [["),
              HasSubstr("scans[0].T_W_C"));
}

TEST_F(BadDataset, YamlSyntaxErrorNamesTheLine) {
  EXPECT_THAT(error_after("bounds: {", "bounds: {{"), HasSubstr("scans.yaml: line "));
}

TEST_F(BadDataset, DepthImageOfTheWrongSize) {
  cv::imwrite((dir_ / "depth_000.png").string(), cv::Mat(10, 10, CV_16UC1, cv::Scalar(1000)));
  const io::ScanDataset d = io::load_scan_dataset(dir_);
  try {
    (void)io::load_depth(d, 0);
    FAIL();
  } catch (const io::ScanDatasetError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("depth_000.png: image is 10x10 but intrinsics.width/height say 376x240"));
  }
}

TEST_F(BadDataset, EightBitDepthImage) {
  cv::imwrite((dir_ / "depth_000.png").string(), cv::Mat(240, 376, CV_8UC1, cv::Scalar(10)));
  const io::ScanDataset d = io::load_scan_dataset(dir_);
  EXPECT_THROW((void)io::load_depth(d, 0), io::ScanDatasetError);
}

TEST(ScanDataset, Version2RoundTripsColourAndStamps) {
  io::ScanDataset d = test::demo_scan_metadata();
  d.scans.resize(2);
  const std::vector<cv::Mat> depth = test::render_demo_scans(d);
  std::vector<cv::Mat> colour;
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    d.scans[i].colour_file = "colour_" + std::to_string(i) + ".png";
    d.scans[i].stamp_s = 0.25 * static_cast<double>(i) + 0.125;
    cv::Mat c(d.K.height, d.K.width, CV_8UC3);
    cv::randu(c, 0, 256);
    colour.push_back(c);
  }
  const auto dir = test::temp_dir("v2_dataset");
  io::save_scan_dataset(dir, d, depth, colour);
  const io::ScanDataset back = io::load_scan_dataset(dir);
  ASSERT_EQ(back.scans.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.scans[i].stamp_s, d.scans[i].stamp_s);
    EXPECT_EQ(cv::norm(io::load_colour(back, i), colour[i], cv::NORM_INF), 0.0) << "lossless";
  }
  // Stamps not increasing and colour given for some scans only are rejected on save.
  io::ScanDataset bad = d;
  bad.scans[1].stamp_s = bad.scans[0].stamp_s;
  EXPECT_THROW(io::save_scan_dataset(dir, bad, depth, colour), std::invalid_argument);
  bad = d;
  bad.scans[1].stamp_s.reset();
  EXPECT_THROW(io::save_scan_dataset(dir, bad, depth, colour), std::invalid_argument);
  // A version-1 file with the new keys is an error naming the key.
  io::ScanDataset v1 = test::demo_scan_metadata();
  v1.scans.resize(1);
  const auto dir1 = test::temp_dir("v1_with_colour");
  io::save_scan_dataset(dir1, v1, std::vector<cv::Mat>{depth[0]});
  {
    std::ofstream out(dir1 / "scans.yaml", std::ios::app);
    out << "    stamp_s: 1.0\n";
  }
  try {
    (void)io::load_scan_dataset(dir1);
    FAIL() << "expected ScanDatasetError";
  } catch (const io::ScanDatasetError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scans[0]"));
    EXPECT_THAT(e.what(), HasSubstr("version 2"));
  }
  // A scan without colour has none to load.
  EXPECT_THROW((void)io::load_colour(io::load_scan_dataset(test::data_path("scans/room")), 0),
               io::ScanDatasetError);
}

TEST(ScanDatasetPaths, MissingDirectory) {
  try {
    (void)io::load_scan_dataset("/nonexistent/scans");
    FAIL();
  } catch (const io::ScanDatasetError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scans: no such file"));
  }
}

}  // namespace
}  // namespace vsep
