#pragma once
// Detail (installed with the kernels' headers, not part of the API): RAII owner of an Embree 3
// device (RTCDevice), shared by the two Embree scenes: the map scene (kernels, map_scene.cpp,
// one device per MapScene, with its configuration string) and the simulated world (vsep::sim,
// world_scene.cpp, one process-wide default device shared by all WorldScenes). Defined in
// vsep::kernels, which owns the Embree dependency; the simulator reaches it only through here.
//
// A device holds Embree's thread-pool settings and memory. Scenes keep a reference to the
// device they were created on (Embree reference counting), so releasing the handle here
// while a scene still exists is safe: the error callback is detached first, and Embree frees
// the device with its last scene.
//
// Errors that Embree reports through its error callback (from any thread, including the TBB
// workers of a BVH build) are recorded per device; take_error() returns the first one since
// the last call, and throw_if_error() turns it into std::runtime_error.
//
// Threading: the device may be used from any number of threads (Embree's guarantee for
// device-level calls); take_error() and throw_if_error() are thread-safe. shared() is
// thread-safe.

#include <memory>
#include <optional>
#include <string>

struct RTCDeviceTy;

namespace vsep {

class EmbreeDevice {
 public:
  /// Creates a device with the Embree configuration string `config` (empty: Embree's
  /// defaults). Debian's Embree runs its BVH builds on TBB; "threads=N" caps them. Throws
  /// std::runtime_error when Embree cannot create a device.
  explicit EmbreeDevice(const std::string& config = {});
  ~EmbreeDevice();
  EmbreeDevice(EmbreeDevice&&) noexcept;
  EmbreeDevice& operator=(EmbreeDevice&&) noexcept;
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  /// The process-wide device with the default configuration: created on first use, released
  /// with the last holder (so no Embree thread pool outlives its users).
  [[nodiscard]] static std::shared_ptr<EmbreeDevice> shared();

  /// The raw handle for Embree calls; owned by this object.
  [[nodiscard]] RTCDeviceTy* handle() const;

  /// The first error Embree reported since the last call, cleared by the call.
  [[nodiscard]] std::optional<std::string> take_error() const;

  /// Throws std::runtime_error("<what>: Embree <error>") if Embree reported an error.
  void throw_if_error(const std::string& what) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vsep
