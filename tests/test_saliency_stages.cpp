// The stages that the fast path and the reference path of the saliency model share
// (kernels/src/saliency_stages.hpp): the opponent planes of eq. (1) and the finishing step
// (min-max normalisation, 8 bits, histogram equalisation, threshold to zero at
// 256 (1 - keep_top_fraction), the conspicuity floors). test_saliency compares the two paths
// with each other, so a bug here would show in neither; these cases check the stages against
// their definitions, computed here in double on inputs whose answer is known (issue 28).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>

#include "saliency_stages.hpp"
#include "vsep/kernels/saliency.hpp"

namespace vsep {
namespace {

using saliency_detail::finish;
using saliency_detail::FinishBuffers;
using saliency_detail::opponent_plane;
using saliency_detail::split_bgr;

// Eq. (1) on the [0, 1] scale, in double: I = (R + G + B) / 3, RG = R - G, BY = B - (R + G) / 2.
double eq1(SaliencyChannel c, double r, double g, double b) {
  switch (c) {
    case SaliencyChannel::kIntensity:
      return (r + g + b) / 3.0;
    case SaliencyChannel::kRedGreen:
      return r - g;
    case SaliencyChannel::kBlueYellow:
      return b - 0.5 * (r + g);
  }
  return 0.0;
}

TEST(SaliencyStages, OpponentPlanesAreEquationOneInTheOpenCvChannelOrder) {
  // Pure colours first (a swapped B/R plane or a sign error shows at once), then random BGR.
  cv::Mat img(4, 67, CV_8UC3);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(
          static_cast<uint8_t>(u(rng)), static_cast<uint8_t>(u(rng)), static_cast<uint8_t>(u(rng)));
  img.at<cv::Vec3b>(0, 0) = {0, 0, 255};  // red (OpenCV: B, G, R)
  img.at<cv::Vec3b>(0, 1) = {255, 0, 0};  // blue
  img.at<cv::Vec3b>(0, 2) = {0, 255, 0};  // green
  std::array<cv::Mat, 3> bgr;
  split_bgr(img, bgr);
  constexpr double kTol = 1e-6;  // float arithmetic on values <= 1
  for (int c = 0; c < kSaliencyChannels; ++c) {
    const auto ch = static_cast<SaliencyChannel>(c);
    cv::Mat plane;
    opponent_plane(bgr, ch, plane);
    ASSERT_EQ(plane.type(), CV_32FC1);
    ASSERT_EQ(plane.size(), img.size());
    double worst = 0.0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        const double want = eq1(ch, p[2] / 255.0, p[1] / 255.0, p[0] / 255.0);
        worst = std::max(worst, std::abs(plane.at<float>(y, x) - want));
      }
    EXPECT_LE(worst, kTol) << to_string(ch);
  }
  cv::Mat rg, by;
  opponent_plane(bgr, SaliencyChannel::kRedGreen, rg);
  opponent_plane(bgr, SaliencyChannel::kBlueYellow, by);
  EXPECT_FLOAT_EQ(rg.at<float>(0, 0), 1.0f);   // red: R - G = 1
  EXPECT_FLOAT_EQ(by.at<float>(0, 0), -0.5f);  // red: B - (R + G)/2
  EXPECT_FLOAT_EQ(by.at<float>(0, 1), 1.0f);   // blue
  EXPECT_FLOAT_EQ(rg.at<float>(0, 2), -1.0f);  // green

