#include "vsep/sim/texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace vsep::sim {
namespace {

constexpr std::array<std::pair<Pattern, const char*>, 10> kNames = {{
    {Pattern::kNoise, "noise"},
    {Pattern::kChecker, "checker"},
    {Pattern::kStripes, "stripes"},
    {Pattern::kGradient, "gradient"},
    {Pattern::kPainting, "painting"},
    {Pattern::kLandscape, "landscape"},
    {Pattern::kPortrait, "portrait"},
    {Pattern::kWarning, "warning"},
    {Pattern::kProhibition, "prohibition"},
    {Pattern::kFire, "fire"},
}};

uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Small deterministic generator (splitmix64): identical sequences on every platform, unlike
/// the standard distributions.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(mix(seed ^ 0x5EED5EED5EEDULL)) {}
  double uniform() {
    state_ = mix(state_);
    return static_cast<double>(state_ >> 11) * 0x1.0p-53;
  }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int integer(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }

 private:
  uint64_t state_;
};

cv::Scalar bgr(const Vec3f& rgb) {
  return {255.0 * rgb.z(), 255.0 * rgb.y(), 255.0 * rgb.x()};
}

/// HSV (h in [0, 1)) to RGB.
Vec3f hsv(double h, double s, double v) {
  const double hh = 6.0 * (h - std::floor(h));
  const int i = static_cast<int>(hh) % 6;
  const double f = hh - std::floor(hh);
  const auto p = static_cast<float>(v * (1 - s)), q = static_cast<float>(v * (1 - s * f)),
             t = static_cast<float>(v * (1 - s * (1 - f))), w = static_cast<float>(v);
  switch (i) {
    case 0:
      return {w, t, p};
    case 1:
      return {q, w, p};
    case 2:
      return {p, w, t};
    case 3:
      return {p, q, w};
    case 4:
      return {t, p, w};
    default:
      return {w, p, q};
  }
}

Vec3f saturated(Rng& rng) {
  return hsv(rng.uniform(), rng.uniform(0.65, 1.0), rng.uniform(0.7, 1.0));
}

Vec3f colour_or(const PatternSpec& s, std::size_t i, const Vec3f& fallback) {
  return i < s.colours.size() ? s.colours[i] : fallback;
}

cv::Point pt(double x, double y) {
  return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))};
}

// ---- value noise, tileable over the image ------------------------------------------------

double lattice(int64_t ix, int64_t iy, int octave, uint64_t seed) {
  const uint64_t h =
      mix(seed ^
          mix(static_cast<uint64_t>(ix) * 0x632BE59BD9B4E019ULL ^
              mix(static_cast<uint64_t>(iy) + 0x1234567ULL * static_cast<uint64_t>(octave + 1))));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
}

double smooth(double t) {
  return t * t * (3.0 - 2.0 * t);
}

cv::Mat noise(const PatternSpec& s) {
  cv::Mat img(s.height_px, s.width_px, CV_8UC3);
  const Vec3f base = colour_or(s, 0, Vec3f(0.75f, 0.74f, 0.70f));
  constexpr std::array<double, 3> kWeights = {0.57, 0.29, 0.14};
  for (int y = 0; y < s.height_px; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < s.width_px; ++x) {
      double n = 0.0;
      for (int o = 0; o < 3; ++o) {
        const double f = std::max(1.0, s.feature_px / std::pow(2.0, o));
        const int cx = std::max(1, static_cast<int>(std::lround(s.width_px / f)));
        const int cy = std::max(1, static_cast<int>(std::lround(s.height_px / f)));
        const double gx = (x + 0.5) * cx / s.width_px, gy = (y + 0.5) * cy / s.height_px;
        const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
        const double fx = smooth(gx - ix), fy = smooth(gy - iy);
        auto L = [&](int i, int j) {
          return lattice(((i % cx) + cx) % cx, ((j % cy) + cy) % cy, o, s.seed);
        };
        const double top = (1 - fx) * L(ix, iy) + fx * L(ix + 1, iy);
        const double bot = (1 - fx) * L(ix, iy + 1) + fx * L(ix + 1, iy + 1);
        n += kWeights[static_cast<std::size_t>(o)] * ((1 - fy) * top + fy * bot);
      }
      const double k = 1.0 + s.amplitude * n;
      for (int c = 0; c < 3; ++c)
        row[x][2 - c] = cv::saturate_cast<uint8_t>(255.0 * base[c] * k);
    }
  }
  return img;
}

