// The judge of demogen/core/tasks/demo_judge.h: every rule reads the scene's structure (which
// bodies have joints, of what range, which geometry is fixed, which site is the goal marker)
// and the prompt's words; none names a task, an object or an entity.
#include "demogen/core/tasks/demo_judge.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "demogen/core/text.h"
#include "demogen/kinematics.h"

namespace demogen::core::tasks {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// index of every joint's first value in Readout::joints, per body and joint
struct JointSlot {
  int body = -1;
  const Joint* joint = nullptr;
  size_t index = 0;
};

std::vector<JointSlot> JointSlots(const Scene& scene, size_t* width) {
  std::vector<JointSlot> slots;
  size_t index = 0;
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    for (const Joint& j : scene.bodies[b].joints) {
      slots.push_back({static_cast<int>(b), &j, index});
      index += j.type == JointType::kFree ? 7 : 1;
    }
  }
  *width = index;
  return slots;
}

bool HasJoint(const Body& body) { return !body.joints.empty(); }
bool IsFree(const Body& body) {
  return std::any_of(body.joints.begin(), body.joints.end(), [](const Joint& j) { return j.type == JointType::kFree; });
}

// bodies that never move: no joint on them or on any ancestor
std::vector<bool> FixedBodies(const Scene& scene) {
  std::vector<bool> fixed(scene.bodies.size(), true);
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    bool parent_fixed = true;
    for (size_t k = 0; k < i; ++k) {
      if (scene.bodies[k].name == scene.bodies[i].parent) parent_fixed = fixed[k];
    }
    fixed[i] = parent_fixed && !HasJoint(scene.bodies[i]);
  }
  return fixed;
}

// the point of a geom farthest along world direction d (its support point)
Vec3 Support(const Geom& g, const Pose& world, const Vec3& d) {
  const Vec3 c = world.pos;
  switch (g.type) {
    case GeomType::kSphere:
      return Add(c, Scale(d, g.size[0]));
    case GeomType::kBox: {
      Vec3 p = c;
      for (int i = 0; i < 3; ++i) {
        Vec3 axis{0, 0, 0};
        axis[i] = 1;
        const Vec3 u = Rotate(world.quat, axis);
        p = Add(p, Scale(u, (Dot(d, u) >= 0 ? 1.0 : -1.0) * g.size[i]));
      }
      return p;
    }
    case GeomType::kCylinder:
    case GeomType::kCapsule: {
      const Vec3 a = Rotate(world.quat, Vec3{0, 0, 1});
      Vec3 p = Add(c, Scale(a, (Dot(d, a) >= 0 ? 1.0 : -1.0) * g.size[1]));
      if (g.type == GeomType::kCapsule) return Add(p, Scale(d, g.size[0]));
      const Vec3 perp = Sub(d, Scale(a, Dot(d, a)));
      return Norm(perp) > 1e-9 ? Add(p, Scale(Normalized(perp), g.size[0])) : p;
    }
  }
  return c;
}

// how deep point p lies inside a box (0 when outside)
double DepthInBox(const Geom& box, const Pose& world, const Vec3& p) {
  const Vec3 local = Rotate(Conjugate(world.quat), Sub(p, world.pos));
  double depth = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) depth = std::min(depth, box.size[i] - std::abs(local[i]));
  return depth > 0 ? depth : 0;
}

struct FixedBox {
  const Geom* geom;
  Pose world;
  std::string body;
};

// world poses of every fixed, colliding box (fixed bodies do not move: the first readout's)
std::vector<FixedBox> FixedBoxes(const Scene& scene, const Readout& r) {
  const std::vector<bool> fixed = FixedBodies(scene);
  std::vector<FixedBox> boxes;
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    if (!fixed[b]) continue;
    for (const Geom& g : scene.bodies[b].geoms) {
      if (g.type == GeomType::kBox && g.collide) boxes.push_back({&g, Compose(r.bodies[b], g.pose), scene.bodies[b].name});
    }
  }
  return boxes;
}

// --- physical laws --------------------------------------------------------------------------

