// GLFW window + swapchain (see engine/viewer.h). One frame in flight: the renderer's frame
// fence is waited before the next frame is recorded, which keeps the shared per-frame buffers
// simple and costs nothing on lavapipe.
#define GLFW_INCLUDE_VULKAN
#include "engine/viewer.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/error.h"
#include "renderer_impl.h"

namespace engine {

struct Viewer::Impl {
  GLFWwindow* window = nullptr;
  std::unique_ptr<Renderer> renderer;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_B8G8R8A8_UNORM;
  VkExtent2D extent{};
  std::vector<VkImage> images;
  std::vector<VkSemaphore> renderDone;  // one per swapchain image
  VkSemaphore acquired = VK_NULL_HANDLE;
  bool needRecreate = false;
  int recreations = 0;
  ViewerInput pending;
  bool dragging = false;
  double lastX = 0, lastY = 0, cursorX = 0, cursorY = 0;

  // The window callbacks and Viewer::inject both land here.
  void onKey(Key k, bool shift) { pending.keys.push_back({k, shift}); }
  void onButton(MouseButton b, bool pressed, bool shift) {
    pending.buttons.push_back({b, pressed, cursorX, cursorY, shift});
    if (b == MouseButton::Left) {
      dragging = pressed;
      lastX = cursorX;
      lastY = cursorY;
    }
  }
  void onCursor(double x, double y) {
    cursorX = x;
    cursorY = y;
    if (!dragging) return;
    pending.dragX += x - lastX;
    pending.dragY += y - lastY;
    lastX = x;
    lastY = y;
  }

