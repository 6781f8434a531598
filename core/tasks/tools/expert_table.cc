// expert-table: runs the scripted expert of every task (or a set) for N seeded episodes on a
// simulator plugin and prints the success table.
//
//   expert-table [--episodes 50] [--epsilon 0.1] [--set all] [--seed 0]
//                [--plugin path/libsimulator-mujoco.so] [--tasks configs/tasks] [--verbose]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"

namespace {

// a logger to stderr and the host services a simulator plugin needs outside a run
class StderrLogger final : public demogen::Logger {
 public:
  void Log(demogen::LogLevel level, std::string_view message) override {
    if (level >= demogen::LogLevel::kWarn) std::cerr << "[simulator] " << message << "\n";
  }
};

class ToolHost final : public demogen::HostContext {
 public:
  demogen::Logger& logger() override { return logger_; }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }

 private:
  StderrLogger logger_;
};

int Usage() {
  std::cerr << "usage: expert-table [--episodes N] [--epsilon E] [--set NAME] [--seed S] [--plugin LIB] "
               "[--tasks DIR] [--verbose]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace demogen::core::tasks;
  int episodes = 50;
  double epsilon = 0;
  uint64_t seed = 0;
  bool verbose = false;
  std::string set = "all";
  std::string plugin = std::string(DEMOGEN_PLUGIN_DIR) + "/libsimulator-mujoco.so";
  std::string dir = TaskSuite::DefaultDirectory();
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--verbose") {
      verbose = true;
    } else if ((a == "--episodes") && (v = next())) {
      episodes = std::atoi(v);
    } else if (a == "--epsilon" && (v = next())) {
      epsilon = std::atof(v);
    } else if (a == "--seed" && (v = next())) {
      seed = std::strtoull(v, nullptr, 10);
    } else if (a == "--set" && (v = next())) {
      set = v;
    } else if (a == "--plugin" && (v = next())) {
      plugin = v;
    } else if (a == "--tasks" && (v = next())) {
      dir = v;
    } else {
      return Usage();
    }
  }

  // the task suite and the simulator plugin, through the host's loader
  auto suite = TaskSuite::Load(dir);
  if (!suite.ok()) {
    std::cerr << suite.status().ToString() << "\n";
    return 1;
  }
  auto names = suite->ResolveSet(set);
  if (!names.ok()) {
    std::cerr << names.status().ToString() << "\n";
    return 1;
  }
  demogen::core::PluginRegistry registry;
  auto loaded = registry.LoadLibrary(plugin);
  if (!loaded.ok() || loaded->empty()) {
    std::cerr << (loaded.ok() ? "no plugins in " + plugin : loaded.status().ToString()) << "\n";
    return 1;
  }
  auto created = demogen::core::CreatePlugin<demogen::Simulator>(registry, *loaded->front(), demogen::Config(),
                                                                  std::make_shared<ToolHost>());
  if (!created.ok()) {
    std::cerr << created.status().ToString() << "\n";
    return 1;
  }
  demogen::Simulator* sim = created->get();

  std::printf("expert success, %d episodes per task (seeds %llu..%llu), epsilon %.2f, %s\n", episodes,
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed + episodes - 1), epsilon,
              plugin.c_str());
  std::printf("%-28s %8s %9s %6s %11s %9s\n", "task", "episodes", "successes", "rate", "median step", "at end");
  int total = 0, total_ok = 0, below = 0;
  for (const auto& name : *names) {
    const TaskDefinition* task = *suite->Find(name);
    auto t0 = std::chrono::steady_clock::now();
    auto env = TaskEnv::Create(*sim, *task);
    if (!env.ok()) {
      std::cerr << env.status().ToString() << "\n";
      return 1;
    }
    auto run = RunExpert(*env, episodes, seed, epsilon);
    if (!run.ok()) {
      std::cerr << run.status().ToString() << "\n";
      return 1;
    }
    std::vector<int> steps;
    int at_end = 0;
    for (const auto& ep : run->details) {
      if (ep.success) steps.push_back(ep.first_success);
      if (ep.final_success) ++at_end;
    }
    std::sort(steps.begin(), steps.end());
    int median = steps.empty() ? -1 : steps[steps.size() / 2];
    double rate = run->episodes ? double(run->successes) / run->episodes : 0;
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-28s %8d %9d %5.0f%% %11d %9d   (%.1f s)\n", name.c_str(), run->episodes, run->successes, 100 * rate,
                median, at_end, secs);
    if (verbose) {
      for (const auto& ep : run->details) {
        if (!ep.success) std::printf("    seed %llu failed, final distance %.4f\n", static_cast<unsigned long long>(ep.seed), ep.final_distance);
      }
    }
    std::fflush(stdout);
    total += run->episodes;
    total_ok += run->successes;
    if (rate < 0.95) ++below;
  }
  std::printf("%-28s %8d %9d %5.1f%%   tasks below 95%%: %d\n", "total", total, total_ok,
              total ? 100.0 * total_ok / total : 0.0, below);
  return 0;
}
