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

namespace {

using namespace demogen;
using Clock = std::chrono::steady_clock;
constexpr double kMetaWorldPython = 450.0;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// the expert's actions for `steps` steps (episodes back to back, seeds 0, 1, ...), untimed
Expected<std::vector<std::vector<double>>> ExpertActions(Simulator& sim, const core::tasks::TaskDefinition& task,
                                                         int steps) {
  DEMOGEN_ASSIGN_OR_RETURN(auto env, core::tasks::TaskEnv::Create(sim, task));
  core::tasks::Expert expert(task);
  std::vector<std::vector<double>> actions;
  uint64_t seed = 0;
  DEMOGEN_ASSIGN_OR_RETURN(auto obs, env.Reset(seed));
  for (int t = 0; t < steps; ++t) {
    if (env.steps() >= task.horizon) {
      DEMOGEN_ASSIGN_OR_RETURN(obs, env.Reset(++seed));
    }
    DEMOGEN_ASSIGN_OR_RETURN(auto action, expert.Act(obs));
    DEMOGEN_ASSIGN_OR_RETURN(auto step, env.Step(action));
    obs = std::move(step.observation);
    actions.push_back(std::move(action));
  }
  return actions;
}

// env-steps/s of TaskEnv::Step replaying `actions` (the expert's time is not counted)
Expected<double> EnvStepsPerSecond(Simulator& sim, const core::tasks::TaskDefinition& task,
                                   const std::vector<std::vector<double>>& actions, std::vector<Vec3>* mocaps) {
  DEMOGEN_ASSIGN_OR_RETURN(auto env, core::tasks::TaskEnv::Create(sim, task));
  uint64_t seed = 0;
  DEMOGEN_RETURN_IF_ERROR(env.Reset(seed).status());
  double stepping = 0;
  for (const auto& action : actions) {
    if (env.steps() >= task.horizon) DEMOGEN_RETURN_IF_ERROR(env.Reset(++seed).status());
    auto start = Clock::now();
    DEMOGEN_RETURN_IF_ERROR(env.Step(action).status());
    stepping += Seconds(start, Clock::now());
    if (mocaps) mocaps->push_back(env.mocap());
  }
  return actions.size() / stepping;
}

// mj_step x5 per env-step on the MJCF of the same scene, the mocap and the finger servos
// following the recorded run
Expected<double> RawStepsPerSecond(const Scene& scene, const std::vector<Vec3>& mocaps,
                                   const std::vector<std::vector<double>>& actions) {
  DEMOGEN_ASSIGN_OR_RETURN(mujoco::ModelPtr model, mujoco::CompileScene(scene, mujoco::MjcfOptions{}));
  mujoco::DataPtr data(mj_makeData(model.get()));
  mj_resetData(model.get(), data.get());
  const int right = mj_name2id(model.get(), mjOBJ_ACTUATOR, mujoco::GripperNames::kRightJoint);
  const int left = mj_name2id(model.get(), mjOBJ_ACTUATOR, mujoco::GripperNames::kLeftJoint);
  auto start = Clock::now();
  for (size_t t = 0; t < mocaps.size(); ++t) {
    for (int i = 0; i < 3; ++i) data->mocap_pos[i] = mocaps[t][i];
    if (right >= 0 && left >= 0 && t < actions.size()) {
      data->ctrl[right] = actions[t][3];
      data->ctrl[left] = -actions[t][3];
    }
    for (int s = 0; s < scene.physics.substeps; ++s) mj_step(model.get(), data.get());
  }
  return mocaps.size() / Seconds(start, Clock::now());
}

Expected<double> FramesPerSecond(Simulator& sim, const core::tasks::TaskDefinition& task, int size, int frames) {
  DEMOGEN_ASSIGN_OR_RETURN(auto env, core::tasks::TaskEnv::Create(sim, task));
  DEMOGEN_ASSIGN_OR_RETURN(auto obs, env.Reset(0));
  Camera camera;
  camera.width = camera.height = size;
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

  std::printf("env-steps/s (TaskEnv::Step replaying expert actions, %d steps per task; 1 env-step = 5 substeps)\n\n", steps);
  std::printf("%-22s %12s", "task", "raw mj_step");
  for (const auto* b : backends) std::printf(" %18s %8s", b->name.c_str(), "vs raw");
  std::printf("\n");
  std::map<std::string, double> sum_rate;
  double sum_raw = 0;
  for (const std::string& name : tasks) {
    auto task = suite->Find(name);
    if (!task.ok()) {
      std::fprintf(stderr, "%s\n", task.status().ToString().c_str());
      return 1;
    }
    std::vector<double> rates;
    std::vector<Vec3> mocaps;
    auto actions = ExpertActions(*sims.front(), **task, steps);
    if (!actions.ok()) {
      std::fprintf(stderr, "%s\n", actions.status().ToString().c_str());
      return 1;
    }
    for (size_t i = 0; i < sims.size(); ++i) {
      bool mujoco_backend = backends[i]->name.find("mujoco") != std::string::npos;
      auto r = EnvStepsPerSecond(*sims[i], **task, *actions, mujoco_backend && mocaps.empty() ? &mocaps : nullptr);
      if (!r.ok()) {
        std::fprintf(stderr, "%s: %s\n", backends[i]->name.c_str(), r.status().ToString().c_str());
        return 1;
      }
      rates.push_back(*r);
      sum_rate[backends[i]->name] += *r;
    }
    if (mocaps.empty()) {
      // no MuJoCo backend: follow a fixed path for the raw loop
      for (int t = 0; t < steps; ++t) mocaps.push_back({0.1 * std::sin(0.01 * t), 0.6, 0.15});
    }
    auto raw = RawStepsPerSecond((*task)->BuildScene(), mocaps, *actions);
    if (!raw.ok()) {
      std::fprintf(stderr, "raw: %s\n", raw.status().ToString().c_str());
      return 1;
    }
    sum_raw += *raw;
    std::printf("%-22s %12.0f", name.c_str(), *raw);
    for (double r : rates) std::printf(" %18.0f %7.0f%%", r, 100.0 * r / *raw);
    std::printf("\n");
  }
  const double n = static_cast<double>(tasks.size());
  std::printf("%-22s %12.0f", "mean", sum_raw / n);
  for (const auto* b : backends) {
    std::printf(" %18.0f %7.0f%%", sum_rate[b->name] / n, 100.0 * sum_rate[b->name] / sum_raw);
  }
  std::printf("\n\nagainst MetaWorld v2 in Python (~%.0f env-steps/s, one core):", kMetaWorldPython);
  for (const auto* b : backends) std::printf("  %s %.0fx", b->name.c_str(), sum_rate[b->name] / n / kMetaWorldPython);
  std::printf("   (target >= 20x; engine overhead target <= 15%% over raw MuJoCo)\n");

  std::printf("\nframes/s (Render after each step, fast CPU settings, task %s)\n\n", tasks.front().c_str());
  auto task = suite->Find(tasks.front());
  for (size_t i = 0; i < sims.size(); ++i) {
    for (int size : {128, 512}) {
      auto fps = FramesPerSecond(*sims[i], **task, size, frames);
      if (!fps.ok()) {
        std::printf("%-20s %3dx%-3d  %s\n", backends[i]->name.c_str(), size, size, fps.status().ToString().c_str());
        continue;
      }
      std::printf("%-20s %3dx%-3d  %7.1f frames/s  (%5.1f ms/frame)\n", backends[i]->name.c_str(), size, size, *fps,
                  1000.0 / *fps);
    }
  }
  std::printf("\nanchor: MuJoCo 2.2.2 + OSMesa with the same fast settings, 6-9 ms at 128x128 and 12-14 ms at "
              "512x512 (performance-and-ecosystem.md A3)\n");
  return 0;
}
