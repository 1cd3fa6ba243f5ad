// Regenerates the images in data/images/ from the public-domain / CC0 sample photographs
// shipped in Debian 12's python3-skimage package (see data/README.md for the licences).
// Not part of the build: the outputs are committed and frozen (tests and benchmarks compare
// against them), so run this only to audit their provenance.
//
//   apt-get install -y --no-install-recommends python3-skimage
//   g++ -std=c++20 -O2 data/images/make_images.cpp -I/usr/include/opencv4 \
//       -lopencv_imgcodecs -lopencv_imgproc -lopencv_core -o /tmp/make_images
//   /tmp/make_images /usr/lib/python3/dist-packages/skimage/data data/images

#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace {

cv::Mat load(const std::string& dir, const std::string& name) {
  cv::Mat m = cv::imread(dir + "/" + name, cv::IMREAD_COLOR);
  if (m.empty()) {
    std::cerr << "make_images: cannot read " << dir << "/" << name << "\n";
    std::exit(1);
  }
  return m;
}

void save(const std::string& path, const cv::Mat& m, const std::vector<int>& params) {
  if (!cv::imwrite(path, m, params)) {
    std::cerr << "make_images: cannot write " << path << "\n";
    std::exit(1);
  }
  std::cout << path << " " << m.cols << "x" << m.rows << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_images SKIMAGE_DATA_DIR OUT_DIR\n";
    return 2;
  }
  const std::string in = argv[1], out = argv[2];
  const std::vector<int> png{cv::IMWRITE_PNG_COMPRESSION, 9};
  cv::Mat t;

  // Photographs for the tests, downsized (cv::INTER_AREA) to stay under 300 KB.
  const cv::Mat coffee = load(in, "coffee.png");  // 600 x 400
  cv::resize(coffee, t, cv::Size(450, 300), 0, 0, cv::INTER_AREA);
  save(out + "/coffee.png", t, png);
  save(out + "/chelsea.png", load(in, "chelsea.png"), png);  // 451 x 300, unchanged pixels
  cv::resize(load(in, "astronaut.png"), t, cv::Size(384, 384), 0, 0, cv::INTER_AREA);
  save(out + "/astronaut.png", t, png);

  // The frozen benchmark frame, 752 x 480 (the camera size): coffee enlarged to 752 x 501
  // (bilinear) and cropped to rows 10..489; JPEG quality 92 keeps it small.
  cv::resize(coffee, t, cv::Size(752, 501), 0, 0, cv::INTER_LINEAR);
  save(out + "/frame_752x480.jpg", t(cv::Rect(0, 10, 752, 480)).clone(),
       {cv::IMWRITE_JPEG_QUALITY, 92});
  return 0;
}
