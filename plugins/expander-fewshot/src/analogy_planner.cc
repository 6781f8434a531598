// expander-fewshot: example selection, entity mapping, frame adaptation, wall rules, checks.
#include "analogy_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "demogen/kinematics.h"
#include "demogen/plan.h"

namespace demogen::expander_fewshot {
namespace {

constexpr double kParallel = 0.9;   // |cos| above which two motion directions count as the same axis
constexpr double kOtherAxisPenalty = 4;  // an example moving its object along another axis approaches it otherwise
constexpr int kSegmentSamples = 50;  // points checked along a straight hand path
constexpr int kWaypointSteps = 150;  // control steps allowed to reach an added waypoint
constexpr double kGapClearance = 0.005;  // free space each side of the fingers in a gap behind a wall (metres)
constexpr double kFixtureReach = 0.2;  // a fixture farther than this from a free object across the table does not frame it

std::string Format(const Vec3& v) {
  std::ostringstream s;
  s.precision(3);
  s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return s.str();
}

/// How an entity moves in its scene.
struct Articulation {
  enum class Kind { kStatic, kJoint, kFree } kind = Kind::kStatic;
  int body = -1;               // the articulated or free body
  const Joint* joint = nullptr;
};

/// Forward kinematics of one scene and the entity queries the rules need.
class SceneView {
 public:
  explicit SceneView(const Scene& scene) : scene_(&scene), world_(WorldPoses(scene)) {}

  bool Has(const std::string& entity) const { return FindSite(*scene_, entity) >= 0 || FindBody(*scene_, entity) >= 0; }

  /// Body index the entity is attached to (-1 = world).
  int BodyOf(const std::string& entity) const {
    int s = FindSite(*scene_, entity);
    if (s >= 0) return FindBody(*scene_, scene_->sites[static_cast<size_t>(s)].body);
    return FindBody(*scene_, entity);
  }

  /// World position of a site or body origin; "" is the world origin.
  Vec3 Position(const std::string& entity) const {
    int s = FindSite(*scene_, entity);
    if (s >= 0) {
      const Site& site = scene_->sites[static_cast<size_t>(s)];
      int b = FindBody(*scene_, site.body);
      return b >= 0 ? Transform(world_[static_cast<size_t>(b)], site.pos) : site.pos;
    }
    int b = FindBody(*scene_, entity);
    return b >= 0 ? world_[static_cast<size_t>(b)].pos : Vec3{0, 0, 0};
  }

  /// The first body from the entity up its parents that moves, and how.
  Articulation ArticulationOf(const std::string& entity) const {
    Articulation a;
    for (int b = BodyOf(entity); b >= 0; b = FindBody(*scene_, scene_->bodies[static_cast<size_t>(b)].parent)) {
      const Body& body = scene_->bodies[static_cast<size_t>(b)];
      if (body.joints.empty()) continue;
      a.body = b;
      bool single = body.joints.size() == 1 && body.joints[0].type != JointType::kFree;
      a.kind = single ? Articulation::Kind::kJoint : Articulation::Kind::kFree;
      if (single) a.joint = &body.joints[0];
      return a;
    }
    return a;
  }

  /// The world direction in which the articulation moves the entity (unit; zero if none).
  Vec3 MotionDirection(const std::string& entity) const {
    Articulation a = ArticulationOf(entity);
    if (a.kind != Articulation::Kind::kJoint) return {0, 0, 0};
    const Pose& f = world_[static_cast<size_t>(a.body)];
    Vec3 axis = Normalized(Rotate(f.quat, a.joint->axis));
    if (a.joint->type == JointType::kSlide) return axis;
    Vec3 anchor = Transform(f, a.joint->anchor);
    return Normalized(Cross(axis, Sub(Position(entity), anchor)));
  }

  const Pose& BodyPose(int body) const { return world_[static_cast<size_t>(body)]; }
  const Scene& scene() const { return *scene_; }

  /// The scene's free-standing slabs (demogen/kinematics.h): what a hand goes over or around.
  std::vector<WorldBox> Slabs() const { return StandingSlabs(*scene_, world_); }

