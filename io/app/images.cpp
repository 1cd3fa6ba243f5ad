#include "images.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

namespace vsep::cli {

void write_image(const std::filesystem::path& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write '" + path.string() + "': " + e.msg);
  }
  if (!ok)
    throw std::runtime_error("cannot write '" + path.string() +
                             "' (is the directory writable, the extension .png or .jpg?)");
}

}  // namespace vsep::cli
