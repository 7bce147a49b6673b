#include "apps/devices.h"

#include <cstdio>
#include <string>

#include "apps/cli_common.h"
#include "runtime/context.h"
#include "runtime/error.h"

namespace sppnet::apps {

void add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "list the Vulkan devices found (lavapipe shows as a CPU device)");
  cmd->callback([] {
    auto devices = rt::Context::list_devices();
    if (devices.empty()) throw rt::VulkanUnavailable("no Vulkan device found: `apt-get install mesa-vulkan-drivers`");
    rt::Context chosen;  // applies --device / SPPNET_DEVICE and the default choice
    for (const rt::DeviceInfo& d : devices) {
      std::printf("%s[%u] %s — %s, Vulkan %s\n", d.index == chosen.info().index ? "*" : " ", d.index, d.name.c_str(),
                  d.type.c_str(), d.api_version.c_str());
      std::printf("      driver: %s\n", d.driver.c_str());
      std::printf("      device-local memory %.1f GiB, subgroup %u, max storage buffer %llu MiB, shared memory %u KiB,"
                  " push constants %u B, workgroup ≤ %u invocations, timestamps %s\n",
                  double(d.device_local_bytes) / (1ull << 30), d.subgroup_size,
                  (unsigned long long)(d.max_storage_buffer_range >> 20), d.max_shared_memory / 1024,
                  d.max_push_constants, d.max_workgroup_invocations, d.timestamps ? "yes" : "no");
    }
    std::printf("* = used by default (choose with --device N or SPPNET_DEVICE=N)\n");
  });
}

}  // namespace sppnet::apps
