// Few-shot plans cut from the executed trajectory of a task's own scripted expert.
#include "demogen/core/tasks/plan_derivation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "demogen/core/tasks/expert.h"
#include "demogen/kinematics.h"

namespace demogen::core::tasks {
namespace {

constexpr double kMovedBody = 0.01;     // a body whose points moved less over the run was not manipulated
constexpr double kMovedInStep = 0.005;  // a segment that moved the manipulated body this much was in contact
constexpr double kFirstMove = 0.002;    // the manipulated body has begun to move
constexpr double kGripDeadband = 0.2;   // |command| below this is neither open nor closed
constexpr double kSettled = 0.001;      // finger opening change per step below which the fingers have settled
constexpr int kMinHold = 5, kMaxHold = 30;
constexpr double kMinTolerance = 0.01, kMaxTolerance = 0.03;
constexpr double kAcrossTableMargin = 0.05;  // x and y targets stay this far inside the mocap box: other
                                             // layouts move the entity they are relative to
constexpr double kAimReached = 0.05;    // an aim the hand came this near was a place to go
constexpr double kToleranceSlack = 0.005;

constexpr double kProbe = 0.05;       // how far the goal, the object or the hand are moved to ask what an aim reads
constexpr double kFollows = 1e-3;     // an aim that moves less than this when they move does not read them

struct Sample {
  int phase = 0;
  double grip = 0;  // the gripper command of the step that led here
  Vec3 aim{0, 0, 0};  // where the expert's phase aimed the hand at that step
  bool fixed_aim = false;         // the aim reads neither the goal, the object nor the hand's place on the table
  bool phase_reads_goal = false;  // with the goal elsewhere the expert would be in another phase
  Readout readout;  // after the step
};

// an observation with the goal, the object or the hand moved across the table
std::vector<double> Probed(const std::vector<double>& obs, size_t at) {
  std::vector<double> moved = obs;
  moved[at] += kProbe;
  moved[at + 1] += kProbe;
  return moved;
}

// would the expert's phase aim the hand at the same point were the goal, the object or the hand
// elsewhere on the table? The observation is changed, not the scene, and the phase is kept: its
// target expression either reads them or it does not (a hand's height may be read: "stay at
// this height")
Expected<bool> AimIsFixed(const Expert& expert, const std::vector<double>& obs, int phase, const Vec3& aim) {
  for (size_t at : {ObservationLayout::kGoal, ObservationLayout::kObject, ObservationLayout::kHand}) {
    DEMOGEN_ASSIGN_OR_RETURN(Vec3 other, expert.Target(Probed(obs, at), phase));
    if (Norm(Sub(other, aim)) > kFollows) return false;
  }
  return true;
}

int GripSign(double g) { return g > kGripDeadband ? 1 : (g < -kGripDeadband ? -1 : 0); }

double Opening(const Readout& r) { return Norm(Sub(r.right_tip, r.left_tip)); }

// is `body` the body `ancestor` or under it through jointless bodies only?
bool RidesOn(const Scene& scene, int body, int ancestor) {
  for (int b = body; b >= 0; b = FindBody(scene, scene.bodies[static_cast<size_t>(b)].parent)) {
    if (b == ancestor) return true;
    if (!scene.bodies[static_cast<size_t>(b)].joints.empty()) return false;
  }
  return false;
}

// world points that move with jointed body `body`: its sites and geom centres, and those of
// the jointless bodies under it
std::vector<Vec3> PointsOf(const Scene& scene, const Readout& r, int body) {
  std::vector<Vec3> pts;
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    if (!RidesOn(scene, static_cast<int>(b), body)) continue;
    for (const Geom& g : scene.bodies[b].geoms) pts.push_back(Transform(r.bodies[b], g.pose.pos));
    pts.push_back(r.bodies[b].pos);
  }
  for (size_t s = 0; s < scene.sites.size(); ++s) {
    if (RidesOn(scene, FindBody(scene, scene.sites[s].body), body)) pts.push_back(r.sites[s]);
  }
  return pts;
}

// does the segment [begin, end) end at a point of the world whatever the goal and the object? Its
// aims are fixed throughout, and it ends near its aim or where the expert changes phase by a
// test that does not read the goal (a run that ends at success ends where the goal is)
bool FixedPoint(const std::vector<Sample>& run, size_t begin, size_t end, bool aimed) {
  for (size_t i = begin; i < end; ++i) {
    if (!run[i].fixed_aim) return false;
  }
  return aimed || (end < run.size() && !run[end].phase_reads_goal);
}

double Moved(const Scene& scene, const Readout& a, const Readout& b, int body) {
  std::vector<Vec3> pa = PointsOf(scene, a, body), pb = PointsOf(scene, b, body);
  double m = 0;
  for (size_t i = 0; i < pa.size() && i < pb.size(); ++i) m = std::max(m, Norm(Sub(pa[i], pb[i])));
  return m;
}

// world position of a site or body origin in a readout ("" = the world origin)
Vec3 EntityAt(const Scene& scene, const Readout& r, const std::string& entity) {
  int s = FindSite(scene, entity);
  if (s >= 0) return r.sites[static_cast<size_t>(s)];
  int b = FindBody(scene, entity);
  return b >= 0 ? r.bodies[static_cast<size_t>(b)].pos : Vec3{0, 0, 0};
}

bool FreeBody(const Body& b) { return b.joints.size() == 1 && b.joints[0].type == JointType::kFree; }

// a body that moves about the table rather than along one joint: a free joint, or several (a
// plate on two slides)
bool Loose(const Body& b) { return !b.joints.empty() && !(b.joints.size() == 1 && b.joints[0].type != JointType::kFree); }

std::string Fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

Expected<MotionPlan> DeriveExamplePlan(TaskEnv& env, uint64_t seed, const DerivationSettings& settings) {
  const TaskDefinition& task = env.task();
  const Scene& scene = env.scene();
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> obs, env.Reset(seed));
  DEMOGEN_ASSIGN_OR_RETURN(Readout start, env.simulator().Read());
  Expert expert(task);
  std::vector<Sample> run;
  bool success = false;
  int after = 0;          // steps run since the first success
  size_t succeeded = 0;   // the run index of the first success
  for (int t = 0; t < task.horizon && after < settings.after_success; ++t) {
    DEMOGEN_ASSIGN_OR_RETURN(int phase, expert.Phase(obs));
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> action, expert.Act(obs));
    DEMOGEN_ASSIGN_OR_RETURN(Vec3 aim, expert.Target(obs));
    DEMOGEN_ASSIGN_OR_RETURN(bool fixed_aim, AimIsFixed(expert, obs, phase, aim));
    DEMOGEN_ASSIGN_OR_RETURN(int goal_elsewhere, expert.Phase(Probed(obs, ObservationLayout::kGoal)));
    DEMOGEN_ASSIGN_OR_RETURN(StepResult r, env.Step(action));
    DEMOGEN_ASSIGN_OR_RETURN(Readout readout, env.simulator().Read());
    obs = std::move(r.observation);
    if (success) ++after;
    if (!success && r.success) succeeded = run.size();
    success = success || r.success;
    run.push_back({phase, action[3], aim, fixed_aim, goal_elsewhere != phase, std::move(readout)});
  }
  if (!success) {
    return FailedPreconditionError("the scripted expert of '" + task.info.name + "' (" + task.source_file +
                                   ") does not accomplish it at the example layout (seed " + std::to_string(seed) +
                                   ") within its horizon of " + std::to_string(task.horizon) +
                                   " steps, so no few-shot plan can be derived from it; fix the expert or choose "
                                   "another example seed");
  }

  // the manipulated body: the jointed body whose points moved most
  int body = -1;
  double most = kMovedBody;
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    if (scene.bodies[b].joints.empty()) continue;
    double m = Moved(scene, start, run.back().readout, static_cast<int>(b));
    if (m > most) most = m, body = static_cast<int>(b);
  }
  // contact moves go to a point relative to the goal marker when the manipulated body moved
  // toward it (a free object to its goal, a drawer to where the marker shows it open), else
  // relative to the body itself
  const std::string marker = FindSite(scene, task.goal_site) >= 0 ? task.goal_site : "";
  bool toward_marker = false;
  if (body >= 0 && !marker.empty()) {
    auto nearest = [&](const Readout& r) {
      double d = 1e9;
      Vec3 g = EntityAt(scene, r, marker);
      for (const Vec3& p : PointsOf(scene, r, body)) d = std::min(d, Norm(Sub(p, g)));
      return d;
    };
    toward_marker = nearest(run.back().readout) < nearest(start) - kMovedBody;
  }

  // the entity: the manipulated body's site nearest to the hand when it first moved
  std::string entity = marker;
  if (body >= 0) {
    size_t first = run.size() - 1;
    for (size_t i = 0; i < run.size(); ++i) {
      if (Moved(scene, start, run[i].readout, body) > kFirstMove) {
        first = i;
        break;
      }
    }
    const Vec3 hand = run[first].readout.hand;
    entity = scene.bodies[static_cast<size_t>(body)].name;  // its origin when it carries no site
    double nearest = 1e9;
    for (size_t s = 0; s < scene.sites.size(); ++s) {
      if (!RidesOn(scene, FindBody(scene, scene.sites[s].body), body)) continue;
      double d = Norm(Sub(hand, run[first].readout.sites[s]));
      if (d < nearest) nearest = d, entity = scene.sites[s].name;
    }
  }

  // segments: one expert phase and one gripper sign each
  struct Segment {
    size_t begin, end;  // run indices [begin, end)
  };
  std::vector<Segment> segments;
  // a segment that did not move the manipulated body
  auto free_move = [&](const Segment& g) {
    const Readout& first = g.begin == 0 ? start : run[g.begin - 1].readout;
    return !(body >= 0 && Moved(scene, first, run[g.end - 1].readout, body) > kMovedInStep);
  };
  for (size_t i = 0; i < run.size(); ++i) {
    bool cut = i == 0 || run[i].phase != run[i - 1].phase || GripSign(run[i].grip) != GripSign(run[i - 1].grip);
    if (cut) segments.push_back({i, i + 1});
    else segments.back().end = i + 1;
  }
  std::vector<Segment> merged;
  for (const Segment& s : segments) {
    if (!merged.empty() && static_cast<int>(s.end - s.begin) < settings.min_segment) merged.back().end = s.end;
    else merged.push_back(s);
  }
  if (merged.size() > 1 && static_cast<int>(merged.front().end - merged.front().begin) < settings.min_segment) {
    merged[1].begin = merged.front().begin;
    merged.erase(merged.begin());
  }

  // a segment whose hand path bends by more than path_tolerance is cut at the farthest point
  // from its chord (Douglas-Peucker), so each step's straight line follows what the hand did
  std::vector<Segment> pieces;
  std::function<void(size_t, size_t)> split = [&](size_t b, size_t e) {
    const Vec3 from = b == 0 ? start.hand : run[b - 1].readout.hand, to = run[e - 1].readout.hand;
    const Vec3 chord = Sub(to, from);
    const double len = Norm(chord);
    double worst = 0;
    size_t at = b;
    for (size_t i = b; i + 1 < e; ++i) {
      Vec3 d = Sub(run[i].readout.hand, from);
      double along = len > 1e-9 ? std::clamp(Dot(d, chord) / (len * len), 0.0, 1.0) : 0.0;
      double off = Norm(Sub(d, Scale(chord, along)));
      if (off > worst) worst = off, at = i;
    }
    if (worst > settings.path_tolerance && static_cast<int>(at + 1 - b) >= settings.min_segment &&
        static_cast<int>(e - at - 1) >= settings.min_segment) {
      split(b, at + 1);
      split(at + 1, e);
    } else {
      pieces.push_back({b, e});
    }
  };
  for (const Segment& m : merged) split(m.begin, m.end);
  merged = std::move(pieces);
  // what the expert did once the task was done and the body let go of (a retreat) is not part
  // of it; a push past the edge of success, into where the body settles, is
  if (settings.trim_after_success) {
    while (merged.size() > 1 && merged.back().begin > succeeded && free_move(merged.back())) merged.pop_back();
  }

  MotionPlan plan;
  plan.task = task.info.name;
  int previous_sign = GripSign(-1);  // the hand starts open
  for (size_t k = 0; k < merged.size(); ++k) {
    const Segment& seg = merged[k];
    const Readout& before = seg.begin == 0 ? start : run[seg.begin - 1].readout;
    const Readout& last_readout = run[seg.end - 1].readout;
    double grip = 0;
    for (size_t i = seg.begin; i < seg.end; ++i) grip += run[i].grip;
    grip = std::clamp(grip / static_cast<double>(seg.end - seg.begin), -1.0, 1.0);
    const int sign = GripSign(grip);
    const bool contact = !free_move(seg);
    const bool changes = sign != 0 && sign != previous_sign;
    // the fingers' closing or opening, held for as long as they took to settle in the run: before
    // a segment in contact, after a free move (which runs with the fingers as they were)
    auto hold = [&]() {
      int settle = kMinHold;
      for (size_t i = seg.begin + 1; i < seg.end && settle < kMaxHold; ++i, ++settle) {
        if (std::abs(Opening(run[i].readout) - Opening(run[i - 1].readout)) < kSettled &&
            static_cast<int>(i - seg.begin) >= kMinHold) {
          break;
        }
      }
      PlanStep h;
      h.primitive = sign > 0 ? "grip" : "release";
      h.entity = entity;
      h.gripper = sign > 0 ? 1 : -1;
      h.max_steps = settle;
      h.purpose = std::string(sign > 0 ? "close" : "open") + " the fingers (expert phase " +
                  std::to_string(run[seg.begin].phase) + ")";
      return h;
    };
    if (changes && contact) plan.steps.push_back(hold());
    PlanStep step;
    step.entity = contact && toward_marker ? marker : entity;
    // the target: where the expert aimed the hand at the segment's last step when the hand got
    // near it (the step then ends as near it as the expert's hand was), else where the hand was
    // (an aim far beyond, "climb toward z = 1", gives a direction, not a place)
    const Vec3 aim = run[seg.end - 1].aim;
    const bool aimed = Norm(Sub(aim, last_readout.hand)) < kAimReached;
    const Vec3 hand_end = aimed ? aim : last_readout.hand;
    const Vec3 travel = Sub(hand_end, before.hand);
    if (contact) step.primitive = FreeBody(scene.bodies[static_cast<size_t>(body)]) ? "slide" : "push";
    else if (-travel[2] > 0.5 * Norm(travel) && Norm(travel) > 0.01) step.primitive = "descend";
    else step.primitive = "move";
    // a free object dragged to a point the expert fixed whatever the goal and the object (a
    // waypoint of the table, not of the task's layout) is dragged to that point of the world
    if (contact && Loose(scene.bodies[static_cast<size_t>(body)]) && FixedPoint(run, seg.begin, seg.end, aimed)) {
      step.entity = "";
    }
    step.offset = Sub(hand_end, EntityAt(scene, before, step.entity));
    // a target the hand can be sent to: inside the mocap box where the plan's check puts it (the
    // entity where the run started, plus the offset)
    const Vec3 at_start = EntityAt(scene, start, step.entity);
    for (size_t a = 0; a < 3; ++a) {
      const double margin = a < 2 ? kAcrossTableMargin : 0.0;
      step.offset[a] = std::clamp(at_start[a] + step.offset[a], scene.gripper.mocap_low[a] + margin,
                                  scene.gripper.mocap_high[a] - margin) - at_start[a];
    }
    step.gripper = changes && !contact ? (previous_sign > 0 ? 1.0 : -1.0) : grip;
    step.gain = task.expert.phases[static_cast<size_t>(run[seg.begin].phase)].gain;
    const bool last = k + 1 == merged.size();
    double late = seg.end - seg.begin >= 3 ? Norm(Sub(last_readout.hand, run[seg.end - 3].readout.hand)) : 0.01;
    step.tolerance = aimed ? std::max(kMinTolerance, Norm(Sub(last_readout.hand, aim)) + kToleranceSlack)
                           : std::clamp(late, kMinTolerance, kMaxTolerance);
    if (last) step.tolerance = kMinTolerance;
    step.max_steps = static_cast<int>(std::ceil(settings.budget_factor * static_cast<double>(seg.end - seg.begin))) +
                     settings.budget_slack;
    step.purpose = step.primitive + (contact ? " " + scene.bodies[static_cast<size_t>(body)].name : "") +
                   " (expert phase " + std::to_string(run[seg.begin].phase) + ", steps " + std::to_string(seg.begin + 1) +
                   "-" + std::to_string(seg.end) + ")";
    plan.steps.push_back(step);
    // a free move into another free move changes the fingers on the way; a hold stops the hand
    // only where the next segment needs them set (it is in contact) or where the plan ends
    const bool next_free = !last && free_move(merged[k + 1]);
    if (changes && !contact && !(settings.fingers_on_the_way && next_free)) plan.steps.push_back(hold());
    if (sign != 0) previous_sign = sign;
  }
  plan.rationale = "derived from the scripted expert of '" + task.info.name + "' at the layout of seed " +
                   std::to_string(seed) + ": " + std::to_string(run.size() - static_cast<size_t>(after)) + " steps to success (and " + std::to_string(after) + " after), " +
                   (body >= 0 ? "manipulating '" + scene.bodies[static_cast<size_t>(body)].name + "' (moved " +
                                    Fmt(most) + " m), entity '" + entity + "'"
                              : "nothing manipulated, relative to '" + (marker.empty() ? "the world" : marker) + "'");
  return plan;
}

}  // namespace demogen::core::tasks
