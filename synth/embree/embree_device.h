#pragma once
// One Embree device for the process (creating one per query structure would spawn thread pools each time).
#include <embree3/rtcore.h>

namespace sppnet::synth {

// The shared device; std::runtime_error with Embree's message when it cannot be created.
RTCDevice embree_device();

// Throws std::runtime_error naming `what` when the device holds an error.
void check_embree(const char* what);

}  // namespace sppnet::synth
