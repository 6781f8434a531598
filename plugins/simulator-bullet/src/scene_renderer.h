// scene_renderer.h: draws a Scene at given body poses (the Bullet backend's Render).
#pragma once

#include <memory>
#include <vector>

#include "demogen/logger.h"
#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::bullet {

/// Everything that moves in a frame: world poses of the Scene's bodies (Scene order), the
/// hand and both fingers, and the world positions of the sites (Scene order).
struct ScenePoses {
  std::vector<Pose> bodies;
  Pose hand;
  Pose right_finger;
  Pose left_finger;
  std::vector<Vec3> sites;
};

/// Draws one Scene from free cameras. Created once per Build; not copyable.
class SceneRenderer {
 public:
  SceneRenderer() = default;
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;
  virtual ~SceneRenderer() = default;

  /// Renders `poses` from `camera`; rows top-first, RGB.
  virtual Expected<Image> Render(const ScenePoses& poses, const Camera& camera) = 0;
};

/// The renderer for `scene`: MuJoCo's renderer on a kinematic copy of the scene (every body,
/// the hand and the fingers as mocap bodies), so frames match the MuJoCo backend's for the
/// same poses. Unavailable when no GL context (OSMesa or EGL) can be created; `logger` gets
/// the GL renderer's name once.
Expected<std::unique_ptr<SceneRenderer>> MakeSceneRenderer(const Scene& scene, Logger& logger);

}  // namespace demogen::bullet