void CheckPhysics(const Scene& scene, const std::vector<Readout>& readouts, const std::vector<Action>& actions,
                  const std::vector<JointSlot>& slots, const JudgeSettings& s, DemoVerdict* v) {
  std::set<std::string> kinds;
  auto fault = [&](const std::string& kind, const std::string& text) {
    if (kinds.insert(kind).second) v->faults.push_back(text);
  };
  for (size_t t = 0; t < actions.size(); ++t) {
    for (size_t i = 0; i < actions[t].size(); ++i) {
      const double a = actions[t][i];
      if (!std::isfinite(a) || std::abs(a) > 1.0 + s.action_tolerance) {
        fault("action", "action " + std::to_string(t) + "[" + std::to_string(i) + "] = " + Fixed(a, 3) +
                            " is outside [-1, 1]");
      }
    }
  }
  const std::vector<FixedBox> boxes = FixedBoxes(scene, readouts.front());
  const std::vector<bool> fixed = FixedBodies(scene);
  const std::array<Vec3, 6> directions = {{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};
  for (size_t t = 0; t < readouts.size(); ++t) {
    const Readout& r = readouts[t];
    for (const JointSlot& slot : slots) {
      const Joint& j = *slot.joint;
      if (j.type == JointType::kFree || !j.limited) continue;
      const double q = r.joints[slot.index];
      const double margin = s.joint_limit_fraction * (j.upper - j.lower);
      if (!std::isfinite(q) || q < j.lower - margin || q > j.upper + margin) {
        fault("limit:" + j.name, "joint " + j.name + " at " + Fixed(q, 3) + " beyond its range [" + Fixed(j.lower, 3) +
                                     ", " + Fixed(j.upper, 3) + "] at step " + std::to_string(t));
      }
    }
    // free objects' geometry and the fingertips inside fixed boxes
    for (size_t b = 0; b < scene.bodies.size(); ++b) {
      if (!IsFree(scene.bodies[b])) continue;
      for (const Geom& g : scene.bodies[b].geoms) {
        if (!g.collide) continue;
        const Pose world = Compose(r.bodies[b], g.pose);
        for (const Vec3& d : directions) {
          const Vec3 p = Support(g, world, d);
          for (const FixedBox& box : boxes) {
            const double depth = DepthInBox(*box.geom, box.world, p);
            if (depth > s.penetration_m) {
              fault("penetration:" + scene.bodies[b].name + ":" + box.body,
                    scene.bodies[b].name + " " + Fixed(depth * 100, 1) + " cm inside " + box.body + " at step " +
                        std::to_string(t));
            }
          }
        }
      }
    }
    for (const Vec3& tip : {r.right_tip, r.left_tip}) {
      for (const FixedBox& box : boxes) {
        const double depth = DepthInBox(*box.geom, box.world, tip);
        if (depth > s.penetration_m) {
          fault("penetration:hand:" + box.body,
                "a fingertip " + Fixed(depth * 100, 1) + " cm inside " + box.body + " at step " + std::to_string(t));
        }
      }
    }
    if (t == 0) continue;
    const Readout& before = readouts[t - 1];
    for (size_t b = 0; b < scene.bodies.size(); ++b) {
      if (fixed[b]) continue;
      const double jump = Norm(Sub(r.bodies[b].pos, before.bodies[b].pos));
      if (!std::isfinite(jump) || jump > s.max_step_motion_m) {
        fault("jump:" + scene.bodies[b].name, scene.bodies[b].name + " moved " + Fixed(jump * 100, 1) +
                                                  " cm in one control step (step " + std::to_string(t) + ")");
      }
    }
    const double hand_jump = Norm(Sub(r.hand, before.hand));
    if (!std::isfinite(hand_jump) || hand_jump > s.max_step_motion_m) {
      fault("jump:hand", "the hand moved " + Fixed(hand_jump * 100, 1) + " cm in one control step (step " +
                             std::to_string(t) + ")");
    }
  }
  v->physical = v->faults.empty();
}

// --- what the prompt names ------------------------------------------------------------------

struct Subject {
  enum Kind { kNone, kParts, kHand } kind = kNone;
  std::vector<int> bodies;  // the moving bodies that stand for the object
  std::string word;
  std::string how;          // how it was found
};

bool NameHolds(const std::string& name, const std::string& word) {
  return !word.empty() && Lower(name).find(word) != std::string::npos;
}

Subject FindSubject(const Scene& scene, const std::string& goal_marker, const ExpandedPrompt& prompt) {
  const std::vector<bool> fixed = FixedBodies(scene);
  // a body's moving descendants, itself included when it moves
  auto moving_under = [&](int root) {
    std::vector<int> out;
    std::vector<bool> in(scene.bodies.size(), false);
    in[root] = true;
    for (size_t i = 0; i < scene.bodies.size(); ++i) {
      for (size_t k = 0; k < i; ++k) {
        if (in[k] && scene.bodies[k].name == scene.bodies[i].parent) in[i] = true;
      }
      if (in[i] && !fixed[i]) out.push_back(static_cast<int>(i));
    }
    return out;
  };
  for (const std::string& object : prompt.objects) {
    const std::string word = Lower(object);
    std::set<int> found;
    std::vector<std::string> names;
    for (size_t b = 0; b < scene.bodies.size(); ++b) {
      const Body& body = scene.bodies[b];
      bool named = NameHolds(body.name, word);
      for (const Geom& g : body.geoms) named = named || NameHolds(g.name, word);
      if (!named) continue;
      for (int m : moving_under(static_cast<int>(b))) found.insert(m);
      names.push_back(body.name);
    }
    for (const Site& site : scene.sites) {
      if (!NameHolds(site.name, word)) continue;
      const int b = FindBody(scene, site.body);
      if (b >= 0) {
        for (int m : moving_under(b)) found.insert(m);
      }
    }
    if (!found.empty()) {
      Subject s{Subject::kParts, {found.begin(), found.end()}, word, ""};
      std::string moving;
      for (int b : s.bodies) moving += (moving.empty() ? "" : ", ") + scene.bodies[b].name;
      s.how = "'" + word + "' is the moving part(s) " + moving;
      return s;
    }
    if (!goal_marker.empty() && NameHolds(goal_marker, word)) {
      return {Subject::kHand, {}, word, "'" + word + "' is the goal marker " + goal_marker + ": the hand is to reach it"};
    }
  }
  std::vector<int> free;
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    if (IsFree(scene.bodies[b])) free.push_back(static_cast<int>(b));
  }
  if (free.size() == 1) {
    const std::string word = prompt.objects.empty() ? "" : Lower(prompt.objects.front());
    return {Subject::kParts, free, word, "'" + word + "' names nothing in the scene; the scene's one free object is " +
                                             scene.bodies[free.front()].name};
  }
  return {};
}

