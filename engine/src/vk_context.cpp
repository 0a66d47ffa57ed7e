// Instance and device creation: prefer a real GPU (discrete > integrated > virtual), else the
// CPU device (lavapipe). Requires Vulkan 1.3 (dynamic rendering, synchronization2).
#include "vk_context.h"

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#endif

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "common/error.h"

namespace engine::vk {

const char* resultName(VkResult r) {
  switch (r) {
#define TH_CASE(x) \
  case x:          \
    return #x;
    TH_CASE(VK_SUCCESS)
    TH_CASE(VK_NOT_READY)
    TH_CASE(VK_TIMEOUT)
    TH_CASE(VK_INCOMPLETE)
    TH_CASE(VK_SUBOPTIMAL_KHR)
    TH_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    TH_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    TH_CASE(VK_ERROR_INITIALIZATION_FAILED)
    TH_CASE(VK_ERROR_DEVICE_LOST)
    TH_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    TH_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    TH_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    TH_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    TH_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    TH_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    TH_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    TH_CASE(VK_ERROR_SURFACE_LOST_KHR)
    TH_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    TH_CASE(VK_ERROR_OUT_OF_DATE_KHR)
#undef TH_CASE
    default:
      return "VkResult(unknown)";
  }
}

void fail(VkResult result, const char* call, const char* file, int line) {
  std::string msg = std::string(call) + " failed: " + resultName(result) + " (" + file + ":" +
                    std::to_string(line) + ")";
  if (result == VK_ERROR_DEVICE_LOST) msg = "Vulkan device lost: " + msg;
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
    msg += " — no usable Vulkan driver (ICD); on Debian install mesa-vulkan-drivers for lavapipe";
  throw th::EnvironmentError(msg);
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debugCallback(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    static_cast<Context*>(user)->m_messages.fetch_add(1);
    std::fprintf(stderr, "vulkan validation: %s\n", data->pMessage);
  }
  return VK_FALSE;
}

namespace {
bool hasLayer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

int typeRank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 3;
    default:
      return 4;
  }
}

const char* typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    default:
      return "other";
  }
}
}  // namespace

Context::Context(const ContextOptions& options) {
  try {
    init(options);
  } catch (...) {
    release();
    throw;
  }
}

void Context::init(const ContextOptions& options) {
#if defined(__SANITIZE_ADDRESS__)
  // The loader dlcloses lavapipe at instance destruction, orphaning a few static allocations
  // that LeakSanitizer then reports from an unknown module. Keeping the ICD loaded avoids that.
  static void* const keepLavapipe = dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);
  (void)keepLavapipe;
