// Headless GL contexts: OSMesa and EGL (device platform), both opened with dlopen.
#include "gl_context.h"

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/osmesa.h>

namespace demogen::mujoco::internal {
namespace {

using GetStringFn = const GLubyte* (*)(GLenum);

// opens the first library of `names` that loads; `tried` collects dlerror texts
void* OpenLibrary(std::initializer_list<const char*> names, int flags, std::string* tried) {
  for (const char* name : names) {
    void* handle = dlopen(name, flags);
    if (handle != nullptr) return handle;
    const char* e = dlerror();
    if (!tried->empty()) *tried += "; ";
    *tried += e ? e : name;
  }
  return nullptr;
}

template <typename Fn>
bool Bind(void* handle, const char* name, Fn* out) {
  *out = reinterpret_cast<Fn>(dlsym(handle, name));
  return *out != nullptr;
}

// -------------------------------------------------------------------------------------------
// OSMesa: Mesa's software rasteriser (llvmpipe) into a client buffer

using OSMesaCreateContextExtFn = OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext);
using OSMesaMakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using OSMesaGetCurrentContextFn = OSMesaContext (*)();
using OSMesaDestroyContextFn = void (*)(OSMesaContext);
using OSMesaGetProcAddressFn = OSMESAproc (*)(const char*);

class OsMesaContext final : public GlContext {
 public:
  static Expected<std::unique_ptr<GlContext>> Create(int width, int height) {
    std::string tried;
    // RTLD_GLOBAL: MuJoCo's loader must find OSMesaGetProcAddress in the global scope
    void* lib = OpenLibrary({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"},
                            RTLD_NOW | RTLD_GLOBAL, &tried);
    if (lib == nullptr) {
      return UnavailableError("OSMesa is not installed (" + tried + "); install libosmesa6");
    }
    auto ctx = std::unique_ptr<OsMesaContext>(new OsMesaContext());
    if (!Bind(lib, "OSMesaCreateContextExt", &ctx->create_) ||
        !Bind(lib, "OSMesaMakeCurrent", &ctx->make_current_) ||
        !Bind(lib, "OSMesaGetCurrentContext", &ctx->get_current_) ||
        !Bind(lib, "OSMesaDestroyContext", &ctx->destroy_) ||
        !Bind(lib, "OSMesaGetProcAddress", &ctx->get_proc_)) {
      return UnavailableError("libOSMesa lacks an OSMesa entry point");
    }
    ctx->context_ = ctx->create_(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (ctx->context_ == nullptr) return UnavailableError("OSMesaCreateContextExt failed");
    ctx->width_ = width;
    ctx->height_ = height;
    ctx->buffer_.assign(static_cast<size_t>(width) * height * 4, 0);
    return std::unique_ptr<GlContext>(std::move(ctx));
  }

  ~OsMesaContext() override {
    if (context_ != nullptr) destroy_(context_);
  }

  Status MakeCurrent() override {
    if (get_current_() == context_) return OkStatus();
    if (!make_current_(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
      return InternalError("OSMesaMakeCurrent failed");
    }
    return OkStatus();
  }

  std::string backend() const override { return "osmesa"; }

  void* GetProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(get_proc_(name));
  }

 private:
  OsMesaContext() = default;

  OSMesaCreateContextExtFn create_ = nullptr;
  OSMesaMakeCurrentFn make_current_ = nullptr;
  OSMesaGetCurrentContextFn get_current_ = nullptr;
  OSMesaDestroyContextFn destroy_ = nullptr;
  OSMesaGetProcAddressFn get_proc_ = nullptr;
  OSMesaContext context_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::vector<unsigned char> buffer_;
};

// -------------------------------------------------------------------------------------------
// EGL on a device (EGL_EXT_platform_device), no window system

struct EglApi {
  PFNEGLGETPROCADDRESSPROC GetProcAddress = nullptr;
  PFNEGLQUERYDEVICESEXTPROC QueryDevices = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC QueryDeviceString = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplay = nullptr;
  PFNEGLINITIALIZEPROC Initialize = nullptr;
  PFNEGLTERMINATEPROC Terminate = nullptr;
  PFNEGLCHOOSECONFIGPROC ChooseConfig = nullptr;
  PFNEGLBINDAPIPROC BindAPI = nullptr;
  PFNEGLCREATECONTEXTPROC CreateContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC DestroyContext = nullptr;
  PFNEGLCREATEPBUFFERSURFACEPROC CreatePbufferSurface = nullptr;
  PFNEGLDESTROYSURFACEPROC DestroySurface = nullptr;
  PFNEGLMAKECURRENTPROC MakeCurrent = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC GetCurrentContext = nullptr;
  PFNEGLGETERRORPROC GetError = nullptr;
  PFNEGLQUERYSTRINGPROC QueryString = nullptr;
};

std::string EglErrorText(const EglApi& egl) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(egl.GetError()));
  return buf;
}

class EglContext final : public GlContext {
 public:
  // allow_software: accept Mesa's software device when no GPU device exists
  static Expected<std::unique_ptr<GlContext>> Create(int device_index, bool allow_software,
                                                     int width, int height, Logger& logger) {
    std::string tried;
    // local first: when no usable device exists, EGL must not shadow OSMesa for MuJoCo
    void* lib = OpenLibrary({"libEGL.so.1", "libEGL.so"}, RTLD_NOW | RTLD_LOCAL, &tried);
    if (lib == nullptr) return UnavailableError("libEGL is not installed (" + tried + ")");
    auto ctx = std::unique_ptr<EglContext>(new EglContext());
    EglApi& e = ctx->egl_;
    if (!Bind(lib, "eglGetProcAddress", &e.GetProcAddress) ||
        !Bind(lib, "eglInitialize", &e.Initialize) || !Bind(lib, "eglTerminate", &e.Terminate) ||
        !Bind(lib, "eglChooseConfig", &e.ChooseConfig) || !Bind(lib, "eglBindAPI", &e.BindAPI) ||
        !Bind(lib, "eglCreateContext", &e.CreateContext) ||
        !Bind(lib, "eglDestroyContext", &e.DestroyContext) ||
        !Bind(lib, "eglCreatePbufferSurface", &e.CreatePbufferSurface) ||
        !Bind(lib, "eglDestroySurface", &e.DestroySurface) ||
        !Bind(lib, "eglMakeCurrent", &e.MakeCurrent) ||
        !Bind(lib, "eglGetCurrentContext", &e.GetCurrentContext) ||
        !Bind(lib, "eglGetError", &e.GetError) || !Bind(lib, "eglQueryString", &e.QueryString)) {
      return UnavailableError("libEGL lacks a core EGL 1.4 entry point");
    }
    e.QueryDevices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(e.GetProcAddress("eglQueryDevicesEXT"));
    e.QueryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        e.GetProcAddress("eglQueryDeviceStringEXT"));
    e.GetPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        e.GetProcAddress("eglGetPlatformDisplayEXT"));
    if (!e.QueryDevices || !e.QueryDeviceString || !e.GetPlatformDisplay) {
      return UnavailableError("EGL lacks EGL_EXT_device_enumeration / EGL_EXT_platform_device");
    }

