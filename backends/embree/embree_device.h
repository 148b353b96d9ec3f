#pragma once
// An Embree device with its errors turned into granary::Error: Embree reports failures through
// a callback and a per-device code, never by exception.

#include <embree3/rtcore.h>

#include <mutex>
#include <string>
#include <string_view>

namespace granary::render::embree {

class Device {
  public:
    Device();
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    [[nodiscard]] RTCDevice get() const { return device_; }
    /// Throws granary::Error naming `what` if Embree recorded an error since the last check.
    void check(std::string_view what) const;

  private:
    static void on_error(void* self, RTCError code, const char* message);

    RTCDevice device_ = nullptr;
    mutable std::mutex mutex_;
    mutable std::string last_message_;
};

}  // namespace granary::render::embree
