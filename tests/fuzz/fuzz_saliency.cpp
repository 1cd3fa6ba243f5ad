// Fuzz target: images into the saliency model (SaliencyModel::compute, the camera path, and
// reference_saliency), of any size, type and layout, and image files decoded by OpenCV the
// way `vsep saliency` reads them.
// Contract (saliency.hpp): bad input gives a status other than kOk and leaves the output
// untouched; kOk gives CV_8UC1 of the input's size; neither throws. The model's buffers are
// reused across inputs of different sizes, as a camera's would be after a resolution change.

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fuzz_support.hpp"
#include "vsep/engine/config.hpp"
#include "vsep/kernels/saliency.hpp"

namespace {

void check(vsep::SaliencyStatus status, const cv::Mat& in, const cv::Mat& out, const char* path) {
  if (status != vsep::SaliencyStatus::kOk) return;
  if (out.type() != CV_8UC1 || out.size() != in.size())
    vsep::fuzz::finding(std::string(path) + ": kOk with an output of another type or size");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  static SaliencyModel model(default_saliency_model());  // reused, as in a camera pipeline
  FuzzedDataProvider in(data, size);
  cv::Mat image;
  if (in.ConsumeBool()) {
    const std::vector<uint8_t> file = in.ConsumeRemainingBytes<uint8_t>();
    if (file.empty()) return 0;  // imdecode asserts a non-empty buffer; imread reads none
    image = cv::imdecode(file, cv::IMREAD_UNCHANGED);
    if (image.empty() || image.total() > 512 * 512) return 0;
  } else {
    static const int kTypes[] = {CV_8UC1,  CV_8UC3,  CV_8UC4,  CV_8UC2, CV_16UC1, CV_16UC3,
                                 CV_32FC1, CV_32FC3, CV_64FC3, CV_8SC3, CV_32SC3, CV_16SC1};
    const int rows = in.ConsumeIntegralInRange<int>(0, 72);
    const int cols = in.ConsumeIntegralInRange<int>(0, 96);
    const int type = in.PickValueInArray(kTypes);
    const int pad = in.ConsumeIntegralInRange<int>(0, 3);  // a region of a larger image
    cv::Mat full(rows + pad, cols + pad, type, cv::Scalar::all(0));
    const std::vector<uint8_t> pixels = in.ConsumeBytes<uint8_t>(full.total() * full.elemSize());
    std::copy(pixels.begin(), pixels.end(), full.data);
    image = full(cv::Rect(pad, pad > 0 ? 1 : 0, cols, rows));
  }
  cv::Mat fast, reference;
  check(model.compute(image, fast), image, fast, "SaliencyModel::compute");
  check(reference_saliency(image, model.config(), reference), image, reference,
        "reference_saliency");
  return 0;
}