cv::Vec3b to_vec(const Vec3f& rgb) {
  const cv::Scalar c = bgr(rgb);
  return {cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
          cv::saturate_cast<uint8_t>(c[2])};
}

cv::Mat checker(const PatternSpec& s) {
  cv::Mat img(s.height_px, s.width_px, CV_8UC3);
  const cv::Vec3b c0 = to_vec(colour_or(s, 0, Vec3f(0.8f, 0.8f, 0.8f)));
  const cv::Vec3b c1 = to_vec(colour_or(s, 1, Vec3f(0.3f, 0.3f, 0.3f)));
  for (int y = 0; y < s.height_px; ++y)
    for (int x = 0; x < s.width_px; ++x) {
      const auto i = static_cast<int64_t>(std::floor(x / s.feature_px)) +
                     static_cast<int64_t>(std::floor(y / s.feature_px));
      img.at<cv::Vec3b>(y, x) = (i % 2 == 0) ? c0 : c1;
    }
  return img;
}

cv::Mat stripes(const PatternSpec& s) {
  std::vector<Vec3f> cols = s.colours;
  if (cols.size() < 2) cols = {Vec3f(0.98f, 0.80f, 0.05f), Vec3f(0.05f, 0.05f, 0.05f)};
  cv::Mat img(s.height_px, s.width_px, CV_8UC3);
  const double a = s.angle_deg * std::numbers::pi / 180.0;
  const double ca = std::cos(a), sa = std::sin(a);
  for (int y = 0; y < s.height_px; ++y)
    for (int x = 0; x < s.width_px; ++x) {
      const double up = s.height_px - (y + 0.5);  // y up, as in uv
      const double t = ((x + 0.5) * ca + up * sa) / s.feature_px;
      const auto band = static_cast<int64_t>(std::floor(t));
      const auto n = static_cast<int64_t>(cols.size());
      img.at<cv::Vec3b>(y, x) = to_vec(cols[static_cast<std::size_t>(((band % n) + n) % n)]);
    }
  return img;
}

cv::Mat gradient(const PatternSpec& s) {
  const Vec3f c0 = colour_or(s, 0, Vec3f(0.1f, 0.2f, 0.7f)),
              c1 = colour_or(s, 1, Vec3f(0.9f, 0.9f, 0.95f));
  cv::Mat img(s.height_px, s.width_px, CV_8UC3);
  const double a = s.angle_deg * std::numbers::pi / 180.0;
  const double ca = std::cos(a), sa = std::sin(a);
  // Range of the projection over the image corners, so t covers [0, 1] exactly.
  const double w = s.width_px, h = s.height_px;
  const double lo = std::min({0.0, w * ca, h * sa, w * ca + h * sa});
  const double hi = std::max({0.0, w * ca, h * sa, w * ca + h * sa});
  for (int y = 0; y < s.height_px; ++y)
    for (int x = 0; x < s.width_px; ++x) {
      const double t = std::clamp(((x + 0.5) * ca + (h - y - 0.5) * sa - lo) / (hi - lo), 0.0, 1.0);
      img.at<cv::Vec3b>(y, x) =
          to_vec((1.0f - static_cast<float>(t)) * c0 + static_cast<float>(t) * c1);
    }
  return img;
}

void frame(cv::Mat& img, const Vec3f& rgb) {
  const int t = std::max(2, static_cast<int>(0.06 * std::min(img.cols, img.rows)));
  cv::rectangle(img, cv::Rect(0, 0, img.cols, img.rows), bgr(rgb), 2 * t);
  cv::rectangle(img, cv::Rect(t, t, img.cols - 2 * t, img.rows - 2 * t), bgr(0.4f * rgb),
                std::max(1, t / 4));
}

