#pragma once
// The offscreen renderer: deformation (compute) + shading (graphics, MSAA) + readback.
//
// One Renderer owns a Vulkan instance and device (a real GPU when present, else lavapipe), one
// mesh, and colour/depth targets of a fixed size. Frames are rendered one at a time (render:
// submit, wait with a timeout, read back) or two in flight (submit/collect, double-buffered
// readback): deterministic either way.
//
// Errors: no Vulkan loader/ICD/device, a missing feature, device lost or a GPU that stops
// answering -> th::EnvironmentError with a message naming the Vulkan call and result.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "engine/deformable_mesh.h"
#include "engine/image.h"

namespace engine {

struct RendererOptions {
  int width = 512, height = 512;
  int samples = 4;  // MSAA (1 or 4; 0 = auto: 1 on a CPU device such as lavapipe, else 4)
  // Khronos validation layer with a counting debug messenger. Also on when the environment
  // variable TH_VK_VALIDATION=1 is set.
  bool validation = false;
  std::array<float, 3> background{0.16f, 0.17f, 0.19f};
  // Used by the window path: instance extensions the surface needs (e.g. from GLFW).
  std::vector<std::string> instanceExtensions;
};

struct DeviceInfo {
  std::string name;
  std::string type;  // "cpu", "discrete", "integrated", "virtual", "other"
  uint32_t apiVersion = 0;
};

class Renderer {
 public:
  explicit Renderer(const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const DeviceInfo& device() const;
  // Validation messages (warnings + errors) seen so far; 0 when validation is off.
  int validationMessageCount() const;

  // Preconditions, std::logic_error when broken (callers build their arguments from validated
  // faces and options): a mesh that passes DeformableMesh::validate(), #C×3 control points,
  // marked vertices inside the mesh, a size within 1..16384 (constructor and resize).
  //
  // Uploads a mesh (replacing any previous one).
  void setMesh(const DeformableMesh& mesh);
  // Live update of the control points C' (#C×3) the control map H carries to the base.
  void setControlPoints(const std::vector<float>& points);
  // Vertices whose deformed positions the overlay marks (empty: no overlay).
  void setMarkedVertices(const std::vector<uint32_t>& vertices);

  // Which parts (DeformableMesh::parts; bit p = part p) are drawn. Default: all.
  void setVisibleParts(uint32_t mask);
  // Parts drawn once into a cached colour + depth layer that later frames with the same camera
  // start from, drawing only the other parts (the edit view's head while the fitted face and
  // cage move). The caller promises the frozen parts' deformed geometry stays the same: the
  // layer is redrawn after setMesh, resize, a change of camera, visible or frozen parts, or
  // invalidateFrozenParts(). Default: none.
  void setFrozenParts(uint32_t mask);
  void invalidateFrozenParts();

  // Deforms and renders one frame, and reads the image back (no frame may be in flight).
  const RgbaImage& render(const FrameInput& frame, const Camera& camera);
  // Pipelined rendering (video): submit() records and submits a frame and returns at once;
  // collect() waits for the oldest submitted frame and returns its image (valid until the next
  // collect() or render()). At most two frames are in flight, each with its own command buffer,
  // fence and readback buffer, and the frame parameters travel inside the command buffer, so
  // the host can encode frame N while the device renders N+1. Same pixels as render().
  // submit() with two in flight, or collect() with none, is a logic_error.
  void submit(const FrameInput& frame, const Camera& camera);
  const RgbaImage& collect();
  int framesInFlight() const;
  // Deforms only and reads back the positions (#V×3) — for tests against a CPU reference.
  std::vector<float> deform(const FrameInput& frame);
  // Resizes the colour/depth targets.
  void resize(int width, int height);

  int width() const;
  int height() const;

 private:
  // The renderer's state and passes (engine/src/renderer_impl.h); the window path reaches
  // them through RendererAccess, which is defined there too.
  struct Impl;
  friend struct RendererAccess;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace engine
