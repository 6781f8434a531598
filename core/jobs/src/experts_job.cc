// The experts job: scripted experts on a task set and backend, with a per-task success table.
#include "experts_job.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "demogen/core/logging.h"
#include "demogen/core/paths.h"
#include "demogen/core/progress.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"

namespace demogen::core {
namespace {

constexpr const char* kSchema = R"schema(
[episodes]
type = "int"
doc = "seeded episodes per task"
default = 50
min = 1
max = 100000

[epsilon]
type = "float"
doc = "probability that a step's action is replaced by a uniform random one"
default = 0.0
min = 0.0
max = 1.0

[first_seed]
type = "int"
doc = "seed of the first episode; episode i uses first_seed + i (plus engine.seed)"
default = 0
min = 0

[stop_at_success]
type = "bool"
doc = "end an episode at its first success (success at any step is the criterion either way)"
default = true
)schema";

}  // namespace

Expected<std::vector<const tasks::TaskDefinition*>> SelectTasks(const tasks::TaskSuite& suite,
                                                                const std::vector<std::string>& names) {
  std::vector<const tasks::TaskDefinition*> out;
  for (const std::string& name : names) {
    std::vector<std::string> members;
    auto set = suite.ResolveSet(name);
    if (set.ok()) {
      members = *set;
    } else {
      auto task = suite.Find(name);
      if (!task.ok()) return task.status();
      members = {name};
    }
    for (const std::string& m : members) {
      DEMOGEN_ASSIGN_OR_RETURN(const tasks::TaskDefinition* t, suite.Find(m));
      if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
    }
  }
  if (out.empty()) return InvalidArgumentError("no tasks selected");
  return out;
}

Expected<tasks::TaskSuite> LoadSuite(const Config& section) {
  std::string dir = section.GetString("tasks_dir").ok() ? *section.GetString("tasks_dir") : "";
  if (dir.empty()) dir = (std::filesystem::path(ConfigsDir()) / "tasks").string();
  return tasks::TaskSuite::Load(dir);
}