  // 16-bit and float input: the same planes on the [0, 1] scale.
  cv::Mat img16, img32;
  img.convertTo(img16, CV_16UC3, 257.0);  // 255 -> 65535
  img.convertTo(img32, CV_32FC3, 1.0 / 255.0);
  for (const cv::Mat* other : {&img16, &img32}) {
    std::array<cv::Mat, 3> planes;
    split_bgr(*other, planes);
    for (int c = 0; c < kSaliencyChannels; ++c) {
      cv::Mat a, b;
      opponent_plane(bgr, static_cast<SaliencyChannel>(c), a);
      opponent_plane(planes, static_cast<SaliencyChannel>(c), b);
      EXPECT_LE(cv::norm(a, b, cv::NORM_INF), kTol) << "depth " << other->depth();
    }
  }
}

/// finish() on a `mean` map of one row: a ramp of 256 distinct values from `lo` in steps of
/// `step`, in a shuffled order (so that the kept pixels are found by value, not by place).
struct Ramp {
  cv::Mat mean;
  std::vector<int> rank;  // rank[x]: the ramp index of pixel x
};
Ramp ramp(double lo, double step) {
  Ramp r;
  r.mean.create(1, 256, CV_32FC1);
  r.rank.resize(256);
  for (int i = 0; i < 256; ++i)
    r.rank[static_cast<std::size_t>(i)] = i;
  std::mt19937 rng(3);
  std::shuffle(r.rank.begin(), r.rank.end(), rng);
  for (int x = 0; x < 256; ++x)
    r.mean.at<float>(0, x) = static_cast<float>(lo + step * r.rank[static_cast<std::size_t>(x)]);
  return r;
}

TEST(SaliencyStages, FinishNormalisesEqualisesAndKeepsTheTopFraction) {
  const Ramp r = ramp(0.02, 0.001);
  SaliencyConfig config;  // keep_top_fraction 0.05, no floors
  FinishBuffers buf;
  buf.mean = r.mean.clone();
  cv::Mat s;
  finish(buf, r.mean.size(), config, s);
  ASSERT_EQ(s.type(), CV_8UC1);
  // Min-max normalisation: rank / 255 (float rounding only).
  for (int x = 0; x < 256; ++x)
    EXPECT_NEAR(buf.normalized.at<float>(0, x), r.rank[static_cast<std::size_t>(x)] / 255.0, 1e-5);
  // 256 distinct levels, each once: equalisation is the identity up to one level, and the
  // threshold keeps v > 256 (1 - 0.05) = 243.2, i.e. the top 12 ranks (244 ... 255), exactly
  // the pixels of highest raw saliency.
  int kept = 0;
  for (int x = 0; x < 256; ++x) {
    const int rank = r.rank[static_cast<std::size_t>(x)];
    const int v = s.at<uint8_t>(0, x);
    if (v > 0) {
      ++kept;
      EXPECT_GE(v, 244) << "x " << x;
      EXPECT_GE(rank, 243) << "x " << x;
    }
    if (rank >= 245) {
      EXPECT_GT(v, 0) << "rank " << rank;
    }
  }
  EXPECT_GE(kept, 11);
  EXPECT_LE(kept, 13);
  EXPECT_NEAR(kept / 256.0, config.keep_top_fraction, 0.01);
}

TEST(SaliencyStages, FinishAppliesTheFloorsAndLeavesFlatFramesEmpty) {
  const Ramp r = ramp(0.0, 0.0001);  // raw saliency 0 ... 0.0255
  FinishBuffers buf;
  cv::Mat s;
  SaliencyConfig config;
  // The absolute floor (min_conspicuity) above the frame's peak: nothing is kept.
  config.min_conspicuity = 0.03;
  buf.mean = r.mean.clone();
  finish(buf, r.mean.size(), config, s);
  EXPECT_EQ(cv::countNonZero(s), 0);
  // A floor at raw 0.02495: of the top 12 ranks (244 ... 255, raw 0.0244 ... 0.0255) only
  // ranks 250 ... 255 stay.
  config.min_conspicuity = 0.02495;
  buf.mean = r.mean.clone();
  finish(buf, r.mean.size(), config, s);
  for (int x = 0; x < 256; ++x) {
    const int rank = r.rank[static_cast<std::size_t>(x)];
    EXPECT_EQ(s.at<uint8_t>(0, x) > 0, rank >= 250) << "rank " << rank;
  }
  // min_peak_over_median 2: floor at 2 x median raw (median rank 128: 0.0128 -> 0.0256): above
  // the peak, nothing stays.
  config.min_conspicuity = 0.0;
  config.min_peak_over_median = 2.0;
  buf.mean = r.mean.clone();
  finish(buf, r.mean.size(), config, s);
  EXPECT_EQ(cv::countNonZero(s), 0);
  // A flat frame (max - min below min_contrast): all zero, normalised map too.
  config = SaliencyConfig{};
  buf.mean = cv::Mat(8, 8, CV_32FC1, cv::Scalar(0.5));
  buf.mean.at<float>(3, 3) = 0.5f + 0.5f * static_cast<float>(config.min_contrast);
  finish(buf, buf.mean.size(), config, s);
  EXPECT_EQ(cv::countNonZero(s), 0);
  EXPECT_EQ(cv::countNonZero(buf.normalized), 0);
}

}  // namespace
}  // namespace vsep