 private:
  const Scene* scene_;
  std::vector<Pose> world_;
};

/// The words of a task, from the vocabulary or read from its instruction.
TaskWords WordsOf(const KnownTask& task, const Lexicon& lexicon) {
  if (const TaskWords* tw = lexicon.Find(task.name)) return *tw;
  Reading r = lexicon.Read(task.instruction);
  TaskWords tw;
  tw.task = task;
  tw.action = r.actions.empty() ? "" : r.actions[0];
  tw.object = r.objects.empty() ? "" : r.objects[0];
  tw.objects.insert(r.objects.begin(), r.objects.end());
  tw.context.insert(r.context.begin(), r.context.end());
  return tw;
}

/// The rotation that turns an example's frame at an entity into the new scene's frame.
struct FrameMap {
  Quat from{1, 0, 0, 0};  // example frame -> world
  Quat to{1, 0, 0, 0};    // new frame -> world
  bool mirror = false;    // mirror along the new motion direction
  Vec3 motion{0, 0, 0};
  Vec3 Apply(const Vec3& offset) const {
    Vec3 o = Rotate(to, Rotate(Conjugate(from), offset));
    if (mirror) o = Sub(o, Scale(motion, 2 * Dot(o, motion)));
    return o;
  }
};

/// The yaw frame of a free object: x along its goal direction in the table plane.
Quat GoalFrame(const SceneView& v, const std::string& object) {
  if (FindSite(v.scene(), "goal") < 0) return {1, 0, 0, 0};
  Vec3 d = Sub(v.Position("goal"), v.Position(object));
  if (std::hypot(d[0], d[1]) < 1e-6) return {1, 0, 0, 0};
  return AxisAngle({0, 0, 1}, std::atan2(d[1], d[0]));
}

/// An orthonormal frame at a fixed point of the scene, set by an articulation: for a hinge, x
/// from the hinge axis out to the point, z along the axis, y = z x x (the way the hinge turns
/// the point); for a slide, z along the slide and x, y across it.
struct Basis {
  Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  bool hinge = false;
  Vec3 ToLocal(const Vec3& o) const { return {Dot(o, x), Dot(o, y), Dot(o, z)}; }
  Vec3 ToWorld(const Vec3& l) const { return Add(Add(Scale(x, l[0]), Scale(y, l[1])), Scale(z, l[2])); }
};

Basis ArticulationBasis(const SceneView& v, const Articulation& a, const Vec3& point) {
  Basis b;
  const Pose& f = v.BodyPose(a.body);
  Vec3 axis = Normalized(Rotate(f.quat, a.joint->axis));
  b.z = axis;
  Vec3 out;
  if (a.joint->type == JointType::kHinge) {
    b.hinge = true;
    Vec3 r = Sub(point, Transform(f, a.joint->anchor));
    out = Sub(r, Scale(axis, Dot(r, axis)));
  } else {
    out = std::abs(axis[2]) < 0.9 ? Cross(axis, Vec3{0, 0, 1}) : Cross(axis, Vec3{1, 0, 0});
  }
  if (Norm(out) < 1e-9) out = std::abs(axis[2]) < 0.9 ? Cross(axis, Vec3{0, 0, 1}) : Cross(axis, Vec3{1, 0, 0});
  b.x = Normalized(out);
  b.y = Cross(b.z, b.x);
  return b;
}

/// One example, adapted or refused.
struct Candidate {
  const PlanExample* example = nullptr;
  double score = 0;
  std::string refusal;  // non-empty: why it does not apply
  std::vector<std::string> notes;
  MotionPlan plan;
  // set when the example (a push) was refused because its mirrored approach passes through
  // the scene: the entity it moved and the way that entity must move here (a pull to compose)
  std::string pull_entity;
  Vec3 pull_motion{0, 0, 0};
};

struct Target {
  std::string action;
  std::string object;
  std::vector<std::string> context;
};

double ContextScore(const std::vector<std::string>& target, const std::set<std::string>& example, const Lexicon& lex,
                    std::vector<std::string>* notes) {
  double score = 0;
  std::set<std::string> used;
  for (const std::string& t : target) {
    for (const std::string& e : example) {
      if (t != e && !used.count(t) && !used.count(e) && lex.AreAntonyms(t, e) &&
          std::find(target.begin(), target.end(), e) == target.end() && !example.count(t)) {
        score -= 3;
        used.insert(t);
        used.insert(e);
        notes->push_back("'" + t + "' is the opposite of the example's '" + e + "'");
      }
    }
  }
  for (const std::string& t : target) {
    if (used.count(t)) continue;
    score += example.count(t) ? 1 : -1;
  }
  for (const std::string& e : example) {
    if (!used.count(e) && std::find(target.begin(), target.end(), e) == target.end()) score -= 1;
  }
  return score;
}

bool IsContact(const PlanStep& s) { return s.primitive == "push" || s.primitive == "pull" || s.primitive == "slide"; }

/// A step that keeps the hand where it is (grip, release).
bool IsHold(const PlanStep& s) {
  const PlanPrimitive* p = FindPlanPrimitive(s.primitive);
  return p != nullptr && p->motion == PlanMotion::kHold;
}

/// How far a finger has closed at a gripper command: the command is the finger servo's position
/// target in metres (as every backend drives it, demogen/scene.h Gripper), so any command at or
/// below 0 leaves the finger open and one at or above its range closes it fully.
double ClosedTravel(const Gripper& g, double grip, bool left) {
  return std::clamp(grip, 0.0, left ? g.left_range : g.right_range);
}

/// How far one finger reaches from the hand's axis across the hand (world y) at a gripper
/// command: its offset (the left finger, on +y, closes less far than the right one) and the
/// pad's half thickness.
double FingerReach(const Gripper& g, double grip, bool left) {
  return g.finger_open - ClosedTravel(g, grip, left) + g.pad_half[1];
}

/// The farther of the two fingers' reaches.
double HalfSpread(const Gripper& g, double grip) {
  return std::max(FingerReach(g, grip, true), FingerReach(g, grip, false));
}

/// Adds clearance waypoints where a straight hand path would cross a wall of the new scene.
std::vector<PlanStep> ClearWalls(const std::vector<PlanStep>& steps, const SceneView& v, const PlannerSettings& s,
                                 std::vector<std::string>* notes) {
  auto walls = v.Slabs();
  if (walls.empty()) return steps;
  const Gripper& g = v.scene().gripper;
  double below = g.tip_offset + g.pad_half[2];            // the fingers reach this far below the hand
  double side_x = g.pad_half[0] + s.wall_margin;
  double side_y = 0;  // the fingers' half spread across the hand, for the step's gripper value
  auto inside = [&](const Vec3& q, const Vec3& lo, const Vec3& hi) {
    return q[0] > lo[0] - side_x && q[0] < hi[0] + side_x && q[1] > lo[1] - side_y && q[1] < hi[1] + side_y &&
           q[2] - below < hi[2] + s.wall_margin;
  };
  std::vector<PlanStep> out;
  Vec3 prev = g.init_pos;
  for (size_t i = 0; i < steps.size(); ++i) {
    PlanStep step = steps[i];
    const bool hold = IsHold(step);
    // the fingers open as wide as this step or the next one (which starts where this ends) sets them
    double grip = std::min(step.gripper, i + 1 < steps.size() ? steps[i + 1].gripper : step.gripper);
    side_y = HalfSpread(g, grip) + s.wall_margin;
    Vec3 target = hold ? prev : Add(v.Position(step.entity), step.offset);
    // a target inside the wall (the hand itself, not its fingers, which may touch it): shorten
    // its horizontal standoff from the entity until the hand clears the wall
    double spread = side_y;
    side_y = g.pad_half[1] + s.wall_margin;
    for (const auto& [lo, hi] : walls) {
      if (hold || !inside(target, lo, hi)) continue;
      Vec3 horizontal{step.offset[0], step.offset[1], 0};
      for (double f = 1; f >= 0 && inside(target, lo, hi); f -= 0.05) {
        step.offset = {horizontal[0] * f, horizontal[1] * f, step.offset[2]};
        target = Add(v.Position(step.entity), step.offset);
      }
      notes->push_back("shortened the standoff of '" + step.purpose + "' to " + Format(step.offset) + " to fit beside the wall");
    }
    side_y = spread;
    for (const auto& [lo, hi] : walls) {
      // only a path from one side of the wall to the other crosses it
      double mid_y = (lo[1] + hi[1]) / 2;
      if ((prev[1] - mid_y) * (target[1] - mid_y) > 0) continue;
      bool hits = false;
      for (int k = 0; k <= kSegmentSamples && !hits; ++k) {
        hits = inside(Add(prev, Scale(Sub(target, prev), static_cast<double>(k) / kSegmentSamples)), lo, hi);
      }
      if (!hits) continue;
      bool from_low_y = prev[1] < lo[1];
      double near_y = from_low_y ? lo[1] - side_y : hi[1] + side_y;
      double far_y = from_low_y ? hi[1] + side_y : lo[1] - side_y;
      const std::string wall_entity;  // absolute points: the wall does not move
      PlanStep a = step, b = step;
      a.entity = b.entity = wall_entity;
      a.tolerance = b.tolerance = std::max(step.tolerance, 0.02);
      a.max_steps = b.max_steps = std::min(step.max_steps, kWaypointSteps);
      if (IsContact(step)) {
        // in contact: keep the height and go round the nearer end of the wall
        double mid_x = (prev[0] + target[0]) / 2;
        double end_x = (mid_x - lo[0] < hi[0] - mid_x) ? lo[0] - side_x - 0.05 : hi[0] + side_x + 0.05;
        a.offset = {end_x, prev[1], prev[2]};
        b.offset = {end_x, far_y + 0.05, prev[2]};
        a.purpose = b.purpose = "go around the wall";
        notes->push_back("added two waypoints around the wall's end at x = " + std::to_string(end_x).substr(0, 6));
        // a push of a part that stands beyond the wall: come back onto the push's own line in the
        // gap between the wall and the part, so that the push meets the part head on instead of
        // sweeping into it from the side. The fingers close as far as they must to fit the gap;
        // the hand's base, wider than the fingers, cannot follow them into it below the wall's
        // top, so where the push ran at such a height the fingers push at the part's point
        // instead, with the base above the wall (the push keeps its own gripper command)
        if (step.primitive == "push" && !step.entity.empty()) {
          const Vec3 part = v.Position(step.entity);
          const double wall_y = from_low_y ? hi[1] : lo[1];
          const double gap = from_low_y ? part[1] - wall_y : wall_y - part[1];
          // coming from low y the fingers' rear one is the right finger (on -y)
          auto rear = [&](double grip) { return FingerReach(g, grip, !from_low_y); };
          auto front = [&](double grip) { return FingerReach(g, grip, from_low_y); };
          auto fits = [&](double grip) { return gap >= rear(grip) + front(grip) + 2 * kGapClearance; };
          const double grip = fits(step.gripper) ? step.gripper : 1.0;  // 1: closed
          const double base_low = kHandBaseCenter[2] - kHandBaseHalf[2];  // the base's underside above the hand
          auto base_clears = [&](double z) { return z + base_low >= hi[2] + kGapClearance; };
          const double z = base_clears(target[2]) ? target[2] : std::max(target[2], part[2] + g.tip_offset);
          if (fits(grip) && base_clears(z)) {
            // the fingers in the middle of the gap, as much room before them as behind
            const double sign = from_low_y ? 1 : -1;
            const double gap_y = wall_y + sign * (rear(grip) + (gap - rear(grip) - front(grip)) / 2);
            a.offset = {end_x, prev[1], z};
            b.offset = {end_x, gap_y, z};
            b.tolerance = kGapClearance;  // into the gap before moving along it
            PlanStep c = b;
            c.offset = {target[0], gap_y, z};
            c.purpose = "come onto the push's line behind the wall";
            a.gripper = b.gripper = c.gripper = grip;
            std::string note = "and one on the push's line between the wall and '" + step.entity + "' at y = " +
                               std::to_string(gap_y).substr(0, 5);
            if (grip != step.gripper) note += ", the fingers closed to fit the gap";
            if (z != target[2]) {
              note += "; the push raised " + std::to_string(z - target[2]).substr(0, 5) +
                      " m so that the hand's base passes over the wall";
              step.offset[2] += z - target[2];
            }
            notes->push_back(note);
            out.push_back(a);
            out.push_back(b);
            out.push_back(c);
            break;
          }
        }
      } else {
        double z = hi[2] + below + s.wall_margin;
        a.primitive = b.primitive = "move";
        a.offset = {prev[0], near_y, std::max(z, prev[2])};
        b.offset = {target[0], far_y, std::max(z, target[2])};
        a.purpose = b.purpose = "clear the wall";
        notes->push_back("added two waypoints over the wall at z = " + std::to_string(z).substr(0, 5));
      }
      out.push_back(a);
      out.push_back(b);
      break;
    }
    out.push_back(step);
    prev = target;
  }
  return out;
}

/// How far a hand path keeps from a slab, per axis: the fingers beside the hand when open and
/// below it, plus the margin.
Vec3 HandClearance(const Gripper& g, double margin) {
  return {g.pad_half[0] + margin, HalfSpread(g, -1) + margin, g.tip_offset + g.pad_half[2] + margin};
}

/// Where a step sends the hand in scene `v`, having been at `from` (a hold stays there).
Vec3 TargetOf(const PlanStep& step, const SceneView& v, const Vec3& from) {
  return IsHold(step) ? from : Add(v.Position(step.entity), step.offset);
}

/// A detour of a plan: steps [first, last) are waypoints on the way to step `last`.
struct Detour {
  size_t first = 0;
  size_t last = 0;
};

/// Distance from `p` to the segment a-b.
double DistanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = Sub(b, a);
  const double len2 = Dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(Dot(Sub(p, a), ab) / len2, 0.0, 1.0) : 0.0;
  return Norm(Sub(p, Add(a, Scale(ab, t))));
}

/// The detours of a plan in its scene: runs of moving steps (all free or all in contact; a hold
/// ends a run) whose straight path, from where the run starts to where it ends, meets a slab
/// of the scene (within `clearance` per axis), and whose waypoints leave that straight path by
/// more than `margin`. Geometry only: no step's name or purpose is read.
std::vector<Detour> DetoursOf(const std::vector<PlanStep>& steps, const SceneView& v, const Vec3& clearance, double margin) {
  const std::vector<WorldBox> slabs = v.Slabs();
  std::vector<Detour> detours;
  if (slabs.empty()) return detours;
  std::vector<Vec3> at(steps.size() + 1);  // at[i]: where the hand is before step i
  at[0] = v.scene().gripper.init_pos;
  for (size_t i = 0; i < steps.size(); ++i) at[i + 1] = TargetOf(steps[i], v, at[i]);
  for (size_t i = 0; i < steps.size();) {
    if (IsHold(steps[i])) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < steps.size() && !IsHold(steps[j + 1]) && IsContact(steps[j + 1]) == IsContact(steps[i])) ++j;
    // how far the waypoints leave the straight path
    double off = 0;
    for (size_t k = i + 1; k <= j; ++k) off = std::max(off, DistanceToSegment(at[k], at[i], at[j + 1]));
    auto around = [&](const WorldBox& b) { return off > margin && PathMeets(at[i], at[j + 1], b, clearance); };
    if (j > i && std::any_of(slabs.begin(), slabs.end(), around)) detours.push_back({i, j});
    i = j + 1;
  }
  return detours;
}