cv::Mat painting(const PatternSpec& s) {
  Rng rng(s.seed);
  const double W = s.width_px, H = s.height_px, D = std::min(W, H);
  cv::Mat img(s.height_px, s.width_px, CV_8UC3,
              bgr(hsv(rng.uniform(), rng.uniform(0.1, 0.35), rng.uniform(0.85, 1.0))));
  const int n = 10 + rng.integer(8);
  for (int i = 0; i < n; ++i) {
    const cv::Scalar c = bgr(rng.uniform() < 0.12 ? Vec3f(0.05f, 0.05f, 0.08f) : saturated(rng));
    const double x = rng.uniform(0, W), y = rng.uniform(0, H), r = D * rng.uniform(0.06, 0.25);
    switch (rng.integer(5)) {
      case 0:
        cv::circle(img, pt(x, y), static_cast<int>(r), c, cv::FILLED, cv::LINE_AA);
        break;
      case 1:
        cv::rectangle(img, pt(x - r, y - 0.6 * r), pt(x + r, y + 0.6 * r), c, cv::FILLED,
                      cv::LINE_AA);
        break;
      case 2: {
        const std::vector<cv::Point> tri = {pt(x, y - r), pt(x - r, y + r),
                                            pt(x + r * rng.uniform(0.3, 1.2), y + 0.8 * r)};
        cv::fillPoly(img, std::vector<std::vector<cv::Point>>{tri}, c, cv::LINE_AA);
        break;
      }
      case 3:
        cv::line(img, pt(x, y), pt(rng.uniform(0, W), rng.uniform(0, H)), c,
                 std::max(2, static_cast<int>(0.03 * D)), cv::LINE_AA);
        break;
      default:
        cv::ellipse(img, pt(x, y), cv::Size(static_cast<int>(r), static_cast<int>(0.5 * r)),
                    rng.uniform(0, 180), 0, 360, c, cv::FILLED, cv::LINE_AA);
    }
  }
  frame(img, colour_or(s, 0, Vec3f(0.62f, 0.45f, 0.16f)));
  return img;
}

cv::Mat landscape(const PatternSpec& s) {
  Rng rng(s.seed);
  const double W = s.width_px, H = s.height_px;
  cv::Mat img(s.height_px, s.width_px, CV_8UC3);
  const double horizon = H * rng.uniform(0.45, 0.6);
  const Vec3f sky_top = hsv(rng.uniform(0.55, 0.68), 0.8, 0.75),
              sky_low = hsv(rng.uniform(0.0, 0.12), 0.35, 1.0);
  for (int y = 0; y < s.height_px; ++y) {
    const float t = static_cast<float>(std::clamp(y / horizon, 0.0, 1.0));
    cv::line(img, cv::Point(0, y), cv::Point(s.width_px - 1, y),
             bgr((1 - t) * sky_top + t * sky_low));
  }
  cv::circle(img, pt(rng.uniform(0.15, 0.85) * W, horizon * rng.uniform(0.25, 0.6)),
             static_cast<int>(0.08 * std::min(W, H)), bgr(Vec3f(1.0f, 0.85f, 0.2f)), cv::FILLED,
             cv::LINE_AA);
  for (int layer = 0; layer < 3; ++layer) {
    const double base = horizon + layer * 0.14 * (H - horizon) + 0.02 * H;
    const double amp = H * rng.uniform(0.04, 0.12), k = rng.uniform(1.0, 3.5),
                 ph = rng.uniform(0, 6.3);
    std::vector<cv::Point> poly = {pt(0, H), pt(W, H)};
    for (int i = 32; i >= 0; --i) {
      const double x = W * i / 32.0;
      poly.push_back(pt(x, base - amp * std::sin(k * x / W * 2 * std::numbers::pi + ph) - amp));
    }
    const Vec3f c = layer == 0 ? hsv(rng.uniform(0.6, 0.75), 0.35, 0.55)
                               : hsv(rng.uniform(0.2, 0.36), 0.7, 0.35 + 0.2 * layer);
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, bgr(c), cv::LINE_AA);
  }
  cv::ellipse(img, pt(W * rng.uniform(0.3, 0.7), H * 0.86),
              cv::Size(static_cast<int>(W * 0.22), static_cast<int>(H * 0.05)), 0, 0, 360,
              bgr(Vec3f(0.15f, 0.45f, 0.85f)), cv::FILLED, cv::LINE_AA);
  for (int i = 0; i < 4; ++i) {
    const double x = W * rng.uniform(0.05, 0.95), y = H * rng.uniform(0.75, 0.92), h = H * 0.12;
    cv::rectangle(img, pt(x - 0.01 * W, y), pt(x + 0.01 * W, y - 0.4 * h),
                  bgr(Vec3f(0.35f, 0.2f, 0.1f)), cv::FILLED);
    const std::vector<cv::Point> tri = {pt(x, y - 1.3 * h), pt(x - 0.06 * W, y - 0.35 * h),
                                        pt(x + 0.06 * W, y - 0.35 * h)};
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{tri}, bgr(Vec3f(0.05f, 0.3f, 0.1f)),
                 cv::LINE_AA);
  }
  frame(img, colour_or(s, 0, Vec3f(0.62f, 0.45f, 0.16f)));
  return img;
}

