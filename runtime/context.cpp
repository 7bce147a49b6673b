#include "runtime/context.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "runtime/error.h"

namespace sppnet::rt {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

const char* install_advice() {
  return "install a Vulkan driver: `apt-get install mesa-vulkan-drivers` gives the CPU driver (lavapipe)";
}

bool env_flag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

// $SPPNET_MEMORY_BUDGET: bytes, optionally with a binary K, M or G suffix; unset or empty: 0 (no cap).
uint64_t env_bytes(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return 0;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v, &end, 10);
  uint64_t unit = 1;
  if (*end == 'K' || *end == 'k') unit = 1ull << 10, ++end;
  else if (*end == 'M' || *end == 'm') unit = 1ull << 20, ++end;
  else if (*end == 'G' || *end == 'g') unit = 1ull << 30, ++end;
  if (end == v || *end != '\0' || errno == ERANGE || !std::isdigit(static_cast<unsigned char>(v[0])) || n == 0 || n > UINT64_MAX / unit)
    throw std::invalid_argument(std::string(name) + "='" + v +
                                "': expected a positive number of bytes, optionally with K, M or G (e.g. 512M)");
  return uint64_t(n) * unit;
}

std::string mib(uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / double(1 << 20));
  return text;
}

bool has_device_extension(VkPhysicalDevice pd, const char* name) {
  uint32_t n = 0;
  check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr), "vkEnumerateDeviceExtensionProperties");
  std::vector<VkExtensionProperties> ext(n);
  check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, ext.data()), "vkEnumerateDeviceExtensionProperties");
  return std::any_of(ext.begin(), ext.end(), [&](const auto& e) { return std::strcmp(e.extensionName, name) == 0; });
}