  vk::Context& ctx() { return *RendererAccess::passes(*renderer).ctx; }
  void createSwapchain();
  void destroySwapchain();
};

namespace {
std::string glfwLastError() {
  const char* description = nullptr;
  const int code = glfwGetError(&description);
  return description ? std::string(description) + " (GLFW error " + std::to_string(code) + ")"
                     : "unknown GLFW error";
}

Key mapKey(int key, bool& known) {
  known = true;
  switch (key) {
    case GLFW_KEY_SPACE:
      return Key::Space;
    case GLFW_KEY_LEFT:
      return Key::Left;
    case GLFW_KEY_RIGHT:
      return Key::Right;
    case GLFW_KEY_HOME:
      return Key::Home;
    case GLFW_KEY_END:
      return Key::End;
    case GLFW_KEY_L:
      return Key::L;
    case GLFW_KEY_O:
      return Key::O;
    case GLFW_KEY_F:
      return Key::F;
    case GLFW_KEY_C:
      return Key::C;
    case GLFW_KEY_R:
      return Key::R;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      return Key::Plus;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      return Key::Minus;
    case GLFW_KEY_ESCAPE:
      return Key::Escape;
    case GLFW_KEY_Q:
      return Key::Q;
    case GLFW_KEY_Z:
      return Key::Z;
    case GLFW_KEY_Y:
      return Key::Y;
    case GLFW_KEY_S:
      return Key::S;
    case GLFW_KEY_M:
      return Key::M;
    case GLFW_KEY_H:
      return Key::H;
    case GLFW_KEY_D:
      return Key::D;
    case GLFW_KEY_N:
      return Key::N;
    case GLFW_KEY_P:
      return Key::P;
    case GLFW_KEY_TAB:
      return Key::Tab;
    case GLFW_KEY_DELETE:
      return Key::Delete;
    case GLFW_KEY_BACKSPACE:
      return Key::Backspace;
    default:
      known = false;
      return Key::Escape;
  }
}
}  // namespace

Viewer::Viewer(const ViewerOptions& options) : m_impl(std::make_unique<Impl>()) {
  Impl& s = *m_impl;
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland))
    throw th::EnvironmentError(
        "no display: DISPLAY is not set (for headless output use `talkinghead render`, or run "
        "under xvfb-run)");
  if (!glfwInit())
    throw th::EnvironmentError("cannot initialise the window system: " + glfwLastError());
  try {
    if (!glfwVulkanSupported())
      throw th::EnvironmentError("GLFW found no Vulkan loader/ICD that can present to a window");
    uint32_t count = 0;
    const char** required = glfwGetRequiredInstanceExtensions(&count);
    if (!required)
      throw th::EnvironmentError("no Vulkan surface extensions for this window system: " +
                                 glfwLastError());
    RendererOptions ro;
    ro.width = std::max(1, options.width);
    ro.height = std::max(1, options.height);
    ro.validation = options.validation;
    ro.samples = options.samples;
    for (uint32_t i = 0; i < count; ++i) ro.instanceExtensions.emplace_back(required[i]);
    s.renderer = std::make_unique<Renderer>(ro);

    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    s.window =
        glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (!s.window) throw th::EnvironmentError("cannot create a window: " + glfwLastError());
    glfwSetWindowUserPointer(s.window, &s);
    glfwSetKeyCallback(s.window, [](GLFWwindow* w, int key, int, int action, int mods) {
      if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
      bool known = false;
      const Key k = mapKey(key, known);
      if (known)
        static_cast<Impl*>(glfwGetWindowUserPointer(w))->onKey(k, (mods & GLFW_MOD_SHIFT) != 0);
    });
    glfwSetMouseButtonCallback(s.window, [](GLFWwindow* w, int button, int action, int mods) {
      auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
      glfwGetCursorPos(w, &self->cursorX, &self->cursorY);
      const MouseButton b = button == GLFW_MOUSE_BUTTON_RIGHT    ? MouseButton::Right
                            : button == GLFW_MOUSE_BUTTON_MIDDLE ? MouseButton::Middle
                                                                 : MouseButton::Left;
      if (button <= GLFW_MOUSE_BUTTON_MIDDLE)
        self->onButton(b, action == GLFW_PRESS, (mods & GLFW_MOD_SHIFT) != 0);
    });
    glfwSetCursorPosCallback(s.window, [](GLFWwindow* w, double x, double y) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->onCursor(x, y);
    });
    glfwSetScrollCallback(s.window, [](GLFWwindow* w, double, double dy) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->pending.scroll += dy;
    });
    glfwSetFramebufferSizeCallback(s.window, [](GLFWwindow* w, int, int) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->needRecreate = true;
    });

    VkResult r = glfwCreateWindowSurface(s.ctx().instance, s.window, nullptr, &s.surface);
    if (r != VK_SUCCESS) vk::fail(r, "glfwCreateWindowSurface", __FILE__, __LINE__);
    VkBool32 canPresent = VK_FALSE;
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(s.ctx().physical, s.ctx().queueFamily, s.surface,
                                                  &canPresent));
    if (!canPresent)
      throw th::EnvironmentError(s.ctx().info.name +
                                 " cannot present to this window (no presentation support)");
    VkSemaphoreCreateInfo si{.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VK_CHECK(vkCreateSemaphore(s.ctx().device, &si, nullptr, &s.acquired));
    s.createSwapchain();
  } catch (...) {
    // Tear down in reverse order; the destructor does not run for a throwing constructor.
    if (s.renderer) {
      s.destroySwapchain();
      if (s.acquired) vkDestroySemaphore(s.ctx().device, s.acquired, nullptr);
      if (s.surface) vkDestroySurfaceKHR(s.ctx().instance, s.surface, nullptr);
      s.renderer.reset();
    }
    if (s.window) glfwDestroyWindow(s.window);
    glfwTerminate();
    throw;
  }
}

Viewer::~Viewer() {
  Impl& s = *m_impl;
  vkDeviceWaitIdle(s.ctx().device);
  s.destroySwapchain();
  vkDestroySemaphore(s.ctx().device, s.acquired, nullptr);
  vkDestroySurfaceKHR(s.ctx().instance, s.surface, nullptr);
  s.renderer.reset();
  glfwDestroyWindow(s.window);
  glfwTerminate();
}

