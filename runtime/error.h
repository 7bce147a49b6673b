#pragma once
// Every VkResult is checked: a failure becomes a VulkanError naming the call and the result code.
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace sppnet::rt {

// Vulkan is missing or unusable (no loader, no device, no queue): the message says what to install.
class VulkanUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class VulkanError : public std::runtime_error {
 public:
  VulkanError(VkResult result, const std::string& what);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

const char* result_name(VkResult r);

inline void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw VulkanError(r, what);
}

}  // namespace sppnet::rt