#endif
  bool validation = options.validation;
  if (const char* env = std::getenv("TH_VK_VALIDATION"))
    validation = validation || std::strcmp(env, "1") == 0;

  uint32_t loaderVersion = 0;
  if (vkEnumerateInstanceVersion(&loaderVersion) != VK_SUCCESS ||
      loaderVersion < VK_API_VERSION_1_3)
    throw th::EnvironmentError("the Vulkan loader is older than 1.3 (found " +
                               std::to_string(VK_API_VERSION_MAJOR(loaderVersion)) + "." +
                               std::to_string(VK_API_VERSION_MINOR(loaderVersion)) + ")");

  std::vector<const char*> layers, extensions;
  for (const auto& e : options.instanceExtensions) extensions.push_back(e.c_str());
  if (validation) {
    if (!hasLayer("VK_LAYER_KHRONOS_validation"))
      throw th::EnvironmentError(
          "Vulkan validation was requested but VK_LAYER_KHRONOS_validation is not installed "
          "(Debian: vulkan-validationlayers)");
    layers.push_back("VK_LAYER_KHRONOS_validation");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO,
                        .pApplicationName = "talkinghead",
                        .applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0),
                        .pEngineName = "talkinghead-engine",
                        .engineVersion = VK_MAKE_API_VERSION(0, 0, 1, 0),
                        .apiVersion = VK_API_VERSION_1_3};
  VkDebugUtilsMessengerCreateInfoEXT messengerInfo{
      .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
      .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
      .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
      .pfnUserCallback = &Context::debugCallback,
      .pUserData = this};
  VkInstanceCreateInfo ici{.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
                           .pNext = validation ? &messengerInfo : nullptr,
                           .pApplicationInfo = &app,
                           .enabledLayerCount = static_cast<uint32_t>(layers.size()),
                           .ppEnabledLayerNames = layers.data(),
                           .enabledExtensionCount = static_cast<uint32_t>(extensions.size()),
                           .ppEnabledExtensionNames = extensions.data()};
  VkResult r = vkCreateInstance(&ici, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw th::EnvironmentError(std::string("cannot create a Vulkan instance (") + resultName(r) +
                               "): no Vulkan driver (ICD) found or it failed to load; check "
                               "VK_DRIVER_FILES, or install mesa-vulkan-drivers for lavapipe");
  if (r != VK_SUCCESS) fail(r, "vkCreateInstance", __FILE__, __LINE__);
  if (validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    if (create) VK_CHECK(create(instance, &messengerInfo, nullptr, &m_messenger));
  }

  // Pick the device: Vulkan 1.3, a graphics+compute queue, best type first.
  uint32_t n = 0;
  r = vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  if (r == VK_SUCCESS || r == VK_INCOMPLETE)
    r = vkEnumeratePhysicalDevices(instance, &n, devices.data());
  if (n == 0) {
    throw th::EnvironmentError(
        "no Vulkan device found (no GPU driver and no lavapipe: install mesa-vulkan-drivers, or "
        "check VK_DRIVER_FILES)");
  }
  int best = -1, bestRank = 99;
  std::string rejected;
  for (uint32_t d = 0; d < n; ++d) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[d], &p);
    if (p.apiVersion < VK_API_VERSION_1_3) {
      rejected += std::string(" ") + p.deviceName + " (Vulkan < 1.3);";
      continue;
    }
    VkPhysicalDeviceVulkan13Features f13{.sType =
                                             VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 f2{.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
                                 .pNext = &f13};
    vkGetPhysicalDeviceFeatures2(devices[d], &f2);
    if (!f13.dynamicRendering || !f13.synchronization2) {
      rejected += std::string(" ") + p.deviceName + " (no dynamic rendering/sync2);";
      continue;
    }
    if (typeRank(p.deviceType) < bestRank) {
      bestRank = typeRank(p.deviceType);
      best = static_cast<int>(d);
    }
  }
  if (best < 0) {
    throw th::EnvironmentError("no Vulkan 1.3 device with dynamic rendering:" + rejected);
  }
  physical = devices[static_cast<size_t>(best)];
  vkGetPhysicalDeviceProperties(physical, &properties);
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  info.name = properties.deviceName;
  info.type = typeName(properties.deviceType);
  info.apiVersion = properties.apiVersion;

  uint32_t qn = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &qn, nullptr);
  std::vector<VkQueueFamilyProperties> families(qn);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &qn, families.data());
  bool found = false;
  for (uint32_t q = 0; q < qn && !found; ++q)
    if ((families[q].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) ==
        (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) {
      queueFamily = q;
      found = true;
    }
  if (!found) {
    throw th::EnvironmentError(info.name + " has no graphics+compute queue");
  }

  VkPhysicalDeviceFeatures supported{};
  vkGetPhysicalDeviceFeatures(physical, &supported);
  largePoints = supported.largePoints;
  float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
                              .queueFamilyIndex = queueFamily,
                              .queueCount = 1,
                              .pQueuePriorities = &priority};
  VkPhysicalDeviceVulkan13Features f13{
      .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES,
      .synchronization2 = VK_TRUE,
      .dynamicRendering = VK_TRUE};
  VkPhysicalDeviceFeatures2 f2{.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
                               .pNext = &f13};
  f2.features.largePoints = supported.largePoints;
  f2.features.samplerAnisotropy = VK_FALSE;
  std::vector<const char*> deviceExtensions;
  if (options.needSwapchain) deviceExtensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  VkDeviceCreateInfo dci{.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
                         .pNext = &f2,
                         .queueCreateInfoCount = 1,
                         .pQueueCreateInfos = &qci,
                         .enabledExtensionCount = static_cast<uint32_t>(deviceExtensions.size()),
                         .ppEnabledExtensionNames = deviceExtensions.data()};
  r = vkCreateDevice(physical, &dci, nullptr, &device);
  if (r != VK_SUCCESS) {
    fail(r, "vkCreateDevice", __FILE__, __LINE__);
  }
  vkGetDeviceQueue(device, queueFamily, 0, &queue);
  VkCommandPoolCreateInfo pci{.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                              .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
                              .queueFamilyIndex = queueFamily};
  VK_CHECK(vkCreateCommandPool(device, &pci, nullptr, &commandPool));
}