bool has_layer(const char* name) {
  uint32_t n = 0;
  check(vkEnumerateInstanceLayerProperties(&n, nullptr), "vkEnumerateInstanceLayerProperties");
  std::vector<VkLayerProperties> layers(n);
  check(vkEnumerateInstanceLayerProperties(&n, layers.data()), "vkEnumerateInstanceLayerProperties");
  return std::any_of(layers.begin(), layers.end(), [&](const auto& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool has_instance_extension(const char* name) {
  uint32_t n = 0;
  check(vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr), "vkEnumerateInstanceExtensionProperties");
  std::vector<VkExtensionProperties> ext(n);
  check(vkEnumerateInstanceExtensionProperties(nullptr, &n, ext.data()), "vkEnumerateInstanceExtensionProperties");
  return std::any_of(ext.begin(), ext.end(), [&](const auto& e) { return std::strcmp(e.extensionName, name) == 0; });
}

VkInstance create_instance(bool validation, bool debug_utils) {
  load_vulkan_loader();
  uint32_t api = VK_API_VERSION_1_0;
  if (vkEnumerateInstanceVersion) vkEnumerateInstanceVersion(&api);
  if (api < VK_API_VERSION_1_1)
    throw VulkanUnavailable("the Vulkan loader supports only Vulkan 1.0; sppnet needs 1.1 — update libvulkan1");

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "sppnet";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers, extensions;
  if (validation) layers.push_back(kValidationLayer);
  if (debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) throw VulkanUnavailable(std::string("no Vulkan driver found: ") + install_advice());
  check(r, "vkCreateInstance");
  load_instance_functions(instance);
  return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  uint32_t n = 0;
  check(vkEnumeratePhysicalDevices(instance, &n, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(n);
  check(vkEnumeratePhysicalDevices(instance, &n, devices.data()), "vkEnumeratePhysicalDevices");
  return devices;
}

const char* type_name(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

std::string version_string(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

DeviceInfo describe(VkPhysicalDevice pd, uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(pd, &base);
  subgroup.pNext = base.apiVersion >= VK_API_VERSION_1_2 ? &driver : nullptr;
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(pd, &props);
  const VkPhysicalDeviceLimits& lim = props.properties.limits;

  DeviceInfo info;
  info.index = index;
  info.name = props.properties.deviceName;
  info.type = type_name(props.properties.deviceType);
  info.api_version = version_string(props.properties.apiVersion);
  info.driver = subgroup.pNext ? std::string(driver.driverName) + " " + driver.driverInfo
                               : "driver version " + std::to_string(props.properties.driverVersion);
  info.subgroup_size = subgroup.subgroupSize;
  info.max_storage_buffer_range = lim.maxStorageBufferRange;
  info.max_texel_buffer_elements = lim.maxTexelBufferElements;
  info.max_shared_memory = lim.maxComputeSharedMemorySize;
  info.max_push_constants = lim.maxPushConstantsSize;
  info.max_workgroup_invocations = lim.maxComputeWorkGroupInvocations;
  info.max_workgroup_count_x = lim.maxComputeWorkGroupCount[0];
  info.timestamp_period_ns = lim.timestampPeriod;
  info.timestamps = lim.timestampComputeAndGraphics;
  VkPhysicalDeviceFeatures features{};
  vkGetPhysicalDeviceFeatures(pd, &features);
  info.int64 = features.shaderInt64;

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  for (uint32_t h = 0; h < mem.memoryHeapCount; ++h)
    if (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) info.device_local_bytes += mem.memoryHeaps[h].size;
  return info;
}

// Default choice: a discrete GPU, else an integrated one, else anything else (lavapipe is a CPU device). Where
// there are several of the best kind, $SPPNET_DEVICE_SLOT (a data-parallel run sets it to each rank's place on
// its machine) picks the slot-th of them, modulo their count: the ranks of one machine take a GPU each.
uint32_t default_device(const std::vector<DeviceInfo>& infos) {
  uint32_t slot = 0;
  if (const char* env = std::getenv("SPPNET_DEVICE_SLOT"); env && *env) slot = uint32_t(std::strtoul(env, nullptr, 10));
  for (const char* t : {"discrete GPU", "integrated GPU", "virtual GPU"}) {
    std::vector<uint32_t> kind;
    for (const DeviceInfo& d : infos)
      if (d.type == t) kind.push_back(d.index);
    if (!kind.empty()) return kind[slot % kind.size()];
  }
  return 0;
}

uint32_t requested_device(const ContextOptions& options, const std::vector<DeviceInfo>& infos) {
  std::optional<uint32_t> want = options.device;
  if (!want) {
    if (const char* env = std::getenv("SPPNET_DEVICE"); env && *env) {
      char* end = nullptr;
      unsigned long v = std::strtoul(env, &end, 10);
      if (*end != '\0') throw std::invalid_argument(std::string("SPPNET_DEVICE='") + env + "' is not a device index");
      want = uint32_t(v);
    }
  }
  if (!want) return default_device(infos);
  if (*want >= infos.size())
    throw std::invalid_argument("device " + std::to_string(*want) + " does not exist: " +
                                std::to_string(infos.size()) + " Vulkan device(s) found (see `sppnet devices`)");
  return *want;
}

}  // namespace

std::vector<DeviceInfo> Context::list_devices() {
  VkInstance instance = create_instance(false, false);
  std::vector<DeviceInfo> infos;
  try {
    auto devices = physical_devices(instance);
    for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return infos;
}

Context::Context(const ContextOptions& options)
    : validation_(options.validation || env_flag("SPPNET_VALIDATION")),
      profile_(options.profile || env_flag("SPPNET_PROFILE")),
      force_staging_(options.force_staging || env_flag("SPPNET_FORCE_STAGING")),
      memory_cap_(options.memory_budget ? options.memory_budget : env_bytes("SPPNET_MEMORY_BUDGET")) {
  load_vulkan_loader();
  if (validation_ && !has_layer(kValidationLayer))
    throw VulkanUnavailable(
        "the Vulkan validation layer was requested but is not installed: `apt-get install vulkan-validationlayers`");
  bool debug_utils = validation_ && has_instance_extension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  instance_ = create_instance(validation_, debug_utils);
  try {
    if (debug_utils) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
      mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      mci.pfnUserCallback = &Context::on_debug_message;
      mci.pUserData = this;
      check(create(instance_, &mci, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }

    auto devices = physical_devices(instance_);
    if (devices.empty()) throw VulkanUnavailable(std::string("no Vulkan device found: ") + install_advice());
    std::vector<DeviceInfo> infos;
    for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], i));
    uint32_t chosen = requested_device(options, infos);
    physical_ = devices[chosen];
    info_ = infos[chosen];
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    heap_held_.assign(memory_.memoryHeapCount, 0);

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, families.data());
    // Prefer a compute-only family (async compute on GPUs), else any family with compute.
    std::optional<uint32_t> family;
    for (uint32_t i = 0; i < nq && !family; ++i)
      if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && !(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT))
        family = i;
    for (uint32_t i = 0; i < nq && !family; ++i)
      if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) family = i;
    if (!family) throw VulkanUnavailable("device '" + info_.name + "' has no compute queue");
    queue_family_ = *family;
    if (families[queue_family_].timestampValidBits == 0) info_.timestamps = false;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = queue_family_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    VkPhysicalDeviceFeatures enabled{};
    enabled.shaderInt64 = info_.int64;
    dci.pEnabledFeatures = &enabled;
    // The driver's memory budget, where it reports one (GPUs do; lavapipe does not).
    const char* budget_extension = VK_EXT_MEMORY_BUDGET_EXTENSION_NAME;
    get_memory_properties2_ = reinterpret_cast<PFN_vkGetPhysicalDeviceMemoryProperties2>(
        vkGetInstanceProcAddr(instance_, "vkGetPhysicalDeviceMemoryProperties2"));
    memory_budget_ext_ = get_memory_properties2_ && has_device_extension(physical_, budget_extension);
    if (memory_budget_ext_) {
      dci.enabledExtensionCount = 1;
      dci.ppEnabledExtensionNames = &budget_extension;
    }
    check(vkCreateDevice(physical_, &dci, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family_;
    check(vkCreateCommandPool(device_, &pci, nullptr, &command_pool_), "vkCreateCommandPool");
    VkPipelineCacheCreateInfo cci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    check(vkCreatePipelineCache(device_, &cci, nullptr, &pipeline_cache_), "vkCreatePipelineCache");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(device_, &fci, nullptr, &fence_), "vkCreateFence");
  } catch (...) {
    release();
    throw;
  }
  if (profile_ && !info_.timestamps) profile_ = false;
}

Context::~Context() {
  // Outside the test suite (which checks after every test) a validation message must not pass unseen.
  for (const std::string& m : messages_) std::fprintf(stderr, "validation: %s\n", m.c_str());
  release();
}

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (fence_) vkDestroyFence(device_, fence_, nullptr);
    if (pipeline_cache_) vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
    if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
}

uint32_t Context::memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                              VkMemoryPropertyFlags preferred) const {
  std::optional<uint32_t> fallback;
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if (!(type_bits & (1u << i))) continue;
    VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (!fallback) fallback = i;
  }
  if (!fallback) throw VulkanError(VK_ERROR_OUT_OF_DEVICE_MEMORY, "finding a memory type on '" + info_.name + "'");
  return *fallback;
}

