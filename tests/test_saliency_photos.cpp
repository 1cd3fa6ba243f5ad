// Saliency on the photographs in data/images (licences in data/README.md): qualitative
// properties checked against regions read off the photographs, and the fast path against
// the reference path at full and at the released node's quarter resolution.

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "support/test_paths.hpp"
#include "test_saliency_metrics.hpp"
#include "vsep/kernels/saliency.hpp"

namespace vsep {
namespace {

// About 5 % of the pixels are kept (ties and the 8-bit histogram make it a little less).
constexpr double kMinKeptFraction = 0.03;
constexpr double kMaxKeptFraction = 0.06;
// Fraction of the kept pixels on the regions read off the photographs by eye.
constexpr double kMinKeptOnFace = 0.8;  // chelsea.png: eyes and nose
constexpr double kMinKeptOnCup = 0.5;   // coffee.png: the cup and its rim

using test::kept_fraction;
using test::kept_iou;
using test::kMinKeptIoU;
using test::kMinPearson;
using test::kMinPearsonSl;
using test::pearson;

cv::Mat load(const std::string& name) {
  const auto path = test::data_path("images") / name;
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << "cannot read " << path;
  return img;
}

SaliencyConfig at_scale(double scale) {
  SaliencyConfig c;
  c.processing_scale = scale;
  return c;
}

cv::Mat fast_saliency(const cv::Mat& img, const SaliencyConfig& c) {
  SaliencyModel model(c);
  cv::Mat out;
  EXPECT_EQ(model.compute(img, out), SaliencyStatus::kOk);
  return out;
}

/// Fraction of the kept pixels inside `box`.
double kept_inside(const cv::Mat& s, const cv::Rect& box) {
  return static_cast<double>(cv::countNonZero(s(box))) / static_cast<double>(cv::countNonZero(s));
}

const char* const kPhotos[] = {"coffee.png", "chelsea.png", "astronaut.png", "frame_752x480.jpg"};

TEST(SaliencyPhotos, FastAgreesWithReferenceOnEveryPhotograph) {
  for (const char* name : kPhotos) {
    const cv::Mat img = load(name);
    ASSERT_FALSE(img.empty());
    for (const double scale : {1.0, 0.25}) {
      const SaliencyConfig c = at_scale(scale);
      SaliencyModel model(c);
      cv::Mat fast;
      ASSERT_EQ(model.compute(img, fast), SaliencyStatus::kOk);
      SaliencyMaps maps;
      cv::Mat ref;
      ASSERT_EQ(reference_saliency(img, c, ref, &maps), SaliencyStatus::kOk);
      const double r = pearson(model.saliency_normalized(), maps.saliency);
      const double r_u8 = pearson(fast, ref);
      const double iou = kept_iou(fast, ref);
      std::printf(
          "[agreement] %-18s scale %.2f  pearson %.5f (>= %.4f), on S_l %.4f (>= %.2f)  kept IoU "
          "%.4f "
          "(>= %.2f)  kept %.2f%% / %.2f%%\n",
          name, scale, r, kMinPearson, r_u8, kMinPearsonSl, iou, kMinKeptIoU,
          100.0 * kept_fraction(fast), 100.0 * kept_fraction(ref));
      EXPECT_GE(r, kMinPearson) << name << " scale " << scale;
      EXPECT_GE(r_u8, kMinPearsonSl) << name << " scale " << scale;
      EXPECT_GE(iou, kMinKeptIoU) << name << " scale " << scale;
      for (int ch = 0; ch < kSaliencyChannels; ++ch) {
        const auto channel = static_cast<SaliencyChannel>(ch);
        EXPECT_GE(
            pearson(model.conspicuity(channel), maps.conspicuity[static_cast<std::size_t>(ch)]),
            kMinPearson)
            << name << " " << to_string(channel);
      }
    }
  }
}

TEST(SaliencyPhotos, KeepsAboutTheTopFivePercent) {
  // Equalisation spreads the values uniformly, so about 5 % lie above 243.2; ties and the
  // 8-bit histogram make it a little less.
  for (const char* name : kPhotos) {
    for (const double scale : {1.0, 0.25}) {
      const cv::Mat s = fast_saliency(load(name), at_scale(scale));
      EXPECT_EQ(s.type(), CV_8UC1);
      EXPECT_GT(kept_fraction(s), kMinKeptFraction) << name << " scale " << scale;
      EXPECT_LT(kept_fraction(s), kMaxKeptFraction) << name << " scale " << scale;
    }
  }
}

// Regions read off the photographs by eye (pixel boxes of the committed images).
TEST(SaliencyPhotos, TheCatsEyesAndNoseStandOut) {
  const cv::Rect face(130, 80, 220, 195);  // both eyes and the nose of chelsea.png (451 x 300)
  for (const double scale : {1.0, 0.25}) {
    const double inside = kept_inside(fast_saliency(load("chelsea.png"), at_scale(scale)), face);
    std::printf("[chelsea] scale %.2f: %.1f%% of the kept pixels on the eyes and nose\n", scale,
                100.0 * inside);
    EXPECT_GT(inside, kMinKeptOnFace) << scale;
  }
}

TEST(SaliencyPhotos, TheCupRimStandsOutAtFullResolution) {
  const cv::Rect cup(125, 10, 190, 150);  // the cup with its white rim in coffee.png (450 x 300)
  const double inside = kept_inside(fast_saliency(load("coffee.png"), at_scale(1.0)), cup);
  std::printf("[coffee] %.1f%% of the kept pixels on the cup\n", 100.0 * inside);
  EXPECT_GT(inside, kMinKeptOnCup);
}

TEST(SaliencyPhotos, ThePlainBackdropIsNeverSalient) {
  const cv::Rect backdrop(200, 0, 60, 110);  // grey studio backdrop in astronaut.png (384 x 384)
  for (const double scale : {1.0, 0.25}) {
    const cv::Mat s = fast_saliency(load("astronaut.png"), at_scale(scale));
    EXPECT_EQ(cv::countNonZero(s(backdrop)), 0) << scale;
  }
}

}  // namespace
}  // namespace vsep
