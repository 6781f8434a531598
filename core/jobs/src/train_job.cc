// The train job: a PolicyLearner (`--policy`, section [policy_learner]) or a DynamicsLabeler
// (`--labeler`, section [dynamics_labeler]), exactly one, trained on robomimic HDF5 datasets
// (expert demos of the few-shot tasks, labelled generated demos), with few-shot validation
// only. A labeler trains on video: every training episode must have the train.camera frames.
//
// What it writes into the run directory:
//   checkpoint               the path handed to the learner's Save (a file or a folder)
//   train.json               episodes, samples, tasks, validation tasks, wall time, peak RSS,
//                            why training stopped, the last reported metrics
//   metrics.jsonl            one "train.report" line per learner report
#include "train_job.h"

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "demogen/core/data/episode_source.h"
#include "demogen/core/logging.h"
#include "demogen/core/tasks/play_scene.h"
#include "demogen/core/training_monitor.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/policy_learner.h"
#include "experts_job.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSchema = R"schema(
[datasets]
type = "string[]"
doc = "robomimic HDF5 files, or folders of them, to train on (`demogen collect` writes <run>/datasets/)"
default = []

[tasks]
type = "string[]"
doc = "train on episodes of these tasks or task sets only (fold1, door-group, ...); [\"all\"]: every episode. A dynamics labeler also keeps robot play in scenes assembled from the asset library (`collect.scenes = \"random\"`, task \"play-scene\"), which belongs to no task"
default = ["all"]

[tasks_dir]
type = "string"
doc = "folder of task files (relative to the working directory); empty: the shipped configs/tasks"
default = ""

[zero_shot_tasks]
type = "string[]"
doc = "tasks or sets the policy is to be evaluated on zero-shot: an expert episode of one is refused, none validates"
default = []

[validation_episodes]
type = "int"
doc = "expert episodes per training task held out for validation (its last ones, never its only one); 0: none"
default = 2
min = 0
max = 100000

[validation_tasks]
type = "string[]"
doc = "few-shot tasks or sets held out whole: nothing of theirs trains, their expert episodes are the validation set (in place of validation_episodes per task); a measure of how the learner does on tasks it never saw"
default = []

[camera]
type = "string"
doc = "camera whose frames (obs/<camera>_image) a learner reading video is given (a dynamics labeler always reads them)"
default = "agentview"

[time_limit_s]
type = "float"
doc = "ask the learner to stop after this many seconds (0: no limit); the first Ctrl-C does the same"
default = 0.0
min = 0.0
)schema";

// task or set names -> task names (["all"] -> empty: no filter)
Expected<std::vector<std::string>> TaskNames(const tasks::TaskSuite& suite, const std::vector<std::string>& names,
                                             bool all_is_everything) {
  if (names.empty()) return std::vector<std::string>{};
  for (const auto& n : names) {
    if (all_is_everything && n == "all") return std::vector<std::string>{};
  }
  DEMOGEN_ASSIGN_OR_RETURN(auto selected, SelectTasks(suite, names));
  std::vector<std::string> out;
  for (const auto* t : selected) out.push_back(t->info.name);
  return out;
}

// peak resident set size of this process in MiB
double PeakRssMiB() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // KiB on Linux
}

struct Counts {
  int64_t episodes = 0;
  int64_t samples = 0;
  std::map<std::string, int64_t> by_provenance;
};

Expected<std::map<std::string, Counts>> CountByTask(const EpisodeSource& source) {
  std::map<std::string, Counts> out;
  for (size_t i = 0; i < source.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
    Counts& c = out[info.task.name];
    ++c.episodes;
    c.samples += static_cast<int64_t>(info.length);
    ++c.by_provenance[info.provenance];
  }
  return out;
}

// the learner being trained: a policy or a dynamics labeler, behind one Train/Save
struct Learner {
  std::string kind;    // "policy_learner" or "dynamics_labeler"
  std::string role;    // "policy" or "labeler", the key of train.json
  const PluginInfo* plugin = nullptr;
  std::function<Status(const EpisodeSource&, const EpisodeSource*, TrainingMonitor&)> train;
  std::function<Status(const std::string&)> save;
};