Status RunExpertsJob(JobContext& context) {
  DEMOGEN_ASSIGN_OR_RETURN(Config section, context.config().Section("experts"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(auto names, section.GetStringArray("tasks"));
  DEMOGEN_ASSIGN_OR_RETURN(auto selected, SelectTasks(suite, names));
  const int episodes = static_cast<int>(*section.GetInt("episodes"));
  const double epsilon = *section.GetDouble("epsilon");
  const uint64_t first_seed = static_cast<uint64_t>(*section.GetInt("first_seed") + context.config().seed);
  const bool stop_at_success = *section.GetBool("stop_at_success");
  DEMOGEN_ASSIGN_OR_RETURN(auto simulator, context.Create<Simulator>());
  const std::string backend = context.config().plugins.at("simulator").info->name;

  HostLog().Info("experts: " + std::to_string(selected.size()) + " tasks x " + std::to_string(episodes) +
                 " episodes on " + backend + (epsilon > 0 ? ", epsilon " + std::to_string(epsilon) : ""));
  nlohmann::json results = {{"simulator", backend},
                            {"episodes_per_task", episodes},
                            {"epsilon", epsilon},
                            {"first_seed", first_seed},
                            {"config_hash", context.config().Hash()},
                            {"tasks", nlohmann::json::object()}};
  std::ostringstream table;
  table << "| task | episodes | successes | rate | 95% interval | median first success step |\n"
        << "|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << "task,episodes,successes,rate,wilson_low,wilson_high,median_first_success\n";
  int total_episodes = 0, total_successes = 0;
  Progress progress("experts", static_cast<int64_t>(selected.size()) * episodes, "episodes");
  for (const tasks::TaskDefinition* task : selected) {
    DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskEnv env, tasks::TaskEnv::Create(*simulator, *task));
    tasks::ExpertRun run;
    run.task = task->info.name;
    // one episode at a time, so progress shows while a task runs
    for (int e = 0; e < episodes; ++e) {
      DEMOGEN_ASSIGN_OR_RETURN(tasks::ExpertRun one, tasks::RunExpert(env, 1, first_seed + e, epsilon, stop_at_success));
      run.episodes += one.episodes;
      run.successes += one.successes;
      run.details.insert(run.details.end(), one.details.begin(), one.details.end());
      progress.Tick(1, task->info.name);
    }
    std::vector<int> firsts;
    for (const auto& d : run.details) {
      if (d.first_success > 0) firsts.push_back(d.first_success);
    }
    std::sort(firsts.begin(), firsts.end());
    const size_t n = firsts.size();
    double median = n == 0 ? -1 : (n % 2 ? firsts[n / 2] : 0.5 * (firsts[n / 2 - 1] + firsts[n / 2]));
    double rate = run.episodes ? static_cast<double>(run.successes) / run.episodes : 0;
    Interval ci = WilsonInterval(run.successes, run.episodes);
    total_episodes += run.episodes;
    total_successes += run.successes;
    nlohmann::json seeds = nlohmann::json::array();
    for (const auto& d : run.details) seeds.push_back({{"seed", d.seed}, {"success", d.success}, {"first_success", d.first_success}});
    results["tasks"][task->info.name] = {{"group", task->info.group},  {"episodes", run.episodes},
                                         {"successes", run.successes}, {"rate", rate},
                                         {"wilson95", {ci.low, ci.high}}, {"median_first_success", median},
                                         {"per_episode", seeds}};
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %d | %d | %.2f | [%.2f, %.2f] | %g |\n", task->info.name.c_str(),
                  run.episodes, run.successes, rate, ci.low, ci.high, median);
    table << line;
    std::snprintf(line, sizeof line, "%s,%d,%d,%.4f,%.4f,%.4f,%g\n", task->info.name.c_str(), run.episodes,
                  run.successes, rate, ci.low, ci.high, median);
    csv << line;
    nlohmann::json metric = {{"event", "experts.task"}, {"task", task->info.name}, {"episodes", run.episodes},
                             {"successes", run.successes}, {"rate", rate}};
    DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(metric.dump()));
  }
  progress.Finish();
  results["total"] = {{"episodes", total_episodes}, {"successes", total_successes},
                      {"rate", total_episodes ? static_cast<double>(total_successes) / total_episodes : 0}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.json", results.dump(2) + "\n"));
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.csv", csv.str()));
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile(
      "results.md", "Scripted experts on " + backend + " (" + std::to_string(episodes) + " episodes per task, epsilon " +
                        std::to_string(epsilon) + ")\n\n" + table.str()));
  std::printf("\nScripted experts on %s, %d episodes per task, epsilon %.2f\n\n%s\ntotal: %d/%d\nresults: %s\n",
              backend.c_str(), episodes, epsilon, table.str().c_str(), total_successes, total_episodes,
              context.run_dir().File("results.json").c_str());
  return OkStatus();
}

std::string TaskSetSchema() {
  return R"schema(
[tasks]
type = "string[]"
doc = "task names or task-set names (all, fold1, fold2, a group such as door-group)"
default = ["all"]

[tasks_dir]
type = "string"
doc = "folder of task files (relative to the working directory); empty: the shipped configs/tasks"
default = ""
)schema";
}

std::vector<JobFlag> TaskSetFlags(const std::string& section, const std::string& episodes_help) {
  return {
      {"simulator", "simulator.plugin", "simulator plugin (simulator-mujoco, simulator-bullet, ...)", false},
      {"tasks", section + ".tasks", "comma-separated task or set names (all, fold1, fold2, door-group, ...)", true},
      {"episodes", section + ".episodes", episodes_help, false},
      {"epsilon", section + ".epsilon", "probability of a random action per step", false},
  };
}

Job ExpertsJob() {
  Job job;
  job.name = "experts";
  job.doc = "Run the scripted experts on a task set and report per-task success";
  job.required_kinds = {"simulator"};
  job.run = RunExpertsJob;
  job.default_config = "experts.toml";
  job.flags = TaskSetFlags("experts", "episodes per task");
  return job;
}

std::string ExpertsSchema() { return TaskSetSchema() + kSchema; }

}  // namespace demogen::core
