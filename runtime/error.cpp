#include "runtime/error.h"

namespace sppnet::rt {

const char* result_name(VkResult r) {
  switch (r) {
#define SPPNET_CASE(x) \
  case x:              \
    return #x;
    SPPNET_CASE(VK_SUCCESS)
    SPPNET_CASE(VK_NOT_READY)
    SPPNET_CASE(VK_TIMEOUT)
    SPPNET_CASE(VK_INCOMPLETE)
    SPPNET_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    SPPNET_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    SPPNET_CASE(VK_ERROR_INITIALIZATION_FAILED)
    SPPNET_CASE(VK_ERROR_DEVICE_LOST)
    SPPNET_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    SPPNET_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    SPPNET_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    SPPNET_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    SPPNET_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    SPPNET_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    SPPNET_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    SPPNET_CASE(VK_ERROR_FRAGMENTED_POOL)
    SPPNET_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    SPPNET_CASE(VK_ERROR_INVALID_SHADER_NV)
#undef SPPNET_CASE
    default:
      return "VkResult(unknown)";
  }
}

VulkanError::VulkanError(VkResult result, const std::string& what)
    : std::runtime_error(what + " failed: " + result_name(result)), result_(result) {}

}  // namespace sppnet::rt