BufferMemory choose_buffer_memory(const VkPhysicalDeviceMemoryProperties& memory, uint32_t type_bits,
                                  bool force_staging) {
  const VkMemoryPropertyFlags local = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                              mappable = local | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                         VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  auto allowed = [&](uint32_t i, VkMemoryPropertyFlags flags) {
    return (type_bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & flags) == flags;
  };
  // The largest device-local heap that an allowed type uses: where the device keeps the bulk of its memory.
  std::optional<uint32_t> main_heap;
  for (uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    const uint32_t h = memory.memoryTypes[i].heapIndex;
    if (allowed(i, local) && (!main_heap || memory.memoryHeaps[h].size > memory.memoryHeaps[*main_heap].size))
      main_heap = h;
  }
  if (!main_heap)
    throw VulkanError(VK_ERROR_OUT_OF_DEVICE_MEMORY, "finding a device-local memory type for a storage buffer");
  auto on_main = [&](uint32_t i) { return memory.memoryTypes[i].heapIndex == *main_heap; };
  if (!force_staging)
    for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
      if (allowed(i, mappable) && on_main(i)) return {i, true};
  // Staged: a type the host cannot see where there is one (keeps any host-visible window free for staging).
  std::optional<uint32_t> visible;
  for (uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    if (!allowed(i, local) || !on_main(i)) continue;
    if (!(memory.memoryTypes[i].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)) return {i, false};
    if (!visible) visible = i;
  }
  return {*visible, false};
}