// the points that stand for a set of bodies: their origins, geometry centres and sites, per
// readout (a part turning about its own origin moves its geometry)
std::vector<Vec3> PointsOf(const Scene& scene, const std::vector<int>& bodies, const Readout& r) {
  std::vector<Vec3> points;
  for (int b : bodies) {
    points.push_back(r.bodies[b].pos);
    for (const Geom& g : scene.bodies[b].geoms) points.push_back(Transform(r.bodies[b], g.pose.pos));
    for (size_t i = 0; i < scene.sites.size(); ++i) {
      if (scene.sites[i].body == scene.bodies[b].name) points.push_back(r.sites[i]);
    }
  }
  return points;
}

Vec3 Tcp(const Readout& r) { return Scale(Add(r.right_tip, r.left_tip), 0.5); }

// The joint value in its range at which the body's points come nearest `goal`: the body's pose at readout `r` (joint at q0) moved about the joint by
// q - q0 (a hinge turns about its anchor and axis, a slide moves along its axis, both in the
// body frame), sampled over the range.
double NearestToGoal(const Scene& scene, const JointSlot& slot, const Readout& r, const Vec3& goal, double q0) {
  const Body& body = scene.bodies[slot.body];
  const Joint& j = *slot.joint;
  // the points the scene marks on the body (its sites) when it has any, else its geometry's
  // centres, else its origin: a marker stands for where a marked point goes, and a body's
  // origin or a panel may pass through it on the way
  std::vector<Vec3> local;
  for (size_t i = 0; i < scene.sites.size(); ++i) {
    if (scene.sites[i].body == body.name) local.push_back(scene.sites[i].pos);
  }
  if (local.empty()) {
    for (const Geom& g : body.geoms) local.push_back(g.pose.pos);
  }
  if (local.empty()) local.push_back({0, 0, 0});
  const Pose at = r.bodies[slot.body];
  double best_q = q0, best_d = std::numeric_limits<double>::infinity();
  constexpr int kSamples = 200;
  for (int k = 0; k <= kSamples; ++k) {
    const double q = j.lower + (j.upper - j.lower) * k / kSamples;
    Pose moved = at;
    if (j.type == JointType::kHinge) {
      const Quat turn = AxisAngle(j.axis, q - q0);
      moved = Compose(at, Pose{Sub(j.anchor, Rotate(turn, j.anchor)), turn});
    } else {
      moved.pos = Transform(at, Scale(Normalized(j.axis), q - q0));
    }
    for (const Vec3& p : local) {
      const double d = Norm(Sub(Transform(moved, p), goal));
      if (d < best_d) {
        best_d = d;
        best_q = q;
      }
    }
  }
  return best_q;
}

}  // namespace