// exactly one of [policy_learner] and [dynamics_labeler] is configured
Status CheckOneLearner(const RunConfig& config) {
  const bool policy = config.plugins.count(std::string(PolicyLearner::kKind)) != 0;
  const bool labeler = config.plugins.count(std::string(DynamicsLabeler::kKind)) != 0;
  if (policy && labeler) {
    return InvalidArgumentError(
        "train: both [policy_learner] (" + config.plugins.at(std::string(PolicyLearner::kKind)).info->name +
        ") and [dynamics_labeler] (" + config.plugins.at(std::string(DynamicsLabeler::kKind)).info->name +
        ") are configured; a train run trains one of them. Fix: give --policy or --labeler, not both (or drop one "
        "section from the config)");
  }
  if (!policy && !labeler) {
    return InvalidArgumentError(
        "train: nothing to train; give --policy NAME (a policy_learner, e.g. policy-bc) or --labeler NAME (a "
        "dynamics_labeler, e.g. labeler-idm), or add a [policy_learner] or [dynamics_labeler] section");
  }
  return OkStatus();
}

template <typename Iface>
Expected<Learner> MakeLearner(JobContext& context, std::string role) {
  DEMOGEN_ASSIGN_OR_RETURN(std::shared_ptr<Iface> object, context.Create<Iface>());
  Learner l;
  l.kind = std::string(Iface::kKind);
  l.role = std::move(role);
  l.plugin = context.config().plugins.at(l.kind).info;
  l.train = [object](const EpisodeSource& e, const EpisodeSource* v, TrainingMonitor& m) { return object->Train(e, v, m); };
  l.save = [object](const std::string& path) { return object->Save(path); };
  return l;
}

// a labeler learns from video: every episode must have the camera's frames
Status CheckVideo(const data::DatasetEpisodeSource& source, const std::string& camera, const std::string& labeler) {
  for (size_t i = 0; i < source.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
    if (!info.has_video) {
      return InvalidArgumentError(
          source.Describe(i) + " has no 'obs/" + camera + "_image' frames, and the dynamics labeler " + labeler +
          " trains on video. Fix: collect with images (collect.images = true, the default), or set train.camera "
          "to the camera the datasets recorded");
    }
  }
  return OkStatus();
}

}  // namespace

