#pragma once
// Writing the command-line tool's pictures.

#include <filesystem>
#include <opencv2/core/mat.hpp>

namespace vsep::cli {

/// Writes `img` to `path` in the format its extension names (.png, .jpg). Throws
/// std::runtime_error naming the path when OpenCV cannot encode or write it.
void write_image(const std::filesystem::path& path, const cv::Mat& img);

}  // namespace vsep::cli
