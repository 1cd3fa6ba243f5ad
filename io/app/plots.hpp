#pragma once
// Small charts drawn with OpenCV for `vsep compare` (no plotting library in Debian's C++
// stack that we would want to depend on): grouped bars with error bars, and lines over time.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vsep::cli {

struct BarGroup {
  std::string label;          // e.g. the scene
  std::vector<double> mean;   // one per series
  std::vector<double> stdev;  // same size
};

/// Bars of `series` (e.g. planners) for every group, with ±1 std error bars.
[[nodiscard]] cv::Mat bar_chart(const std::string& title, const std::string& y_label,
                                const std::vector<std::string>& series,
                                const std::vector<BarGroup>& groups, cv::Size size = {900, 420});

struct Line {
  std::string label;
  std::vector<cv::Point2d> points;  // (x, y) in data units
  int series = 0;                   // colour index
  int thickness = 2;
};

[[nodiscard]] cv::Mat line_chart(const std::string& title, const std::string& x_label,
                                 const std::string& y_label, const std::vector<Line>& lines,
                                 const std::vector<std::string>& series,
                                 cv::Size size = {440, 320});

/// Tiles images in rows of `per_row` on white.
[[nodiscard]] cv::Mat tile(const std::vector<cv::Mat>& images, int per_row);

}  // namespace vsep::cli