// ---- pulling a part away from its body (geometry only) ----

constexpr double kCatchLength = 0.06;  // a finger moving this far along a pull must meet the part
constexpr double kFitStep = 0.002;     // search step of the engagement's shift along the pull
constexpr double kFitRange = 0.06;     // and its largest shift
constexpr double kFitMargin = 0.003;   // free space kept around the fingers
constexpr double kArcStep = 0.26;      // radians between waypoints along a hinge's arc (15 degrees)
constexpr double kLead = 0.01;         // a hand this far ahead of its part's centre, along the motion, pulls it

/// Where the hand is before each step of `steps` in scene `v` (at[i]), and after the last (at[n]).
std::vector<Vec3> HandPath(const std::vector<PlanStep>& steps, const SceneView& v) {
  std::vector<Vec3> at(steps.size() + 1);
  at[0] = v.scene().gripper.init_pos;
  for (size_t i = 0; i < steps.size(); ++i) at[i + 1] = TargetOf(steps[i], v, at[i]);
  return at;
}

/// A plan's first run of contact steps [first, end) and the entity the hand engaged for it: the
/// entity of the last moving step before the run, where the hand was when the run began.
struct ContactRun {
  size_t first = 0;
  size_t end = 0;
  std::string entity;
  Vec3 start{0, 0, 0};   // the hand when the run begins
  Vec3 finish{0, 0, 0};  // and when it ends
};

bool FindContactRun(const std::vector<PlanStep>& steps, const SceneView& v, ContactRun* run) {
  size_t first = 0;
  while (first < steps.size() && !IsContact(steps[first])) ++first;
  if (first == 0 || first == steps.size()) return false;
  size_t engaged = first;
  while (engaged > 0 && IsHold(steps[engaged - 1])) --engaged;
  if (engaged == 0 || steps[engaged - 1].entity.empty()) return false;
  size_t end = first;
  while (end < steps.size() && IsContact(steps[end])) ++end;
  const std::vector<Vec3> at = HandPath(steps, v);
  *run = {first, end, steps[engaged - 1].entity, at[first], at[end]};
  return true;
}

/// Is body `i` the body `part` or one under it (any body when `part` < 0)?
bool InPart(const Scene& scene, size_t i, int part) {
  if (part < 0) return true;
  for (int b = static_cast<int>(i); b >= 0; b = FindBody(scene, scene.bodies[static_cast<size_t>(b)].parent)) {
    if (b == part) return true;
  }
  return false;
}

/// The fixture nearest a free object: the body, fixed to the world (no joint on it or above it),
/// whose colliding geoms come nearest the object's point across the table, not counting geoms
/// that stay below the point (what the object rests on). Its index, or nullopt when no such
/// geom lies within kFixtureReach.
std::optional<int> NearestFixture(const SceneView& v, const std::string& object) {
  const Scene& scene = v.scene();
  const Vec3 at = v.Position(object);
  double nearest = kFixtureReach;
  std::optional<int> fixture;
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    if (v.ArticulationOf(scene.bodies[b].name).kind != Articulation::Kind::kStatic) continue;
    for (const Geom& g : scene.bodies[b].geoms) {
      if (!g.collide) continue;
      const WorldBox box = BoundingBox(v.BodyPose(static_cast<int>(b)), g);
      if (box.hi[2] <= at[2]) continue;  // under the object
      const double dx = std::max({box.lo[0] - at[0], 0.0, at[0] - box.hi[0]});
      const double dy = std::max({box.lo[1] - at[1], 0.0, at[1] - box.hi[1]});
      if (const double d = std::hypot(dx, dy); d < nearest) nearest = d, fixture = static_cast<int>(b);
    }
  }
  return fixture;
}

/// The world boxes of the colliding geoms of body `body` and every body under it; of every body
/// of the scene when `body` < 0.
std::vector<WorldBox> PartBoxes(const SceneView& v, int body) {
  const Scene& scene = v.scene();
  std::vector<WorldBox> boxes;
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    if (!InPart(scene, i, body)) continue;
    for (const Geom& g : scene.bodies[i].geoms) {
      if (g.collide) boxes.push_back(BoundingBox(v.BodyPose(static_cast<int>(i)), g));
    }
  }
  return boxes;
}

/// The direction a contact run moved its entity along the entity's articulation (unit).
Vec3 RunMotion(const ContactRun& run, const SceneView& v) {
  const Vec3 d = v.MotionDirection(run.entity);
  return Dot(Sub(run.finish, run.start), d) >= 0 ? d : Scale(d, -1);
}

/// A frame set by a horizontal-ish motion `m`: x along it, y across it in the table plane, z up.
Basis MotionFrame(const Vec3& m) {
  Basis b;
  b.x = Normalized(m);
  b.y = Normalized(Cross(Vec3{0, 0, 1}, b.x));
  b.z = Cross(b.x, b.y);
  return b;
}

/// The two fingers of the hand at `hand` with gripper command `grip` (<= 0 open, +1 closed): a box
/// per finger, its claw and pad (demogen/scene.h Gripper), as centre and half extents.
std::array<std::pair<Vec3, Vec3>, 2> Fingers(const Gripper& g, const Vec3& hand, double grip) {
  const Vec3 half{g.pad_half[0], 2 * g.pad_half[1], g.pad_half[2]};
  const double right = -g.finger_open + ClosedTravel(g, grip, false) + g.pad_half[1];
  const double left = g.finger_open - ClosedTravel(g, grip, true) - g.pad_half[1];
  return {{{Add(hand, {0, right, 0}), half}, {Add(hand, {0, left, 0}), half}}};
}

/// Do the fingers, going straight from `a` to `b` with command `grip`, come within `margin` of a box?
bool FingersMeet(const Gripper& g, const Vec3& a, const Vec3& b, double grip, const std::vector<WorldBox>& boxes,
                 double margin) {
  const auto from = Fingers(g, a, grip);
  const auto to = Fingers(g, b, grip);
  for (size_t f = 0; f < 2; ++f) {
    const Vec3 grow = Add(from[f].second, {margin, margin, margin});
    for (const WorldBox& box : boxes) {
      if (PathMeets(from[f].first, to[f].first, box, grow)) return true;
    }
  }
  return false;
}

