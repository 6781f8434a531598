// gl_context.h: a headless OpenGL context (OSMesa on the CPU, EGL on a GPU) for MuJoCo.
//
// MuJoCo 2.2.2 binds its GL function pointers once per process, at the first mjr_makeContext,
// from the first of eglGetProcAddress, OSMesaGetProcAddress, glXGetProcAddressARB that is
// visible in the process's global symbol scope (then from the GL libraries already loaded).
// So no GL library is linked: the chosen one is opened here with RTLD_GLOBAL, and a choice
// that contradicts what MuJoCo would bind to is refused instead of rendering garbage.
#pragma once

#include <memory>
#include <string>

#include "demogen/logger.h"
#include "demogen/status.h"

namespace demogen::mujoco::internal {

/// One GL context owned by one renderer. Not copyable or movable.
class GlContext {
 public:
  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  virtual ~GlContext();

  /// Creates a context. `backend` is "auto" (an EGL GPU device, else OSMesa), "egl" or
  /// "osmesa"; `egl_device` picks an EGL device (-1: MUJOCO_EGL_DEVICE_ID or the first GPU).
  /// `width` x `height` sizes the default framebuffer. Unavailable with the reasons when no
  /// backend can be used.
  static Expected<std::unique_ptr<GlContext>> Create(const std::string& backend, int egl_device,
                                                     int width, int height, Logger& logger);

  /// Makes the context current on the calling thread (a no-op when it already is).
  virtual Status MakeCurrent() = 0;

  /// "osmesa" or "egl".
  virtual std::string backend() const = 0;

  /// A GL entry point of this context, or nullptr.
  virtual void* GetProcAddress(const char* name) const = 0;

  /// GL_RENDERER and GL_VERSION of the current context ("" before MakeCurrent).
  std::string RendererString() const;
};

/// Which GL platform MuJoCo's loader would bind to now: "egl", "osmesa", "glx" or "".
std::string MujocoGlPlatform();

}  // namespace demogen::mujoco::internal
