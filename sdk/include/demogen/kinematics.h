// demogen/kinematics.h: rigid-body arithmetic and forward kinematics over a Scene.
//
// Header-only and dependency-free, so a planner plugin can read a scene the way a vision
// model would see it: where each body, site and joint is at the scene's joint values, and in
// which direction an articulation moves a point.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "demogen/scene.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

inline Vec3 Add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 Sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 Scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double Norm(const Vec3& a) { return std::sqrt(Dot(a, a)); }
/// `a` scaled to unit length; zero stays zero.
inline Vec3 Normalized(const Vec3& a) {
  double n = Norm(a);
  return n > 0 ? Scale(a, 1.0 / n) : Vec3{0, 0, 0};
}

/// MetaWorld's gripper observation (obs[3]): the fingertips' distance over 0.1 m, clipped to
/// [0, 1]; about 1 open and 0.3 closed on nothing.
inline double GripperOpenness(const Vec3& right_tip, const Vec3& left_tip) {
  const double d = Norm(Sub(right_tip, left_tip)) / 0.1;
  return d < 0 ? 0 : (d > 1 ? 1 : d);
}

/// Hamilton product a * b of (w, x, y, z) quaternions.
inline Quat Multiply(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
inline Quat Conjugate(const Quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }
/// The rotation by `angle` radians about `axis` (normalised here).
inline Quat AxisAngle(const Vec3& axis, double angle) {
  Vec3 u = Normalized(axis);
  double s = std::sin(angle / 2);
  return {std::cos(angle / 2), u[0] * s, u[1] * s, u[2] * s};
}
/// `v` rotated by the unit quaternion `q`.
inline Vec3 Rotate(const Quat& q, const Vec3& v) {
  Quat p{0, v[0], v[1], v[2]};
  Quat r = Multiply(Multiply(q, p), Conjugate(q));
  return {r[1], r[2], r[3]};
}
/// The transform `a` followed by `b` expressed in a's frame: world <- a <- b.
inline Pose Compose(const Pose& a, const Pose& b) { return {Add(a.pos, Rotate(a.quat, b.pos)), Multiply(a.quat, b.quat)}; }
/// `p` (a point in frame `f`) in the frame's parent.
inline Vec3 Transform(const Pose& f, const Vec3& p) { return Add(f.pos, Rotate(f.quat, p)); }

/// The scene with `layout` applied: body positions, joint initial values and site positions
/// as the episode starts, and the gripper's start at the layout's hand position. Names the
/// layout gives that the scene lacks are ignored.
inline Scene ApplyLayout(Scene scene, const Layout& layout) {
  for (const auto& [name, pos] : layout.body_positions) {
    for (Body& b : scene.bodies) {
      if (b.name == name) b.pose.pos = pos;
    }
  }
  for (const auto& [name, value] : layout.joint_positions) {
    for (Body& b : scene.bodies) {
      for (Joint& j : b.joints) {
        if (j.name == name) j.initial = value;
      }
    }
  }
  for (const auto& [name, pos] : layout.site_positions) {
    for (Site& s : scene.sites) {
      if (s.name == name) s.pos = pos;
    }
  }
  scene.gripper.init_pos = layout.mocap;
  return scene;
}

/// World poses of every body (Scene::bodies order) with each joint at its `initial` value.
/// A slide moves the body along its axis, a hinge turns it about its anchor and axis (both in
/// the body frame, applied in order); a free joint leaves the body where its pose puts it.
/// Parents must precede children, as Scene requires; an unknown parent counts as the world.
inline std::vector<Pose> WorldPoses(const Scene& scene) {
  std::vector<Pose> world(scene.bodies.size());
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& b = scene.bodies[i];
    Pose parent;
    for (size_t k = 0; k < i; ++k) {
      if (scene.bodies[k].name == b.parent) parent = world[k];
    }
    Pose pose = Compose(parent, b.pose);
    for (const Joint& j : b.joints) {
      if (j.type == JointType::kSlide) {
        pose.pos = Transform(pose, Scale(Normalized(j.axis), j.initial));
      } else if (j.type == JointType::kHinge) {
        Quat r = AxisAngle(j.axis, j.initial);
        // about the anchor: x -> anchor + R (x - anchor), in the body frame
        Vec3 shift = Sub(j.anchor, Rotate(r, j.anchor));
        pose = Compose(pose, Pose{shift, r});
      }
    }
    world[i] = pose;
  }
  return world;
}

/// Index of the body named `name` in Scene::bodies, or -1.
inline int FindBody(const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    if (scene.bodies[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

/// Index of the site named `name` in Scene::sites, or -1.
inline int FindSite(const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.sites.size(); ++i) {
    if (scene.sites[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace v1
}  // namespace demogen
