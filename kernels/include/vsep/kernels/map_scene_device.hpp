#pragma once
// RAII owner of an Embree 3 device (RTCDevice).
//
// A device holds Embree's thread pool settings and memory; scenes keep a reference to the
// device they were created on (Embree reference counting), so a scene stays valid even if
// the EmbreeDevice object that made it is destroyed first.
//
// Errors that Embree reports through its error callback are recorded per device; the
// first one since the last check is returned by take_error() (build and update code turns
// it into an exception). The callback may run on Embree's worker threads, hence the mutex.
//
// Threading: the device itself may be used from any number of threads (Embree's guarantee
// for device-level calls); take_error() is thread-safe.
//
// NOTE for unification: the simulator creates its own device in its own files; one shared
// device per process is the goal, and this class is the candidate wrapper.

#include <memory>
#include <optional>
#include <string>

struct RTCDeviceTy;

namespace vsep {

class EmbreeDevice {
 public:
  /// Creates a device with the Embree configuration string `config` (empty: defaults).
  /// Debian's Embree runs its BVH builds on TBB; "threads=N" caps them. Throws
  /// std::runtime_error when Embree cannot create a device.
  explicit EmbreeDevice(const std::string& config = {});
  ~EmbreeDevice();
  EmbreeDevice(EmbreeDevice&&) noexcept;
  EmbreeDevice& operator=(EmbreeDevice&&) noexcept;
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  /// The raw handle for Embree calls; owned by this object.
  [[nodiscard]] RTCDeviceTy* handle() const;

  /// The first error Embree reported since the last call, cleared by the call.
  [[nodiscard]] std::optional<std::string> take_error() const;

  /// Throws std::runtime_error("<what>: <embree error>") if Embree reported an error.
  void throw_if_error(const char* what) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vsep
