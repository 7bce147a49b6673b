#include "runtime/vulkan_api.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>

#include "runtime/error.h"

PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
#define SPPNET_VK_DEFINE(name) PFN_##name name = nullptr;
SPPNET_VK_GLOBAL_FUNCTIONS(SPPNET_VK_DEFINE)
SPPNET_VK_INSTANCE_FUNCTIONS(SPPNET_VK_DEFINE)
#undef SPPNET_VK_DEFINE

namespace sppnet::rt {

void load_vulkan_loader() {
  static std::once_flag once;
  static std::string failure;
  std::call_once(once, [] {
    const char* override_path = std::getenv("SPPNET_VULKAN_LOADER");
    const char* path = override_path ? override_path : "libvulkan.so.1";
    void* lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      failure = std::string("no Vulkan loader (") + path +
                "): install the loader and a driver, e.g. `apt-get install libvulkan1 mesa-vulkan-drivers`";
      return;
    }
    vkGetInstanceProcAddr = reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(lib, "vkGetInstanceProcAddr"));
    if (!vkGetInstanceProcAddr) {
      failure = std::string(path) + " has no vkGetInstanceProcAddr: not a Vulkan loader";
      return;
    }
#define SPPNET_VK_LOAD_GLOBAL(name) name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(nullptr, #name));
    SPPNET_VK_GLOBAL_FUNCTIONS(SPPNET_VK_LOAD_GLOBAL)
#undef SPPNET_VK_LOAD_GLOBAL
    if (!vkCreateInstance) failure = std::string(path) + " does not provide vkCreateInstance";
  });
  if (!failure.empty()) throw VulkanUnavailable(failure);
}

void load_instance_functions(VkInstance instance) {
#define SPPNET_VK_LOAD_INSTANCE(name)                                               \
  name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(instance, #name));     \
  if (!name) throw VulkanUnavailable("the Vulkan loader lacks " #name " (Vulkan 1.1 is required)");
  SPPNET_VK_INSTANCE_FUNCTIONS(SPPNET_VK_LOAD_INSTANCE)
#undef SPPNET_VK_LOAD_INSTANCE
}

}  // namespace sppnet::rt
