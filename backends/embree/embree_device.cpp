#include "backends/embree/embree_device.h"

#include "core/error.h"

#include <fmt/format.h>

namespace granary::render::embree {

namespace {

std::string_view error_name(RTCError code) {
    switch (code) {
        case RTC_ERROR_NONE:
            return "no error";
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
        case RTC_ERROR_UNKNOWN:
            break;
    }
    return "unknown error";
}

}  // namespace

Device::Device() {
    device_ = rtcNewDevice(nullptr);
    if (device_ == nullptr) {
        throw Error(fmt::format("Embree: cannot create a device: {}",
                                error_name(rtcGetDeviceError(nullptr))));
    }
    rtcSetDeviceErrorFunction(device_, &Device::on_error, this);
    // The filters that transparency and shadows rely on may be compiled out of an Embree build.
    if (rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED) == 0) {
        rtcReleaseDevice(device_);
        throw Error("Embree: this Embree build lacks filter functions (EMBREE_FILTER_FUNCTION)");
    }
}

Device::~Device() {
    rtcReleaseDevice(device_);
}

void Device::on_error(void* self, RTCError code, const char* message) {
    auto* device = static_cast<Device*>(self);
    const std::lock_guard lock(device->mutex_);
    device->last_message_ =
        fmt::format("{} ({})", message != nullptr ? message : "", error_name(code));
}

void Device::check(std::string_view what) const {
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) {
        return;
    }
    std::string message;
    {
        const std::lock_guard lock(mutex_);
        message.swap(last_message_);
    }
    if (message.empty()) {
        message = std::string(error_name(code));
    }
    throw Error(fmt::format("Embree: {} failed: {}", what, message));
}

}  // namespace granary::render::embree