void Viewer::Impl::destroySwapchain() {
  if (!renderer) return;
  VkDevice dev = ctx().device;
  for (VkSemaphore sem : renderDone) vkDestroySemaphore(dev, sem, nullptr);
  renderDone.clear();
  if (swapchain) vkDestroySwapchainKHR(dev, swapchain, nullptr);
  swapchain = VK_NULL_HANDLE;
  images.clear();
}

void Viewer::Impl::createSwapchain() {
  vk::Context& c = ctx();
  vkDeviceWaitIdle(c.device);
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(c.physical, surface, &caps));
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window, &fw, &fh);
  while (fw == 0 || fh == 0) {  // minimised: wait until it has a size again
    glfwWaitEventsTimeout(0.1);
    glfwGetFramebufferSize(window, &fw, &fh);
    if (glfwWindowShouldClose(window)) return;
  }
  extent = caps.currentExtent.width != UINT32_MAX
               ? caps.currentExtent
               : VkExtent2D{std::clamp(static_cast<uint32_t>(fw), caps.minImageExtent.width,
                                       caps.maxImageExtent.width),
                            std::clamp(static_cast<uint32_t>(fh), caps.minImageExtent.height,
                                       caps.maxImageExtent.height)};
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
    throw th::EnvironmentError("the window's swapchain images cannot be written by transfers on " +
                               c.info.name);
  uint32_t n = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(c.physical, surface, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(c.physical, surface, &n, formats.data()));
  // The shader writes display-ready (sRGB-encoded) values, so a UNORM swapchain shows them as is.
  VkSurfaceFormatKHR chosen =
      formats.empty()
          ? VkSurfaceFormatKHR{VK_FORMAT_B8G8R8A8_UNORM, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR}
          : formats[0];
  for (const auto& f : formats)
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
      chosen = f;
      break;
    }
  format = chosen.format;
  const VkSwapchainKHR old = swapchain;
  VkSwapchainCreateInfoKHR ci{
      .sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR,
      .surface = surface,
      .minImageCount =
          std::min(caps.minImageCount + 1, caps.maxImageCount ? caps.maxImageCount : 8u),
      .imageFormat = chosen.format,
      .imageColorSpace = chosen.colorSpace,
      .imageExtent = extent,
      .imageArrayLayers = 1,
      .imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT,
      .imageSharingMode = VK_SHARING_MODE_EXCLUSIVE,
      .preTransform = caps.currentTransform,
      .compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR,
      .presentMode = VK_PRESENT_MODE_FIFO_KHR,  // always available
      .clipped = VK_TRUE,
      .oldSwapchain = old};
  VK_CHECK(vkCreateSwapchainKHR(c.device, &ci, nullptr, &swapchain));
  for (VkSemaphore sem : renderDone) vkDestroySemaphore(c.device, sem, nullptr);
  renderDone.clear();
  if (old) vkDestroySwapchainKHR(c.device, old, nullptr);
  VK_CHECK(vkGetSwapchainImagesKHR(c.device, swapchain, &n, nullptr));
  images.resize(n);
  VK_CHECK(vkGetSwapchainImagesKHR(c.device, swapchain, &n, images.data()));
  VkSemaphoreCreateInfo si{.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  renderDone.resize(n);
  for (auto& sem : renderDone) VK_CHECK(vkCreateSemaphore(c.device, &si, nullptr, &sem));
  renderer->resize(static_cast<int>(extent.width), static_cast<int>(extent.height));
  needRecreate = false;
}

Renderer& Viewer::renderer() {
  return *m_impl->renderer;
}
int Viewer::width() const {
  return static_cast<int>(m_impl->extent.width);
}
int Viewer::height() const {
  return static_cast<int>(m_impl->extent.height);
}
int Viewer::swapchainRecreations() const {
  return m_impl->recreations;
}
void Viewer::resizeWindow(int w, int h) {
  glfwSetWindowSize(m_impl->window, std::max(1, w), std::max(1, h));
}
void Viewer::setTitle(const std::string& title) {
  glfwSetWindowTitle(m_impl->window, title.c_str());
}

