// Saliency model (kernels/saliency.hpp) on synthetic stimuli and bad input; the fast path
// against the reference path. Photographs: test_saliency_photos.cpp.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_saliency_metrics.hpp"
#include "vsep/kernels/saliency.hpp"

namespace vsep {
namespace {

using test::kept_fraction;
using test::kept_iou;
using test::kMinKeptIoU;
using test::kMinPearson;
using test::kMinPearsonSl;
using test::pearson;

// A conspicuity map counts as silent below this (constant opponent planes give exactly
// constant blurs, so c - s is rounding noise of order 1e-8).
constexpr float kSilentConspicuity = 1e-6f;
// A map lit by its own stimulus peaks well above the rounding noise of the silent maps.
constexpr float kLitConspicuity = 1e-3f;
// Kept pixels are above 256 (1 - 0.05) = 243.2 after equalisation: 244 and up in 8 bits.
constexpr double kMinKeptU8 = 244.0;
// The peak of a single bright pixel's saliency: that pixel or a (diagonal) neighbour.
constexpr double kPeakOffset_px = 1.5;
// The peak of a disc stimulus lies within the disc (radius 12 px).
constexpr double kDiscRadius_px = 12.0;

SaliencyConfig full_resolution() {
  SaliencyConfig c;
  c.processing_scale = 1.0;
  return c;
}

cv::Mat grey_with_disc(cv::Size size, cv::Point centre, int radius, cv::Scalar background,
                       cv::Scalar disc) {
  cv::Mat img(size, CV_8UC3, background);
  cv::circle(img, centre, radius, disc, cv::FILLED, cv::LINE_8);
  return img;
}

struct SaliencyRun {
  cv::Mat u8;
  cv::Mat normalized;
  std::array<cv::Mat, kSaliencyChannels> conspicuity;
};

SaliencyRun run_fast(const cv::Mat& img, const SaliencyConfig& config) {
  SaliencyModel model(config);
  SaliencyRun r;
  EXPECT_EQ(model.compute(img, r.u8), SaliencyStatus::kOk);
  r.normalized = model.saliency_normalized().clone();
  for (int c = 0; c < kSaliencyChannels; ++c) {
    r.conspicuity[static_cast<std::size_t>(c)] =
        model.conspicuity(static_cast<SaliencyChannel>(c)).clone();
  }
  return r;
}

SaliencyRun run_reference(const cv::Mat& img, const SaliencyConfig& config) {
  SaliencyRun r;
  SaliencyMaps maps;
  EXPECT_EQ(reference_saliency(img, config, r.u8, &maps), SaliencyStatus::kOk);
  r.normalized = maps.saliency;
  r.conspicuity = maps.conspicuity;
  return r;
}

float max_of(const cv::Mat& m) {
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(m, &lo, &hi);
  return static_cast<float>(hi);
}

cv::Point argmax(const cv::Mat& m) {
  cv::Point p;
  cv::minMaxLoc(m, nullptr, nullptr, nullptr, &p);
  return p;
}

/// Fast against reference on one image: prints and checks the issue's targets.
void expect_agreement(const std::string& name, const cv::Mat& img, const SaliencyConfig& config) {
  const SaliencyRun fast = run_fast(img, config);
  const SaliencyRun ref = run_reference(img, config);
  const double r = pearson(fast.normalized, ref.normalized);
  const double r_u8 = pearson(fast.u8, ref.u8);
  const double iou = kept_iou(fast.u8, ref.u8);
  std::printf(
      "[agreement] %-24s pearson %.5f (>= %.4f), on S_l %.4f (>= %.2f)  kept IoU %.4f (>= %.2f)  "
      "kept %.2f%% "
      "/ "
      "%.2f%%\n",
      name.c_str(), r, kMinPearson, r_u8, kMinPearsonSl, iou, kMinKeptIoU,
      100.0 * kept_fraction(fast.u8), 100.0 * kept_fraction(ref.u8));
  EXPECT_GE(r, kMinPearson) << name;
  EXPECT_GE(r_u8, kMinPearsonSl) << name;
  EXPECT_GE(iou, kMinKeptIoU) << name;
}

// ---- configuration ----------------------------------------------------------------------

TEST(SaliencyConfig, DefaultsAreTheIssuesValues) {
  const SaliencyConfig c;
  EXPECT_EQ(c.center_sigma_px, 3.0);
  EXPECT_EQ(c.surround_sigma_px, 13.0);
  EXPECT_EQ(c.scales_per_octave, 2);
  EXPECT_EQ(c.first_octave, 0);
  EXPECT_EQ(c.last_octave, 4);
  EXPECT_EQ(c.keep_top_fraction, 0.05);
  EXPECT_EQ(c.processing_scale, 0.25);
  EXPECT_NO_THROW(validate(c));
}

TEST(SaliencyConfig, InvalidFieldsThrowNamingTheField) {
  const auto expect_bad = [](const char* field, auto mutate) {
    SaliencyConfig c;
    mutate(c);
    try {
      SaliencyModel model(c);
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    cv::Mat out;
    EXPECT_THROW((void)reference_saliency(cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(0)), c, out),
                 std::invalid_argument);
  };
  expect_bad("center_sigma_px", [](SaliencyConfig& c) { c.center_sigma_px = 0.0; });
  expect_bad("center_sigma_px", [](SaliencyConfig& c) { c.center_sigma_px = std::nan(""); });
  expect_bad("surround_sigma_px", [](SaliencyConfig& c) { c.surround_sigma_px = 3.0; });
  expect_bad("scales_per_octave", [](SaliencyConfig& c) { c.scales_per_octave = 0; });
  expect_bad("first_octave", [](SaliencyConfig& c) { c.first_octave = -1; });
  expect_bad("last_octave", [](SaliencyConfig& c) { c.last_octave = -1; });
  expect_bad("processing_scale", [](SaliencyConfig& c) { c.processing_scale = 0.0; });
  expect_bad("processing_scale", [](SaliencyConfig& c) { c.processing_scale = 2.0; });
  expect_bad("keep_top_fraction", [](SaliencyConfig& c) { c.keep_top_fraction = 0.0; });
  expect_bad("min_contrast", [](SaliencyConfig& c) { c.min_contrast = -1.0; });
}

// ---- synthetic stimuli --------------------------------------------------------------------

TEST(Saliency, RedDiscOnGreyPeaksInsideTheDiscAndKeepsPixelsAroundIt) {
  const cv::Point centre(70, 80);
  const int radius = 15;
  const cv::Mat img =
      grey_with_disc({200, 150}, centre, radius, cv::Scalar::all(128), cv::Scalar(0, 0, 255));
  for (const bool fast : {true, false}) {
    const SaliencyRun r =
        fast ? run_fast(img, full_resolution()) : run_reference(img, full_resolution());
    const cv::Point peak = argmax(r.normalized);
    EXPECT_LE(cv::norm(peak - centre), radius) << (fast ? "fast" : "reference") << " peak " << peak;
    ASSERT_GT(cv::countNonZero(r.u8), 0);
    // Every kept pixel is on the disc or in a ring around it.
    int far = 0;
    for (int y = 0; y < r.u8.rows; ++y) {
      for (int x = 0; x < r.u8.cols; ++x) {
        if (r.u8.at<uint8_t>(y, x) > 0 && cv::norm(cv::Point(x, y) - centre) > 2.5 * radius) ++far;
      }
    }
    EXPECT_EQ(far, 0) << (fast ? "fast" : "reference");
    // The kept pixels are the values above 256 (1 - 0.05) after equalisation.
    double lo = 0.0;
    cv::minMaxLoc(r.u8, &lo, nullptr, nullptr, nullptr, r.u8 > 0);
    EXPECT_GE(lo, kMinKeptU8);
  }
  expect_agreement("red disc", img, full_resolution());
}

TEST(Saliency, UniformImagesKeepNothing) {
  for (const cv::Scalar& colour :
       {cv::Scalar::all(0), cv::Scalar::all(128), cv::Scalar(30, 200, 90)}) {
    const cv::Mat img(120, 160, CV_8UC3, colour);
    for (const double scale : {1.0, 0.25}) {
      SaliencyConfig c;
      c.processing_scale = scale;
      const SaliencyRun fast = run_fast(img, c);
      const SaliencyRun ref = run_reference(img, c);
      EXPECT_EQ(cv::countNonZero(fast.u8), 0) << colour << " scale " << scale;
      EXPECT_EQ(cv::countNonZero(ref.u8), 0) << colour << " scale " << scale;
      EXPECT_EQ(fast.u8.size(), img.size());
    }
  }
}

/// Mid grey with uniform noise of ±`amplitude` grey levels per pixel (seeded).
cv::Mat noisy_grey(cv::Size size, int amplitude, uint64_t seed) {
  cv::Mat noise(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(128 - amplitude),
           cv::Scalar::all(128 + amplitude + 1));
  return noise;
}

/// Pixels where `r` (with a floor at `floor_n` on the normalised scale) differs from the floor's
/// definition: kept iff kept by `plain` (the same image without the floor) and at or above the
/// floor. Pixels within `rounding` of the floor may go either way and are not counted.
int pixels_off_the_floor_rule(const SaliencyRun& r, const SaliencyRun& plain, float floor_n,
                              float rounding) {
  int differ = 0;
  for (int y = 0; y < r.u8.rows; ++y)
    for (int x = 0; x < r.u8.cols; ++x) {
      const float n = r.normalized.at<float>(y, x);
      if (std::abs(n - floor_n) <= rounding) continue;
      const bool want = plain.u8.at<uint8_t>(y, x) > 0 && n >= floor_n;
      differ += want != (r.u8.at<uint8_t>(y, x) > 0) ? 1 : 0;
    }
  return differ;
}

TEST(Saliency, ConspicuityFloorDropsFaintTextureAndKeepsAStrongObject) {
  constexpr double kFloor = 4.0;      // kept pixels need 4 x the median raw saliency
  constexpr float kRounding = 1e-6f;  // of the normalised scale
  SaliencyConfig with = full_resolution();
  with.min_peak_over_median = kFloor;
  const cv::Mat texture = noisy_grey({200, 150}, 6, 3);
  // Without the floor the top fraction always keeps something, even of faint texture.
  EXPECT_GT(cv::countNonZero(run_fast(texture, full_resolution()).u8), 0);
  EXPECT_EQ(cv::countNonZero(run_fast(texture, with).u8), 0);
  EXPECT_EQ(cv::countNonZero(run_reference(texture, with).u8), 0);

  cv::Mat object = texture.clone();
  const cv::Point centre(70, 80);
  cv::circle(object, centre, 15, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_8);
  for (const bool fast : {true, false}) {
    const SaliencyRun r = fast ? run_fast(object, with) : run_reference(object, with);
    const SaliencyRun plain =
        fast ? run_fast(object, full_resolution()) : run_reference(object, full_resolution());
    ASSERT_GT(cv::countNonZero(r.u8), 0) << fast;
    // The definition: kept = kept without the floor and raw >= k median(raw), where the raw
    // map is the mean of the conspicuity maps (at full resolution, the input size).
    const cv::Mat raw =
        (r.conspicuity[0] + r.conspicuity[1] + r.conspicuity[2]) / static_cast<double>(3);
    std::vector<float> v(raw.begin<float>(), raw.end<float>());
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(raw, &lo, &hi);
    const auto floor_n = static_cast<float>((kFloor * v[v.size() / 2] - lo) / (hi - lo));
    EXPECT_EQ(pixels_off_the_floor_rule(r, plain, floor_n, kRounding), 0)
        << (fast ? "fast" : "reference");
  }
}

TEST(Saliency, AbsoluteConspicuityFloorKeepsOnlyWhatStandsOut) {
  constexpr float kRounding = 1e-6f;  // of the normalised scale
  const cv::Mat texture = noisy_grey({200, 150}, 6, 3);
  cv::Mat object = texture.clone();
  cv::circle(object, cv::Point(70, 80), 15, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_8);
  // The floor between the texture's raw peak and the object's: derived from the maps, not
  // a constant, so that the test holds whatever the model's absolute scale.
  const auto raw_of = [](const SaliencyRun& r) {
    return cv::Mat((r.conspicuity[0] + r.conspicuity[1] + r.conspicuity[2]) /
                   static_cast<double>(3));
  };
  double tex_hi = 0.0, obj_hi = 0.0;
  cv::minMaxLoc(raw_of(run_reference(texture, full_resolution())), nullptr, &tex_hi);
  cv::minMaxLoc(raw_of(run_reference(object, full_resolution())), nullptr, &obj_hi);
  ASSERT_LT(2.0 * tex_hi, obj_hi);
  SaliencyConfig with = full_resolution();
  with.min_conspicuity = 1.5 * tex_hi;
  EXPECT_GT(cv::countNonZero(run_fast(texture, full_resolution()).u8), 0);
  EXPECT_EQ(cv::countNonZero(run_fast(texture, with).u8), 0);
  EXPECT_EQ(cv::countNonZero(run_reference(texture, with).u8), 0);
  for (const bool fast : {true, false}) {
    const SaliencyRun r = fast ? run_fast(object, with) : run_reference(object, with);
    const SaliencyRun plain =
        fast ? run_fast(object, full_resolution()) : run_reference(object, full_resolution());
    ASSERT_GT(cv::countNonZero(r.u8), 0) << fast;
    // The definition: kept = kept without the floor and raw >= min_conspicuity.
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(raw_of(r), &lo, &hi);
    const auto floor_n = static_cast<float>((with.min_conspicuity - lo) / (hi - lo));
    EXPECT_EQ(pixels_off_the_floor_rule(r, plain, floor_n, kRounding), 0)
        << (fast ? "fast" : "reference");
  }
  // Above every pixel's raw saliency: nothing, also for the object.
  with.min_conspicuity = 2.0 * obj_hi;
  EXPECT_EQ(cv::countNonZero(run_fast(object, with).u8), 0);
}

TEST(Saliency, SingleBrightPixelIsThePeak) {
  cv::Mat img(101, 121, CV_8UC3, cv::Scalar::all(0));
  const cv::Point pixel(60, 45);
  img.at<cv::Vec3b>(pixel) = cv::Vec3b(255, 255, 255);
  for (const bool fast : {true, false}) {
    const SaliencyRun r =
        fast ? run_fast(img, full_resolution()) : run_reference(img, full_resolution());
    EXPECT_LE(cv::norm(argmax(r.normalized) - pixel), kPeakOffset_px)
        << (fast ? "fast" : "reference");
    ASSERT_GT(cv::countNonZero(r.u8), 0);
    cv::Mat kept_points;
    cv::findNonZero(r.u8, kept_points);
    const cv::Rect box = cv::boundingRect(kept_points);
    EXPECT_TRUE(box.contains(pixel));
    EXPECT_LE(box.width, 25);  // a compact blob around the pixel
    EXPECT_LE(box.height, 25);
  }
  expect_agreement("single bright pixel", img, full_resolution());
}

TEST(Saliency, CheckerboardIsSymmetricAndPeriodicInside) {
  constexpr int kSquare = 16, kSide = 384;
  cv::Mat img(kSide, kSide, CV_8UC3);
  for (int y = 0; y < kSide; ++y) {
    for (int x = 0; x < kSide; ++x) {
      const bool white = ((x / kSquare) + (y / kSquare)) % 2 == 0;
      img.at<cv::Vec3b>(y, x) = white ? cv::Vec3b(230, 230, 230) : cv::Vec3b(25, 25, 25);
    }
  }
  // Symmetric under transposition (so is the board) and periodic away from the borders,
  // where replicated borders break the pattern. Tolerances on the [0,1] normalised map.
  constexpr float kSymmetryTolerance = 1e-3f;
  constexpr float kPeriodTolerance = 0.005f;
  const cv::Rect inside(128, 128, 96, 96);
  for (const bool fast : {true, false}) {
    const SaliencyRun r =
        fast ? run_fast(img, full_resolution()) : run_reference(img, full_resolution());
    const cv::Mat s = r.normalized;
    const double asym = cv::norm(s, s.t(), cv::NORM_INF);
    const cv::Rect shifted_x = inside + cv::Point(2 * kSquare, 0);
    const cv::Rect shifted_y = inside + cv::Point(0, 2 * kSquare);
    const double period_x = cv::norm(s(inside), s(shifted_x), cv::NORM_INF);
    const double period_y = cv::norm(s(inside), s(shifted_y), cv::NORM_INF);
    std::printf(
        "[checkerboard] %-9s |S - S^T| %.2e  |S(x) - S(x+2a)| %.4f  |S(y) - S(y+2a)| %.4f\n",
        fast ? "fast" : "reference", asym, period_x, period_y);
    EXPECT_LE(asym, kSymmetryTolerance);
    EXPECT_LE(period_x, kPeriodTolerance);
    EXPECT_LE(period_y, kPeriodTolerance);
  }
  expect_agreement("checkerboard", img, full_resolution());
}

TEST(Saliency, EachChannelLightsUpItsOwnConspicuityMap) {
  // Stimuli that differ from the grey background in one opponent channel only, eq. (1).
  struct Stimulus {
    SaliencyChannel channel;
    cv::Scalar bgr;
  };
  const Stimulus stimuli[] = {
      {SaliencyChannel::kIntensity, cv::Scalar(200, 200, 200)},   // I only
      {SaliencyChannel::kRedGreen, cv::Scalar(128, 96, 160)},     // R+G, B kept: RG only
      {SaliencyChannel::kBlueYellow, cv::Scalar(176, 104, 104)},  // R = G, R+G+B kept: BY only
  };
  for (const Stimulus& st : stimuli) {
    const cv::Mat img = grey_with_disc({160, 120}, {80, 60}, 12, cv::Scalar::all(128), st.bgr);
    for (const bool fast : {true, false}) {
      const SaliencyRun r =
          fast ? run_fast(img, full_resolution()) : run_reference(img, full_resolution());
      for (int c = 0; c < kSaliencyChannels; ++c) {
        const float peak = max_of(r.conspicuity[static_cast<std::size_t>(c)]);
        if (static_cast<SaliencyChannel>(c) == st.channel) {
          EXPECT_GT(peak, kLitConspicuity)
              << to_string(st.channel) << " own map, " << (fast ? "fast" : "ref");
        } else {
          EXPECT_LT(peak, kSilentConspicuity)
              << to_string(static_cast<SaliencyChannel>(c)) << " lit by a " << to_string(st.channel)
              << " stimulus, " << (fast ? "fast" : "ref");
        }
      }
      EXPECT_LE(cv::norm(argmax(r.normalized) - cv::Point(80, 60)), kDiscRadius_px);
    }
  }
}

TEST(Saliency, FastAgreesWithReferenceAcrossConfigurations) {
  cv::Mat img(150, 200, CV_8UC3, cv::Scalar(90, 110, 120));
  cv::circle(img, {50, 50}, 14, cv::Scalar(0, 0, 255), cv::FILLED);
  cv::rectangle(img, {120, 30}, {170, 60}, cv::Scalar(255, 200, 0), cv::FILLED);
  cv::circle(img, {140, 110}, 9, cv::Scalar(240, 240, 240), cv::FILLED);
  cv::line(img, {10, 140}, {190, 100}, cv::Scalar(20, 20, 20), 3);

  expect_agreement("defaults (scale 0.25)", img, SaliencyConfig{});
  expect_agreement("full resolution", img, full_resolution());
  SaliencyConfig c = full_resolution();
  c.first_octave = 1;
  expect_agreement("first_octave 1", img, c);
  c = full_resolution();
  c.scales_per_octave = 1;
  expect_agreement("1 scale per octave", img, c);
  c.scales_per_octave = 3;
  expect_agreement("3 scales per octave", img, c);
  c = full_resolution();
  c.center_sigma_px = 1.0;
  c.surround_sigma_px = 4.0;  // sigma_x 3.9: surround at full octave resolution
  expect_agreement("small surround", img, c);
  c = full_resolution();
  c.last_octave = 2;
  expect_agreement("last_octave 2", img, c);
  c.processing_scale = 0.5;
  expect_agreement("odd sizes (scale 0.5)", img(cv::Rect(0, 0, 187, 133)), c);
}

// ---- bad and unusual input -----------------------------------------------------------------

TEST(SaliencyInput, EmptyImageIsRejectedAndTheOutputLeftAlone) {
  SaliencyModel model;
  cv::Mat out(3, 3, CV_8UC1, cv::Scalar(7));
  EXPECT_EQ(model.compute(cv::Mat(), out), SaliencyStatus::kEmptyImage);
  EXPECT_EQ(reference_saliency(cv::Mat(), SaliencyConfig{}, out), SaliencyStatus::kEmptyImage);
  EXPECT_EQ(cv::countNonZero(out != 7), 0);
  EXPECT_EQ(model.compute(cv::Mat(0, 5, CV_8UC3), out), SaliencyStatus::kEmptyImage);
}

TEST(SaliencyInput, UnsupportedTypesAreRejected) {
  SaliencyModel model;
  cv::Mat out;
  for (const int type : {CV_8UC2, CV_8UC4, CV_64FC3, CV_16SC3, CV_32SC1}) {
    const cv::Mat img(10, 10, type, cv::Scalar::all(1));
    EXPECT_EQ(model.compute(img, out), SaliencyStatus::kUnsupportedType) << type;
    EXPECT_EQ(reference_saliency(img, SaliencyConfig{}, out), SaliencyStatus::kUnsupportedType);
  }
  const int dims[] = {4, 4, 4};
  EXPECT_EQ(model.compute(cv::Mat(3, dims, CV_8UC3, cv::Scalar::all(0)), out),
            SaliencyStatus::kUnsupportedType);
  EXPECT_TRUE(out.empty());
  EXPECT_NE(std::string(to_string(SaliencyStatus::kUnsupportedType)).find("channels"),
            std::string::npos);
}

TEST(SaliencyInput, TinyImagesAreHandled) {
  // Down to 1 x 1 the model runs with as many octaves as fit (one for 1 x 1, two for 2 x 2);
  // the map has the input size and keeps the most salient pixel.
  for (const cv::Size& size : {cv::Size(2, 2), cv::Size(3, 1), cv::Size(1, 7), cv::Size(4, 4)}) {
    cv::Mat img(size, CV_8UC3);
    cv::randu(img, 0, 256);
    for (const double scale : {1.0, 0.25}) {
      SaliencyConfig c;
      c.processing_scale = scale;
      const SaliencyRun fast = run_fast(img, c);
      const SaliencyRun ref = run_reference(img, c);
      ASSERT_EQ(fast.u8.size(), size);
      ASSERT_EQ(ref.u8.size(), size);
      EXPECT_EQ(fast.u8.type(), CV_8UC1);
      if (scale == 1.0) {
        EXPECT_GT(fast.u8.at<uint8_t>(argmax(fast.normalized)), 0) << size;
        EXPECT_GT(ref.u8.at<uint8_t>(argmax(ref.normalized)), 0) << size;
      } else {
        // Processed at 1 x 1 (0.25 of at most 7 pixels): flat, nothing kept.
        EXPECT_EQ(cv::countNonZero(fast.u8), 0) << size;
        EXPECT_EQ(cv::countNonZero(ref.u8), 0) << size;
      }
    }
  }
  // 1 x 1: a single value, so the map is flat and empty.
  const SaliencyRun one = run_fast(cv::Mat(1, 1, CV_8UC3, cv::Scalar(1, 2, 3)), full_resolution());
  ASSERT_EQ(one.u8.size(), cv::Size(1, 1));
  EXPECT_EQ(one.u8.at<uint8_t>(0, 0), 0);
}

TEST(SaliencyInput, GreyInputEqualsTheReplicatedColourImage) {
  cv::Mat grey(90, 120, CV_8UC1, cv::Scalar(60));
  cv::circle(grey, {40, 45}, 10, cv::Scalar(220), cv::FILLED);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const SaliencyRun a = run_fast(grey, full_resolution());
  const SaliencyRun b = run_fast(bgr, full_resolution());
  EXPECT_EQ(cv::countNonZero(a.u8 != b.u8), 0);
  EXPECT_EQ(cv::norm(a.normalized, b.normalized, cv::NORM_INF), 0.0);
  EXPECT_EQ(max_of(a.conspicuity[1]), 0.0f);  // RG = BY = 0 exactly
  EXPECT_EQ(max_of(a.conspicuity[2]), 0.0f);
  EXPECT_GT(cv::countNonZero(a.u8), 0);
}

TEST(SaliencyInput, SixteenBitAndFloatInputMatchEightBit) {
  const cv::Mat img =
      grey_with_disc({160, 120}, {60, 50}, 14, cv::Scalar(40, 120, 90), cv::Scalar(250, 30, 200));
  const SaliencyRun ref8 = run_fast(img, full_resolution());
  cv::Mat img16, img32;
  img.convertTo(img16, CV_16U, 257.0);  // 255 * 257 = 65535
  img.convertTo(img32, CV_32F, 1.0 / 255.0);
  // Only the rounding of the [0,1] scaling differs.
  constexpr double kMaxDifference = 1e-4;
  constexpr double kMinInputDepthKeptIoU = 0.98;  // the same rounding may flip a few kept pixels
  for (const cv::Mat* m : {&img16, &img32}) {
    const SaliencyRun r = run_fast(*m, full_resolution());
    const double diff = cv::norm(r.normalized, ref8.normalized, cv::NORM_INF);
    std::printf("[input depth] %s: max |S - S_8U| %.2e (<= %.0e), kept IoU %.4f\n",
                m->depth() == CV_16U ? "16U" : "32F", diff, kMaxDifference,
                kept_iou(r.u8, ref8.u8));
    EXPECT_LE(diff, kMaxDifference);
    EXPECT_GE(kept_iou(r.u8, ref8.u8), kMinInputDepthKeptIoU);
  }
  cv::Mat bad = img32.clone();
  bad.at<cv::Vec3f>(3, 4)[1] = std::numeric_limits<float>::quiet_NaN();
  SaliencyModel model(full_resolution());
  cv::Mat out;
  EXPECT_EQ(model.compute(bad, out), SaliencyStatus::kNonFiniteInput);
  bad.at<cv::Vec3f>(3, 4)[1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(reference_saliency(bad, full_resolution(), out), SaliencyStatus::kNonFiniteInput);
}

TEST(SaliencyInput, NonContiguousViewsAreReadInPlace) {
  cv::Mat big(200, 260, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::circle(big, {120, 90}, 16, cv::Scalar(0, 200, 255), cv::FILLED);
  const cv::Mat view = big(cv::Rect(37, 21, 171, 133));
  ASSERT_FALSE(view.isContinuous());
  for (const double scale : {1.0, 0.25}) {
    SaliencyConfig c;
    c.processing_scale = scale;
    const SaliencyRun a = run_fast(view, c);
    const SaliencyRun b = run_fast(view.clone(), c);
    EXPECT_EQ(cv::countNonZero(a.u8 != b.u8), 0);
    EXPECT_EQ(cv::norm(a.normalized, b.normalized, cv::NORM_INF), 0.0);
    cv::Mat ref_view, ref_copy;
    ASSERT_EQ(reference_saliency(view, c, ref_view), SaliencyStatus::kOk);
    ASSERT_EQ(reference_saliency(view.clone(), c, ref_copy), SaliencyStatus::kOk);
    EXPECT_EQ(cv::countNonZero(ref_view != ref_copy), 0);
  }
}

// ---- sizes, reuse and threads --------------------------------------------------------------

TEST(SaliencyModel, OutputHasTheInputSizeAtAnyProcessingScale) {
  cv::Mat img(77, 101, CV_8UC3);
  cv::randu(img, 0, 256);
  for (const double scale : {1.0, 0.5, 0.25, 0.1}) {
    SaliencyConfig c;
    c.processing_scale = scale;
    const SaliencyRun r = run_fast(img, c);
    EXPECT_EQ(r.u8.size(), img.size()) << scale;
    EXPECT_EQ(r.normalized.size(), img.size()) << scale;
    EXPECT_EQ(r.conspicuity[0].size(), cv::Size(static_cast<int>(std::lround(101 * scale)),
                                                static_cast<int>(std::lround(77 * scale))));
  }
}

TEST(SaliencyModel, ReusesItsBuffersAndKeepsNoStateBetweenFrames) {
  cv::Mat a(120, 160, CV_8UC3), b(120, 160, CV_8UC3), small(60, 80, CV_8UC3);
  cv::randu(a, 0, 256);
  cv::randu(b, 0, 256);
  cv::randu(small, 0, 256);
  SaliencyModel model(full_resolution());
  cv::Mat out;
  ASSERT_EQ(model.compute(a, out), SaliencyStatus::kOk);
  const uchar* conspicuity_data = model.conspicuity(SaliencyChannel::kIntensity).data;
  const uchar* out_data = out.data;
  ASSERT_EQ(model.compute(b, out), SaliencyStatus::kOk);
  EXPECT_EQ(model.conspicuity(SaliencyChannel::kIntensity).data, conspicuity_data);
  EXPECT_EQ(out.data, out_data);
  const cv::Mat out_b = out.clone();
  ASSERT_EQ(model.compute(small, out), SaliencyStatus::kOk);
  ASSERT_EQ(model.compute(b, out), SaliencyStatus::kOk);
  EXPECT_EQ(cv::countNonZero(out != out_b), 0);
  EXPECT_EQ(cv::countNonZero(run_fast(b, full_resolution()).u8 != out_b), 0);
}

TEST(SaliencyModel, ResultIsIdenticalForOneAndTwoThreads) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(80, 90, 100));
  cv::randu(img(cv::Rect(40, 40, 100, 80)), 0, 256);
  cv::circle(img, {230, 150}, 25, cv::Scalar(10, 220, 240), cv::FILLED);
  SaliencyRun runs[2];
  int threads[2] = {1, 2};
  for (int i = 0; i < 2; ++i) {
    tbb::task_arena arena(threads[i]);
    arena.execute([&] { runs[i] = run_fast(img, full_resolution()); });
  }
  EXPECT_EQ(cv::countNonZero(runs[0].u8 != runs[1].u8), 0);
  EXPECT_EQ(cv::norm(runs[0].normalized, runs[1].normalized, cv::NORM_INF), 0.0);
  for (int c = 0; c < kSaliencyChannels; ++c) {
    const auto i = static_cast<std::size_t>(c);
    EXPECT_EQ(cv::norm(runs[0].conspicuity[i], runs[1].conspicuity[i], cv::NORM_INF), 0.0);
  }
}

}  // namespace
}  // namespace vsep
