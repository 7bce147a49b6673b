#include "synth/embree/embree_device.h"

#include <mutex>
#include <stdexcept>
#include <string>

namespace sppnet::synth {

RTCDevice embree_device() {
  static std::once_flag once;
  static RTCDevice device = nullptr;
  std::call_once(once, [] {
    // Embree's own task threads are not used: sppnet parallelises over candidates itself.
    device = rtcNewDevice("threads=1,set_affinity=0");
  });
  if (!device) throw std::runtime_error("Embree: could not create a device (rtcNewDevice failed)");
  return device;
}

void check_embree(const char* what) {
  const RTCError e = rtcGetDeviceError(embree_device());
  if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree: ") + what + " failed (error " +
                                                    std::to_string(int(e)) + ")");
}

}  // namespace sppnet::synth
