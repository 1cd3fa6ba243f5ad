// Fuzz target: ROS 1 bags (ros1::BagReader, what `vsep replay` reads) and the conversion of
// the messages it decodes (ros1::depth_metres, colour_bgr, mono8, intrinsics, pose).
// Contract (bag_io.hpp, messages.hpp): a bad bag or message throws ros1::BagError or
// ros1::MessageError; an image it converts has the message's size.

#include <cstdint>
#include <opencv2/core.hpp>

#include "fuzz_support.hpp"
#include "vsep/ros1/bag_io.hpp"
#include "vsep/ros1/messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  const std::filesystem::path p = vsep::fuzz::write_scratch("fuzz.bag", {data, size});
  try {
    const ros1::BagReader bag(p.string());
    std::vector<std::string> topics;
    for (const ros1::TopicInfo& t : bag.topics())
      topics.push_back(t.topic);
    std::size_t seen = 0;
    bag.read(topics, [&](const ros1::BagMessage& m) {
      if (++seen > 64) return;
      try {
        if (m.datatype() == ros1::kImageType) {
          const ros1::ImageMsg img = m.image();
          for (int which = 0; which < 3; ++which) {
            try {
              const cv::Mat out = which == 0   ? ros1::depth_metres(img)
                                  : which == 1 ? ros1::colour_bgr(img)
                                               : ros1::mono8(img);
              if (out.cols != static_cast<int>(img.width) ||
                  out.rows != static_cast<int>(img.height))
                vsep::fuzz::finding("an image converted to another size");
            } catch (const ros1::MessageError&) {
            }
          }
        } else if (m.datatype() == ros1::kCameraInfoType) {
          (void)ros1::intrinsics(m.camera_info(), true);
        } else if (m.datatype() == ros1::kTfType) {
          for (const ros1::TransformMsg& t : m.transforms())
            (void)ros1::pose(t);
        } else if (m.datatype() == ros1::kStringType) {
          (void)m.text();
        }
      } catch (const ros1::MessageError&) {
      }
    });
  } catch (const ros1::BagError&) {
  }
  return 0;
}
