// Offscreen rendering of MuJoCo models from a free camera.
#include "demogen/mujoco/offscreen_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include "demogen/mujoco/mjcf_builder.h"
#include "gl_context.h"

namespace demogen::mujoco {
namespace {

constexpr int kMaxSide = 8192;
constexpr int kMaxSceneGeoms = 2000;
// fast frames never draw shadows; a token map keeps the context small
constexpr int kFastShadowSize = 64;

Status CheckCamera(const Camera& c) {
  if (c.width < 1 || c.height < 1 || c.width > kMaxSide || c.height > kMaxSide) {
    return InvalidArgumentError("camera size " + std::to_string(c.width) + "x" +
                                std::to_string(c.height) + " is outside 1x1 .. " +
                                std::to_string(kMaxSide) + "x" + std::to_string(kMaxSide));
  }
  if (!IsFinite(c.lookat) || !std::isfinite(c.azimuth) || !std::isfinite(c.elevation)) {
    return InvalidArgumentError("camera lookat, azimuth and elevation must be finite");
  }
  if (!(c.distance > 0) || !std::isfinite(c.distance)) {
    return InvalidArgumentError("camera distance must be > 0, got " + std::to_string(c.distance));
  }
  if (!(c.fovy > 0 && c.fovy < 180)) {
    return InvalidArgumentError("camera fovy must be in (0, 180) degrees, got " +
                                std::to_string(c.fovy));
  }
  return OkStatus();
}

bool IsSoftwareRenderer(const std::string& renderer) {
  return renderer.find("llvmpipe") != std::string::npos ||
         renderer.find("softpipe") != std::string::npos ||
         renderer.find("Software") != std::string::npos;
}

}  // namespace

// the GPU copy of the model at one quality, with its offscreen buffer
struct OffscreenRenderer::ModelContext {
  mjrContext con;
  ModelContext() { mjr_defaultContext(&con); }
  ~ModelContext() { mjr_freeContext(&con); }
  ModelContext(const ModelContext&) = delete;
  ModelContext& operator=(const ModelContext&) = delete;
};

Expected<std::unique_ptr<OffscreenRenderer>> OffscreenRenderer::Create(
    const RendererOptions& options, Logger& logger) {
  if (options.buffer_width < 1 || options.buffer_height < 1 || options.buffer_width > kMaxSide ||
      options.buffer_height > kMaxSide) {
    return InvalidArgumentError("offscreen buffer must be between 1x1 and 8192x8192");
  }
  if (options.hq_samples < 0 || options.hq_samples > 16 || options.hq_shadow_size < 0) {
    return InvalidArgumentError("hq_samples must be in [0, 16] and hq_shadow_size >= 0");
  }
  DEMOGEN_ASSIGN_OR_RETURN(
      auto gl, internal::GlContext::Create(options.backend, options.egl_device,
                                           options.buffer_width, options.buffer_height, logger));
  DEMOGEN_RETURN_IF_ERROR(gl->MakeCurrent());
  std::unique_ptr<OffscreenRenderer> renderer(new OffscreenRenderer(options, std::move(gl)));
  renderer->gl_renderer_ = renderer->gl_->RendererString();
  std::string line = "MuJoCo renders with " + renderer->backend() + ": " + renderer->gl_renderer_;
  if (renderer->backend() == "egl" && IsSoftwareRenderer(renderer->gl_renderer_)) {
    logger.Warn(line +
                " -- a software rasteriser behind EGL (is the NVIDIA EGL vendor file "
                "/usr/share/glvnd/egl_vendor.d/10_nvidia.json missing?)");
  } else {
    logger.Info(line);
  }
  return renderer;
}

OffscreenRenderer::OffscreenRenderer(const RendererOptions& options,
                                     std::unique_ptr<internal::GlContext> gl)
    : options_(options), gl_(std::move(gl)) {}

OffscreenRenderer::~OffscreenRenderer() {
  // GL objects go while their context is current
  if (gl_ && gl_->MakeCurrent().ok()) ReleaseModel();
}

std::string OffscreenRenderer::backend() const { return gl_->backend(); }

void OffscreenRenderer::ReleaseModel() {
  if (model_ == nullptr) return;
  if (!gl_->MakeCurrent().ok()) return;
  fast_.reset();
  high_quality_.reset();
  if (scene_) mjv_freeScene(scene_.get());
  scene_.reset();
  model_ = nullptr;
}

Status OffscreenRenderer::Prepare(const mjModel* model, const Camera& camera, ModelContext** out) {
  DEMOGEN_RETURN_IF_ERROR(gl_->MakeCurrent());
  // a new model: drop the old GPU copies and abstract scene
  if (model != model_) {
    ReleaseModel();
    model_ = model;
    scene_ = std::make_unique<mjvScene>();
    mjv_defaultScene(scene_.get());
    mjv_makeScene(model, scene_.get(), kMaxSceneGeoms);
  }
  // one context per quality, remade when a camera outgrows its buffer
  std::unique_ptr<ModelContext>& slot = camera.high_quality ? high_quality_ : fast_;
  if (slot && (slot->con.offWidth < camera.width || slot->con.offHeight < camera.height))
    slot.reset();
  if (!slot) {
    mjModel view = *model;  // shallow copy: only its visual settings differ
    view.vis.global.offwidth = std::max(options_.buffer_width, camera.width);
    view.vis.global.offheight = std::max(options_.buffer_height, camera.height);
    view.vis.quality.offsamples = camera.high_quality ? options_.hq_samples : 0;
    view.vis.quality.shadowsize = camera.high_quality ? options_.hq_shadow_size : kFastShadowSize;
    slot = std::make_unique<ModelContext>();
    mjr_makeContext(&view, &slot->con, mjFONTSCALE_100);
    if (slot->con.offWidth < camera.width || slot->con.offHeight < camera.height) {
      slot.reset();
      return InternalError("MuJoCo could not make a " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height) + " offscreen buffer");
    }
  }
  *out = slot.get();
  return OkStatus();
}

