// bench-generation: demonstrations per minute of the render generator at 128x128 and 512x512,
// next to its anchor, the same plans executed with no rendering (a 16x16 frame, one sampled).
// One run, side by side: read the ratios, not the absolute figures, on a noisy machine.
//
//   bench-generation [--n 10] [--task door-open]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/knowledge.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/kinematics.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/video_generator.h"

namespace {

class QuietHost final : public demogen::HostContext {
 public:
  demogen::Logger& logger() override { return demogen::NullLogger(); }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }
};

template <typename Iface>
std::shared_ptr<Iface> Make(demogen::core::PluginRegistry& reg, const std::string& name, const demogen::Config& config) {
  auto info = reg.Find(std::string(Iface::kKind), name);
  if (!info.ok()) std::cerr << info.status().ToString() << "\n", std::exit(1);
  auto obj = demogen::core::CreatePlugin<Iface>(reg, **info, config, std::make_shared<QuietHost>());
  if (!obj.ok()) std::cerr << obj.status().ToString() << "\n", std::exit(1);
  return *obj;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace demogen;
  int n = 10;
  std::string task_name = "door-open";
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--n") {
      n = std::atoi(argv[i + 1]);
    } else if (a == "--task") {
      task_name = argv[i + 1];
    } else {
      std::cerr << "usage: bench-generation [--n N] [--task NAME]\n";
      return 2;
    }
  }
  auto suite = core::tasks::TaskSuite::Load();
  if (!suite.ok()) return std::cerr << suite.status().ToString() << "\n", 1;
  auto task = suite->Find(task_name);
  if (!task.ok()) return std::cerr << task.status().ToString() << "\n", 1;
  core::PluginRegistry reg;
  reg.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({DEMOGEN_PLUGIN_DIR}));
  auto expander = Make<PromptExpander>(reg, "expander-fewshot", Config());
  auto sim = Make<Simulator>(reg, "simulator-mujoco", Config());

  // the plans: zero-shot, from the other fold
  auto fold = core::tasks::OtherFold(*suite, task_name);
  auto knowledge = core::tasks::BuildPlanningKnowledge(*suite, {*fold});
  if (!knowledge.ok() || !expander->Learn(*knowledge).ok()) return std::cerr << "learning failed\n", 1;
  auto prompt = expander->Expand((*task)->info.instruction);
  if (!prompt.ok()) return std::cerr << prompt.status().ToString() << "\n", 1;
  std::vector<GenerateRequest> requests;
  for (int i = 0; i < n; ++i) {
    GenerateRequest r;
    r.prompt = *prompt;
    r.scene = (*task)->BuildScene();
    r.layout = *(*task)->SampleLayout(static_cast<uint64_t>(i));
    auto plan = expander->Plan(r.prompt, ApplyLayout(r.scene, r.layout));
    if (!plan.ok()) return std::cerr << plan.status().ToString() << "\n", 1;
    r.plan = *plan;
    r.seed = static_cast<uint64_t>(i);
    r.simulator = sim.get();
    requests.push_back(std::move(r));
  }
  if (auto s = sim->Build((*task)->BuildScene()); !s.ok()) return std::cerr << s.ToString() << "\n", 1;

  struct Case {
    const char* name;
    int size;
    bool full_rate;
  };
  const Case cases[] = {{"anchor: plan execution, no rendering", 16, false},
                        {"128x128, 36 sampled frames", 128, false},
                        {"128x128, full rate", 128, true},
                        {"512x512, 36 sampled frames", 512, false},
                        {"512x512, full rate", 512, true}};
  std::printf("bench-generation: %d demos of %s (zero-shot plans from %s), simulator-mujoco\n", n, task_name.c_str(), fold->c_str());
  std::printf("%-38s %12s %12s %12s %10s\n", "case", "demos/min", "frames/demo", "ms/demo", "vs anchor");
  double anchor = 0;
  for (const Case& c : cases) {
    auto cfg = Config::Parse("full_rate = " + std::string(c.full_rate ? "true" : "false"), "bench");
    auto generator = Make<VideoGenerator>(reg, "generator-render", *cfg);
    size_t frames = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (GenerateRequest r : requests) {
      r.camera.width = r.camera.height = c.size;
      r.max_frames = c.size == 16 ? 1 : 36;
      auto demo = generator->Generate(r);
      if (!demo.ok()) return std::cerr << demo.status().ToString() << "\n", 1;
      frames += demo->video.frames.size();
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double per_min = 60.0 * n / s;
    if (anchor == 0) anchor = per_min;
    std::printf("%-38s %12.1f %12.1f %12.1f %9.2fx\n", c.name, per_min, static_cast<double>(frames) / n, 1000 * s / n,
                per_min / anchor);
  }
  return 0;
}