Status RunTrainJob(JobContext& context) {
  const auto wall_start = std::chrono::steady_clock::now();
  DEMOGEN_ASSIGN_OR_RETURN(Config section, context.config().Section("train"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(auto dataset_names, section.GetStringArray("datasets"));
  if (dataset_names.empty()) {
    return InvalidArgumentError(
        "train.datasets is empty: give the datasets to train on, e.g. --datasets runs/collect-<time>/datasets "
        "(files or folders, comma-separated)");
  }
  DEMOGEN_ASSIGN_OR_RETURN(auto task_filter, TaskNames(suite, *section.GetStringArray("tasks"), true));
  DEMOGEN_ASSIGN_OR_RETURN(auto zero_shot, TaskNames(suite, *section.GetStringArray("zero_shot_tasks"), false));
  const int validation_episodes = static_cast<int>(*section.GetInt("validation_episodes"));
  DEMOGEN_ASSIGN_OR_RETURN(auto held_out, TaskNames(suite, *section.GetStringArray("validation_tasks"), false));
  const std::string camera = *section.GetString("camera");
  const double time_limit_s = *section.GetDouble("time_limit_s");
  DEMOGEN_RETURN_IF_ERROR(CheckOneLearner(context.config()));
  const bool labeler = context.config().plugins.count(std::string(DynamicsLabeler::kKind)) != 0;

  // the episodes, every one validated before training starts
  std::vector<fs::path> paths(dataset_names.begin(), dataset_names.end());
  data::EpisodeSourceOptions options;
  options.tasks = task_filter;
  // play in scenes assembled from the asset library belongs to no task: a labeler's task filter
  // keeps it (a policy's does not: its instruction "play" is no task to learn)
  if (labeler && !options.tasks.empty()) options.tasks.push_back(tasks::kPlaySceneTask);
  options.camera = camera;
  auto opened = data::DatasetEpisodeSource::Open(paths, options);
  if (!opened.ok()) return opened.status().WithPrefix("train.datasets");
  data::DatasetEpisodeSource source = std::move(*opened);
  HostLog().Info("train: checking " + std::to_string(source.size()) + " episodes of " +
                 std::to_string(source.files().size()) + " dataset files");
  DEMOGEN_RETURN_IF_ERROR(source.ValidateAll());
  if (labeler) {
    const std::string name = context.config().plugins.at(std::string(DynamicsLabeler::kKind)).info->name;
    DEMOGEN_RETURN_IF_ERROR(CheckVideo(source, camera, name));
  }

  // zero-shot leakage: no expert episode of a task evaluated zero-shot
  const std::set<std::string> zero_shot_set(zero_shot.begin(), zero_shot.end());
  for (size_t i = 0; i < source.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
    if (info.provenance == "expert" && zero_shot_set.count(info.task.name)) {
      return InvalidArgumentError(
          source.Describe(i) + " is an expert demonstration of '" + info.task.name +
          "', a task listed in train.zero_shot_tasks: evaluating on it would not be zero-shot. Fix: leave that "
          "dataset out of train.datasets, filter it with train.tasks, or drop the task from train.zero_shot_tasks");
    }
  }

  // validation: held-out expert episodes of the training (few-shot) tasks only, or whole few-shot tasks held out
  auto split_or = held_out.empty() ? data::SplitValidation(source, validation_episodes, zero_shot)
                                   : data::SplitHeldOutTasks(source, held_out, zero_shot);
  if (!split_or.ok()) return split_or.status().WithPrefix(held_out.empty() ? "train.validation_episodes" : "train.validation_tasks");
  data::EpisodeSplit split = std::move(*split_or);
  DEMOGEN_ASSIGN_OR_RETURN(auto train_counts, CountByTask(split.train));
  DEMOGEN_ASSIGN_OR_RETURN(auto valid_counts, CountByTask(split.validation));
  for (const auto& [task, c] : valid_counts) {
    const bool trained = train_counts.count(task) != 0;
    const bool held_whole = !held_out.empty();  // a task held out whole never trains; one split per task always does
    if (zero_shot_set.count(task) || trained == held_whole) {
      return InternalError("validation task '" + task + "' is not a few-shot task split as train.validation_tasks says");
    }
  }
  if (split.train.size() == 0) return InvalidArgumentError("train: no training episodes are left after the split");

  DEMOGEN_ASSIGN_OR_RETURN(Learner learner, labeler ? MakeLearner<DynamicsLabeler>(context, "labeler")
                                                     : MakeLearner<PolicyLearner>(context, "policy"));
  const PluginInfo& plugin = *learner.plugin;
  int64_t train_samples = 0, valid_samples = 0;
  for (const auto& [t, c] : train_counts) train_samples += c.samples;
  for (const auto& [t, c] : valid_counts) valid_samples += c.samples;
  HostLog().Info("train: " + plugin.name + " on " + std::to_string(split.train.size()) + " episodes (" +
                 std::to_string(train_samples) + " samples) of " + std::to_string(train_counts.size()) +
                 " tasks; validation " + std::to_string(split.validation.size()) + " episodes of " +
                 std::to_string(split.validation_tasks.size()) + " tasks" +
                 (held_out.empty() ? "" : " held out whole (train.validation_tasks)"));

  // train, then save whatever state the learner kept (also after a stop)
  TrainingMonitorOptions monitor_options;
  monitor_options.time_limit_s = time_limit_s;
  HostTrainingMonitor monitor(&context.run_dir(), monitor_options);
  const auto train_start = std::chrono::steady_clock::now();
  Status trained = learner.train(split.train, split.validation.size() ? &split.validation : nullptr, monitor);
  const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - train_start).count();
  if (!trained.ok()) return trained;
  const std::string checkpoint = context.run_dir().File("checkpoint");
  DEMOGEN_RETURN_IF_ERROR(learner.save(checkpoint));

  // the summary
  ordered_json tasks = ordered_json::object();
  for (const auto& [task, c] : train_counts) {
    ordered_json provenance = ordered_json::object();
    for (const auto& [p, n] : c.by_provenance) provenance[p] = n;
    const Counts v = valid_counts.count(task) ? valid_counts.at(task) : Counts{};
    tasks[task] = {{"train_episodes", c.episodes}, {"train_samples", c.samples}, {"validation_episodes", v.episodes},
                   {"provenance", provenance}};
  }
  for (const auto& [task, v] : valid_counts) {  // tasks held out whole
    if (!train_counts.count(task)) {
      tasks[task] = {{"train_episodes", 0}, {"train_samples", 0}, {"validation_episodes", v.episodes},
                     {"provenance", ordered_json::object()}};
    }
  }
  ordered_json final_metrics = ordered_json::object();
  for (const auto& [name, value] : monitor.last_metrics()) {
    final_metrics[name] = std::isfinite(value) ? ordered_json(value) : ordered_json();
  }
  ordered_json files = ordered_json::array();
  for (const auto& f : source.files()) files.push_back(f.string());
  const std::string stop_reason = monitor.stop_reason();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ordered_json summary = {
      {learner.role, {{"plugin", plugin.name}, {"version", plugin.version}, {"library", plugin.library_path}}},
      {"kind", learner.kind},
      {"camera", labeler ? ordered_json(camera) : ordered_json()},
      {"checkpoint", checkpoint},
      {"datasets", files},
      {"episodes", {{"train", split.train.size()}, {"validation", split.validation.size()}}},
      {"samples", {{"train", train_samples}, {"validation", valid_samples}}},
      {"tasks", tasks},
      {"validation_tasks", split.validation_tasks},
      {"validation", held_out.empty() ? "the last train.validation_episodes expert episodes of every training task"
                                      : "every expert episode of train.validation_tasks, held out whole"},
      {"zero_shot_tasks", zero_shot},
      {"stopped", !stop_reason.empty()},
      {"stop_reason", stop_reason},
      {"reports", monitor.reports()},
      {"final", {{"done", monitor.last_done()}, {"total", monitor.last_total()}, {"metrics", final_metrics}}},
      {"train_s", train_s},
      {"wall_s", wall_s},
      {"peak_rss_mib", PeakRssMiB()},
      {"config_hash", context.config().Hash()}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("train.json", summary.dump(2) + "\n"));
  ordered_json metric = {{"event", "train.done"}, {"episodes", split.train.size()}, {"samples", train_samples},
                         {"train_s", train_s}, {"stop_reason", stop_reason}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(metric.dump()));
  std::printf("\ntrained %s on %zu episodes (%lld samples, %zu tasks) in %.1f s%s; peak RSS %.0f MiB\n"
              "checkpoint: %s\nsummary: %s\n",
              plugin.name.c_str(), split.train.size(), static_cast<long long>(train_samples), train_counts.size(),
              train_s, stop_reason.empty() ? "" : (" (stopped: " + stop_reason + ")").c_str(), PeakRssMiB(),
              checkpoint.c_str(), context.run_dir().File("train.json").c_str());
  return monitor.write_status();
}

Job TrainJob() {
  Job job;
  job.name = "train";
  job.doc = "Train a policy learner or a dynamics labeler on robomimic HDF5 datasets (few-shot validation only)";
  job.required_kinds = {};  // exactly one of policy_learner and dynamics_labeler, checked by the job
  job.run = RunTrainJob;
  job.default_config = "train.toml";
  job.flags = {
      {"policy", "policy_learner.plugin", "policy learner plugin to train (policy-bc, ...)", false},
      {"labeler", "dynamics_labeler.plugin", "dynamics labeler plugin to train instead (labeler-idm, ...)", false},
      {"camera", "train.camera", "camera whose frames a labeler trains on (obs/<camera>_image)", false},
      {"datasets", "train.datasets", "comma-separated HDF5 files or folders of them", true},
      {"tasks", "train.tasks", "train on these tasks or sets only (fold1, door-group, ...)", true},
      {"zero-shot-tasks", "train.zero_shot_tasks", "tasks or sets evaluated zero-shot: their expert demos are refused", true},
      {"validation-episodes", "train.validation_episodes", "expert episodes per task held out for validation", false},
      {"validation-tasks", "train.validation_tasks", "few-shot tasks held out whole for validation", true},
      {"time-limit", "train.time_limit_s", "stop training after this many seconds", false},
  };
  return job;
}

std::string TrainSchema() { return kSchema; }

}  // namespace demogen::core
