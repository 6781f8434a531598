// generation-table: for every task of a set, expands its instruction, plans N seeded scenes
// with the few-shot examples of the other fold (zero-shot) or its own fold (few-shot), executes
// each plan on the render generator and reports how many executed motions accomplish the task.
//
//   generation-table [--n 20] [--set all] [--mode zero-shot|few-shot] [--seed 0] [--plans derived|written]
//                    [--example-seed 0] [--tasks DIR] [--examples SET,...] [--sentence S] [--verbose]
// --tasks: a folder of task files instead of configs/tasks; --examples: plan from these sets'
// examples (instead of the other or own fold); --sentence: expand this sentence instead of
// each task's instruction, and plan for the task it matches (a match to another task than the
// row's counts as not planned).
// --plans derived (the default): the few-shot examples' plans are cut from their own scripted
// experts' runs at the example layout; written: the task files' [plan] sections (an ablation).
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/knowledge.h"
#include "demogen/core/tasks/recording_simulator.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/kinematics.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/video_generator.h"

namespace {

constexpr double kIdle = 0.0005;  // a control step in which the hand moved less than this (m) was idle

double Ratio(size_t part, size_t whole) { return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 0.0; }

class StderrLogger final : public demogen::Logger {
 public:
  void Log(demogen::LogLevel level, std::string_view message) override {
    if (level >= demogen::LogLevel::kWarn) std::cerr << message << "\n";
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

template <typename Iface>
std::shared_ptr<Iface> Make(demogen::core::PluginRegistry& reg, const std::string& name) {
  auto info = reg.Find(std::string(Iface::kKind), name);
  if (!info.ok()) {
    std::cerr << info.status().ToString() << "\n";
    std::exit(1);
  }
  auto obj = demogen::core::CreatePlugin<Iface>(reg, **info, demogen::Config(), std::make_shared<ToolHost>());
  if (!obj.ok()) {
    std::cerr << obj.status().ToString() << "\n";
    std::exit(1);
  }
  return *obj;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace demogen;
  using namespace demogen::core::tasks;
  int n = 20;
  uint64_t seed = 0;
  bool verbose = false, fewshot = false, written = false;
  uint64_t example_seed = 0;
  std::string set = "all", simulator = "simulator-mujoco", tasks_dir, sentence;
  std::vector<std::string> example_sets;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--verbose") {
      verbose = true;
    } else if (a == "--n" && v) {
      n = std::atoi(v), ++i;
    } else if (a == "--seed" && v) {
      seed = std::strtoull(v, nullptr, 10), ++i;
    } else if (a == "--set" && v) {
      set = v, ++i;
    } else if (a == "--simulator" && v) {
      simulator = v, ++i;
    } else if (a == "--tasks" && v) {
      tasks_dir = v, ++i;
    } else if (a == "--sentence" && v) {
      sentence = v, ++i;
    } else if (a == "--examples" && v) {
      std::string list = v;
      for (size_t at = 0; at <= list.size();) {
        size_t comma = list.find(',', at);
        if (comma == std::string::npos) comma = list.size();
        if (comma > at) example_sets.push_back(list.substr(at, comma - at));
        at = comma + 1;
      }
      ++i;
    } else if (a == "--plans" && v) {
      if (std::string(v) != "written" && std::string(v) != "derived") {
        std::cerr << "--plans: '" << v << "' is neither derived nor written\n";
        return 2;
      }
      written = std::string(v) == "written", ++i;
    } else if (a == "--example-seed" && v) {
      example_seed = std::strtoull(v, nullptr, 10), ++i;
    } else if (a == "--mode" && v) {
      fewshot = std::string(v) == "few-shot", ++i;
    } else {
      std::cerr << "usage: generation-table [--n N] [--set NAME] [--mode zero-shot|few-shot] [--seed S] [--simulator NAME] [--plans derived|written] [--example-seed S] [--tasks DIR] [--examples SET,...] [--sentence S] [--verbose]\n";
      return 2;
    }
  }
  auto suite = tasks_dir.empty() ? TaskSuite::Load() : TaskSuite::Load(tasks_dir);
  if (!suite.ok()) return std::cerr << suite.status().ToString() << "\n", 1;
  auto names = suite->ResolveSet(set);
  if (!names.ok()) return std::cerr << names.status().ToString() << "\n", 1;
  core::PluginRegistry reg;
  reg.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({DEMOGEN_PLUGIN_DIR}));
  auto expander = Make<PromptExpander>(reg, "expander-fewshot");
  auto generator = Make<VideoGenerator>(reg, "generator-render");
  auto sim = Make<Simulator>(reg, simulator);