/// Does a finger, going straight from `a` to `b` with command `grip`, pass through a box: its
/// centre crossing the box's middle plane across the box's thinnest axis, inside the box's other
/// two extents? A finger that grazes a box, or ends against it, does not.
bool FingersCross(const Gripper& g, const Vec3& a, const Vec3& b, double grip, const std::vector<WorldBox>& boxes) {
  const auto from = Fingers(g, a, grip);
  const auto to = Fingers(g, b, grip);
  for (size_t f = 0; f < 2; ++f) {
    const Vec3& p = from[f].first;
    const Vec3& q = to[f].first;
    for (const WorldBox& box : boxes) {
      size_t thin = 0;
      for (size_t k = 1; k < 3; ++k) {
        if (box.hi[k] - box.lo[k] < box.hi[thin] - box.lo[thin]) thin = k;
      }
      const double mid = (box.lo[thin] + box.hi[thin]) / 2;
      if ((p[thin] - mid) * (q[thin] - mid) >= 0) continue;
      const Vec3 x = Add(p, Scale(Sub(q, p), (mid - p[thin]) / (q[thin] - p[thin])));
      bool inside = true;
      for (size_t k = 0; k < 3 && inside; ++k) inside = k == thin || (x[k] > box.lo[k] && x[k] < box.hi[k]);
      if (inside) return true;
    }
  }
  return false;
}

/// Do the fingers, along the approach (steps [0, first) from the hand's start) to the part that
/// carries `entity`, pass through any colliding geom of the scene (FingersCross)? The last move,
/// which ends at the part, only counts when it passes through something else.
bool ApproachMeets(const std::vector<PlanStep>& steps, size_t first, const std::string& entity, const SceneView& v) {
  const int part = v.ArticulationOf(entity).body;
  std::vector<WorldBox> everything, others;
  const Scene& scene = v.scene();
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    const bool in_part = InPart(scene, b, part);
    for (const Geom& g : scene.bodies[b].geoms) {
      if (!g.collide) continue;
      everything.push_back(BoundingBox(v.BodyPose(static_cast<int>(b)), g));
      if (!in_part) others.push_back(everything.back());
    }
  }
  const std::vector<Vec3> at = HandPath(steps, v);
  size_t last = first;
  while (last > 0 && IsHold(steps[last - 1])) --last;
  for (size_t i = 0; i < first; ++i) {
    if (IsHold(steps[i])) continue;
    if (FingersCross(scene.gripper, at[i], at[i + 1], steps[i].gripper, i + 1 == last ? others : everything)) return true;
  }
  return false;
}

/// The centre of a part's volume: the volume-weighted centre of the colliding geoms of body
/// `body` and the bodies under it.
Vec3 PartCentre(const SceneView& v, int body) {
  const Scene& scene = v.scene();
  Vec3 sum{0, 0, 0};
  double total = 0;
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    if (!InPart(scene, i, body)) continue;
    for (const Geom& g : scene.bodies[i].geoms) {
      if (!g.collide) continue;
      const Vec3 h = HalfExtents(g);
      const double r = g.size[0];
      double volume = 8 * h[0] * h[1] * h[2];
      if (g.type == GeomType::kSphere) volume = 4.0 / 3 * M_PI * r * r * r;
      if (g.type == GeomType::kCylinder) volume = 2 * M_PI * r * r * g.size[1];
      if (g.type == GeomType::kCapsule) volume = 2 * M_PI * r * r * g.size[1] + 4.0 / 3 * M_PI * r * r * r;
      sum = Add(sum, Scale(Transform(v.BodyPose(static_cast<int>(i)), g.pose.pos), volume));
      total += volume;
    }
  }
  return total > 0 ? Scale(sum, 1 / total) : v.BodyPose(body).pos;
}

/// How far ahead of its part's centre, along the run's motion, the hand was as the run began:
/// positive, the hand drew the part toward itself (a pull: it hooked or held it); negative, it
/// pushed the part ahead of it.
double Lead(const ContactRun& run, const SceneView& v) {
  return Dot(Sub(run.start, PartCentre(v, v.ArticulationOf(run.entity).body)), RunMotion(run, v));
}

/// A plan that pulls `entity` (moving along `m` at it in scene `nv`) away from its body, composed
/// from a pull example: the example's approach and engagement, carried from the entity it pulled
/// to this one in the frames the two pulls set (x along the pull, y across, z up), moved along the
/// pull until the fingers fit beside the part and catch it; then the pull itself along the
/// entity's own slide or arc to the goal marker, past it as far as the example went past its own.
Expected<std::vector<PlanStep>> ComposePull(const PlanExample& ex, const ContactRun& run, const SceneView& ev,
                                            const std::string& entity, const Vec3& m, const SceneView& nv,
                                            std::vector<std::string>* notes) {
  const Gripper& g = nv.scene().gripper;
  if (std::abs(m[2]) > kParallel) return InvalidArgumentError("'" + entity + "' moves vertically here: no pull is composed for that");
  const Basis from = MotionFrame(RunMotion(run, ev));
  const Basis to = MotionFrame(m);
  const Vec3 ex_at = ev.Position(run.entity);
  const Vec3 at = nv.Position(entity);
  const std::vector<Vec3> ex_path = HandPath(ex.plan.steps, ev);
  std::vector<PlanStep> steps;
  std::vector<Vec3> points;  // where each approach step sends the hand
  for (size_t i = 0; i < run.first; ++i) {
    PlanStep s = ex.plan.steps[i];
    s.entity = entity;
    s.offset = to.ToWorld(from.ToLocal(Sub(ex_path[i + 1], ex_at)));
    steps.push_back(s);
    points.push_back(Add(at, s.offset));
  }
  // the engagement: the approach, shifted along the pull, whose fingers (after its first move)
  // pass clear of everything and end where moving along the pull catches the part
  const std::vector<WorldBox> everything = PartBoxes(nv, -1);
  const std::vector<WorldBox> part = PartBoxes(nv, nv.ArticulationOf(entity).body);
  const double grip = steps.back().gripper;
  auto fits = [&](double t) {
    const Vec3 shift = Scale(to.x, -t);
    for (size_t k = 1; k < points.size(); ++k) {
      if (IsHold(steps[k])) continue;
      if (FingersMeet(g, Add(points[k - 1], shift), Add(points[k], shift), steps[k].gripper, everything, kFitMargin)) return false;
    }
    const Vec3 p = Add(points.back(), shift);
    return FingersMeet(g, p, Add(p, Scale(to.x, kCatchLength)), grip, part, 0);
  };
  double shift = NAN;
  for (double d = 0; d <= kFitRange + 1e-9 && std::isnan(shift); d += kFitStep) {
    if (fits(d)) shift = d;
    else if (d > 0 && fits(-d)) shift = -d;
  }
  if (std::isnan(shift)) {
    return InvalidArgumentError("no place near '" + entity + "' within " + std::to_string(static_cast<int>(kFitRange * 100)) +
                                " cm along the pull where the fingers of example '" + ex.task.name +
                                "' fit beside its part and catch it");
  }
  for (PlanStep& s : steps) s.offset = Sub(s.offset, Scale(to.x, shift));
  const Vec3 p = Sub(points.back(), Scale(to.x, shift));
  if (std::abs(shift) > 1e-9) {
    notes->push_back("the engagement moved " + std::to_string(shift * 100).substr(0, 4) + " cm against the pull to fit the fingers beside the part");
  }

  // how far the example's hand went past its goal marker when its pull ended, beyond the
  // distance it kept from the entity it engaged
  double past = 0;
  if (FindSite(ev.scene(), "goal") >= 0) {
    const Vec3 d = Sub(run.finish, ev.Position("goal"));
    const Vec3 e = Sub(run.start, ex_at);
    past = std::clamp(std::hypot(d[0], d[1]) - std::hypot(e[0], e[1]), 0.0, kCatchLength * 2);
  }
  // the hand goes no farther than the joint's range, nor past the goal beyond its reach
  auto reachable = [&](const Vec3& q) {
    for (size_t k = 0; k < 3; ++k) {
      if (q[k] < g.mocap_low[k] || q[k] > g.mocap_high[k]) return false;
    }
    return true;
  };
  const PlanStep& ex_pull = ex.plan.steps[run.first];
  int ex_budget = 0;
  for (size_t i = run.first; i < run.end; ++i) ex_budget += ex.plan.steps[i].max_steps;
  const double ex_length = std::max(Norm(Sub(run.finish, run.start)), 0.01);
  auto pull_to = [&](const Vec3& target, double length, bool last) {
    PlanStep s = ex_pull;
    s.primitive = "pull";
    s.entity.clear();  // a point of the world: where the hand carries the part
    s.offset = target;
    s.tolerance = last ? 0.01 : 0.02;
    s.max_steps = std::max(25, static_cast<int>(std::ceil(ex_budget * length / ex_length)));
    s.purpose = "pull '" + entity + "' along its articulation";
    steps.push_back(s);
  };
  if (FindSite(nv.scene(), "goal") < 0) return InvalidArgumentError("the scene has no goal marker to pull '" + entity + "' to");
  const Vec3 goal = nv.Position("goal");
  const Articulation a = nv.ArticulationOf(entity);
  const Pose& f = nv.BodyPose(a.body);
  const Joint& j = *a.joint;
  if (j.type == JointType::kSlide) {
    const double travel = Dot(Sub(goal, at), to.x);
    if (travel <= 0) return InvalidArgumentError("the goal marker is not along the pull of '" + entity + "'");
    double length = travel + past;
    if (j.limited) {
      // the slide's room left in the pull's direction
      const double room = Dot(Rotate(f.quat, j.axis), to.x) >= 0 ? j.upper - j.initial : j.initial - j.lower;
      length = std::min(length, std::max(travel, room));
    }
    while (length - kFitStep > travel && !reachable(Add(p, Scale(to.x, length)))) length -= kFitStep;
    past = length - travel;
    pull_to(Add(p, Scale(to.x, length)), length, true);
    notes->push_back("pulled along the slide " + std::to_string(travel * 100).substr(0, 4) + " cm to the goal marker and " +
                     std::to_string(past * 100).substr(0, 4) + " cm past it");
  } else {
    const Vec3 axis = Normalized(Rotate(f.quat, j.axis));
    const Vec3 anchor = Transform(f, j.anchor);
    const double sign = Dot(Cross(axis, Sub(at, anchor)), to.x) >= 0 ? 1 : -1;  // the turn that moves the entity along the pull
    double limit = M_PI;
    if (j.limited) limit = std::min(limit, sign > 0 ? j.upper - j.initial : j.initial - j.lower);
    auto turned = [&](const Vec3& q, double angle) { return Add(anchor, Rotate(AxisAngle(axis, sign * angle), Sub(q, anchor))); };
    double best = 0, nearest = Norm(Sub(at, goal));
    for (double angle = 0; angle <= limit; angle += M_PI / 180) {
      const double d = Norm(Sub(turned(at, angle), goal));
      if (d < nearest) nearest = d, best = angle;
    }
    if (best <= 0) return InvalidArgumentError("turning '" + entity + "' along the pull brings it no nearer the goal marker");
    const Vec3 r = Sub(p, anchor);
    const double radius = std::max(Norm(Sub(r, Scale(axis, Dot(r, axis)))), 0.05);
    double end = std::max(best, std::min(best + past / radius, limit));
    while (end - M_PI / 180 > best && !reachable(turned(p, end))) end -= M_PI / 180;
    past = (end - best) * radius;
    const int n = std::max(1, static_cast<int>(std::ceil(end / kArcStep)));
    int clamped = 0;
    for (int k = 1; k <= n; ++k) {
      Vec3 q = turned(p, end * k / n);
      if (!reachable(q)) {
        for (size_t a = 0; a < 3; ++a) q[a] = std::clamp(q[a], g.mocap_low[a], g.mocap_high[a]);
        ++clamped;
      }
      pull_to(q, radius * end / n, k == n);
    }
    if (clamped > 0) notes->push_back(std::to_string(clamped) + " waypoint(s) of the arc beyond the hand's reach held on its edge");
    notes->push_back("pulled along the arc " + std::to_string(static_cast<int>(std::lround(best * 180 / M_PI))) +
                     " degrees to the goal marker and " + std::to_string(past * 100).substr(0, 4) + " cm past it, in " +
                     std::to_string(n) + " steps");
  }
  return steps;
}

