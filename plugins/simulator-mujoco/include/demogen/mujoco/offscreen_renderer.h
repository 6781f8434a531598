// demogen/mujoco/offscreen_renderer.h: headless MuJoCo rendering from a free camera.
//
//   DEMOGEN_ASSIGN_OR_RETURN(auto renderer, OffscreenRenderer::Create({}, host.logger()));
//   DEMOGEN_ASSIGN_OR_RETURN(Image frame, renderer->Render(model, data, camera));
//
// The renderer owns one GL context (OSMesa on the CPU, EGL on a GPU; see RendererOptions)
// and the GPU copies of one model at a time. It draws what `data` holds: run mj_kinematics
// (or any mj_step/mj_forward) after changing positions. Sites in groups 0-2 are drawn, so
// goal markers appear; geoms and sites in kHiddenGroup are not.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "demogen/logger.h"
#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::mujoco {

namespace internal {
class GlContext;
}

/// How the renderer makes its GL context and buffers.
struct RendererOptions {
  std::string backend = "auto";  // "auto" (EGL GPU device, else OSMesa) | "osmesa" | "egl"
  int egl_device = -1;           // -1: MUJOCO_EGL_DEVICE_ID, else the first GPU device
  int buffer_width = 512;        // offscreen buffer; grown on demand for larger cameras
  int buffer_height = 512;
  int hq_samples = 4;         // multisampling of Camera::high_quality frames
  int hq_shadow_size = 4096;  // shadow map of Camera::high_quality frames
};

/// Renders MuJoCo models offscreen. Use from one thread at a time (the context is made
/// current on the calling thread each call). Neither copyable nor movable.
class OffscreenRenderer {
 public:
  /// Creates the GL context and logs the GL renderer once through `logger` (warning when it
  /// is a software rasteriser). Unavailable when no backend works, with the reasons.
  static Expected<std::unique_ptr<OffscreenRenderer>> Create(const RendererOptions& options,
                                                             Logger& logger);

  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  ~OffscreenRenderer();

  /// Draws `data` of `model` from `camera` and returns RGB pixels, rows top-first. Fast
  /// settings (no shadows, reflections, skybox or multisampling) unless camera.high_quality.
  /// InvalidArgument for a camera with non-finite or out-of-range values.
  Expected<Image> Render(const mjModel* model, mjData* data, const Camera& camera);

  /// Frees the GPU copies of the current model; call before deleting a model that was
  /// rendered (Render with another model does it too).
  void ReleaseModel();

  /// "osmesa" or "egl".
  std::string backend() const;

  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (OpenGL 4.5 ...)".
  const std::string& gl_renderer() const { return gl_renderer_; }

 private:
  struct ModelContext;
  OffscreenRenderer(const RendererOptions& options, std::unique_ptr<internal::GlContext> gl);
  Status Prepare(const mjModel* model, const Camera& camera, ModelContext** out);

  RendererOptions options_;
  std::unique_ptr<internal::GlContext> gl_;
  std::string gl_renderer_;
  const mjModel* model_ = nullptr;
  std::unique_ptr<ModelContext> fast_;
  std::unique_ptr<ModelContext> high_quality_;
  std::unique_ptr<mjvScene> scene_;
  std::vector<unsigned char> rgb_;
};

}  // namespace demogen::mujoco
