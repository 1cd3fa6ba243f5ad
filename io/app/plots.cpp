#include "plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace vsep::cli {
namespace {

const cv::Scalar kSeries[] = {{40, 120, 230}, {180, 110, 40}, {60, 170, 60}, {150, 60, 160}};
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar colour(int i) {
  return kSeries[static_cast<std::size_t>(i) % 4];
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          cv::Scalar c = kBlack, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, c, thickness, cv::LINE_AA);
}
int text_width(const std::string& s, double scale = 0.45) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, 1, &base).width;
}

/// A "nice" axis maximum and tick step for data up to `hi`.
std::pair<double, double> axis(double hi) {
  if (!(hi > 0.0)) return {1.0, 0.25};
  const double raw = hi / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  return {step * std::ceil(hi / step), step};
}

std::string number(double v) {
  char buf[32];
  if (std::abs(v) >= 100 || v == std::floor(v))
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.2g", v);
  return buf;
}

struct Frame {
  cv::Rect plot;
  double x0, x1, y0, y1;
  [[nodiscard]] cv::Point map(double x, double y) const {
    return {
        plot.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * plot.width)),
        plot.y + plot.height - static_cast<int>(std::lround((y - y0) / (y1 - y0) * plot.height))};
  }
};

/// Axes, y grid with ticks, title and y label.
Frame axes(cv::Mat& img, const std::string& title, const std::string& y_label, double y_hi,
           int bottom_margin) {
  const auto [top, step] = axis(y_hi);
  Frame f{cv::Rect(70, 40, img.cols - 90, img.rows - 40 - bottom_margin), 0.0, 1.0, 0.0, top};
  text(img, title, {f.plot.x, 24}, 0.55, kBlack, 1);
  for (double y = 0.0; y <= top + 1e-9; y += step) {
    const cv::Point p = f.map(0.0, y);
    cv::line(img, {f.plot.x, p.y}, {f.plot.x + f.plot.width, p.y}, kGrid, 1);
    const std::string s = number(y);
    text(img, s, {f.plot.x - 8 - text_width(s, 0.4), p.y + 4}, 0.4);
  }
  cv::rectangle(img, f.plot, kBlack, 1);
  // y label, rotated.
  cv::Mat label(22, text_width(y_label) + 8, CV_8UC3, kWhite);
  text(label, y_label, {4, 16});
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int y = std::max(0, f.plot.y + (f.plot.height - rotated.rows) / 2);
  if (y + rotated.rows <= img.rows) rotated.copyTo(img(cv::Rect(4, y, rotated.cols, rotated.rows)));
  return f;
}

void legend(cv::Mat& img, const std::vector<std::string>& series, cv::Point at) {
  for (std::size_t i = 0; i < series.size(); ++i) {
    const cv::Point p{at.x, at.y + static_cast<int>(i) * 18};
    cv::rectangle(img, cv::Rect(p.x, p.y - 10, 14, 12), colour(static_cast<int>(i)), cv::FILLED);
    text(img, series[i], {p.x + 20, p.y});
  }
}

}  // namespace