/// How far a box of centre `c` and half extents `h` overlaps `b` along each axis (negative: apart).
Vec3 BoxOverlap(const Vec3& c, const Vec3& h, const WorldBox& b) {
  Vec3 e;
  for (size_t k = 0; k < 3; ++k) e[k] = std::min(c[k] + h[k], b.hi[k]) - std::max(c[k] - h[k], b.lo[k]);
  return e;
}

/// How many fingers of the hand at `hand` with command `grip` touch the part `part` (its world
/// boxes: a finger's box overlaps one by 2 mm on every axis); `which` gets the last that does
/// (0 right, 1 left, as Fingers).
int FingersTouching(const Gripper& g, const Vec3& hand, double grip, const std::vector<WorldBox>& part, int* which) {
  constexpr double kTouch = 0.002;  // overlap that counts as touching
  const auto fingers = Fingers(g, hand, grip);
  int count = 0;
  for (size_t f = 0; f < 2; ++f) {
    const bool touches = std::any_of(part.begin(), part.end(), [&](const WorldBox& b) {
      const Vec3 e = BoxOverlap(fingers[f].first, fingers[f].second, b);
      return e[0] >= kTouch && e[1] >= kTouch && e[2] >= kTouch;
    });
    if (touches) *which = static_cast<int>(f), ++count;
  }
  return count;
}

/// The largest area (m^2, in the table plane) by which a finger of the hand at `hand` with
/// command `grip` overlaps a box of `part`, among those its box meets in height.
double FingerOverlap(const Gripper& g, const Vec3& hand, double grip, const std::vector<WorldBox>& part) {
  double best = 0;
  for (const auto& [c, h] : Fingers(g, hand, grip)) {
    for (const WorldBox& b : part) {
      const Vec3 e = BoxOverlap(c, h, b);
      if (e[2] >= 0 && e[0] > 0 && e[1] > 0) best = std::max(best, e[0] * e[1]);
    }
  }
  return best;
}

