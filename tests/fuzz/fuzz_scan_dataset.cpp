// Fuzz target: a scan dataset (io::load_scan_dataset, load_depth, load_colour).
// Input: scans.yaml, then optionally the bytes of a PNG after a line "---png": the dataset's
// directory holds that file as fuzz.png, next to a valid 16-bit depth PNG (depth.png) and an
// 8-bit colour PNG (colour.png) of 8 x 6 pixels that the YAML may name.
// Contract (scan_dataset.hpp): a bad dataset or image throws io::ScanDatasetError; images it
// accepts are CV_32FC1 (depth) and CV_8UC3 (colour) of the intrinsics' size.

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "fuzz_support.hpp"
#include "vsep/io/scan_dataset.hpp"

namespace {

const std::filesystem::path& dataset_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = vsep::fuzz::scratch_dir() / "scans";
    std::filesystem::create_directories(d);
    cv::Mat depth(6, 8, CV_16UC1, cv::Scalar(1500));
    cv::Mat colour(6, 8, CV_8UC3, cv::Scalar(10, 200, 30));
    if (!cv::imwrite((d / "depth.png").string(), depth) ||
        !cv::imwrite((d / "colour.png").string(), colour))
      vsep::fuzz::finding("cannot write the dataset's fixed images");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  const std::filesystem::path& dir = dataset_dir();
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::string marker = "\n---png\n";
  const std::size_t cut = all.find(marker);
  const std::string yaml = all.substr(0, cut);
  const std::string png =
      cut == std::string::npos ? std::string() : all.substr(cut + marker.size());
  auto bytes = [](const std::string& s) {
    return std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  };
  vsep::fuzz::write_scratch("scans/scans.yaml", bytes(yaml));
  vsep::fuzz::write_scratch("scans/fuzz.png", bytes(png));
  io::ScanDataset ds;
  try {
    ds = io::load_scan_dataset(dir);
  } catch (const io::ScanDatasetError&) {
    return 0;
  }
  for (std::size_t i = 0; i < ds.scans.size() && i < 16; ++i) {
    try {
      const cv::Mat d = io::load_depth(ds, i);
      if (d.type() != CV_32FC1 || d.cols != ds.K.width || d.rows != ds.K.height)
        vsep::fuzz::finding("load_depth returned an image of another type or size");
    } catch (const io::ScanDatasetError&) {
    }
    if (ds.scans[i].colour_file.empty()) continue;
    try {
      const cv::Mat c = io::load_colour(ds, i);
      if (c.type() != CV_8UC3 || c.cols != ds.K.width || c.rows != ds.K.height)
        vsep::fuzz::finding("load_colour returned an image of another type or size");
    } catch (const io::ScanDatasetError&) {
    }
  }
  return 0;
}
