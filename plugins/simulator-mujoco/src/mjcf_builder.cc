// Scene -> MJCF text, and MJCF compilation from memory.
#include "demogen/mujoco/mjcf_builder.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "demogen/kinematics.h"

namespace demogen::mujoco {
namespace {

using Names = GripperNames;

// contact parameters of MetaWorld's object geoms and gripper pads (spec §1)
constexpr const char* kObjectSolref = "0.01 1";
constexpr const char* kObjectSolimp = "0.99 0.99 0.01";
constexpr const char* kPadSolimp = "0.95 0.99 0.01";

constexpr double kFingerArmature = 100;
constexpr double kFingerDamping = 1000;
constexpr double kTipSiteRadius = 0.01;

// the reserved element names of the generated robot, per MJCF namespace
const std::set<std::string>& ReservedBodies() {
  static const std::set<std::string> names{Names::kHand, Names::kMocap, Names::kRightFinger,
                                           Names::kLeftFinger};
  return names;
}
const std::set<std::string>& ReservedJoints() {
  static const std::set<std::string> names{Names::kHandJoint, Names::kRightJoint,
                                           Names::kLeftJoint};
  return names;
}
const std::set<std::string>& ReservedGeoms() {
  static const std::set<std::string> names{"hand_base", "rightclaw_it", "leftclaw_it",
                                           "rightpad_geom", "leftpad_geom"};
  return names;
}
const std::set<std::string>& ReservedSites() {
  static const std::set<std::string> names{Names::kRightTip, Names::kLeftTip};
  return names;
}

// the shortest text that reads back as the same double
std::string Num(double v) {
  char buf[32];
  auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

std::string Nums(std::initializer_list<double> values) {
  std::string out;
  for (double v : values) {
    if (!out.empty()) out += ' ';
    out += Num(v);
  }
  return out;
}

std::string Vec(const Vec3& v) { return Nums({v[0], v[1], v[2]}); }
std::string QuatText(const Quat& q) { return Nums({q[0], q[1], q[2], q[3]}); }
std::string RgbaText(const Rgba& c) { return Nums({c[0], c[1], c[2], c[3]}); }

std::string Escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}


Quat Normalized(const Quat& q) {
  double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

// parent ⊗ child with both rotations normalised first (task files give rounded quaternions)
Pose ComposeUnit(const Pose& parent, const Pose& child) {
  Pose out = Compose(Pose{parent.pos, Normalized(parent.quat)}, Pose{child.pos, Normalized(child.quat)});
  out.quat = Normalized(out.quat);
  return out;
}

double Volume(const Geom& g) {
  const double pi = std::numbers::pi;
  switch (g.type) {
    case GeomType::kBox:
      return 8 * g.size[0] * g.size[1] * g.size[2];
    case GeomType::kSphere:
      return 4.0 / 3.0 * pi * std::pow(g.size[0], 3);
    case GeomType::kCylinder:
      return pi * g.size[0] * g.size[0] * 2 * g.size[1];
    case GeomType::kCapsule:
      return pi * g.size[0] * g.size[0] * 2 * g.size[1] + 4.0 / 3.0 * pi * std::pow(g.size[0], 3);
  }
  return 0;
}

// where an explicit inertia is centred (scene.h, Body::inertia): the density-weighted centroid
// of the body's colliding geoms, or of all its geoms when none collides, as simulator-bullet
// computes it
Vec3 CentreOfMass(const Body& b) {
  for (bool colliding_only : {true, false}) {
    double mass = 0;
    Vec3 sum{0, 0, 0};
    for (const Geom& g : b.geoms) {
      if (colliding_only && !g.collide) continue;
      const double m = Volume(g) * g.density;
      mass += m;
      for (int k = 0; k < 3; ++k) sum[k] += m * g.pose.pos[k];
    }
    if (mass > 0) return {sum[0] / mass, sum[1] / mass, sum[2] / mass};
  }
  return {0, 0, 0};
}

const char* GeomTypeName(GeomType t) {
  switch (t) {
    case GeomType::kBox:
      return "box";
    case GeomType::kSphere:
      return "sphere";
    case GeomType::kCylinder:
      return "cylinder";
    case GeomType::kCapsule:
      return "capsule";
  }
  return "box";
}

std::string GeomSize(const Geom& g) {
  switch (g.type) {
    case GeomType::kBox:
      return Vec(g.size);
    case GeomType::kSphere:
      return Num(g.size[0]);
    case GeomType::kCylinder:
    case GeomType::kCapsule:
      return Nums({g.size[0], g.size[1]});
  }
  return Vec(g.size);
}

std::string Label(const char* what, const std::string& name, const std::string& body) {
  std::string s = std::string(what) + " '" + name + "'";
  if (!body.empty()) s += " of body '" + body + "'";
  return s;
}

// checks every part of a Scene the MJCF cannot express or MuJoCo would reject obscurely
Status Validate(const Scene& scene) {
  const Physics& ph = scene.physics;
  if (!(ph.timestep > 0) || !std::isfinite(ph.timestep)) {
    return InvalidArgumentError("scene '" + scene.name + "': physics.timestep must be > 0, got " +
                                Num(ph.timestep));
  }
  if (ph.substeps < 1) {
    return InvalidArgumentError("scene '" + scene.name + "': physics.substeps must be >= 1");
  }
  if (!IsFinite(ph.gravity))
    return InvalidArgumentError("scene '" + scene.name + "': gravity is not finite");

  const Gripper& g = scene.gripper;
  if (!IsFinite(g.init_pos) || !IsFinite(g.pad_half) || !std::isfinite(g.finger_open) ||
      !std::isfinite(g.right_range) || !std::isfinite(g.left_range) ||
      !std::isfinite(g.pad_friction) || !std::isfinite(g.finger_kp) ||
      !std::isfinite(g.weld_time_constant) || !std::isfinite(g.tip_offset)) {
    return InvalidArgumentError("scene '" + scene.name + "': the gripper has a non-finite value");
  }
  if (g.pad_half[0] <= 0 || g.pad_half[1] <= 0 || g.pad_half[2] <= 0) {
    return InvalidArgumentError("gripper: pad_half must be positive, got (" + Vec(g.pad_half) +
                                ")");
  }
  if (g.right_range <= 0 || g.left_range <= 0) {
    return InvalidArgumentError("gripper: right_range and left_range must be > 0");
  }
  if (g.weld_time_constant <= 0 || g.finger_kp <= 0 || g.pad_friction <= 0) {
    return InvalidArgumentError(
        "gripper: weld_time_constant, finger_kp and pad_friction must be > 0");
  }

  std::set<std::string> bodies, joints, geoms, sites;
  for (const Body& b : scene.bodies) {
    if (b.name.empty()) return InvalidArgumentError("a body has an empty name (bodies are named)");
    if (ReservedBodies().count(b.name)) {
      return InvalidArgumentError("body '" + b.name + "': the name is reserved for the gripper");
    }
    if (!bodies.insert(b.name).second)
      return InvalidArgumentError("body '" + b.name + "' is defined twice");
    if (!b.parent.empty() && !bodies.count(b.parent)) {
      return InvalidArgumentError(
          "body '" + b.name + "': parent '" + b.parent +
          "' is not defined before it (parents come first in Scene::bodies)");
    }
    if (b.parent == b.name) return InvalidArgumentError("body '" + b.name + "' is its own parent");
    if (!IsFinite(b.pose.pos) || !IsFinite(b.pose.quat)) {
      return InvalidArgumentError("body '" + b.name + "': pose is not finite");
    }
    if (b.pose.quat == Quat{0, 0, 0, 0})
      return InvalidArgumentError("body '" + b.name + "': zero quaternion");
    if (!std::isfinite(b.mass) || b.mass < 0) {
      return InvalidArgumentError("body '" + b.name + "': mass must be >= 0, got " + Num(b.mass));
    }
    if (!IsFinite(b.inertia) || b.inertia[0] < 0 || b.inertia[1] < 0 || b.inertia[2] < 0) {
      return InvalidArgumentError("body '" + b.name + "': inertia must be >= 0");
    }
    bool has_inertia = b.inertia != Vec3{0, 0, 0};
    if (has_inertia && b.mass == 0) {
      return InvalidArgumentError("body '" + b.name + "': gives an inertia without a mass");
    }
    if (has_inertia && (b.inertia[0] == 0 || b.inertia[1] == 0 || b.inertia[2] == 0)) {
      return InvalidArgumentError("body '" + b.name +
                                  "': an explicit inertia needs all three diagonal "
                                  "entries > 0");
    }
    for (const Joint& j : b.joints) {
      std::string label = Label("joint", j.name, b.name);
      if (j.name.empty())
        return InvalidArgumentError("a joint of body '" + b.name + "' has an empty name");
      if (ReservedJoints().count(j.name))
        return InvalidArgumentError(label + ": the name is reserved for the gripper");
      if (!joints.insert(j.name).second) return InvalidArgumentError(label + " is defined twice");
      if (j.type == JointType::kFree) {
        if (b.joints.size() != 1)
          return InvalidArgumentError(label + ": a free joint must be its body's only joint");
        if (!b.parent.empty()) {
          return InvalidArgumentError(label +
                                      ": a free joint needs a body whose parent is the world");
        }
        continue;
      }
      if (!IsFinite(j.axis) || !IsFinite(j.anchor) || !std::isfinite(j.lower) ||
          !std::isfinite(j.upper) || !std::isfinite(j.damping) || !std::isfinite(j.armature) ||
          !std::isfinite(j.stiffness) || !std::isfinite(j.spring_ref) ||
          !std::isfinite(j.initial)) {
        return InvalidArgumentError(label + ": has a non-finite value");
      }
      if (j.axis == Vec3{0, 0, 0}) return InvalidArgumentError(label + ": axis is zero");
      if (j.limited && j.lower > j.upper) {
        return InvalidArgumentError(label + ": lower limit " + Num(j.lower) + " > upper limit " +
                                    Num(j.upper));
      }
      if (j.damping < 0 || j.armature < 0 || j.stiffness < 0) {
        return InvalidArgumentError(label + ": damping, armature and stiffness must be >= 0");
      }
    }
    for (const Geom& geom : b.geoms) {
      std::string label = Label("geom", geom.name, b.name);
      if (!geom.name.empty()) {
        if (ReservedGeoms().count(geom.name))
          return InvalidArgumentError(label + ": the name is reserved for the gripper");
        if (!geoms.insert(geom.name).second)
          return InvalidArgumentError(label + " is defined twice");
      }
      if (!IsFinite(geom.size) || !IsFinite(geom.pose.pos) || !IsFinite(geom.pose.quat) ||
          !IsFinite(geom.rgba) || !std::isfinite(geom.friction) || !std::isfinite(geom.density)) {
        return InvalidArgumentError(label + ": has a non-finite value");
      }
      bool ok = true;
      switch (geom.type) {
        case GeomType::kBox:
          ok = geom.size[0] > 0 && geom.size[1] > 0 && geom.size[2] > 0;
          break;
        case GeomType::kSphere:
          ok = geom.size[0] > 0;
          break;
        case GeomType::kCylinder:
          ok = geom.size[0] > 0 && geom.size[1] > 0;
          break;
        case GeomType::kCapsule:
          ok = geom.size[0] > 0 && geom.size[1] >= 0;
          break;
      }
      if (!ok) {
        return InvalidArgumentError(label + ": size (" + Vec(geom.size) + ") is not valid for a " +
                                    GeomTypeName(geom.type));
      }
      if (geom.pose.quat == Quat{0, 0, 0, 0})
        return InvalidArgumentError(label + ": zero quaternion");
      if (geom.friction < 0 || geom.density < 0) {
        return InvalidArgumentError(label + ": friction and density must be >= 0");
      }
    }
    if (b.mass > 0 && !has_inertia) {
      double volume = 0;
      for (const Geom& geom : b.geoms) volume += Volume(geom);
      if (!(volume > 0)) {
        return InvalidArgumentError("body '" + b.name +
                                    "': a mass without an inertia needs geoms to "
                                    "compute the inertia from");
      }
    }
  }
  for (const Site& s : scene.sites) {
    if (s.name.empty()) return InvalidArgumentError("a site has an empty name (sites are named)");
    if (ReservedSites().count(s.name))
      return InvalidArgumentError("site '" + s.name + "': the name is reserved");
    if (!sites.insert(s.name).second)
      return InvalidArgumentError("site '" + s.name + "' is defined twice");
    if (!s.body.empty() && !bodies.count(s.body)) {
      return InvalidArgumentError("site '" + s.name + "': body '" + s.body + "' does not exist");
    }
    if (!IsFinite(s.pos) || !std::isfinite(s.radius) || !IsFinite(s.rgba)) {
      return InvalidArgumentError("site '" + s.name + "': has a non-finite value");
    }
    if (s.radius <= 0) return InvalidArgumentError("site '" + s.name + "': radius must be > 0");
  }
  return OkStatus();
}

// indented XML lines
class XmlWriter {
 public:
  void Open(const std::string& tag) {
    Line("<" + tag + ">");
    ++depth_;
  }
  void Close(const std::string& name) {
    --depth_;
    Line("</" + name + ">");
  }
  void Line(const std::string& text) {
    text_.append(static_cast<size_t>(depth_) * 2, ' ');
    text_ += text;
    text_ += '\n';
  }
  std::string Take() { return std::move(text_); }

 private:
  std::string text_;
  int depth_ = 0;
};

class MjcfWriter {
 public:
  MjcfWriter(const Scene& scene, const MjcfOptions& options) : scene_(scene), options_(options) {
    for (size_t i = 0; i < scene.bodies.size(); ++i) {
      children_[scene.bodies[i].parent].push_back(i);
    }
    for (size_t i = 0; i < scene.sites.size(); ++i) sites_[scene.sites[i].body].push_back(i);
  }

  std::string Write() {
    const Physics& ph = scene_.physics;
    w_.Open("mujoco model=\"" + Escape(scene_.name.empty() ? "scene" : scene_.name) + "\"");
    w_.Line("<compiler angle=\"radian\" inertiafromgeom=\"auto\"/>");
    w_.Line("<option timestep=\"" + Num(ph.timestep) + "\" gravity=\"" + Vec(ph.gravity) +
            "\" iterations=\"" + std::to_string(options_.solver_iterations) + "\" tolerance=\"" +
            Num(options_.solver_tolerance) +
            "\" solver=\"Newton\" jacobian=\"dense\" cone=\"elliptic\"/>");
    // the lights and buffers of spec §2; the renderer picks per-frame quality itself
    w_.Open("visual");
    w_.Line("<global offwidth=\"" + std::to_string(options_.offscreen_width) + "\" offheight=\"" +
            std::to_string(options_.offscreen_height) + "\"/>");
    w_.Line("<quality shadowsize=\"4096\" offsamples=\"0\"/>");
    w_.Line("<headlight ambient=\"0.4 0.4 0.4\"/>");
    w_.Line("<map znear=\"0.01\"/>");
    w_.Close("visual");
    w_.Open("asset");
    w_.Line(
        "<texture name=\"skybox\" type=\"skybox\" builtin=\"flat\" rgb1=\"0.5 0.495 0.48\" "
        "rgb2=\"0.5 0.495 0.48\" width=\"32\" height=\"32\"/>");
    w_.Close("asset");

    w_.Open("worldbody");
    w_.Line(
        "<light name=\"light0\" directional=\"true\" pos=\"-1 -1 1\" dir=\"1 1 -1\" "
        "diffuse=\"0.3 0.3 0.3\" specular=\"0.3 0.3 0.3\" castshadow=\"false\"/>");
    w_.Line(
        "<light name=\"light1\" directional=\"true\" pos=\"1 -1 1\" dir=\"-1 1 -1\" "
        "diffuse=\"0.3 0.3 0.3\" specular=\"0.3 0.3 0.3\" castshadow=\"true\"/>");
    w_.Line(
        "<light name=\"light2\" directional=\"true\" pos=\"0 1 1\" dir=\"0 -1 -1\" "
        "diffuse=\"0.3 0.3 0.3\" specular=\"0.3 0.3 0.3\" castshadow=\"false\"/>");
    for (size_t s : sites_[""]) WriteSite(scene_.sites[s]);
    if (options_.kinematic) {
      for (const Body& b : scene_.bodies) WriteKinematicBody(b);
    } else {
      for (size_t i : children_[""]) WriteBody(i);
    }
    WriteGripper();
    w_.Close("worldbody");

    if (!options_.kinematic) {
      const Gripper& g = scene_.gripper;
      w_.Open("equality");
      w_.Line(std::string("<weld name=\"") + Names::kWeld + "\" body1=\"" + Names::kMocap +
              "\" body2=\"" + Names::kHand + "\" solref=\"" + Nums({g.weld_time_constant, 1}) +
              "\" relpose=\"0 0 0 1 0 0 0\"/>");
      w_.Close("equality");
      w_.Open("actuator");
      for (const char* joint : {Names::kRightJoint, Names::kLeftJoint}) {
        w_.Line(std::string("<position name=\"") + joint + "\" joint=\"" + joint + "\" kp=\"" +
                Num(g.finger_kp) + "\" ctrllimited=\"true\" ctrlrange=\"-1 1\"/>");
      }
      w_.Close("actuator");
    }
    w_.Close("mujoco");
    return w_.Take();
  }

 private:
  void WriteBody(size_t index) {
    const Body& b = scene_.bodies[index];
    w_.Open("body name=\"" + Escape(b.name) + "\" pos=\"" + Vec(b.pose.pos) + "\" quat=\"" +
            QuatText(b.pose.quat) + "\"");
    if (b.mass > 0 && b.inertia != Vec3{0, 0, 0}) {
      w_.Line("<inertial pos=\"" + Vec(CentreOfMass(b)) + "\" mass=\"" + Num(b.mass) + "\" diaginertia=\"" +
              Vec(b.inertia) + "\"/>");
    }
    for (const Joint& j : b.joints) WriteJoint(j);
    double volume = 0;
    for (const Geom& g : b.geoms) volume += Volume(g);
    for (const Geom& g : b.geoms) {
      std::string mass;
      if (b.mass > 0 && b.inertia == Vec3{0, 0, 0}) {
        mass = "mass=\"" + Num(b.mass * Volume(g) / volume) + "\"";
      } else {
        mass = "density=\"" + Num(g.density) + "\"";
      }
      WriteGeom(g, g.collide, mass);
    }
    for (size_t s : sites_[b.name]) WriteSite(scene_.sites[s]);
    for (size_t child : children_[b.name]) WriteBody(child);
    w_.Close("body");
  }

  // kinematic flavour: a mocap child of the world at the body's world pose
  void WriteKinematicBody(const Body& b) {
    Pose world = b.pose;
    if (!b.parent.empty()) world = ComposeUnit(world_poses_.at(b.parent), b.pose);
    world.quat = Normalized(world.quat);
    world_poses_[b.name] = world;
    w_.Open("body name=\"" + Escape(b.name) + "\" mocap=\"true\" pos=\"" + Vec(world.pos) +
            "\" quat=\"" + QuatText(world.quat) + "\"");
    for (const Geom& g : b.geoms) WriteGeom(g, false, "density=\"" + Num(g.density) + "\"");
    for (size_t s : sites_[b.name]) WriteSite(scene_.sites[s]);
    w_.Close("body");
  }

  void WriteJoint(const Joint& j) {
    if (j.type == JointType::kFree) {
      w_.Line("<freejoint name=\"" + Escape(j.name) + "\"/>");
      return;
    }
    std::string line = "<joint name=\"" + Escape(j.name) + "\" type=\"" +
                       (j.type == JointType::kHinge ? "hinge" : "slide") + "\" axis=\"" +
                       Vec(j.axis) + "\" pos=\"" + Vec(j.anchor) + "\"";
    if (j.limited) {
      line += " limited=\"true\" range=\"" + Nums({j.lower, j.upper}) + "\"";
    } else {
      line += " limited=\"false\"";
    }
    line += " damping=\"" + Num(j.damping) + "\" armature=\"" + Num(j.armature) +
            "\" stiffness=\"" + Num(j.stiffness) + "\" springref=\"" + Num(j.spring_ref) + "\"/>";
    w_.Line(line);
  }

  void WriteGeom(const Geom& g, bool collide, const std::string& mass) {
    std::string line = "<geom";
    if (!g.name.empty()) line += " name=\"" + Escape(g.name) + "\"";
    line += std::string(" type=\"") + GeomTypeName(g.type) + "\" size=\"" + GeomSize(g) +
            "\" pos=\"" + Vec(g.pose.pos) + "\" quat=\"" + QuatText(g.pose.quat) + "\" rgba=\"" +
            RgbaText(g.rgba) + "\"";
    line += collide ? " contype=\"1\" conaffinity=\"1\"" : " contype=\"0\" conaffinity=\"0\"";
    line += " group=\"" + std::to_string(g.visible ? 0 : kHiddenGroup) + "\"";
    line += " condim=\"3\" friction=\"" + Nums({g.friction, 0.005, 0.0001}) + "\" solref=\"" +
            kObjectSolref + "\" solimp=\"" + kObjectSolimp + "\" " + mass + "/>";
    w_.Line(line);
  }

  void WriteSite(const Site& s) {
    w_.Line("<site name=\"" + Escape(s.name) + "\" pos=\"" + Vec(s.pos) + "\" size=\"" +
            Num(s.radius) + "\" rgba=\"" + RgbaText(s.rgba) + "\" group=\"" +
            std::to_string(s.visible ? 0 : kHiddenGroup) + "\"/>");
  }

  // the floating hand (world-aligned frame), its fingers and, when dynamic, the mocap target
  void WriteGripper() {
    const Gripper& g = scene_.gripper;
    const bool kin = options_.kinematic;
    const std::string contact =
        kin ? " contype=\"0\" conaffinity=\"0\"" : " contype=\"1\" conaffinity=\"1\"";
    w_.Open(std::string("body name=\"") + Names::kHand + "\" pos=\"" + Vec(g.init_pos) + "\"" +
            (kin ? " mocap=\"true\"" : ""));
    if (!kin) w_.Line(std::string("<freejoint name=\"") + Names::kHandJoint + "\"/>");
    w_.Line("<geom name=\"hand_base\" type=\"box\" size=\"" + Vec(kHandBaseHalf) + "\" pos=\"" +
            Vec(kHandBaseCenter) + "\" rgba=\"0.5 0.1 0.1 1\"" + contact +
            " condim=\"3\" solref=\"" + kObjectSolref + "\" solimp=\"" + kObjectSolimp + "\"/>");
    if (!kin) {
      WriteFinger(true, Vec3{0, 0, 0});
      WriteFinger(false, Vec3{0, 0, 0});
    }
    w_.Close("body");
    if (kin) {
      WriteFinger(true, g.init_pos);
      WriteFinger(false, g.init_pos);
    } else {
      w_.Line(std::string("<body name=\"") + Names::kMocap + "\" mocap=\"true\" pos=\"" +
              Vec(g.init_pos) + "\"/>");
    }
  }

  // one finger: claw and pad boxes, the slide joint along world y, the fingertip site
  void WriteFinger(bool right, const Vec3& origin) {
    const Gripper& g = scene_.gripper;
    const bool kin = options_.kinematic;
    const double side = right ? -1 : 1;
    const Vec3 pos{origin[0], origin[1] + side * g.finger_open, origin[2]};
    const std::string name = right ? Names::kRightFinger : Names::kLeftFinger;
    const std::string rgba = right ? "1 1 1 1" : "0 1 1 1";
    const std::string contact =
        kin ? " contype=\"0\" conaffinity=\"0\"" : " contype=\"1\" conaffinity=\"1\"";
    w_.Open("body name=\"" + name + "\" pos=\"" + Vec(pos) + "\"" + (kin ? " mocap=\"true\"" : ""));
    if (!kin) {
      const char* joint = right ? Names::kRightJoint : Names::kLeftJoint;
      std::string range = right ? Nums({0, g.right_range}) : Nums({-g.left_range, 0});
      w_.Line(std::string("<joint name=\"") + joint +
              "\" type=\"slide\" axis=\"0 1 0\" limited=\"true\" range=\"" + range +
              "\" armature=\"" + Num(kFingerArmature) + "\" damping=\"" + Num(kFingerDamping) +
              "\"/>");
    }
    w_.Line("<geom name=\"" + std::string(right ? "rightclaw_it" : "leftclaw_it") +
            "\" type=\"box\" size=\"" + Vec(g.pad_half) + "\" rgba=\"" + rgba + "\"" + contact +
            " condim=\"3\" solref=\"" + kObjectSolref + "\" solimp=\"" + kObjectSolimp + "\"/>");
    w_.Line("<geom name=\"" + std::string(right ? "rightpad_geom" : "leftpad_geom") +
            "\" type=\"box\" size=\"" + Vec(g.pad_half) + "\" pos=\"" +
            Vec({0, -side * g.pad_half[1], 0}) + "\" rgba=\"" + rgba + "\"" + contact +
            " condim=\"4\" friction=\"" + Nums({g.pad_friction, 0.1, 0.002}) + "\" solref=\"" +
            kObjectSolref + "\" solimp=\"" + kPadSolimp + "\"/>");
    w_.Line(std::string("<site name=\"") + (right ? Names::kRightTip : Names::kLeftTip) +
            "\" pos=\"" + Vec({0, 0, -g.tip_offset}) + "\" size=\"" + Num(kTipSiteRadius) +
            "\" rgba=\"1 0 0 1\"/>");
    w_.Close("body");
  }

  const Scene& scene_;
  const MjcfOptions& options_;
  std::map<std::string, std::vector<size_t>> children_;
  std::map<std::string, std::vector<size_t>> sites_;
  std::map<std::string, Pose> world_poses_;
  XmlWriter w_;
};

// the generated line an error points at, and the body enclosing it
std::string ErrorContext(std::string_view xml, const std::string& error) {
  // "line = 12" (compiler errors) or "line 12" (XML parser errors)
  size_t at = error.rfind("line = ");
  size_t skip = 7;
  if (at == std::string::npos) {
    at = error.rfind("line ");
    skip = 5;
  }
  if (at == std::string::npos) return "";
  int line = std::atoi(error.c_str() + at + skip);
  if (line <= 0) return "";
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start <= xml.size()) {
    size_t end = xml.find('\n', start);
    if (end == std::string_view::npos) end = xml.size();
    lines.push_back(xml.substr(start, end - start));
    start = end + 1;
  }
  if (static_cast<size_t>(line) > lines.size()) return "";
  auto indent = [](std::string_view s) { return s.find_first_not_of(' '); };
  std::string_view text = lines[line - 1];
  std::string out = "generated MJCF line " + std::to_string(line) + ": " +
                    std::string(text.substr(std::min(indent(text), text.size()), 240));
  // the nearest enclosing body
  for (int i = line - 2; i >= 0; --i) {
    std::string_view l = lines[i];
    size_t li = indent(l);
    if (li < indent(text) && l.substr(li).rfind("<body name=\"", 0) == 0) {
      size_t q = l.find('"', li + 12);
      out += " (in body '" + std::string(l.substr(li + 12, q - li - 12)) + "')";
      break;
    }
  }
  return out;
}

}  // namespace

Expected<std::string> BuildMjcf(const Scene& scene, const MjcfOptions& options) {
  DEMOGEN_RETURN_IF_ERROR(Validate(scene));
  if (options.solver_iterations < 1 || !(options.solver_tolerance >= 0)) {
    return InvalidArgumentError(
        "MJCF options: solver_iterations must be >= 1 and solver_tolerance >= 0");
  }
  if (options.offscreen_width < 1 || options.offscreen_height < 1) {
    return InvalidArgumentError("MJCF options: the offscreen buffer must be at least 1x1");
  }
  MjcfWriter writer(scene, options);
  return writer.Write();
}

Expected<ModelPtr> LoadMjcf(std::string_view xml, std::string_view model_name) {
  // MuJoCo's default warning handler writes MUJOCO_LOG.TXT into the working directory; every
  // user of this library gets stderr instead unless it installed a handler of its own
  if (mju_user_warning == nullptr) {
    mju_user_warning = [](const char* message) { std::fprintf(stderr, "MuJoCo warning: %s\n", message); };
  }
  // a VFS is ~2 MB of file-name table; keep it off the stack
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string name(model_name);
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    return InternalError("could not create the in-memory MJCF file '" + name + "'");
  }
  int index = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* model = mj_loadXML(name.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    std::string message = error;
    while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
      message.pop_back();
    for (char& c : message) {
      if (c == '\n') c = ' ';
    }
    std::string context = ErrorContext(xml, message);
    return InvalidArgumentError("MuJoCo rejected the scene: " + message +
                                (context.empty() ? "" : "; " + context));
  }
  return ModelPtr(model);
}

Expected<ModelPtr> CompileScene(const Scene& scene, const MjcfOptions& options) {
  DEMOGEN_ASSIGN_OR_RETURN(std::string xml, BuildMjcf(scene, options));
  return LoadMjcf(xml, (scene.name.empty() ? std::string("scene") : scene.name) + ".xml");
}

Status SetKinematicPose(const mjModel* m, mjData* d, int body_id, const Pose& world) {
  if (body_id < 0 || body_id >= m->nbody) {
    return InvalidArgumentError("body id " + std::to_string(body_id) + " is out of range");
  }
  int mocap = m->body_mocapid[body_id];
  if (mocap < 0) {
    const char* name = mj_id2name(m, mjOBJ_BODY, body_id);
    return InvalidArgumentError(std::string("body '") + (name ? name : "?") +
                                "' is not a mocap body (build the MJCF with kinematic = true)");
  }
  for (int i = 0; i < 3; ++i) d->mocap_pos[3 * mocap + i] = world.pos[i];
  for (int i = 0; i < 4; ++i) d->mocap_quat[4 * mocap + i] = world.quat[i];
  return OkStatus();
}

}  // namespace demogen::mujoco