HeapBudget Context::heap_budget(uint32_t heap) const {
  std::lock_guard<std::mutex> lock(memory_mutex_);
  return budget_of(heap);
}

HeapBudget Context::budget_of(uint32_t heap) const {
  HeapBudget b;
  b.heap = heap;
  b.size = memory_.memoryHeaps[heap].size;
  b.used = heap_held_[heap];
  if (memory_budget_ext_) {
    VkPhysicalDeviceMemoryBudgetPropertiesEXT budget{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
    VkPhysicalDeviceMemoryProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2};
    props.pNext = &budget;
    get_memory_properties2_(physical_, &props);
    b.budget = budget.heapBudget[heap];
    b.used = std::max(b.used, uint64_t(budget.heapUsage[heap]));
    b.source = VK_EXT_MEMORY_BUDGET_EXTENSION_NAME;
  }
  if (memory_cap_ && (!b.budget || memory_cap_ < b.budget)) {
    b.budget = memory_cap_;
    b.source = "SPPNET_MEMORY_BUDGET";
  }
  return b;
}

void Context::reserve_memory(uint32_t type, uint64_t bytes, const std::string& what) {
  const uint32_t heap = memory_.memoryTypes[type].heapIndex;
  std::lock_guard<std::mutex> lock(memory_mutex_);  // checked and counted at once: threads cannot both fit
  const HeapBudget b = budget_of(heap);
  const std::string asked = what + " needs " + std::to_string(bytes) + " bytes (" + mib(bytes) + ") of device memory";
  const std::string advice = ": use a smaller batch or width";
  if (b.budget) {
    const uint64_t left = b.budget - std::min(b.used, b.budget);
    if (bytes > left)
      throw DeviceMemoryExhausted(asked + ", but heap " + std::to_string(heap) + " of '" + info_.name + "' has " +
                                  mib(left) + " left of its " + mib(b.budget) + " budget (" + b.source + ", " +
                                  mib(b.used) + " in use)" + advice);
  } else if (bytes > b.size) {
    throw DeviceMemoryExhausted(asked + ", more than the whole " + mib(b.size) + " heap " + std::to_string(heap) +
                                " of '" + info_.name + "'" + advice);
  }
  heap_held_[heap] += bytes;
}

void Context::release_memory(uint32_t type, uint64_t bytes) {
  std::lock_guard<std::mutex> lock(memory_mutex_);
  uint64_t& held = heap_held_[memory_.memoryTypes[type].heapIndex];
  held -= std::min(held, bytes);
}

DeviceMemoryExhausted Context::memory_refused(uint32_t type, uint64_t bytes, const std::string& what,
                                              VkResult result) const {
  const HeapBudget b = heap_budget(memory_.memoryTypes[type].heapIndex);
  std::string budget = b.budget ? ", budget " + mib(b.budget) + " (" + b.source + ")" : std::string();
  return DeviceMemoryExhausted(what + " needs " + std::to_string(bytes) + " bytes (" + mib(bytes) +
                               ") of device memory, which '" + info_.name + "' refused (" + result_name(result) +
                               ") with " + mib(b.used) + " of its " + mib(b.size) + " heap " + std::to_string(b.heap) +
                               " in use" + budget + ": use a smaller batch or width");
}

void Context::submit_and_wait(VkCommandBuffer cmd) const {
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  check(vkResetFences(device_, 1, &fence_), "vkResetFences");
  check(vkQueueSubmit(queue_, 1, &si, fence_), "vkQueueSubmit");
  check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                          VkDebugUtilsMessageTypeFlagsEXT,
                                                          const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                          void* user) {
  auto* self = static_cast<Context*>(user);
  std::lock_guard<std::mutex> lock(self->messages_mutex_);
  self->messages_.emplace_back(data && data->pMessage ? data->pMessage : "(empty validation message)");
  return VK_FALSE;
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  return messages_;
}

void Context::clear_validation_messages() {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  messages_.clear();
}

}  // namespace sppnet::rt
