// demogen/mujoco/mjcf_builder.h: the simulator-neutral Scene as MuJoCo MJCF, compiled from
// memory.
//
// The MJCF holds exactly the Scene's bodies, joints, geoms and sites, plus the common robot
// (a floating two-finger hand welded to a mocap body, spec §3 and §19), the physics options
// of spec §1 and the lights of spec §2. The hand frame is world-aligned: the fingers point
// down (world -z) and close along world y.
//
// Two flavours:
//   dynamic    (default) what the MuJoCo simulator steps;
//   kinematic  every body, the hand and both fingers included, becomes a mocap child of the
//              world with no joints and no contacts, so another backend can copy its poses in
//              (SetKinematicPose) and draw the scene with OffscreenRenderer.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <string_view>

#include "demogen/scene.h"
#include "demogen/status.h"

namespace demogen::mujoco {

/// Names the generated MJCF gives the robot; Scene names must not reuse them.
struct GripperNames {
  static constexpr const char* kHand = "hand";
  static constexpr const char* kMocap = "mocap";
  static constexpr const char* kHandJoint = "hand_free";
  static constexpr const char* kRightFinger = "rightclaw";
  static constexpr const char* kLeftFinger = "leftclaw";
  static constexpr const char* kRightJoint = "r_close";
  static constexpr const char* kLeftJoint = "l_close";
  static constexpr const char* kRightTip = "rightEndEffector";
  static constexpr const char* kLeftTip = "leftEndEffector";
  static constexpr const char* kWeld = "mocap_weld";
};

/// Geom and site group of things a Scene marks invisible; OffscreenRenderer hides it.
inline constexpr int kHiddenGroup = 3;

/// How the MJCF is generated.
struct MjcfOptions {
  int solver_iterations = 50;       // spec §1
  double solver_tolerance = 1e-10;  // spec §1
  int offscreen_width = 512;        // visual/global offwidth
  int offscreen_height = 512;       // visual/global offheight
  bool kinematic = false;           // see the file comment
};

/// Writes the MJCF of `scene`. InvalidArgument names the body, joint, geom or site that
/// cannot be expressed (duplicate or reserved names, unknown parents, non-positive sizes,
/// non-finite numbers, inconsistent mass and inertia).
Expected<std::string> BuildMjcf(const Scene& scene, const MjcfOptions& options);

/// Deletes an mjModel.
struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

/// Deletes an mjData.
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

/// Compiles MJCF text held in memory (through a MuJoCo VFS; nothing touches the disk).
/// InvalidArgument carries MuJoCo's error text and the generated line and element it points
/// at, with the enclosing body.
Expected<ModelPtr> LoadMjcf(std::string_view xml, std::string_view model_name = "scene.xml");

/// BuildMjcf then LoadMjcf.
Expected<ModelPtr> CompileScene(const Scene& scene, const MjcfOptions& options);

/// Kinematic flavour: places mocap body `body_id` at `world` (its world pose). The caller runs
/// mj_kinematics before rendering. InvalidArgument when the body is not a mocap body.
Status SetKinematicPose(const mjModel* m, mjData* d, int body_id, const Pose& world);

}  // namespace demogen::mujoco