Candidate Adapt(const PlanExample& ex, const Target& target, const SceneView& nv, const Lexicon& lex,
                const PlannerSettings& settings) {
  Candidate c;
  c.example = &ex;
  TaskWords ew = WordsOf(ex.task, lex);
  auto refuse = [&](std::string why) {
    c.refusal = std::move(why);
    return c;
  };
  if (ew.object != target.object && !ew.objects.count(target.object)) {
    return refuse("it is about the " + ew.object + ", not the " + target.object);
  }
  bool antonym = false;
  if (ew.action == target.action) {
    c.score += 4;
  } else if (lex.AreAntonyms(ew.action, target.action)) {
    c.score += 2;
    antonym = true;
    c.notes.push_back("'" + target.action + "' is the opposite of '" + ew.action + "': the motion along the articulation is mirrored");
  } else {
    return refuse("its action '" + ew.action + "' is neither '" + target.action + "' nor its opposite");
  }
  c.score += ContextScore(target.context, ew.context, lex, &c.notes);

  // entities keep their names: the new scene must have each entity the example's plan uses
  SceneView ev(ex.scene);
  const bool ex_slab = !ev.Slabs().empty();
  const Vec3 clearance = HandClearance(nv.scene().gripper, settings.wall_margin);
  const std::vector<Detour> detours = DetoursOf(ex.plan.steps, ev, clearance, settings.wall_margin);
  std::vector<bool> waypoint(ex.plan.steps.size(), false);  // on a detour of the example
  for (const Detour& d : detours) std::fill(waypoint.begin() + static_cast<long>(d.first), waypoint.begin() + static_cast<long>(d.last), true);
  // a detour's waypoint may be relative to the obstacle itself, which this scene may lack: such a
  // detour can only be dropped (below, where the straight path is clear)
  auto unplaceable = [&](size_t i) {
    const PlanStep& s = ex.plan.steps[i];
    return waypoint[i] && !s.entity.empty() && !nv.Has(s.entity);
  };
  for (size_t i = 0; i < ex.plan.steps.size(); ++i) {
    const PlanStep& s = ex.plan.steps[i];
    if (!s.entity.empty() && !unplaceable(i) && !nv.Has(s.entity)) return refuse("the scene has no '" + s.entity + "'");
  }

  // the plan's first entity that moves the given way, if any: its free object (for goal-direction
  // frames) and its articulated part (steps relative to a fixed point, the goal marker, are
  // carried in that articulation's frame at the point)
  auto first_entity = [&](Articulation::Kind kind) {
    for (size_t i = 0; i < ex.plan.steps.size(); ++i) {
      const PlanStep& s = ex.plan.steps[i];
      if (!s.entity.empty() && !unplaceable(i) && ev.ArticulationOf(s.entity).kind == kind) return s.entity;
    }
    return std::string();
  };
  const std::string object = first_entity(Articulation::Kind::kFree);
  const std::string joint_entity = first_entity(Articulation::Kind::kJoint);

  // another axis of motion costs (a button pressed from the front is not one pressed from above)
  for (size_t i = 0; i < ex.plan.steps.size(); ++i) {
    const PlanStep& s = ex.plan.steps[i];
    if (s.entity.empty() || unplaceable(i) || ev.ArticulationOf(s.entity).kind != Articulation::Kind::kJoint) continue;
    Vec3 a = ev.MotionDirection(s.entity), b = nv.MotionDirection(s.entity);
    if (std::abs(Dot(a, b)) <= kParallel) {
      c.score -= kOtherAxisPenalty;
      c.notes.push_back("'" + s.entity + "' moves along " + Format(b) + " here, " + Format(a) + " in the example: offsets turned with its articulation");
    }
    break;
  }

  // offsets in the frame of each entity's articulation
  std::vector<PlanStep> adapted;
  std::vector<bool> carried(ex.plan.steps.size(), false);  // moved into this scene's frames
  for (size_t i = 0; i < ex.plan.steps.size(); ++i) {
    const PlanStep& s = ex.plan.steps[i];
    PlanStep n = s;
    if (unplaceable(i)) {
      adapted.push_back(n);  // dropped below, its detour being unplaceable here
      continue;
    }
    if (s.entity.empty() && !object.empty() && joint_entity.empty()) {
      // a point of the world the example dragged its object to, whatever its goal: carried from
      // where the object stood when the plan began, in the frame of the fixture nearest it (the
      // structure the point was chosen by), else in the object's goal frame (rule 9)
      FrameMap f;
      const std::optional<int> from = NearestFixture(ev, object), to = NearestFixture(nv, object);
      const bool fixtures = from && to;
      f.from = fixtures ? ev.BodyPose(*from).quat : GoalFrame(ev, object);
      f.to = fixtures ? nv.BodyPose(*to).quat : GoalFrame(nv, object);
      n.offset = Add(nv.Position(object), f.Apply(Sub(s.offset, ev.Position(object))));
      c.notes.push_back("step " + std::to_string(i + 1) + " goes to a point of the example's world: carried from where '" + object +
                        "' stood, in the frame of " +
                        (fixtures ? "the fixture '" + nv.scene().bodies[static_cast<size_t>(*to)].name + "' beside it" : std::string("its goal direction")));
      carried[i] = true;
      adapted.push_back(n);
      continue;
    }
    if (!s.entity.empty()) {
      carried[i] = true;
      FrameMap f;
      Articulation a = ev.ArticulationOf(s.entity);
      if (a.kind == Articulation::Kind::kJoint) {
        Articulation b = nv.ArticulationOf(n.entity);
        if (b.kind != Articulation::Kind::kJoint) return refuse("'" + n.entity + "' is not articulated here as in the example");
        f.from = ev.BodyPose(a.body).quat;
        f.to = nv.BodyPose(b.body).quat;
        if (antonym) {
          f.mirror = true;
          f.motion = nv.MotionDirection(n.entity);
        }
      } else if (!joint_entity.empty() && nv.ArticulationOf(joint_entity).kind == Articulation::Kind::kJoint) {
        // a fixed point where the articulated part is brought: the offset in the frame the
        // articulation sets there; an antonym turns or slides the other way
        Basis from = ArticulationBasis(ev, ev.ArticulationOf(joint_entity), ev.Position(s.entity));
        Basis to = ArticulationBasis(nv, nv.ArticulationOf(joint_entity), nv.Position(s.entity));
        Vec3 local = from.ToLocal(s.offset);
        if (antonym) (to.hinge ? local[1] : local[2]) = -(to.hinge ? local[1] : local[2]);
        n.offset = to.ToWorld(local);
        adapted.push_back(n);
        continue;
      } else if (!object.empty()) {
        f.from = GoalFrame(ev, object);
        f.to = GoalFrame(nv, object);
      }
      n.offset = f.Apply(s.offset);
    }
    adapted.push_back(n);
  }

  // a free object the example dragged with one finger on it (the hand ahead of the object's
  // centre along its first move in contact: only the finger's friction drew the object after
  // it): the hand does not turn with the object's goal frame (its fingers always open along the
  // world's y), so where the turned hand's fingers would overlap the object by less than half as
  // much as the example's finger did, it moves so that a finger lands where the turned contact is
  // (the finger nearer the turned hand; the same finger on a tie). The shift applies to every
  // step carried in that frame. A push (the hand behind the object) meets the object whatever
  // touches it, and a turned hand that still overlaps it as much drags it: both are left as they are.
  if (ContactRun touch; !object.empty() && joint_entity.empty() && FindContactRun(ex.plan.steps, ev, &touch) &&
                        ev.ArticulationOf(touch.entity).kind == Articulation::Kind::kFree &&
                        nv.ArticulationOf(touch.entity).kind == Articulation::Kind::kFree) {
    const Gripper& g = ev.scene().gripper;
    const double grip = ex.plan.steps[touch.first].gripper;
    const int ex_body = ev.ArticulationOf(touch.entity).body;
    const std::vector<WorldBox> ex_part = PartBoxes(ev, ex_body);
    const Vec3 first_move = Sub(HandPath(ex.plan.steps, ev)[touch.first + 1], touch.start);
    const Vec3 flat{first_move[0], first_move[1], 0};
    const bool drag = Norm(flat) > 1e-6 && Dot(Sub(touch.start, PartCentre(ev, ex_body)), Normalized(flat)) > kLead;
    int k = -1;
    const bool one = drag && FingersTouching(g, touch.start, grip, ex_part, &k) == 1;
    const Vec3 turned_at = HandPath(adapted, nv)[touch.first];
    const std::vector<WorldBox> part = PartBoxes(nv, nv.ArticulationOf(touch.entity).body);
    if (one && FingerOverlap(nv.scene().gripper, turned_at, grip, part) < 0.5 * FingerOverlap(g, touch.start, grip, ex_part)) {
      const Quat from = GoalFrame(ev, object), to = GoalFrame(nv, object);
      const auto fingers = Fingers(g, touch.start, grip);
      auto finger = [&](int f) { return Sub(fingers[static_cast<size_t>(f)].first, touch.start); };
      const Vec3 turned = Rotate(to, Rotate(Conjugate(from), finger(k)));
      Vec3 shift = Sub(turned, finger(k));
      if (const Vec3 other = Sub(turned, finger(1 - k)); Norm(other) + 1e-9 < Norm(shift)) shift = other;
      shift[2] = 0;
      for (size_t i = 0; i < adapted.size(); ++i) {
        if (carried[i]) adapted[i].offset = Add(adapted[i].offset, shift);
      }
      c.notes.push_back("the example touched '" + touch.entity + "' with one finger on it, which the turned hand would barely touch; it moves " +
                        Format(shift) + " for a finger to land where the turned contact is");
    }
  }

  // an antonym of a push (the example's hand behind its part's centre, Lead) whose mirrored
  // approach passes the fingers through the scene's geometry where the example's own approach
  // went clear: the hand would have to be inside the part (no hand gets behind a closed
  // drawer's front). Refused here; a pull is composed instead (PlanByAnalogy, ComposePull)
  ContactRun run;
  if (antonym && FindContactRun(ex.plan.steps, ev, &run) && ev.ArticulationOf(run.entity).kind == Articulation::Kind::kJoint &&
      nv.ArticulationOf(run.entity).kind == Articulation::Kind::kJoint && Lead(run, ev) < -kLead &&
      !ApproachMeets(ex.plan.steps, run.first, run.entity, ev) && ApproachMeets(adapted, run.first, run.entity, nv)) {
    const double sign = Dot(RunMotion(run, ev), ev.MotionDirection(run.entity)) >= 0 ? 1 : -1;
    c.pull_entity = run.entity;
    c.pull_motion = Scale(nv.MotionDirection(run.entity), -sign);
    return refuse("mirrored, its approach to '" + run.entity + "' runs the fingers into the scene where the example's went clear");
  }

  // a detour of the example whose straight path meets no slab here is dropped: the hand goes
  // straight to where the detour led
  std::vector<PlanStep> steps;
  const std::vector<WorldBox> slabs = nv.Slabs();
  Vec3 at = nv.scene().gripper.init_pos;
  for (size_t i = 0; i < adapted.size();) {
    auto d = std::find_if(detours.begin(), detours.end(), [&](const Detour& x) { return x.first == i; });
    if (d != detours.end()) {
      const Vec3 end = TargetOf(adapted[d->last], nv, at);
      const bool blocked = std::any_of(slabs.begin(), slabs.end(), [&](const WorldBox& b) { return PathMeets(at, end, b, clearance); });
      if (!blocked) {
        c.notes.push_back("dropped " + std::to_string(d->last - d->first) + " waypoint(s) before '" + adapted[d->last].purpose +
                          "': the example went around an obstacle, the straight path is clear here");
        i = d->last;
        continue;
      }
      for (size_t k = d->first; k < d->last; ++k) {
        if (unplaceable(k)) return refuse("the scene has no '" + adapted[k].entity + "' for a waypoint around an obstacle in the way");
      }
    }
    at = TargetOf(adapted[i], nv, at);
    steps.push_back(adapted[i]);
    ++i;
  }
  if (!slabs.empty() && !ex_slab) steps = ClearWalls(steps, nv, settings, &c.notes);
  c.plan.steps = std::move(steps);
  return c;
}