Expected<Image> OffscreenRenderer::Render(const mjModel* model, mjData* data,
                                          const Camera& camera) {
  if (model == nullptr || data == nullptr)
    return InvalidArgumentError("Render needs a model and its data");
  DEMOGEN_RETURN_IF_ERROR(CheckCamera(camera));
  ModelContext* ctx = nullptr;
  DEMOGEN_RETURN_IF_ERROR(Prepare(model, camera, &ctx));

  // the free camera and what is visible: groups 0-2, never the hidden group
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam.lookat[i] = camera.lookat[i];
  cam.distance = camera.distance;
  cam.azimuth = camera.azimuth;
  cam.elevation = camera.elevation;
  mjvOption opt;
  mjv_defaultOption(&opt);
  for (int g = 0; g < mjNGROUP; ++g) {
    opt.geomgroup[g] = g < kHiddenGroup ? 1 : 0;
    opt.sitegroup[g] = g < kHiddenGroup ? 1 : 0;
  }
  mjvPerturb pert;
  mjv_defaultPerturb(&pert);

  // abstract scene; the free camera's fovy is a model setting, so it goes through a copy
  mjModel view = *model;
  view.vis.global.fovy = static_cast<float>(camera.fovy);
  mjv_updateScene(&view, data, &opt, &pert, &cam, mjCAT_ALL, scene_.get());
  const mjtByte hq = camera.high_quality ? 1 : 0;
  scene_->flags[mjRND_SHADOW] = hq;
  scene_->flags[mjRND_REFLECTION] = hq;
  scene_->flags[mjRND_SKYBOX] = hq;

  // draw and read back; OpenGL rows come bottom-up
  mjr_setBuffer(mjFB_OFFSCREEN, &ctx->con);
  const mjrRect viewport{0, 0, camera.width, camera.height};
  mjr_render(viewport, scene_.get(), &ctx->con);
  const size_t row = static_cast<size_t>(camera.width) * 3;
  rgb_.resize(row * camera.height);
  mjr_readPixels(rgb_.data(), nullptr, viewport, &ctx->con);
  Image image;
  image.width = camera.width;
  image.height = camera.height;
  image.channels = 3;
  image.pixels.resize(rgb_.size());
  for (int y = 0; y < camera.height; ++y) {
    std::memcpy(image.pixels.data() + static_cast<size_t>(y) * row,
                rgb_.data() + static_cast<size_t>(camera.height - 1 - y) * row, row);
  }
  return image;
}

}  // namespace demogen::mujoco