cv::Mat portrait(const PatternSpec& s) {
  Rng rng(s.seed);
  const double W = s.width_px, H = s.height_px, D = std::min(W, H);
  constexpr std::array<std::array<float, 3>, 5> kSkin = {{{0.96f, 0.80f, 0.69f},
                                                          {0.89f, 0.67f, 0.52f},
                                                          {0.78f, 0.55f, 0.38f},
                                                          {0.55f, 0.37f, 0.25f},
                                                          {0.36f, 0.24f, 0.16f}}};
  constexpr std::array<std::array<float, 3>, 5> kHair = {{{0.08f, 0.05f, 0.03f},
                                                          {0.35f, 0.2f, 0.08f},
                                                          {0.75f, 0.55f, 0.2f},
                                                          {0.55f, 0.15f, 0.05f},
                                                          {0.5f, 0.5f, 0.52f}}};
  const auto& sk = kSkin[static_cast<std::size_t>(rng.integer(5))];
  const auto& hr = kHair[static_cast<std::size_t>(rng.integer(5))];
  const Vec3f skin(sk[0], sk[1], sk[2]), hair(hr[0], hr[1], hr[2]);
  const Vec3f back = hsv(rng.uniform(), rng.uniform(0.4, 0.8), rng.uniform(0.25, 0.5));
  const Vec3f cloth = saturated(rng);
  cv::Mat img(s.height_px, s.width_px, CV_8UC3, bgr(back));
  const double cx = W * rng.uniform(0.45, 0.55), cy = H * 0.42;
  const double fw = D * 0.22, fh = D * 0.29;
  cv::ellipse(img, pt(cx, H * 1.02),
              cv::Size(static_cast<int>(W * 0.42), static_cast<int>(H * 0.3)), 0, 180, 360,
              bgr(cloth), cv::FILLED, cv::LINE_AA);
  cv::rectangle(img, pt(cx - 0.35 * fw, cy + 0.6 * fh), pt(cx + 0.35 * fw, cy + 1.25 * fh),
                bgr(0.85f * skin), cv::FILLED);
  cv::ellipse(img, pt(cx, cy - 0.08 * fh),
              cv::Size(static_cast<int>(1.2 * fw), static_cast<int>(1.12 * fh)), 0, 0, 360,
              bgr(hair), cv::FILLED, cv::LINE_AA);
  cv::ellipse(img, pt(cx, cy), cv::Size(static_cast<int>(fw), static_cast<int>(fh)), 0, 0, 360,
              bgr(skin), cv::FILLED, cv::LINE_AA);
  cv::ellipse(img, pt(cx, cy - 0.62 * fh),
              cv::Size(static_cast<int>(1.02 * fw), static_cast<int>(0.5 * fh)), 0, 180, 360,
              bgr(hair), cv::FILLED, cv::LINE_AA);
  const Vec3f iris = hsv(rng.uniform(0.05, 0.65), 0.7, 0.45);
  for (const double side : {-1.0, 1.0}) {
    const cv::Point eye = pt(cx + side * 0.42 * fw, cy - 0.05 * fh);
    cv::ellipse(img, eye, cv::Size(static_cast<int>(0.2 * fw), static_cast<int>(0.1 * fh)), 0, 0,
                360, bgr(Vec3f(0.97f, 0.97f, 0.95f)), cv::FILLED, cv::LINE_AA);
    cv::circle(img, eye, static_cast<int>(0.085 * fh), bgr(iris), cv::FILLED, cv::LINE_AA);
    cv::circle(img, eye, static_cast<int>(0.04 * fh), bgr(Vec3f(0.02f, 0.02f, 0.02f)), cv::FILLED,
               cv::LINE_AA);
    cv::line(img, pt(cx + side * 0.22 * fw, cy - 0.25 * fh),
             pt(cx + side * 0.62 * fw, cy - 0.28 * fh), bgr(0.6f * hair),
             std::max(2, static_cast<int>(0.05 * fh)), cv::LINE_AA);
    cv::circle(img, pt(cx + side * 0.55 * fw, cy + 0.3 * fh), static_cast<int>(0.12 * fw),
               bgr(Vec3f(0.95f, 0.55f, 0.5f).cwiseMin(skin + Vec3f(0.1f, 0.0f, 0.0f))), cv::FILLED,
               cv::LINE_AA);
  }
  cv::line(img, pt(cx, cy), pt(cx - 0.08 * fw, cy + 0.3 * fh), bgr(0.7f * skin),
           std::max(2, static_cast<int>(0.04 * fh)), cv::LINE_AA);
  cv::ellipse(img, pt(cx, cy + 0.55 * fh),
              cv::Size(static_cast<int>(0.32 * fw), static_cast<int>(0.1 * fh)), 0, 0, 360,
              bgr(Vec3f(0.75f, 0.12f, 0.15f)), cv::FILLED, cv::LINE_AA);
  frame(img, colour_or(s, 0, Vec3f(0.62f, 0.45f, 0.16f)));
  return img;
}

