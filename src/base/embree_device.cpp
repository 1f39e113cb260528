#include "base/embree_device.h"

#include <stdexcept>

namespace pmlab {

namespace {
void on_error(void* user, RTCError code, const char* message) {
  auto* error = static_cast<std::string*>(user);
  if (error->empty())
    *error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}
}  // namespace

RTCDevice new_embree_device(std::string& error) {
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device)
    throw std::runtime_error("Embree: cannot create device (error " +
                             std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device, on_error, &error);
  return device;
}

}  // namespace pmlab
