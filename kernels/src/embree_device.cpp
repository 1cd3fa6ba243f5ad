#include "vsep/kernels/detail/embree_device.hpp"

#include <embree3/rtcore.h>

#include <mutex>
#include <stdexcept>

namespace vsep {

struct EmbreeDevice::State {
  RTCDevice device = nullptr;
  mutable std::mutex mutex;
  mutable std::optional<std::string> error;

  ~State() {
    if (device == nullptr) return;
    // Scenes may keep the device alive after this: detach the callback, which points here.
    rtcSetDeviceErrorFunction(device, nullptr, nullptr);
    rtcReleaseDevice(device);
  }
};

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "none";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "?";
}

}  // namespace

EmbreeDevice::EmbreeDevice(const std::string& config) : state_(std::make_unique<State>()) {
  state_->device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (state_->device == nullptr)
    throw std::runtime_error(std::string("EmbreeDevice: rtcNewDevice failed: ") +
                             error_name(rtcGetDeviceError(nullptr)) + " (config \"" + config +
                             "\")");
  rtcSetDeviceErrorFunction(
      state_->device,
      [](void* user, RTCError code, const char* message) {
        auto* s = static_cast<State*>(user);
        const std::lock_guard lock(s->mutex);
        if (!s->error)
          s->error = std::string(error_name(code)) + (message ? std::string(": ") + message : "");
      },
      state_.get());
}

EmbreeDevice::~EmbreeDevice() = default;
EmbreeDevice::EmbreeDevice(EmbreeDevice&&) noexcept = default;
EmbreeDevice& EmbreeDevice::operator=(EmbreeDevice&&) noexcept = default;

std::shared_ptr<EmbreeDevice> EmbreeDevice::shared() {
  static std::mutex mutex;
  static std::weak_ptr<EmbreeDevice> weak;
  const std::lock_guard lock(mutex);
  std::shared_ptr<EmbreeDevice> device = weak.lock();
  if (!device) {
    device = std::make_shared<EmbreeDevice>();
    weak = device;
  }
  return device;
}

RTCDeviceTy* EmbreeDevice::handle() const {
  return state_->device;
}

std::optional<std::string> EmbreeDevice::take_error() const {
  const std::lock_guard lock(state_->mutex);
  std::optional<std::string> e;
  e.swap(state_->error);
  return e;
}

void EmbreeDevice::throw_if_error(const std::string& what) const {
  if (auto e = take_error()) throw std::runtime_error(what + ": Embree " + *e);
}

}  // namespace vsep
