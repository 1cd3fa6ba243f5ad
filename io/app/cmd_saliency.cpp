// vsep saliency IN -o OUT.png [--overlay] [--reference] [--scale S]
//
// Writes the saliency map S_l of one image (kernels/saliency.hpp): CV_8UC1, 0 where the
// robot would not look, 244..255 on the kept top ~5 %. With --overlay it writes instead a
// heat map of the normalised saliency blended over the photograph, with the outline of the
// kept pixels in white, for a person to see what the robot finds salient.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "images.hpp"
#include "vsep/kernels/saliency.hpp"

namespace vsep::cli {
namespace {

struct SaliencyOptions {
  std::string in, out;
  bool overlay = false;
  bool reference = false;
  double scale = SaliencyConfig{}.processing_scale;
};

cv::Mat read_image(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error("saliency: input '" + path + "' does not exist or is not a file");
  }
  // 8-bit or 16-bit colour; grey files are expanded to BGR.
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH);
  if (img.empty()) {
    throw std::runtime_error("saliency: cannot decode '" + path +
                             "': expected an image file OpenCV can read (PNG, JPEG, ...)");
  }
  return img;
}

/// Heat map (JET) of the normalised saliency blended over the photograph, more opaque where
/// saliency is higher (alpha 0.7 s), and the outline of the kept pixels of S_l in white.
cv::Mat overlay(const cv::Mat& photo, const cv::Mat& normalized, const cv::Mat& saliency_u8) {
  cv::Mat photo8;
  if (photo.depth() == CV_16U) {
    photo.convertTo(photo8, CV_8U, 1.0 / 257.0);
  } else {
    photo8 = photo;
  }
  cv::Mat level;
  normalized.convertTo(level, CV_8U, 255.0);
  cv::Mat heat;
  cv::applyColorMap(level, heat, cv::COLORMAP_JET);
  cv::Mat out(photo8.size(), CV_8UC3);
  for (int y = 0; y < out.rows; ++y) {
    const auto* p = photo8.ptr<cv::Vec3b>(y);
    const auto* h = heat.ptr<cv::Vec3b>(y);
    const float* s = normalized.ptr<float>(y);
    auto* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x) {
      const float alpha = 0.7f * s[x];  // the photograph shows through where nothing stands out
      for (int c = 0; c < 3; ++c) {
        o[x][c] = cv::saturate_cast<uint8_t>((1.0f - alpha) * static_cast<float>(p[x][c]) +
                                             alpha * static_cast<float>(h[x][c]));
      }
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat kept = saliency_u8 > 0;
  cv::findContours(kept, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const int thickness = std::max(1, std::min(out.cols, out.rows) / 300);
  cv::drawContours(out, contours, -1, cv::Scalar(255, 255, 255), thickness, cv::LINE_AA);
  return out;
}

int run_saliency(const SaliencyOptions& opt) {
  const cv::Mat img = read_image(opt.in);
  SaliencyConfig config;
  config.processing_scale = opt.scale;
  validate(config);  // a bad --scale fails here, naming the field

  cv::Mat saliency_u8, normalized;
  SaliencyStatus status = SaliencyStatus::kOk;
  const auto start = std::chrono::steady_clock::now();
  if (opt.reference) {
    SaliencyMaps maps;
    status = reference_saliency(img, config, saliency_u8, &maps);
    normalized = maps.saliency;
  } else {
    SaliencyModel model(config);
    status = model.compute(img, saliency_u8);
    normalized = model.saliency_normalized().clone();
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (status != SaliencyStatus::kOk) {
    throw std::runtime_error("saliency: '" + opt.in + "': " + to_string(status));
  }

  write_image(opt.out, opt.overlay ? overlay(img, normalized, saliency_u8) : saliency_u8);
  const double kept =
      100.0 * cv::countNonZero(saliency_u8) / static_cast<double>(saliency_u8.total());
  std::printf(
      "saliency: %s (%dx%d) -> %s%s: %.1f %% kept, %s path at scale %.3g, %.1f ms (one frame, with "
      "set-up)\n",
      opt.in.c_str(), img.cols, img.rows, opt.out.c_str(), opt.overlay ? " (overlay)" : "", kept,
      opt.reference ? "reference" : "fast", opt.scale, ms);
  return 0;
}

}  // namespace

void add_saliency(CLI::App& app, Runner& run) {
  auto* cmd = app.add_subcommand(
      "saliency", "Write the bottom-up saliency map S_l of an image (VOCUS2, paper IV-A.1)");
  auto opt = std::make_shared<SaliencyOptions>();
  cmd->add_option("IN", opt->in, "input image (PNG, JPEG, ...)")->required();
  cmd->add_option("-o,--out", opt->out, "output image (.png): S_l, or the overlay")->required();
  cmd->add_flag("--overlay", opt->overlay,
                "write a heat map over the photograph (kept pixels outlined) instead of S_l");
  cmd->add_flag("--reference", opt->reference, "use the slow reference path");
  cmd->add_option("--scale", opt->scale,
                  "processing resolution as a fraction of the input size, in (0, 1]")
      ->capture_default_str();
  cmd->callback([opt, &run] { run = [opt] { return run_saliency(*opt); }; });
}

}  // namespace vsep::cli
