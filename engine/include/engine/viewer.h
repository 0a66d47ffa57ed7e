#pragma once
// The window path: a GLFW window with a Vulkan swapchain, recreated on resize. Each frame is
// drawn by the offscreen Renderer's passes (deformation, shading, MSAA resolve) and blitted to
// the swapchain image, so window and headless output are the same pixels.
//
// Errors: no display (DISPLAY unset), a window or surface that cannot be created, a device
// that cannot present -> th::EnvironmentError with a clear message.
#include <memory>
#include <string>
#include <vector>

#include "engine/renderer.h"

namespace engine {

struct ViewerOptions {
  int width = 960, height = 720;
  std::string title = "talkinghead";
  bool validation = false;  // see RendererOptions::validation
  int samples = 4;
};

enum class Key { Space, Left, Right, Home, End, L, O, F, C, R, Plus, Minus, Escape, Q };

struct KeyPress {
  Key key;
  bool shift = false;
};

struct ViewerInput {
  std::vector<KeyPress> keys;   // presses since the last poll, in order
  double dragX = 0, dragY = 0;  // left-button drag in pixels since the last poll
  double scroll = 0;            // wheel steps since the last poll
  bool closeRequested = false;
};

class Viewer {
 public:
  explicit Viewer(const ViewerOptions& options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  Renderer& renderer();
  // Processes window events, waiting at most `timeoutSeconds` for one (0: do not wait).
  ViewerInput poll(double timeoutSeconds = 0);
  // Renders a frame at the window's current size and presents it. Recreates the swapchain
  // when the window was resized or the surface went out of date.
  void present(const FrameInput& frame, const Camera& camera);
  // Framebuffer size in pixels (aspect ratio for cameras).
  int width() const;
  int height() const;
  void setTitle(const std::string& title);
  // Asks the window system for a new window size (the swapchain follows on the next present).
  void resizeWindow(int width, int height);
  int swapchainRecreations() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> m_impl;
};

}  // namespace engine
