// demogen/scene.h: the simulator-neutral description of a task scene.
//
// The host builds one Scene per task from the task suite; every Simulator backend builds the
// same bodies, joints, geoms and sites from it, so a task means the same thing on every
// backend. Task logic (randomisation, observation, success, experts) stays in the host: a
// backend only simulates and renders what this file describes.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

using Rgba = std::array<float, 4>;

enum class GeomType { kBox, kSphere, kCylinder, kCapsule };

/// A collision and/or visual primitive attached to a body. Cylinders and capsules run along
/// the geom's local z axis.
struct Geom {
  std::string name;
  GeomType type = GeomType::kBox;
  Vec3 size{0, 0, 0};  // box: half extents; sphere: {r}; cylinder, capsule: {r, half length}
  Pose pose;           // in the body frame
  Rgba rgba{0.5f, 0.5f, 0.5f, 1.0f};
  bool collide = true;  // takes part in contacts
  bool visible = true;  // drawn in renders
  double friction = 1.0;
  double density = 1000.0;  // used for the body's mass when the body gives none
};

enum class JointType { kFree, kHinge, kSlide };

/// A degree of freedom of a body relative to its parent.
struct Joint {
  std::string name;
  JointType type = JointType::kHinge;
  Vec3 axis{0, 0, 1};    // body frame (hinge, slide)
  Vec3 anchor{0, 0, 0};  // body frame (hinge)
  bool limited = false;
  double lower = 0, upper = 0;  // radians or metres
  double damping = 0;
  double armature = 0;
  double stiffness = 0;   // spring toward spring_ref
  double spring_ref = 0;
  double initial = 0;     // position at reset
};

/// A body. A body without joints is welded to its parent.
struct Body {
  std::string name;
  std::string parent;  // "" = world; parents come before children in Scene::bodies
  Pose pose;           // relative to the parent, at joint position zero
  std::vector<Joint> joints;
  double mass = 0;          // 0: computed from the geoms' densities
  /// Diagonal, about the body's centre of mass: the density-weighted centroid of its colliding
  /// geoms (of all its geoms when none collides). Zeros: computed from the geoms.
  Vec3 inertia{0, 0, 0};
  std::vector<Geom> geoms;
};

/// A named point attached to a body: observation points, goal markers.
struct Site {
  std::string name;
  std::string body;  // "" = world
  Vec3 pos{0, 0, 0};  // in the body frame
  double radius = 0.01;
  Rgba rgba{1.0f, 0.0f, 0.0f, 1.0f};
  bool visible = true;
};

/// The floating two-finger gripper every task uses, driven toward a mocap target.
/// Defaults follow MetaWorld's Sawyer hand (see docs/tasks.md).
struct Gripper {
  Vec3 init_pos{0, 0.6, 0.2};
  Vec3 mocap_low{-0.5, 0.40, 0.05};
  Vec3 mocap_high{0.5, 1.0, 0.5};
  Vec3 pad_half{0.015, 0.003, 0.045};  // world x, y, z half extents of each finger pad
  double finger_open = 0.05;           // claw y offset from the hand axis when open
  double right_range = 0.04;           // r_close travel (toward the centre)
  double left_range = 0.03;            // l_close travel
  double pad_friction = 2.0;
  double finger_kp = 400;              // position servo gain
  /// mocap weld stiffness (MuJoCo solref). MetaWorld's weld is 0.02 s, but it pulls a 7-DoF arm
  /// of ~20 kg with damped joints; on this floating hand 0.03 s gives MetaWorld's measured step
  /// response (tools/step_response against its XML in raw MuJoCo).
  double weld_time_constant = 0.03;
  double tip_offset = 0.045;           // fingertip below the hand origin
};

/// The gripper's base above the fingers (MetaWorld's right_hand mesh as a box), in the hand's
/// frame: its centre and half extents. Every backend builds it so; it is wider across the hand
/// than the fingers, so a planner that fits the hand into a gap keeps it in view.
inline constexpr Vec3 kHandBaseCenter{-0.0075, -0.0005, 0.066};
inline constexpr Vec3 kHandBaseHalf{0.0335, 0.0525, 0.027};

struct Physics {
  double timestep = 0.0025;
  int substeps = 5;
  Vec3 gravity{0, 0, -9.81};
};

/// Everything a backend needs to build a task's world.
struct Scene {
  std::string name;
  Physics physics;
  Gripper gripper;
  std::vector<Body> bodies;
  std::vector<Site> sites;
};

/// Per-episode placement: where randomised bodies and markers go, and initial joint values.
struct Layout {
  std::vector<std::pair<std::string, Vec3>> body_positions;  // body name -> position in parent
  std::vector<std::pair<std::string, double>> joint_positions;  // joint name -> value
  std::vector<std::pair<std::string, Vec3>> site_positions;     // site name -> position in body
  Vec3 mocap{0, 0.6, 0.2};  // where the hand starts
};

/// One control command: the mocap target and the gripper actuator value in [-1, 1].
struct Control {
  Vec3 mocap{0, 0, 0};
  double grip = -1;
};

/// MetaWorld's action scale: metres of mocap travel per unit of action per control step.
inline constexpr double kActionScale = 0.01;

/// The mocap target after one action: each axis moves by kActionScale * clip(a, -1, 1),
/// then the target is clipped to the gripper's mocap box. The one definition of how an
/// action moves the hand, shared by the task environment and every plan executor.
inline Vec3 AdvanceMocap(const Vec3& mocap, const Vec3& action, const Gripper& gripper) {
  Vec3 next;
  for (size_t i = 0; i < 3; ++i) {
    double a = action[i] < -1.0 ? -1.0 : (action[i] > 1.0 ? 1.0 : action[i]);
    double m = mocap[i] + kActionScale * a;
    next[i] = m < gripper.mocap_low[i] ? gripper.mocap_low[i] : (m > gripper.mocap_high[i] ? gripper.mocap_high[i] : m);
  }
  return next;
}

/// What the backend reports after reset and after each step.
struct Readout {
  double time = 0;
  Vec3 hand{0, 0, 0};          // hand origin
  Vec3 right_tip{0, 0, 0};     // fingertip points
  Vec3 left_tip{0, 0, 0};
  std::vector<Vec3> sites;     // world positions, in Scene::sites order
  std::vector<double> joints;  // positions, bodies' joints in Scene order (a free joint: 7)
  std::vector<Pose> bodies;    // world poses, in Scene::bodies order
};

/// An opaque snapshot of the full simulation state, restorable on the backend that made it.
struct SimState {
  std::string backend;
  std::vector<double> values;
};

}  // namespace v1
}  // namespace demogen