    // pick a device: an explicit index, else the first that is not Mesa's software device
    EGLDeviceEXT devices[32];
    EGLint count = 0;
    if (!e.QueryDevices(32, devices, &count) || count <= 0) {
      return UnavailableError("EGL reports no devices (error " + EglErrorText(e) + ")");
    }
    if (device_index < 0) {
      if (const char* env = std::getenv("MUJOCO_EGL_DEVICE_ID"); env != nullptr && *env != '\0') {
        device_index = std::atoi(env);
      }
    }
    int chosen = -1;
    int software = 0;
    if (device_index >= 0) {
      if (device_index >= count) {
        return UnavailableError("EGL device " + std::to_string(device_index) +
                                " requested, but only " + std::to_string(count) + " exist");
      }
      chosen = device_index;
    } else {
      for (int i = 0; i < count && chosen < 0; ++i) {
        const char* ext = e.QueryDeviceString(devices[i], EGL_EXTENSIONS);
        bool is_software =
            ext != nullptr && std::strstr(ext, "EGL_MESA_device_software") != nullptr;
        if (is_software) {
          ++software;
        } else {
          chosen = i;
        }
      }
      if (chosen < 0 && allow_software && software > 0) {
        for (int i = 0; i < count && chosen < 0; ++i) chosen = i;
        logger.Warn("EGL: no GPU device, using Mesa's software device (as slow as OSMesa)");
      }
      if (chosen < 0) {
        return UnavailableError("EGL has no GPU device (" + std::to_string(count) + " device(s), " +
                                std::to_string(software) + " software)");
      }
    }

