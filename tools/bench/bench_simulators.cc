// bench-simulators: env-steps/s and frames/s of every simulator backend on real task scenes,
// measured side by side in one run, next to raw MuJoCo on the very same generated MJCF and
// MetaWorld's Python figure.
//
//   bench-simulators [--tasks reach,door-open,...] [--steps N] [--frames N]
//
// Each env-step is TaskEnv::Step (action scale, mocap clipping, 5 substeps, the 39-D
// observation and the success predicate) replaying actions the scripted expert chose in an
// untimed first pass; the
// raw figure is mj_step x5 on the MJCF the MuJoCo backend generates for the same scene, with
// the mocap moving the same way. Anchors: MetaWorld v2 in Python, ~450 env-steps/s on one core
// (Metaworld issue #469); target >= 20x that, and the engine's overhead <= 15% over raw MuJoCo.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "demogen/core/host.h"
#include "demogen/core/logging.h"
#include "demogen/core/paths.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/mujoco/mjcf_builder.h"
#include "demogen/mujoco/state.h"

namespace {

using namespace demogen;
using Clock = std::chrono::steady_clock;
constexpr double kMetaWorldPython = 450.0;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// One episode of the expert from seed 0 (untimed): its actions, the controls TaskEnv sent for
// them, and the simulator's state right after Reset, so every timed loop below follows the
// very same trajectory from the very same state.
struct Recording {
  std::vector<std::vector<double>> actions;
  std::vector<Control> controls;
  SimState start;
};

Expected<Recording> Record(Simulator& sim, const core::tasks::TaskDefinition& task) {
  DEMOGEN_ASSIGN_OR_RETURN(auto env, core::tasks::TaskEnv::Create(sim, task));
  core::tasks::Expert expert(task);
  Recording rec;
  DEMOGEN_ASSIGN_OR_RETURN(auto obs, env.Reset(0));
  DEMOGEN_ASSIGN_OR_RETURN(rec.start, sim.SaveState());
  for (int t = 0; t < task.horizon; ++t) {
    DEMOGEN_ASSIGN_OR_RETURN(auto action, expert.Act(obs));
    DEMOGEN_ASSIGN_OR_RETURN(auto step, env.Step(action));
    obs = std::move(step.observation);
    rec.controls.push_back({env.mocap(), std::clamp(action[3], -1.0, 1.0)});
    rec.actions.push_back(std::move(action));
  }
  return rec;
}

struct Rates {
  double env = 0;   // TaskEnv::Step: the whole engine
  double step = 0;  // Simulator::Step alone, through the host's guard
};

// `repeats` replays of the recorded episode, timing only the stepping
Expected<Rates> Replay(Simulator& sim, const core::tasks::TaskDefinition& task, const Recording& rec, int repeats) {
  DEMOGEN_ASSIGN_OR_RETURN(auto env, core::tasks::TaskEnv::Create(sim, task));
  Rates rates;
  double env_time = 0, step_time = 0;
  for (int r = 0; r < repeats; ++r) {
    DEMOGEN_RETURN_IF_ERROR(env.Reset(0).status());
    auto start = Clock::now();
    for (const auto& action : rec.actions) DEMOGEN_RETURN_IF_ERROR(env.Step(action).status());
    env_time += Seconds(start, Clock::now());
    DEMOGEN_RETURN_IF_ERROR(env.Reset(0).status());
    start = Clock::now();
    for (const Control& c : rec.controls) DEMOGEN_RETURN_IF_ERROR(sim.Step(c));
    step_time += Seconds(start, Clock::now());
  }
  const double n = static_cast<double>(rec.actions.size()) * repeats;
  return Rates{n / env_time, n / step_time};
}

// mj_step x5 per env-step on the MJCF the MuJoCo backend generates, from the MuJoCo
// backend's own saved start state, with the recorded mocap targets and finger servos
Expected<double> RawStepsPerSecond(const Scene& scene, const Recording& rec, int repeats) {
  DEMOGEN_ASSIGN_OR_RETURN(mujoco::ModelPtr model, mujoco::CompileScene(scene, mujoco::MjcfOptions{}));
  mujoco::DataPtr data(mj_makeData(model.get()));
  const int right = mj_name2id(model.get(), mjOBJ_ACTUATOR, mujoco::GripperNames::kRightJoint);
  const int left = mj_name2id(model.get(), mjOBJ_ACTUATOR, mujoco::GripperNames::kLeftJoint);
  if (right < 0 || left < 0) return InternalError("the generated MJCF has no finger actuators");
  double total = 0;
  for (int r = 0; r < repeats; ++r) {
    DEMOGEN_RETURN_IF_ERROR(mujoco::RestoreMujocoState(rec.start, model.get(), data.get()));
    auto start = Clock::now();
    for (const Control& c : rec.controls) {
      for (int i = 0; i < 3; ++i) data->mocap_pos[i] = c.mocap[i];
      data->ctrl[right] = c.grip;
      data->ctrl[left] = -c.grip;
      for (int s = 0; s < scene.physics.substeps; ++s) mj_step(model.get(), data.get());
    }
    total += Seconds(start, Clock::now());
  }
  return rec.controls.size() * repeats / total;
}

Expected<double> FramesPerSecond(Simulator& sim, const core::tasks::TaskDefinition& task, int size, bool high_quality,
                                 int frames) {
  DEMOGEN_ASSIGN_OR_RETURN(auto env, core::tasks::TaskEnv::Create(sim, task));
  DEMOGEN_ASSIGN_OR_RETURN(auto obs, env.Reset(0));
  Camera camera;
  camera.width = camera.height = size;
  camera.high_quality = high_quality;
  DEMOGEN_RETURN_IF_ERROR(sim.Render(camera).status());  // context and buffers
  auto start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    DEMOGEN_RETURN_IF_ERROR(env.Step({0.3, 0.2, 0.0, 0.0}).status());
    DEMOGEN_RETURN_IF_ERROR(sim.Render(camera).status());
  }
  return frames / Seconds(start, Clock::now());
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> tasks = {"reach", "push", "door-open", "drawer-open", "button-press-topdown", "window-open"};
  int steps = 4000, frames = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--tasks")) tasks = Split(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--steps")) steps = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
  }
  core::InitLogging("warn");
  auto suite = core::tasks::TaskSuite::Load((std::filesystem::path(core::ConfigsDir()) / "tasks").string());
  if (!suite.ok()) {
    std::fprintf(stderr, "%s\n", suite.status().ToString().c_str());
    return 1;
  }
  core::PluginRegistry registry;
  registry.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({}));
  registry.LoadAll();
  auto backends = registry.List("simulator");
  if (backends.empty()) {
    std::fprintf(stderr, "no simulator plugins found\n");
    return 1;
  }
  std::vector<std::shared_ptr<Simulator>> sims;
  for (const auto* b : backends) {
    auto sim = core::CreatePlugin<Simulator>(registry, *b, Config(), std::make_shared<core::PluginHost>(b->name, "", ""));
    if (!sim.ok()) {
      std::fprintf(stderr, "%s\n", sim.status().ToString().c_str());
      return 1;
    }
    sims.push_back(*sim);
  }

  const int repeats = std::max(1, steps / 500);
  std::printf("env-steps/s: %d replays of one 500-step expert episode per task, every loop from the same\n"
              "saved state; env = TaskEnv::Step (the whole engine), step = Simulator::Step alone\n\n",
              repeats);
  std::printf("%-22s %11s", "task", "raw mj_step");
  for (const auto* b : backends) std::printf(" | %-16s %7s %7s %6s", b->name.c_str(), "env", "step", "env/raw");
  std::printf("\n");
  std::map<std::string, Rates> sum;
  double sum_raw = 0;
  int mujoco_index = -1;
  for (size_t i = 0; i < backends.size(); ++i) {
    if (backends[i]->name == "simulator-mujoco") mujoco_index = static_cast<int>(i);
  }
  if (mujoco_index < 0) {
    std::fprintf(stderr, "the raw comparison needs the simulator-mujoco plugin\n");
    return 1;
  }
  for (const std::string& name : tasks) {
    auto task = suite->Find(name);
    if (!task.ok()) {
      std::fprintf(stderr, "%s\n", task.status().ToString().c_str());
      return 1;
    }
    auto mujoco_rec = Record(*sims[mujoco_index], **task);
    if (!mujoco_rec.ok()) {
      std::fprintf(stderr, "%s\n", mujoco_rec.status().ToString().c_str());
      return 1;
    }
    auto raw = RawStepsPerSecond((*task)->BuildScene(), *mujoco_rec, repeats);
    if (!raw.ok()) {
      std::fprintf(stderr, "raw: %s\n", raw.status().ToString().c_str());
      return 1;
    }
    sum_raw += *raw;
    std::printf("%-22s %11.0f", name.c_str(), *raw);
    for (size_t i = 0; i < sims.size(); ++i) {
      auto rec = static_cast<int>(i) == mujoco_index ? mujoco_rec : Record(*sims[i], **task);
      auto rates = rec.ok() ? Replay(*sims[i], **task, *rec, repeats) : Expected<Rates>(rec.status());
      if (!rates.ok()) {
        std::fprintf(stderr, "\n%s: %s\n", backends[i]->name.c_str(), rates.status().ToString().c_str());
        return 1;
      }
      sum[backends[i]->name].env += rates->env;
      sum[backends[i]->name].step += rates->step;
      std::printf(" | %-16s %7.0f %7.0f %5.0f%%", "", rates->env, rates->step, 100.0 * rates->env / *raw);
    }
    std::printf("\n");
  }
  const double n = static_cast<double>(tasks.size());
  std::printf("%-22s %11.0f", "mean", sum_raw / n);
  for (const auto* b : backends) {
    std::printf(" | %-16s %7.0f %7.0f %5.0f%%", "", sum[b->name].env / n, sum[b->name].step / n,
                100.0 * sum[b->name].env / sum_raw);
  }
  std::printf("\n\nengine overhead over raw MuJoCo (simulator-mujoco, TaskEnv vs raw): %.0f%%   (target <= 15%%)\n",
              100.0 * (sum_raw / sum["simulator-mujoco"].env - 1.0));
  std::printf("against MetaWorld v2 in Python (~%.0f env-steps/s, one core):", kMetaWorldPython);
  for (const auto* b : backends) std::printf("  %s %.0fx", b->name.c_str(), sum[b->name].env / n / kMetaWorldPython);
  std::printf("   (target >= 20x)\n");

  std::printf("\nframes/s (Render after each step, task %s; fast CPU settings, and high_quality: shadows and "
              "multisampling)\n\n", tasks.front().c_str());
  auto task = suite->Find(tasks.front());
  for (size_t i = 0; i < sims.size(); ++i) {
    for (int size : {128, 512}) {
      double fast = 0;
      for (bool hq : {false, true}) {
        auto fps = FramesPerSecond(*sims[i], **task, size, hq, frames);
        if (!fps.ok()) {
          std::printf("%-20s %3dx%-3d %-4s  %s\n", backends[i]->name.c_str(), size, size, hq ? "hq" : "fast",
                      fps.status().ToString().c_str());
          continue;
        }
        if (!hq) fast = *fps;
        std::printf("%-20s %3dx%-3d %-4s  %7.1f frames/s  (%5.1f ms/frame)", backends[i]->name.c_str(), size, size,
                    hq ? "hq" : "fast", *fps, 1000.0 / *fps);
        if (hq && fast > 0) std::printf("  %.1fx the fast frame's time", fast / *fps);
        std::printf("\n");
      }
    }
  }
  std::printf("\nanchor: MuJoCo 2.2.2 + OSMesa with the same fast settings, 6-9 ms at 128x128 and 12-14 ms at "
              "512x512 (performance-and-ecosystem.md A3)\n");
  return 0;
}