Expected<DemoVerdict> JudgeDemo(const Scene& scene, const std::string& goal_marker, const ExpandedPrompt& prompt,
                                const std::vector<Readout>& readouts, const std::vector<Action>& actions,
                                int steps_per_action, const JudgeSettings& settings) {
  if (steps_per_action < 1) return InvalidArgumentError("judge: steps_per_action must be at least 1");
  if (readouts.size() != 1 + actions.size() * static_cast<size_t>(steps_per_action)) {
    return InvalidArgumentError("judge: " + std::to_string(readouts.size()) + " readouts for " +
                                std::to_string(actions.size()) + " actions of " + std::to_string(steps_per_action) +
                                " control step(s) each (expected " +
                                std::to_string(1 + actions.size() * static_cast<size_t>(steps_per_action)) + ")");
  }
  size_t width = 0;
  const std::vector<JointSlot> slots = JointSlots(scene, &width);
  for (const Readout& r : readouts) {
    if (r.bodies.size() != scene.bodies.size() || r.sites.size() != scene.sites.size() || r.joints.size() != width) {
      return InvalidArgumentError("judge: a readout has " + std::to_string(r.bodies.size()) + " bodies, " +
                                  std::to_string(r.sites.size()) + " sites and " + std::to_string(r.joints.size()) +
                                  " joint values; the scene " + std::to_string(scene.bodies.size()) + ", " +
                                  std::to_string(scene.sites.size()) + " and " + std::to_string(width));
    }
  }
  const int marker = goal_marker.empty() ? -1 : FindSite(scene, goal_marker);
  if (!goal_marker.empty() && marker < 0) {
    return InvalidArgumentError("judge: the goal marker '" + goal_marker + "' is not a site of scene '" + scene.name + "'");
  }

  DemoVerdict v;
  CheckPhysics(scene, readouts, actions, slots, settings, &v);

  const Subject subject = FindSubject(scene, goal_marker, prompt);
  const Readout& first = readouts.front();
  const Readout& last = readouts.back();
  if (subject.kind == Subject::kNone) {
    std::string objects;
    for (const auto& o : prompt.objects) objects += (objects.empty() ? "" : ", ") + o;
    v.why = "the prompt's objects (" + (objects.empty() ? std::string("none") : objects) +
            ") name nothing that moves in the scene, and it has no single free object";
    return v;
  }
  v.subject = subject.how;

  // the subject's joint that moved most: a jointed part when that joint is its body's only one
  // and has a range (a body on two slides, like an object on a surface, is judged by where it
  // went, as a free one is)
  const JointSlot* best = nullptr;
  double best_share = -1;
  if (subject.kind == Subject::kParts) {
    for (const JointSlot& slot : slots) {
      const Joint& j = *slot.joint;
      if (j.type == JointType::kFree || !j.limited || scene.bodies[slot.body].joints.size() != 1) continue;
      if (std::find(subject.bodies.begin(), subject.bodies.end(), slot.body) == subject.bodies.end()) continue;
      const double share =
          std::abs(last.joints[slot.index] - first.joints[slot.index]) / std::max(j.upper - j.lower, 1e-9);
      if (share > best_share) {
        best_share = share;
        best = &slot;
      }
    }
  }

  if (best != nullptr) {
    const Joint& j = *best->joint;
    const double q0 = first.joints[best->index], q1 = last.joints[best->index];
    const double span = j.upper - j.lower;
    double end = std::abs(j.upper - q0) >= std::abs(q0 - j.lower) ? j.upper : j.lower;
    std::string toward = "the end of its range it started farther from";
    double needed = settings.progress;
    if (marker >= 0) {
      // the joint value that brings the part nearest the goal marker, by forward kinematics of
      // its body about the joint from where it started
      end = NearestToGoal(scene, *best, first, last.sites[marker], q0);
      toward = "the joint value that brings it nearest the goal marker";
      needed = settings.goal_progress;
      if (std::abs(end - q0) < settings.min_motion_fraction * span) {
        v.why = "joint " + j.name + " of " + scene.bodies[best->body].name + " starts where the goal marker asks (" +
                Fixed(q0, 3) + ", nearest at " + Fixed(end, 3) + "): nothing to do";
        return v;
      }
    }
    const double progress = (q1 - q0) / (end - q0);
    v.measure = progress;
    v.consistent = best_share >= settings.min_motion_fraction && progress > 0;
    v.accomplished = v.consistent && progress >= needed;
    v.why = "joint " + j.name + " of " + scene.bodies[best->body].name + " from " + Fixed(q0, 3) + " to " + Fixed(q1, 3) +
            ", " + Fixed(progress, 2) + " of the way to " + toward + " (" + Fixed(end, 3) + "; accomplished at >= " +
            Fixed(needed, 2) + ")";
    return v;
  }

  if (marker >= 0) {
    // toward the goal the scene shows: the point of the subject that ends nearest it, relative
    // to where that point started
    const Vec3 goal0 = first.sites[marker], goal1 = last.sites[marker];
    std::vector<Vec3> p0, p1;
    if (subject.kind == Subject::kHand) {
      p0 = {Tcp(first)};
      p1 = {Tcp(last)};
    } else {
      p0 = PointsOf(scene, subject.bodies, first);
      p1 = PointsOf(scene, subject.bodies, last);
    }
    double best_ratio = std::numeric_limits<double>::infinity(), best_d0 = 0, best_d1 = 0, moved = 0;
    for (size_t i = 0; i < p0.size(); ++i) {
      const double travel = Norm(Sub(p1[i], p0[i]));
      moved = std::max(moved, travel);
      if (travel < settings.min_motion_m) continue;
      const double d0 = Norm(Sub(p0[i], goal0)), d1 = Norm(Sub(p1[i], goal1));
      const double ratio = d1 / std::max(d0, 1e-6);
      if (ratio < best_ratio) {
        best_ratio = ratio;
        best_d0 = d0;
        best_d1 = d1;
      }
    }
    const std::string what = subject.kind == Subject::kHand ? "the hand" : "'" + subject.word + "'";
    if (!std::isfinite(best_ratio)) {
      v.why = what + " did not move (at most " + Fixed(moved * 100, 1) + " cm)";
      return v;
    }
    v.measure = best_ratio;
    v.consistent = best_d1 < best_d0 - settings.min_motion_m;
    v.accomplished = v.consistent && best_ratio <= settings.goal_fraction && best_d1 <= settings.goal_radius_m;
    v.why = what + " went from " + Fixed(best_d0 * 100, 1) + " cm to " + Fixed(best_d1 * 100, 1) +
            " cm of the goal marker (" + Fixed(best_ratio, 2) + " of the way left; accomplished at <= " +
            Fixed(settings.goal_fraction, 2) + " and <= " + Fixed(settings.goal_radius_m * 100, 1) + " cm)";
    return v;
  }
  if (subject.kind == Subject::kHand) {
    v.why = "the prompt names the goal, and the scene shows none";
    return v;
  }
  // no goal shown and no jointed part with a range: that it moved is all the prompt can be checked for
  double moved = 0;
  for (int b : subject.bodies) moved = std::max(moved, Norm(Sub(last.bodies[b].pos, first.bodies[b].pos)));
  v.measure = moved;
  v.consistent = v.accomplished = moved >= settings.min_motion_m;
  v.why = "'" + subject.word + "' moved " + Fixed(moved * 100, 1) + " cm and the scene shows no goal";
  return v;
}

}  // namespace demogen::core::tasks
