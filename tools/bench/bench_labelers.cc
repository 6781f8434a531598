// bench-labelers: labelling throughput (frames/s) of every learned dynamics labeler on the same
// real video, side by side in one run, against the anchor of the video's own rate (80 frames/s
// of control) and the generator's output rate.
//
//   bench-labelers [--task door-open] [--frames 500] [--size 128]
//
// Each labeler is trained briefly (a few optimiser steps: throughput does not depend on what it
// learned) on two expert episodes of the task rendered by simulator-mujoco at the paper
// authors' camera, then labels one expert video of --frames frames; the time of Label alone is
// measured, after one untimed call that warms caches. One torch thread, as the jobs run.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "demogen/core/host.h"
#include "demogen/core/paths.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/dynamics_labeler.h"

namespace {

using namespace demogen;
using Clock = std::chrono::steady_clock;

class QuietMonitor final : public TrainingMonitor {
 public:
  void Report(int64_t, int64_t, const Metrics&) override {}
  bool StopRequested() const override { return false; }
};

// one expert episode of `steps` steps with a frame per state, rendered through `camera`
Expected<Episode> Record(core::tasks::TaskEnv& env, uint64_t seed, int steps, const Camera& camera) {
  core::tasks::Expert expert(env.task());
  Episode e;
  e.task = env.task().info;
  e.seed = seed;
  e.provenance = "expert";
  e.video.fps = 80;
  e.video.camera = camera;
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> obs, env.Reset(seed));
  for (int t = 0; t < steps; ++t) {
    DEMOGEN_ASSIGN_OR_RETURN(Image frame, env.simulator().Render(camera));
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> action, expert.Act(obs));
    e.states.push_back(obs);
    e.video.frames.push_back(std::move(frame));
    e.actions.push_back(action);
    e.rewards.push_back(0);
    e.successes.push_back(0);
    DEMOGEN_ASSIGN_OR_RETURN(core::tasks::StepResult step, env.Step(action));
    obs = std::move(step.observation);
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  std::string task_name = "door-open";
  int frames = 500, size = 128;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--task")) task_name = argv[i + 1];
    else if (!std::strcmp(argv[i], "--frames")) frames = std::max(20, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--size")) size = std::max(32, std::atoi(argv[i + 1]));
    else return std::fprintf(stderr, "usage: bench-labelers [--task door-open] [--frames 500] [--size 128]\n"), 2;
  }
  auto suite = core::tasks::TaskSuite::Load((std::filesystem::path(core::ConfigsDir()) / "tasks").string());
  if (!suite.ok()) return std::fprintf(stderr, "%s\n", suite.status().ToString().c_str()), 1;
  auto task = suite->Find(task_name);
  if (!task.ok()) return std::fprintf(stderr, "%s\n", task.status().ToString().c_str()), 1;
  core::PluginRegistry registry;
  registry.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({}));
  registry.LoadAll();
  auto mujoco = registry.Find("simulator", "simulator-mujoco");
  if (!mujoco.ok()) return std::fprintf(stderr, "%s\n", mujoco.status().ToString().c_str()), 1;
  auto sim = core::CreatePlugin<Simulator>(registry, **mujoco, Config(), std::make_shared<core::PluginHost>("sim", "", ""));
  if (!sim.ok()) return std::fprintf(stderr, "%s\n", sim.status().ToString().c_str()), 1;
  auto env = core::tasks::TaskEnv::Create(**sim, **task);
  if (!env.ok()) return std::fprintf(stderr, "%s\n", env.status().ToString().c_str()), 1;

  Camera camera;
  camera.width = camera.height = size;
  const auto render_start = Clock::now();
  EpisodeList train;
  for (uint64_t seed : {0, 1}) {
    auto e = Record(*env, seed, 60, camera);
    if (!e.ok()) return std::fprintf(stderr, "%s\n", e.status().ToString().c_str()), 1;
    train.push_back(std::move(*e));
  }
  auto video = Record(*env, 7, frames, camera);
  if (!video.ok()) return std::fprintf(stderr, "%s\n", video.status().ToString().c_str()), 1;
  const double render_s = std::chrono::duration<double>(Clock::now() - render_start).count();
  const double generator_fps = (60.0 * 2 + frames) / render_s;

  std::printf("bench-labelers: Label on one %d-frame %dx%d expert video of %s (simulator-mujoco, the paper authors' "
              "camera), one torch thread\n\n",
              frames, size, size, task_name.c_str());
  std::printf("%-22s %10s %10s %12s\n", "labeler", "frames/s", "ms/frame", "x real time");
  // tiny trainings: a handful of optimiser steps, the architecture each labeler labels with
  const std::vector<std::pair<std::string, std::string>> labelers = {
      {"labeler-pose", "max_steps = 5\nresponse_epochs = 1\nframe_stride = 5\nchannels = 16\n"},
      {"labeler-idm", "epochs = 1\ntrain_stride = 30\naction_bins = 3\nwindow = 6\nmodel_dim = 64\nfeedforward_dim = 128\n"
                      "layers = 1\npreprocess = \"gray\"\nmotion_input = true\nmotion_stride = 4\n"}};
  for (const auto& [name, text] : labelers) {
    auto info = registry.Find("dynamics_labeler", name);
    if (!info.ok()) {
      std::printf("%-22s (not built)\n", name.c_str());
      continue;
    }
    auto config = Config::Parse(text);
    auto labeler = core::CreatePlugin<DynamicsLabeler>(registry, **info, *config, std::make_shared<core::PluginHost>(name, "", ""));
    if (!labeler.ok()) return std::fprintf(stderr, "%s\n", labeler.status().ToString().c_str()), 1;
    QuietMonitor monitor;
    Status trained = (*labeler)->Train(train, nullptr, monitor);
    if (!trained.ok()) return std::fprintf(stderr, "%s: %s\n", name.c_str(), trained.ToString().c_str()), 1;
    if (auto warm = (*labeler)->Label(train.episodes()[0].video, ""); !warm.ok()) {
      return std::fprintf(stderr, "%s: %s\n", name.c_str(), warm.status().ToString().c_str()), 1;
    }
    const auto start = Clock::now();
    auto labels = (*labeler)->Label(video->video, "");
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (!labels.ok()) return std::fprintf(stderr, "%s: %s\n", name.c_str(), labels.status().ToString().c_str()), 1;
    const double fps = frames / seconds;
    std::printf("%-22s %10.1f %10.2f %12.2f\n", name.c_str(), fps, 1000.0 / fps, fps / 80.0);
  }
  std::printf("\nanchors: the video's own rate, 80 frames/s of control (x real time = 1); simulator-mujoco rendering "
              "these expert videos with the expert stepping: %.0f frames/s\n",
              generator_fps);
  return 0;
}