cv::Mat warning(const PatternSpec& s) {
  const double W = s.width_px, H = s.height_px, D = std::min(W, H);
  const Vec3f yellow = colour_or(s, 0, Vec3f(0.98f, 0.80f, 0.05f)),
              black = colour_or(s, 1, Vec3f(0.05f, 0.05f, 0.05f));
  cv::Mat img(s.height_px, s.width_px, CV_8UC3, bgr(yellow));
  const double cx = W / 2, cy = H / 2 + 0.05 * D, r = 0.45 * D;
  const std::vector<cv::Point> tri = {pt(cx, cy - r), pt(cx - 0.95 * r, cy + 0.62 * r),
                                      pt(cx + 0.95 * r, cy + 0.62 * r)};
  cv::polylines(img, std::vector<std::vector<cv::Point>>{tri}, true, bgr(black),
                std::max(2, static_cast<int>(0.07 * D)), cv::LINE_AA);
  cv::rectangle(img, pt(cx - 0.045 * D, cy - 0.45 * r), pt(cx + 0.045 * D, cy + 0.2 * r),
                bgr(black), cv::FILLED);
  cv::circle(img, pt(cx, cy + 0.38 * r), std::max(1, static_cast<int>(0.05 * D)), bgr(black),
             cv::FILLED, cv::LINE_AA);
  cv::rectangle(img, cv::Rect(0, 0, s.width_px, s.height_px), bgr(black),
                std::max(2, static_cast<int>(0.04 * D)));
  return img;
}

cv::Mat prohibition(const PatternSpec& s) {
  const double W = s.width_px, H = s.height_px, D = std::min(W, H);
  const Vec3f white = colour_or(s, 0, Vec3f(0.97f, 0.97f, 0.97f)),
              red = colour_or(s, 1, Vec3f(0.85f, 0.06f, 0.08f));
  cv::Mat img(s.height_px, s.width_px, CV_8UC3, bgr(white));
  const int t = std::max(2, static_cast<int>(0.1 * D));
  const double r = 0.42 * D - t / 2.0;
  cv::circle(img, pt(W / 2, H / 2), static_cast<int>(r), bgr(red), t, cv::LINE_AA);
  const double k = r * std::numbers::sqrt2 / 2;
  cv::line(img, pt(W / 2 - k, H / 2 - k), pt(W / 2 + k, H / 2 + k), bgr(red), t, cv::LINE_AA);
  return img;
}

