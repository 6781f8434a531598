// demogen/kinematics.h: rigid-body arithmetic and forward kinematics over a Scene.
//
// Header-only and dependency-free, so a planner plugin can read a scene the way a vision
// model would see it: where each body, site and joint is at the scene's joint values, and in
// which direction an articulation moves a point.
#pragma once

#include <algorithm>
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

/// An axis-aligned box in world coordinates.
struct WorldBox {
  Vec3 lo{0, 0, 0};
  Vec3 hi{0, 0, 0};
};

/// A geom's half extents in its own frame: a box's sizes; a sphere's radius on every axis; a
/// cylinder's or capsule's radius across its z axis and its half length (a capsule's plus its
/// radius) along it.
inline Vec3 HalfExtents(const Geom& g) {
  switch (g.type) {
    case GeomType::kBox: return g.size;
    case GeomType::kSphere: return {g.size[0], g.size[0], g.size[0]};
    case GeomType::kCylinder: return {g.size[0], g.size[0], g.size[1]};
    case GeomType::kCapsule: return {g.size[0], g.size[0], g.size[1] + g.size[0]};
  }
  return g.size;
}

/// The axis-aligned world box around geom `g` (any type, HalfExtents) of a body at world pose `body`.
inline WorldBox BoundingBox(const Pose& body, const Geom& g) {
  const Pose gp = Compose(body, g.pose);
  const Vec3 h = HalfExtents(g);
  WorldBox box{{1e9, 1e9, 1e9}, {-1e9, -1e9, -1e9}};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 local{(corner & 1 ? 1 : -1) * h[0], (corner & 2 ? 1 : -1) * h[1], (corner & 4 ? 1 : -1) * h[2]};
    const Vec3 w = Transform(gp, local);
    for (size_t k = 0; k < 3; ++k) {
      box.lo[k] = std::min(box.lo[k], w[k]);
      box.hi[k] = std::max(box.hi[k], w[k]);
    }
  }
  return box;
}

/// The free-standing slabs of a scene whose bodies are at world poses `world` (WorldPoses or a
/// readout's): bodies with exactly one collidable geom, a box thinner than 3 cm across a
/// horizontal axis with its top above the table (z = 0), that neither move nor hold or hang
/// from anything that moves (no joint on the body, its ancestors or its descendants). Found from
/// the scene's structure, never from names: obstacles a hand goes over or around.
inline std::vector<WorldBox> StandingSlabs(const Scene& scene, const std::vector<Pose>& world) {
  const auto parent_of = [&](size_t i) {
    for (size_t k = 0; k < scene.bodies.size(); ++k) {
      if (k != i && scene.bodies[k].name == scene.bodies[i].parent) return static_cast<int>(k);
    }
    return -1;
  };
  // moves[i]: body i or one of its ancestors has a joint
  std::vector<bool> moves(scene.bodies.size(), false);
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    for (int b = static_cast<int>(i); b >= 0 && !moves[i]; b = parent_of(static_cast<size_t>(b))) {
      moves[i] = !scene.bodies[static_cast<size_t>(b)].joints.empty();
    }
  }
  std::vector<WorldBox> slabs;
  for (size_t i = 0; i < scene.bodies.size() && i < world.size(); ++i) {
    if (moves[i]) continue;
    bool holds_moving = false;  // a descendant that moves
    for (size_t d = 0; d < scene.bodies.size() && !holds_moving; ++d) {
      for (int b = parent_of(d); b >= 0 && !holds_moving; b = parent_of(static_cast<size_t>(b))) {
        holds_moving = static_cast<size_t>(b) == i && moves[d];
      }
    }
    if (holds_moving) continue;
    const Geom* only = nullptr;
    int colliding = 0;
    for (const Geom& g : scene.bodies[i].geoms) {
      if (!g.collide) continue;
      ++colliding;
      only = &g;
    }
    if (colliding != 1 || only->type != GeomType::kBox) continue;
    const WorldBox box = BoundingBox(world[i], *only);
    const double thin = std::min(box.hi[0] - box.lo[0], box.hi[1] - box.lo[1]);
    if (thin < 0.03 && box.hi[2] > 0.01) slabs.push_back(box);
  }
  return slabs;
}

/// Does the straight path from `a` to `b` come within `grow` (per axis) of `box`? Sampled every
/// 2 mm along the path.
inline bool PathMeets(const Vec3& a, const Vec3& b, const WorldBox& box, const Vec3& grow) {
  const int samples = std::max(1, static_cast<int>(std::ceil(Norm(Sub(b, a)) / 0.002)));
  for (int s = 0; s <= samples; ++s) {
    const Vec3 q = Add(a, Scale(Sub(b, a), static_cast<double>(s) / samples));
    bool inside = true;
    for (size_t k = 0; k < 3 && inside; ++k) inside = q[k] > box.lo[k] - grow[k] && q[k] < box.hi[k] + grow[k];
    if (inside) return true;
  }
  return false;
}

}  // namespace v1
}  // namespace demogen