cv::Mat bar_chart(const std::string& title, const std::string& y_label,
                  const std::vector<std::string>& series, const std::vector<BarGroup>& groups,
                  cv::Size size) {
  cv::Mat img(size, CV_8UC3, kWhite);
  double hi = 0.0;
  for (const BarGroup& g : groups)
    for (std::size_t s = 0; s < g.mean.size(); ++s)
      hi = std::max(hi, g.mean[s] + g.stdev[s]);
  const Frame f = axes(img, title, y_label, hi, 50);
  const double group_w = static_cast<double>(f.plot.width) /
                         static_cast<double>(std::max<std::size_t>(1, groups.size()));
  const double bar_w = group_w * 0.7 / static_cast<double>(std::max<std::size_t>(1, series.size()));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const double gx = f.plot.x + group_w * static_cast<double>(g) + group_w * 0.15;
    for (std::size_t s = 0; s < groups[g].mean.size(); ++s) {
      const double m = groups[g].mean[s], sd = groups[g].stdev[s];
      const int x0 = static_cast<int>(gx + bar_w * static_cast<double>(s));
      const int x1 = static_cast<int>(gx + bar_w * static_cast<double>(s + 1)) - 2;
      const cv::Point top = f.map(0.0, m);
      cv::rectangle(img, cv::Point(x0, top.y), cv::Point(x1, f.plot.y + f.plot.height),
                    colour(static_cast<int>(s)), cv::FILLED);
      const int xc = (x0 + x1) / 2;
      const int ya = f.map(0.0, m + sd).y, yb = f.map(0.0, std::max(0.0, m - sd)).y;
      cv::line(img, {xc, ya}, {xc, yb}, kBlack, 1, cv::LINE_AA);
      cv::line(img, {xc - 4, ya}, {xc + 4, ya}, kBlack, 1, cv::LINE_AA);
      cv::line(img, {xc - 4, yb}, {xc + 4, yb}, kBlack, 1, cv::LINE_AA);
      const std::string v = number(m);
      text(img, v, {xc - text_width(v, 0.35) / 2, ya - 4}, 0.35);
    }
    const std::string& l = groups[g].label;
    text(img, l,
         {static_cast<int>(f.plot.x + group_w * (static_cast<double>(g) + 0.5)) - text_width(l) / 2,
          f.plot.y + f.plot.height + 20});
  }
  legend(img, series, {f.plot.x + f.plot.width - 110, f.plot.y + 18});
  return img;
}

cv::Mat line_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                   const std::vector<Line>& lines, const std::vector<std::string>& series,
                   cv::Size size) {
  cv::Mat img(size, CV_8UC3, kWhite);
  double x_hi = 0.0, y_hi = 0.0;
  for (const Line& l : lines)
    for (const cv::Point2d& p : l.points) {
      x_hi = std::max(x_hi, p.x);
      y_hi = std::max(y_hi, p.y);
    }
  Frame f = axes(img, title, y_label, y_hi, 45);
  const auto [x_top, x_step] = axis(x_hi);
  f.x1 = x_top;
  for (double x = 0.0; x <= x_top + 1e-9; x += x_step) {
    const cv::Point p = f.map(x, 0.0);
    cv::line(img, {p.x, f.plot.y + f.plot.height}, {p.x, f.plot.y + f.plot.height + 4}, kBlack, 1);
    const std::string s = number(x);
    text(img, s, {p.x - text_width(s, 0.4) / 2, f.plot.y + f.plot.height + 18}, 0.4);
  }
  text(img, x_label, {f.plot.x + f.plot.width / 2 - text_width(x_label) / 2, img.rows - 6});
  for (const Line& l : lines) {
    std::vector<cv::Point> pts;
    for (const cv::Point2d& p : l.points)
      pts.push_back(f.map(p.x, p.y));
    if (pts.size() >= 2) cv::polylines(img, pts, false, colour(l.series), l.thickness, cv::LINE_AA);
  }
  legend(img, series,
         {f.plot.x + f.plot.width - 90,
          f.plot.y + f.plot.height - 12 - 18 * static_cast<int>(series.size() - 1)});
  return img;
}

cv::Mat tile(const std::vector<cv::Mat>& images, int per_row) {
  if (images.empty()) return {};
  int w = 0, h = 0;
  for (const cv::Mat& m : images) {
    w = std::max(w, m.cols);
    h = std::max(h, m.rows);
  }
  const int n = static_cast<int>(images.size());
  const int cols = std::min(per_row, n), rows = (n + per_row - 1) / per_row;
  cv::Mat out(rows * h, cols * w, CV_8UC3, kWhite);
  for (int i = 0; i < n; ++i)
    images[static_cast<std::size_t>(i)].copyTo(
        out(cv::Rect((i % per_row) * w, (i / per_row) * h, images[static_cast<std::size_t>(i)].cols,
                     images[static_cast<std::size_t>(i)].rows)));
  return out;
}

}  // namespace vsep::cli