cv::Mat fire(const PatternSpec& s) {
  const double W = s.width_px, H = s.height_px, D = std::min(W, H);
  const Vec3f red = colour_or(s, 0, Vec3f(0.82f, 0.05f, 0.06f)),
              white = colour_or(s, 1, Vec3f(0.97f, 0.97f, 0.97f));
  cv::Mat img(s.height_px, s.width_px, CV_8UC3, bgr(red));
  const double cx = W / 2, cy = H / 2;
  cv::rectangle(img, pt(cx - 0.13 * D, cy - 0.2 * D), pt(cx + 0.13 * D, cy + 0.38 * D), bgr(white),
                cv::FILLED, cv::LINE_AA);
  cv::ellipse(img, pt(cx, cy - 0.2 * D),
              cv::Size(static_cast<int>(0.13 * D), static_cast<int>(0.08 * D)), 0, 180, 360,
              bgr(white), cv::FILLED, cv::LINE_AA);
  cv::rectangle(img, pt(cx - 0.04 * D, cy - 0.38 * D), pt(cx + 0.04 * D, cy - 0.26 * D), bgr(white),
                cv::FILLED);
  cv::line(img, pt(cx, cy - 0.36 * D), pt(cx - 0.3 * D, cy - 0.2 * D), bgr(white),
           std::max(2, static_cast<int>(0.04 * D)), cv::LINE_AA);
  cv::line(img, pt(cx - 0.3 * D, cy - 0.2 * D), pt(cx - 0.32 * D, cy + 0.2 * D), bgr(white),
           std::max(2, static_cast<int>(0.04 * D)), cv::LINE_AA);
  return img;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("PatternSpec." + what);
}

}  // namespace

const char* to_string(Pattern p) {
  for (const auto& [k, name] : kNames)
    if (k == p) return name;
  return "?";
}

std::optional<Pattern> pattern_from_string(std::string_view name) {
  for (const auto& [k, n] : kNames)
    if (name == n) return k;
  return std::nullopt;
}

void PatternSpec::validate() const {
  require(width_px >= 8 && width_px <= 4096, "width_px must be in [8, 4096]");
  require(height_px >= 8 && height_px <= 4096, "height_px must be in [8, 4096]");
  require(std::isfinite(feature_px) && feature_px > 0.0, "feature_px must be finite and > 0");
  require(std::isfinite(amplitude) && amplitude >= 0.0 && amplitude <= 1.0,
          "amplitude must be in [0, 1]");
  require(std::isfinite(angle_deg), "angle_deg must be finite");
  for (const Vec3f& c : colours)
    require(c.allFinite() && (c.array() >= 0.0f).all() && (c.array() <= 1.0f).all(),
            "colours must have components in [0, 1]");
  if (pattern == Pattern::kStripes)
    require(colours.empty() || colours.size() >= 2, "colours: stripes need at least 2");
}

cv::Mat make_pattern(const PatternSpec& spec) {
  spec.validate();
  switch (spec.pattern) {
    case Pattern::kNoise:
      return noise(spec);
    case Pattern::kChecker:
      return checker(spec);
    case Pattern::kStripes:
      return stripes(spec);
    case Pattern::kGradient:
      return gradient(spec);
    case Pattern::kPainting:
      return painting(spec);
    case Pattern::kLandscape:
      return landscape(spec);
    case Pattern::kPortrait:
      return portrait(spec);
    case Pattern::kWarning:
      return warning(spec);
    case Pattern::kProhibition:
      return prohibition(spec);
    case Pattern::kFire:
      return fire(spec);
  }
  throw std::invalid_argument("PatternSpec.pattern is not a known pattern");
}

}  // namespace vsep::sim