void Viewer::inject(const SyntheticInput& e) {
  Impl& s = *m_impl;
  switch (e.kind) {
    case SyntheticInput::Kind::Key:
      s.onKey(e.key, e.shift);
      break;
    case SyntheticInput::Kind::Cursor:
      s.onCursor(e.x, e.y);
      break;
    case SyntheticInput::Kind::Button:
      s.onCursor(e.x, e.y);
      s.onButton(e.button, e.pressed, e.shift);
      break;
    case SyntheticInput::Kind::Scroll:
      s.pending.scroll += e.y;
      break;
  }
}

ViewerInput Viewer::poll(double timeoutSeconds) {
  Impl& s = *m_impl;
  if (timeoutSeconds > 0)
    glfwWaitEventsTimeout(timeoutSeconds);
  else
    glfwPollEvents();
  ViewerInput out = std::move(s.pending);
  s.pending = {};
  out.cursorX = s.cursorX;
  out.cursorY = s.cursorY;
  out.closeRequested = glfwWindowShouldClose(s.window) != 0;
  return out;
}

void Viewer::present(const FrameInput& frame, const Camera& camera) {
  Impl& s = *m_impl;
  if (s.needRecreate) {
    s.createSwapchain();
    ++s.recreations;
  }
  if (!s.swapchain) return;
  vk::Context& c = s.ctx();
  uint32_t index = 0;
  VkResult r = vkAcquireNextImageKHR(c.device, s.swapchain, vk::kFenceTimeoutNs, s.acquired,
                                     VK_NULL_HANDLE, &index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    s.needRecreate = true;
    return;  // the next present recreates it
  }
  if (r == VK_TIMEOUT)
    throw th::EnvironmentError("the window system did not hand out a swapchain image within 20 s");
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR)
    vk::fail(r, "vkAcquireNextImageKHR", __FILE__, __LINE__);

  auto& ri = RendererAccess::passes(*s.renderer);
  VkCommandBuffer cmd = ri.beginFrame();
  if (ri.hasMesh) {
    ri.writeFrame(frame);
    ri.recordDeform(cmd);
  }
  ri.recordDraw(cmd, camera);  // leaves ri.resolved in TRANSFER_SRC_OPTIMAL (pending)
  const VkImage target = s.images[index];
  ri.pending.image(target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0,
                   VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  ri.pending.record(cmd);
  const auto w =
      static_cast<int32_t>(std::min<uint32_t>(s.extent.width, static_cast<uint32_t>(ri.width)));
  const auto h =
      static_cast<int32_t>(std::min<uint32_t>(s.extent.height, static_cast<uint32_t>(ri.height)));
  VkImageBlit blit{.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                   .srcOffsets = {{0, 0, 0}, {w, h, 1}},
                   .dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                   .dstOffsets = {{0, 0, 0}, {w, h, 1}}};
  vkCmdBlitImage(cmd, ri.resolved.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
  vk::imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                   VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, 0);
  VkSemaphoreSubmitInfo wait{.sType = VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO,
                             .semaphore = s.acquired,
                             .stageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT};
  VkSemaphoreSubmitInfo signal{.sType = VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO,
                               .semaphore = s.renderDone[index],
                               .stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT};
  ri.submitFrame(cmd, &wait, &signal);
  VkPresentInfoKHR pi{.sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR,
                      .waitSemaphoreCount = 1,
                      .pWaitSemaphores = &s.renderDone[index],
                      .swapchainCount = 1,
                      .pSwapchains = &s.swapchain,
                      .pImageIndices = &index};
  r = vkQueuePresentKHR(c.queue, &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
    s.needRecreate = true;
  else if (r != VK_SUCCESS)
    vk::fail(r, "vkQueuePresentKHR", __FILE__, __LINE__);
}

}  // namespace engine