/// A free move on the way to another step (an approach: "move" or "descend", not the plan's
/// last step) whose target lies beyond the hand's reach by more than the reach margin (which
/// CheckReachable would refuse) is pulled onto the edge of the reach along each axis it
/// exceeds: the hand lines up from as far as it can. Targets of contact steps, of presses and
/// of the last step are where the task happens and are never moved; nor is a target within
/// the margin, so every plan accepted without this rule is unchanged by it.
void PullApproachesIntoReach(MotionPlan* plan, const SceneView& v, const PlannerSettings& s,
                             std::vector<std::string>* notes) {
  const Gripper& g = v.scene().gripper;
  for (size_t i = 0; i + 1 < plan->steps.size(); ++i) {
    PlanStep& step = plan->steps[i];
    if (step.primitive != "move" && step.primitive != "descend") continue;
    if (!IsFinite(step.offset)) continue;
    const Vec3 at = v.Position(step.entity);
    const Vec3 t = Add(at, step.offset);
    Vec3 pulled = t;
    bool beyond = false;
    for (size_t k = 0; k < 3; ++k) {
      if (t[k] >= g.mocap_low[k] - s.reach_margin && t[k] <= g.mocap_high[k] + s.reach_margin) continue;
      beyond = true;
      pulled[k] = std::clamp(t[k], g.mocap_low[k], g.mocap_high[k]);
    }
    if (!beyond) continue;
    step.offset = Sub(pulled, at);
    notes->push_back("pulled the approach '" + step.purpose + "' from " + Format(t) + " into the hand's reach at " + Format(pulled));
  }
}

// ---- carrying a free object over what stands in its way (geometry only) ----

/// Does the plan's hand close its fingers on the entity of `run` before it moves it, and keep
/// them closed as it does (a grasp and carry, not a push)?
bool Grips(const std::vector<PlanStep>& steps, const ContactRun& run) {
  bool closed = false;
  for (size_t i = run.first; i > 0 && IsHold(steps[i - 1]); --i) closed = closed || steps[i - 1].gripper > 0;
  return closed && steps[run.first].gripper > 0;
}

/// A colliding geom of a scene as a world box, and its name.
struct Obstacle {
  WorldBox box;
  std::string name;
};

/// The colliding geoms of every body outside part `body`.
std::vector<Obstacle> ObstaclesTo(const SceneView& v, int body) {
  const Scene& scene = v.scene();
  std::vector<Obstacle> out;
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    if (InPart(scene, i, body)) continue;
    for (const Geom& g : scene.bodies[i].geoms) {
      if (!g.collide) continue;
      const WorldBox box = BoundingBox(v.BodyPose(static_cast<int>(i)), g);
      out.push_back({box, g.name.empty() ? scene.bodies[i].name : g.name});
    }
  }
  return out;
}

/// A carry to the goal for an action no example has, composed from an example whose hand closed
/// its fingers on a free object and moved it in contact (rule 10): that example adapted to this
/// scene as for its own action; where the straight carry brings the object (its boxes, as held
/// when the carry began) within kGapClearance of another body's geometry, the carry instead
/// lifts the object straight up until its bottom clears the highest geom in that way by the wall
/// margin, goes over the carry's end at that height and comes straight down to it. Each leg must
/// keep the object and the closed fingers clear of every geom; a way that does not is refused.
/// Of the examples about the target's object that grasp it, the one with the best adapted score
/// gives the carry; *why collects each other example's reason, and the chosen one's when its
/// carry cannot be made.
std::optional<std::vector<PlanStep>> ComposeCarry(const Target& target, const std::vector<PlanExample>& examples, const SceneView& nv,
                                                  const Lexicon& lex, const PlannerSettings& settings, std::string* head,
                                                  std::vector<std::string>* notes, std::string* why) {
  struct Carry {
    const PlanExample* ex;
    Candidate c;
    ContactRun run;
  };
  std::optional<Carry> best;
  for (const PlanExample& ex : examples) {
    const TaskWords ew = WordsOf(ex.task, lex);
    if (ew.object != target.object && !ew.objects.count(target.object)) continue;
    SceneView ev(ex.scene);
    ContactRun run;
    auto no = [&](const std::string& reason) { *why += "\n  " + ex.task.name + ": " + reason; };
    if (!FindContactRun(ex.plan.steps, ev, &run) || ev.ArticulationOf(run.entity).kind != Articulation::Kind::kFree) {
      no("its hand moves no free object in contact");
      continue;
    }
    if (!Grips(ex.plan.steps, run)) {
      no("its fingers do not close on '" + run.entity + "' before it moves it (no grasp to carry with)");
      continue;
    }
    if (!nv.Has(run.entity) || nv.ArticulationOf(run.entity).kind != Articulation::Kind::kFree) {
      no("'" + run.entity + "' is no free object here");
      continue;
    }
    Candidate c = Adapt(ex, Target{ew.action, target.object, target.context}, nv, lex, settings);
    ContactRun here;
    if (!c.refusal.empty()) {
      no("its carry does not apply here: " + c.refusal);
      continue;
    }
    if (!FindContactRun(c.plan.steps, nv, &here) || here.entity != run.entity || !Grips(c.plan.steps, here)) {
      no("adapted to this scene, its plan no longer grasps '" + run.entity + "' before moving it");
      continue;
    }
    if (!best || c.score > best->c.score) best = Carry{&ex, std::move(c), here};
  }
  if (!best) return std::nullopt;

  const std::vector<PlanStep>& steps = best->c.plan.steps;
  const ContactRun& run = best->run;
  const std::vector<Vec3> at = HandPath(steps, nv);
  const Gripper& g = nv.scene().gripper;
  const int body = nv.ArticulationOf(run.entity).body;
  WorldBox held = {{1e9, 1e9, 1e9}, {-1e9, -1e9, -1e9}};
  for (const WorldBox& b : PartBoxes(nv, body)) {
    for (size_t k = 0; k < 3; ++k) held.lo[k] = std::min(held.lo[k], b.lo[k]), held.hi[k] = std::max(held.hi[k], b.hi[k]);
  }
  const Vec3 grasp = at[run.first], end = at[run.end];
  const std::string& name = best->ex->task.name;
  if (int k = -1; FingersTouching(g, grasp, steps[run.first].gripper, PartBoxes(nv, body), &k) < 2) {
    *why += "\n  " + name + ": its fingers close where they do not hold '" + run.entity + "' (not both on it)";
    return std::nullopt;
  }
  const Vec3 half = Scale(Sub(held.hi, held.lo), 0.5);
  const Vec3 hold = Sub(Scale(Add(held.lo, held.hi), 0.5), grasp);  // the object's centre from the hand
  const double drop = grasp[2] - held.lo[2];                          // the hand above the object's bottom
  const std::vector<Obstacle> obstacles = ObstaclesTo(nv, body);
  const Vec3 grow = Add(half, {kGapClearance, kGapClearance, kGapClearance});
  const double grip = steps[run.first].gripper;
  // the geoms a hand leg a -> b brings the held object (or, with fingers, the closed fingers)
  // near, leaving out what the object rests on at either end (geoms whose top is below its bottom)
  auto met = [&](const Vec3& a, const Vec3& b, bool fingers) {
    std::vector<const Obstacle*> out;
    const double floor = std::min(a[2], b[2]) - drop + 0.001;
    for (const Obstacle& o : obstacles) {
      if (o.box.hi[2] <= floor) continue;
      if (PathMeets(Add(a, hold), Add(b, hold), o.box, grow) || (fingers && FingersMeet(g, a, b, grip, {o.box}, kGapClearance))) {
        out.push_back(&o);
      }
    }
    return out;
  };
  std::vector<const Obstacle*> in_way;
  for (size_t i = run.first; i < run.end; ++i) {
    for (const Obstacle* o : met(at[i], at[i + 1], false)) in_way.push_back(o);
  }
  *head = "composed from few-shot example '" + name + "' (\"" + best->ex->task.instruction + "\"): no example about the " +
          target.object + " does '" + target.action + "'; the example's approach to '" + run.entity + "', its grasp (the fingers close on it " +
          "before the hand moves it) and its carry, adapted to this scene";
  notes->insert(notes->end(), best->c.notes.begin(), best->c.notes.end());
  notes->push_back("no example opens its fingers on an object it carries: the plan ends holding '" + run.entity + "' there");
  if (in_way.empty()) {
    notes->push_back("the straight carry is clear of the scene's geometry");
    return steps;
  }
  const Obstacle* top = *std::max_element(in_way.begin(), in_way.end(), [](const Obstacle* a, const Obstacle* b) {
    return a->box.hi[2] < b->box.hi[2];
  });
  const double z = top->box.hi[2] + settings.wall_margin + drop;
  const Vec3 lift{grasp[0], grasp[1], z}, over{end[0], end[1], z};
  for (const auto& [a, b, leg] : {std::tuple{grasp, lift, "up"}, std::tuple{lift, over, "across"}, std::tuple{over, end, "down"}}) {
    if (const auto hit = met(a, b, true); !hit.empty()) {
      *why += "\n  " + name + ": carried over '" + top->name + "', the way " + leg + " meets '" + hit[0]->name + "'";
      return std::nullopt;
    }
  }
  const PlanStep& last = steps[run.end - 1];
  PlanStep up = steps[run.first];
  up.primitive = "pull";
  up.entity = "";
  up.offset = lift;
  up.max_steps = kWaypointSteps;
  up.purpose = "lift '" + run.entity + "' clear of '" + top->name + "'";
  PlanStep across = up;
  across.entity = last.entity;
  across.offset = Sub(over, nv.Position(last.entity));
  across.purpose = "carry '" + run.entity + "' over where it goes";
  PlanStep down = last;
  down.max_steps = std::max(last.max_steps, kWaypointSteps);
  std::vector<PlanStep> out(steps.begin(), steps.begin() + static_cast<long>(run.first));
  out.insert(out.end(), {up, across, down});
  out.insert(out.end(), steps.begin() + static_cast<long>(run.end), steps.end());
  notes->push_back("the straight carry meets '" + top->name + "' (its top at z " + std::to_string(top->box.hi[2]).substr(0, 5) +
                   "): the object is lifted " + std::to_string(settings.wall_margin * 100).substr(0, 3) +
                   " cm clear of it, carried over and lowered");
  return out;
}