Context::~Context() {
  release();
}

void Context::release() {
  if (device) {
    vkDeviceWaitIdle(device);
    if (commandPool) vkDestroyCommandPool(device, commandPool, nullptr);
    vkDestroyDevice(device, nullptr);
    device = VK_NULL_HANDLE;
    commandPool = VK_NULL_HANDLE;
  }
  if (m_messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance, m_messenger, nullptr);
    m_messenger = VK_NULL_HANDLE;
  }
  if (instance) {
    vkDestroyInstance(instance, nullptr);
    instance = VK_NULL_HANDLE;
  }
}

uint32_t Context::memoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                             VkMemoryPropertyFlags preferred) const {
  for (int pass = 0; pass < 2; ++pass) {
    VkMemoryPropertyFlags want = pass == 0 ? required | preferred : required;
    for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
      if ((typeBits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) return i;
  }
  throw th::EnvironmentError("no Vulkan memory type with the needed properties on " + info.name);
}

VkCommandBuffer Context::beginOneShot() {
  VkCommandBufferAllocateInfo ai{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                 .commandPool = commandPool,
                                 .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                 .commandBufferCount = 1};
  VkCommandBuffer cmd;
  VK_CHECK(vkAllocateCommandBuffers(device, &ai, &cmd));
  VkCommandBufferBeginInfo bi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                              .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
  VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
  return cmd;
}

namespace {
// Fault injection for tests of the device-lost path (a real loss cannot be provoked on demand):
// TH_VK_INJECT_DEVICE_LOST=N makes every fence wait after the first N of a device report
// VK_ERROR_DEVICE_LOST after the work has finished, as a driver reset would.
long injectedDeviceLossAfter() {
  static const long n = [] {
    const char* v = std::getenv("TH_VK_INJECT_DEVICE_LOST");
    return v && *v ? std::strtol(v, nullptr, 10) : -1L;
  }();
  return n;
}
}  // namespace

void Context::waitFence(VkFence fence, const char* what) {
  VkResult r = vkWaitForFences(device, 1, &fence, VK_TRUE, kFenceTimeoutNs);
  if (const long after = injectedDeviceLossAfter();
      after >= 0 && r == VK_SUCCESS && m_fenceWaits++ >= after)
    r = VK_ERROR_DEVICE_LOST;
  if (r == VK_TIMEOUT)
    throw th::EnvironmentError(std::string("the Vulkan device did not finish ") + what +
                               " within 20 s (device hung?)");
  if (r != VK_SUCCESS) fail(r, "vkWaitForFences", __FILE__, __LINE__);
}

void Context::endOneShotAndWait(VkCommandBuffer cmd) {
  VK_CHECK(vkEndCommandBuffer(cmd));
  VkFenceCreateInfo fi{.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence;
  VK_CHECK(vkCreateFence(device, &fi, nullptr, &fence));
  VkCommandBufferSubmitInfo cbi{.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO,
                                .commandBuffer = cmd};
  VkSubmitInfo2 si{.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO_2,
                   .commandBufferInfoCount = 1,
                   .pCommandBufferInfos = &cbi};
  VkResult r = vkQueueSubmit2(queue, 1, &si, fence);
  if (r == VK_SUCCESS) {
    try {
      waitFence(fence, "an upload");
    } catch (...) {
      vkDestroyFence(device, fence, nullptr);
      throw;
    }
  }
  vkDestroyFence(device, fence, nullptr);
  vkFreeCommandBuffers(device, commandPool, 1, &cmd);
  if (r != VK_SUCCESS) fail(r, "vkQueueSubmit2", __FILE__, __LINE__);
}

}  // namespace engine::vk