    // display, config, context and a small pbuffer surface
    ctx->display_ = e.GetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[chosen], nullptr);
    if (ctx->display_ == EGL_NO_DISPLAY) {
      return UnavailableError("eglGetPlatformDisplayEXT failed on device " +
                              std::to_string(chosen) + " (error " + EglErrorText(e) + ")");
    }
    EGLint major = 0, minor = 0;
    if (!e.Initialize(ctx->display_, &major, &minor)) {
      ctx->display_ = EGL_NO_DISPLAY;
      return UnavailableError("eglInitialize failed on device " + std::to_string(chosen) +
                              " (error " + EglErrorText(e) +
                              "); check /dev/dri or NVIDIA device permissions");
    }
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT,
                                     EGL_RED_SIZE,
                                     8,
                                     EGL_GREEN_SIZE,
                                     8,
                                     EGL_BLUE_SIZE,
                                     8,
                                     EGL_ALPHA_SIZE,
                                     8,
                                     EGL_DEPTH_SIZE,
                                     24,
                                     EGL_STENCIL_SIZE,
                                     8,
                                     EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_BIT,
                                     EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!e.ChooseConfig(ctx->display_, config_attribs, &config, 1, &configs) || configs < 1) {
      return UnavailableError(
          "eglChooseConfig found no RGBA8/depth24 OpenGL pbuffer config (error " + EglErrorText(e) +
          ")");
    }
    if (!e.BindAPI(EGL_OPENGL_API)) return UnavailableError("eglBindAPI(EGL_OPENGL_API) failed");
    ctx->context_ = e.CreateContext(ctx->display_, config, EGL_NO_CONTEXT, nullptr);
    if (ctx->context_ == EGL_NO_CONTEXT) {
      return UnavailableError("eglCreateContext failed (error " + EglErrorText(e) + ")");
    }
    const EGLint surface_attribs[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
    ctx->surface_ = e.CreatePbufferSurface(ctx->display_, config, surface_attribs);
    if (ctx->surface_ == EGL_NO_SURFACE) {
      return UnavailableError("eglCreatePbufferSurface failed (error " + EglErrorText(e) + ")");
    }
    // now global, so MuJoCo's loader binds to EGL
    dlopen("libEGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
    ctx->device_ = chosen;
    return std::unique_ptr<GlContext>(std::move(ctx));
  }

  ~EglContext() override {
    if (display_ == EGL_NO_DISPLAY) return;
    if (egl_.GetCurrentContext() == context_) {
      egl_.MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    if (surface_ != EGL_NO_SURFACE) egl_.DestroySurface(display_, surface_);
    if (context_ != EGL_NO_CONTEXT) egl_.DestroyContext(display_, context_);
    // the display is shared by every context on this device: not terminated
  }

  Status MakeCurrent() override {
    if (egl_.GetCurrentContext() == context_) return OkStatus();
    if (!egl_.MakeCurrent(display_, surface_, surface_, context_)) {
      return InternalError("eglMakeCurrent failed (error " + EglErrorText(egl_) + ")");
    }
    return OkStatus();
  }

  std::string backend() const override { return "egl"; }

  void* GetProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(egl_.GetProcAddress(name));
  }

 private:
  EglContext() = default;

  EglApi egl_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface surface_ = EGL_NO_SURFACE;
  int device_ = -1;
};

Status Conflict(const std::string& wanted, const std::string& bound) {
  return UnavailableError("render backend '" + wanted +
                          "' requested, but this process already exposes " + bound +
                          " to MuJoCo's GL loader, which binds one platform per process; use "
                          "render_backend = \"" +
                          bound + "\" (or \"auto\") for every renderer");
}

}  // namespace

GlContext::~GlContext() = default;

std::string GlContext::RendererString() const {
  auto get_string = reinterpret_cast<GetStringFn>(GetProcAddress("glGetString"));
  if (get_string == nullptr) return "";
  const GLubyte* renderer = get_string(GL_RENDERER);
  const GLubyte* version = get_string(GL_VERSION);
  std::string out = renderer ? reinterpret_cast<const char*>(renderer) : "";
  if (version) out += std::string(" (OpenGL ") + reinterpret_cast<const char*>(version) + ")";
  return out;
}

std::string MujocoGlPlatform() {
  // the same lookup order as MuJoCo 2.2.2's glad loader
  void* self = dlopen(nullptr, RTLD_NOW);
  if (self == nullptr) return "";
  if (dlsym(self, "eglGetProcAddress")) return "egl";
  if (dlsym(self, "OSMesaGetProcAddress")) return "osmesa";
  if (dlsym(self, "glXGetProcAddressARB")) return "glx";
  return "";
}

Expected<std::unique_ptr<GlContext>> GlContext::Create(const std::string& backend, int egl_device,
                                                       int width, int height, Logger& logger) {
  if (backend != "auto" && backend != "egl" && backend != "osmesa") {
    return InvalidArgumentError("render backend '" + backend + "' is not one of auto, egl, osmesa");
  }
  const std::string bound = MujocoGlPlatform();
  std::string use = backend;
  std::string egl_reason;
  Expected<std::unique_ptr<GlContext>> made = UnavailableError("no backend tried");
  if (backend == "auto") {
    // stay with what the process already uses; otherwise a GPU through EGL, else OSMesa
    if (bound == "egl" || bound == "osmesa") {
      use = bound;
    } else {
      made = EglContext::Create(egl_device, /*allow_software=*/false, width, height, logger);
      use = "egl";
      if (!made.ok()) {
        egl_reason = made.status().message();
        use = "osmesa";
      }
    }
  }
  if (use == "osmesa" && bound == "egl") return Conflict("osmesa", "egl");
  if (use == "egl" && bound == "osmesa") return Conflict("egl", "osmesa");

  if (!made.ok()) {
    made = use == "egl"
               ? EglContext::Create(egl_device, /*allow_software=*/true, width, height, logger)
               : OsMesaContext::Create(width, height);
  }
  if (!made.ok()) {
    std::string message = made.status().message();
    if (!egl_reason.empty()) message = "EGL: " + egl_reason + "; OSMesa: " + message;
    return UnavailableError("no headless OpenGL backend: " + message);
  }
  if (!egl_reason.empty()) logger.Info("EGL not used (" + egl_reason + "); rendering with OSMesa");
  if (MujocoGlPlatform() != use) {
    return UnavailableError("render backend '" + use +
                            "' was opened, but MuJoCo's GL loader would bind to '" +
                            MujocoGlPlatform() + "'");
  }
  return made;
}

}  // namespace demogen::mujoco::internal