/// Every step's target must be finite and within the hand's reach at plan time.
Status CheckReachable(const MotionPlan& plan, const SceneView& v, const PlannerSettings& s) {
  const Gripper& g = v.scene().gripper;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const PlanStep& step = plan.steps[i];
    const PlanPrimitive* p = FindPlanPrimitive(step.primitive);
    if (p == nullptr) return InvalidArgumentError("step " + std::to_string(i) + ": unknown primitive '" + step.primitive + "'");
    if (!IsFinite(step.offset)) return InvalidArgumentError("step " + std::to_string(i) + ": the offset is not finite");
    if (p->motion == PlanMotion::kHold) continue;
    Vec3 t = Add(v.Position(step.entity), step.offset);
    for (size_t k = 0; k < 3; ++k) {
      if (t[k] < g.mocap_low[k] - s.reach_margin || t[k] > g.mocap_high[k] + s.reach_margin) {
        static const char* kAxes = "xyz";
        return InvalidArgumentError("unreachable plan: step " + std::to_string(i) + " (" + step.primitive + " to " +
                                    (step.entity.empty() ? std::string("world") : step.entity) + " + " + Format(step.offset) +
                                    ") targets " + Format(t) + ", outside the hand's reach on " + kAxes[k] + " [" +
                                    std::to_string(g.mocap_low[k]).substr(0, 6) + ", " +
                                    std::to_string(g.mocap_high[k]).substr(0, 6) + "]");
      }
    }
  }
  return OkStatus();
}

}  // namespace

Expected<MotionPlan> PlanByAnalogy(const ExpandedPrompt& prompt, const Scene& scene,
                                   const std::vector<PlanExample>& examples, const Lexicon& lexicon,
                                   const PlannerSettings& settings) {
  Target target;
  if (const TaskWords* tw = prompt.task.empty() ? nullptr : lexicon.Find(prompt.task)) {
    // the sentence was matched to a known task: plan for that task's words, so every phrasing
    // of it gets the same plan
    target.action = tw->action;
    target.object = tw->object;
    target.context.assign(tw->context.begin(), tw->context.end());
  } else {
    target.action = prompt.actions.empty() ? "" : prompt.actions[0];
    target.object = prompt.objects.empty() ? "" : prompt.objects[0];
    target.context = prompt.context;
  }
  if (target.action.empty() || target.object.empty()) {
    return InvalidArgumentError("the prompt \"" + prompt.instruction + "\" names no " +
                                (target.object.empty() ? "object" : "action") + " to plan for; expand it first");
  }
  if (examples.empty()) {
    return InvalidArgumentError("no few-shot examples to plan from; the host must call Learn with the few-shot tasks first");
  }

  SceneView nv(scene);
  std::vector<Candidate> candidates;
  for (const PlanExample& ex : examples) candidates.push_back(Adapt(ex, target, nv, lexicon, settings));
  const Candidate* best = nullptr;
  for (const Candidate& c : candidates) {
    if (c.refusal.empty() && (best == nullptr || c.score > best->score)) best = &c;
  }
  MotionPlan composed;
  std::vector<std::string> compose_notes;
  std::string compose_head, compose_why;
  if (best == nullptr) {
    // a pull no example about the object makes: the approach and engagement of an example that
    // pulls some part away from its body, the motion along this part's own articulation
    struct Hook {
      double lead;
      const PlanExample* ex;
      ContactRun run;
    };
    std::vector<Hook> hooks;  // examples whose hand pulled a part, the clearest first
    for (const PlanExample& ex : examples) {
      SceneView ev(ex.scene);
      ContactRun run;
      if (!FindContactRun(ex.plan.steps, ev, &run) || ev.ArticulationOf(run.entity).kind != Articulation::Kind::kJoint) continue;
      const double lead = Lead(run, ev);
      if (lead > kLead) hooks.push_back({lead, &ex, run});
    }
    std::stable_sort(hooks.begin(), hooks.end(), [](const Hook& a, const Hook& b) { return a.lead > b.lead; });
    for (const Candidate& c : candidates) {
      if (c.pull_entity.empty() || !composed.steps.empty()) continue;
      for (const auto& [lead, ex, run] : hooks) {
        SceneView ev(ex->scene);
        std::vector<std::string> notes;
        auto steps = ComposePull(*ex, run, ev, c.pull_entity, c.pull_motion, nv, &notes);
        if (!steps.ok()) {
          compose_why += "\n  " + ex->task.name + " (pulls '" + run.entity + "'): " + steps.status().message();
          continue;
        }
        composed.steps = std::move(*steps);
        compose_head = "composed from few-shot example '" + ex->task.name + "' (\"" + ex->task.instruction +
                       "\"): no example about the " + target.object + " moves '" + c.pull_entity + "' this way ('" +
                       c.example->task.name + "' pushes it the other way, from a side this scene fills); the approach and "
                       "engagement of '" + ex->task.name + "' (its hand, as it began to move '" + run.entity + "', was " +
                       std::to_string(lead * 100).substr(0, 3) +
                       " cm ahead of its part's centre: it drew the part after it), carried in the frames the two motions set";
        compose_notes.insert(compose_notes.end(), notes.begin(), notes.end());
        break;
      }
    }
  }
  std::string carry_why;
  if (best == nullptr && composed.steps.empty()) {
    // an action no example has on a free object: a carry to the goal (rule 10)
    std::string head;
    std::vector<std::string> notes;
    if (auto steps = ComposeCarry(target, examples, nv, lexicon, settings, &head, &notes, &carry_why)) {
      composed.steps = std::move(*steps);
      compose_head = std::move(head);
      compose_notes = std::move(notes);
    }
  }
  if (best == nullptr && composed.steps.empty()) {
    std::string why;
    for (const Candidate& c : candidates) {
      if (c.refusal.find("it is about") == 0) continue;
      why += "\n  " + c.example->task.name + ": " + c.refusal;
    }
    std::string known;
    for (const PlanExample& ex : examples) known += (known.empty() ? "" : ", ") + ex.task.name;
    return InvalidArgumentError("no few-shot example applies to '" + target.action + " the " + target.object + "' in scene '" +
                                scene.name + "'" + (why.empty() ? " (none is about the " + target.object + ")" : ":" + why) +
                                (compose_why.empty() ? "" : "\n  and no pull could be composed:" + compose_why) +
                                (carry_why.empty() ? "" : "\n  and no carry could be composed:" + carry_why) +
                                "\n  examples: " + known);
  }
  MotionPlan plan = best != nullptr ? best->plan : composed;
  std::vector<std::string> notes = best != nullptr ? best->notes : compose_notes;
  PullApproachesIntoReach(&plan, nv, settings, &notes);
  plan.task = prompt.task.empty() ? prompt.instruction : prompt.task;
  std::string rationale = best == nullptr ? compose_head
                                          : "adapted from few-shot example '" + best->example->task.name + "' (\"" +
                                                best->example->task.instruction + "\", score " +
                                                std::to_string(best->score).substr(0, 4) + ")";
  for (const std::string& n : notes) rationale += "; " + n;
  plan.rationale = rationale;
  DEMOGEN_RETURN_IF_ERROR(CheckReachable(plan, nv, settings));
  return plan;
}

}  // namespace demogen::expander_fewshot