  std::printf("%-26s %-9s %-26s %5s %5s %6s %5s\n", "task", "examples", "adapted from", "ok", "n", "steps", "idle");
  int total = 0, total_ok = 0, total_planned = 0;
  size_t total_steps = 0, total_idle = 0;
  for (const std::string& name : *names) {
    const TaskDefinition* task = *suite->Find(name);
    auto vocab = BuildPlanningKnowledge(*suite, {});
    if (auto s = expander->Learn(*vocab); !s.ok()) return std::cerr << s.ToString() << "\n", 1;
    auto prompt = expander->Expand(sentence.empty() ? task->info.instruction : sentence);
    if (!prompt.ok() || prompt->task != name) {
      std::string why = prompt.ok() ? "matched '" + prompt->task + "'" : prompt.status().message();
      std::printf("%-26s %-9s %-26s %5d %5d %6s %5s  not planned: %s\n", name.c_str(), "", "", 0, n, "-", "-", why.c_str());
      total += n;
      continue;
    }
    Expected<std::string> fold = example_sets.empty() ? (fewshot ? OwnFold(*suite, name) : OtherFold(*suite, name))
                                                      : Expected<std::string>(std::string("given"));
    if (!fold.ok()) return std::cerr << fold.status().ToString() << "\n", 1;
    auto knowledge = BuildPlanningKnowledge(*suite, example_sets.empty() ? std::vector<std::string>{*fold} : example_sets,
                                            example_seed, written ? nullptr : sim.get());
    if (!knowledge.ok()) return std::cerr << knowledge.status().ToString() << "\n", 1;
    if (auto s = expander->Learn(*knowledge); !s.ok()) return std::cerr << s.ToString() << "\n", 1;
    RecordingSimulator rec(*sim);
    if (auto s = rec.Build(task->BuildScene()); !s.ok()) return std::cerr << s.ToString() << "\n", 1;
    int ok = 0, planned = 0;
    size_t steps = 0, idle = 0;  // control steps; those in which the hand moved less than kIdle
    std::string from, refusal;
    for (int i = 0; i < n; ++i) {
      auto setup = task->SampleEpisode(seed + static_cast<uint64_t>(i));
      if (!setup.ok()) return std::cerr << setup.status().ToString() << "\n", 1;
      auto plan = expander->Plan(*prompt, ApplyLayout(task->BuildScene(), setup->layout));
      auto print_example = [&](const std::string& source) {
        for (const PlanExample& ex : knowledge->examples) {
          if (source.find("'" + ex.task.name + "'") == std::string::npos) continue;
          std::cerr << "  example " << ex.task.name << ": " << ex.plan.rationale << "\n";
          for (const PlanStep& s : ex.plan.steps) {
            std::fprintf(stderr, "    %-8s %-20s (%.3f, %.3f, %.3f) g=%.1f gain=%.0f tol=%.3f max=%d %s\n", s.primitive.c_str(),
                         s.entity.c_str(), s.offset[0], s.offset[1], s.offset[2], s.gripper, s.gain, s.tolerance, s.max_steps,
                         s.purpose.c_str());
          }
        }
      };
      if (!plan.ok()) {
        if (refusal.empty()) refusal = plan.status().message();
        if (verbose) std::cerr << name << " seed " << i << ": " << plan.status().message() << "\n";
        if (verbose && i == 0) print_example("'" + name + "'");
        continue;
      }
      size_t q = plan->rationale.find('\'');
      from = plan->rationale.substr(q + 1, plan->rationale.find('\'', q + 1) - q - 1);
      if (verbose && i == 0) {
        print_example(plan->rationale);
        std::cerr << name << ": " << plan->rationale << "\n";
        for (const PlanStep& s : plan->steps) {
          std::fprintf(stderr, "  %-8s %-20s (%.3f, %.3f, %.3f) g=%.1f gain=%.0f tol=%.3f max=%d %s\n", s.primitive.c_str(),
                       s.entity.c_str(), s.offset[0], s.offset[1], s.offset[2], s.gripper, s.gain, s.tolerance, s.max_steps,
                       s.purpose.c_str());
        }
      }
      ++planned;
      GenerateRequest req;
      req.prompt = *prompt;
      req.plan = *plan;
      req.scene = task->BuildScene();
      req.layout = setup->layout;
      req.seed = seed + static_cast<uint64_t>(i);
      req.camera.width = req.camera.height = 16;
      req.max_frames = 1;
      req.simulator = &rec;
      auto demo = generator->Generate(req);
      if (!demo.ok()) return std::cerr << name << ": " << demo.status().ToString() << "\n", 1;
      auto judged = Judge(*task, *setup, rec.readouts());
      if (!judged.ok()) return std::cerr << name << ": " << judged.status().ToString() << "\n", 1;
      bool success = judged->accomplished;
      ok += success;
      steps += rec.readouts().size() - 1;
      for (size_t r = 1; r < rec.readouts().size(); ++r) {
        idle += Norm(Sub(rec.readouts()[r].hand, rec.readouts()[r - 1].hand)) < kIdle;
      }
      if (verbose) {
        if (std::getenv("GENERATION_TABLE_TRACE") != nullptr) {
          for (size_t r = 0; r < rec.readouts().size(); r += 5) {
            auto at = TaskStateOf(*task, rec.readouts()[r], setup->goal);
            std::fprintf(stderr, "    step %zu hand (%.3f, %.3f, %.3f) obj (%.3f, %.3f, %.3f)\n", r, at->hand[0], at->hand[1],
                         at->hand[2], at->obj[0], at->obj[1], at->obj[2]);
          }
        }
        auto st = TaskStateOf(*task, rec.readouts().back(), setup->goal);
        std::fprintf(stderr, "  seed %llu: %s, %zu steps; at the end hand (%.3f, %.3f, %.3f) obj (%.3f, %.3f, %.3f) goal (%.3f, %.3f, %.3f)\n",
                     static_cast<unsigned long long>(seed + i), success ? "accomplished" : "not accomplished",
                     rec.readouts().size() - 1, st->hand[0], st->hand[1], st->hand[2], st->obj[0], st->obj[1], st->obj[2],
                     st->goal[0], st->goal[1], st->goal[2]);
      }
    }
    total += n;
    total_ok += ok;
    total_planned += planned;
    total_steps += steps;
    total_idle += idle;
    std::printf("%-26s %-9s %-26s %5d %5d %6.0f %5.2f", name.c_str(), fold->c_str(), from.c_str(), ok, n,
                Ratio(steps, static_cast<size_t>(planned)), Ratio(idle, steps));
    if (planned < n) {
      std::string first = refusal.substr(0, refusal.find('\n'));
      std::printf("  planned %d; first refusal: %s", planned, first.c_str());
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("%-26s %-9s %-26s %5d %5d %6.0f %5.2f\n", "total", "", "", total_ok, total,
              Ratio(total_steps, static_cast<size_t>(total_planned)), Ratio(total_idle, total_steps));
  return 0;
}
