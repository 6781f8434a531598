// The eval job: a trained PolicyLearner on a task set, by the evaluation protocol of
// DESIGN.md: N seeded episodes per task (fixed seeds), success = the task's success predicate
// at any step within the horizon (500), per-task rates with Wilson 95% intervals, and per
// group accomplished when its rate reaches a threshold.
//
// Seeds: episode i of every task uses seed first_seed + i (+ engine.seed), first_seed
// 1,000,000 by default, so evaluation scenes are never the scenes `demogen collect` and
// `demogen generate` drew their demonstrations from (seeds 0, 1, ... by default).
//
// What it writes into the run directory:
//   results.json, results.csv, results.md   per task and per group (the ✓/✗ table and rates);
//                                            results.json also per episode: success, the success
//                                            distance at its nearest and at the end, the hand's path
//   videos/<task>/episode_<i>.mp4            rollouts of the first `videos` episodes per task
//   metrics.jsonl                            one "eval.task" line per task
#include "eval_job.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "camera_settings.h"
#include "demogen/core/data/video_writer.h"
#include "demogen/core/host.h"
#include "demogen/core/jobs/trained_plugin.h"
#include "demogen/core/logging.h"
#include "demogen/core/progress.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/policy_learner.h"
#include "demogen/simulator.h"
#include "experts_job.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSchema = R"schema(
[checkpoint]
type = "string"
doc = "the checkpoint to load: what `demogen train` saved (runs/train-<time>/checkpoint)"
default = ""

[ensemble]
type = "string[]"
doc = "more checkpoints of the same policy plugin (other training seeds, say): every step each policy acts on the same observation and the episode takes the mean of their actions; empty: the checkpoint alone"
default = []

[config_from_checkpoint]
type = "bool"
doc = "build the policy with the [policy_learner.config] of the train run that saved the checkpoint (its config.resolved.toml), so the architecture matches; false, or no such file: this run's config"
default = true

[episodes]
type = "int"
doc = "seeded episodes per task"
default = 50
min = 1
max = 100000

[first_seed]
type = "int"
doc = "seed of the first episode; episode i uses first_seed + i (plus engine.seed), apart from collect's 0, 1, ..."
default = 1000000
min = 0

[threshold]
type = "float"
doc = "a group (and a task) is accomplished when its success rate reaches this"
default = 0.5
min = 0.0
max = 1.0

[videos]
type = "int"
doc = "rollout mp4s of the first this many episodes per task (0: none)"
default = 2
min = 0

[images]
type = "bool"
doc = "render the camera every step and give the frame to the policy (a state policy needs none)"
default = false

[camera]
type = "string"
doc = "camera name of the frames given to the policy (Observation::images key)"
default = "agentview"

[stop_at_success]
type = "bool"
doc = "end an episode at its first success (success at any step is the criterion either way)"
default = true
)schema";

// control steps per second of a scene (80 for MetaWorld)
double ControlRate(const Scene& scene) { return 1.0 / (scene.physics.timestep * scene.physics.substeps); }

struct EvalSettings {
  std::string checkpoint;
  std::vector<std::string> ensemble;  // more checkpoints whose actions are averaged with the first's
  int episodes = 50;
  uint64_t first_seed = 1000000;
  double threshold = 0.5;
  int videos = 2;
  bool images = false;
  std::string camera_name;
  Camera camera;
  bool stop_at_success = true;
};

constexpr int kPathStride = 10;  // control steps between the hand positions an episode's record keeps

struct EpisodeOutcome {
  uint64_t seed = 0;
  bool success = false;
  int first_success = -1;
  int steps = 0;
  std::string video;  // relative to the run directory; empty when none
  // what a failed episode came to: the success predicate's distance at its nearest and at the
  // end, and the hand (obs[0:3]) every kPathStride steps and at the end
  double nearest = 0, final_distance = 0;
  std::vector<std::array<double, 3>> hand_path;
};

// one rollout of the policy; `video_path` empty: no video
Expected<EpisodeOutcome> RunEpisode(tasks::TaskEnv& env, const std::vector<std::shared_ptr<PolicyLearner>>& policies,
                                    const EvalSettings& s, const std::string& policy_name, uint64_t seed,
                                    const fs::path& video_path) {
  EpisodeOutcome out;
  out.seed = seed;
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> obs, env.Reset(seed));
  for (const auto& policy : policies) DEMOGEN_RETURN_IF_ERROR(policy->BeginEpisode(env.task().info.instruction));
  std::unique_ptr<data::VideoWriter> video;
  if (!video_path.empty()) {
    data::VideoOptions options;
    options.fps = ControlRate(env.scene());
    DEMOGEN_ASSIGN_OR_RETURN(data::VideoWriter v, data::VideoWriter::Create(video_path, s.camera.width, s.camera.height, options));
    video = std::make_unique<data::VideoWriter>(std::move(v));
  }
  const int horizon = env.task().horizon;
  auto hand = [](const std::vector<double>& o) { return std::array<double, 3>{o[0], o[1], o[2]}; };
  out.nearest = std::numeric_limits<double>::infinity();
  out.hand_path.push_back(hand(obs));
  for (int t = 0; t < horizon; ++t) {
    Observation observation;
    observation.state = obs;
    if (s.images || video) {
      DEMOGEN_ASSIGN_OR_RETURN(Image frame, env.simulator().Render(s.camera));
      if (video) DEMOGEN_RETURN_IF_ERROR(video->Write(frame));
      if (s.images) observation.images.emplace(s.camera_name, std::move(frame));
    }
    Action action(4, 0.0);
    for (size_t k = 0; k < policies.size(); ++k) {
      DEMOGEN_ASSIGN_OR_RETURN(Action a, policies[k]->Act(observation));
      if (a.size() != 4 || !std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); })) {
        std::string values;
        for (double x : a) values += (values.empty() ? "" : ", ") + std::to_string(x);
        return InvalidArgumentError(policy_name + (policies.size() > 1 ? " (ensemble member " + std::to_string(k) + ")" : "") +
                                    ": Act returned [" + values + "] at step " + std::to_string(t) + " (seed " +
                                    std::to_string(seed) + "); a policy must return 4 finite values [dx, dy, dz, grip] in [-1, 1]");
      }
      for (size_t i = 0; i < 4; ++i) action[i] += a[i] / static_cast<double>(policies.size());
    }
    DEMOGEN_ASSIGN_OR_RETURN(tasks::StepResult step, env.Step(action));
    obs = std::move(step.observation);
    out.steps = t + 1;
    out.nearest = std::min(out.nearest, step.success_distance);
    out.final_distance = step.success_distance;
    if (out.steps % kPathStride == 0) out.hand_path.push_back(hand(obs));
    if (step.success && out.first_success < 0) {
      out.first_success = t + 1;
      out.success = true;
      if (s.stop_at_success) break;
    }
  }
  if (out.steps % kPathStride != 0) out.hand_path.push_back(hand(obs));
  if (video) {
    // the last frame: the state the final action led to
    DEMOGEN_ASSIGN_OR_RETURN(Image frame, env.simulator().Render(s.camera));
    DEMOGEN_RETURN_IF_ERROR(video->Write(frame));
    DEMOGEN_RETURN_IF_ERROR(video->Close());
  }
  return out;
}

struct Tally {
  std::vector<std::string> tasks;
  int episodes = 0;
  int successes = 0;
};

std::string Rate(double rate, Interval ci) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f | [%.2f, %.2f]", rate, ci.low, ci.high);
  return buf;
}

}  // namespace

Status RunEvalJob(JobContext& context) {
  DEMOGEN_ASSIGN_OR_RETURN(Config section, context.config().Section("eval"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(auto names, section.GetStringArray("tasks"));
  DEMOGEN_ASSIGN_OR_RETURN(auto selected, SelectTasks(suite, names));
  EvalSettings s;
  s.checkpoint = *section.GetString("checkpoint");
  DEMOGEN_ASSIGN_OR_RETURN(s.ensemble, section.GetStringArray("ensemble"));
  s.episodes = static_cast<int>(*section.GetInt("episodes"));
  s.first_seed = static_cast<uint64_t>(*section.GetInt("first_seed") + context.config().seed);
  s.threshold = *section.GetDouble("threshold");
  s.videos = static_cast<int>(*section.GetInt("videos"));
  s.images = *section.GetBool("images");
  s.camera_name = *section.GetString("camera");
  DEMOGEN_ASSIGN_OR_RETURN(s.camera, ReadCamera(section, "eval"));
  s.stop_at_success = *section.GetBool("stop_at_success");
  if (s.checkpoint.empty()) {
    return InvalidArgumentError("eval.checkpoint is empty: give the checkpoint a train run saved, e.g. "
                                "--checkpoint runs/train-<time>/checkpoint");
  }
  std::error_code ec;
  if (!fs::exists(s.checkpoint, ec)) {
    return InvalidArgumentError("eval.checkpoint: '" + s.checkpoint + "' does not exist (give the checkpoint a "
                                "train run saved, e.g. runs/train-<time>/checkpoint)");
  }

  // the policy, built as it was trained (the train run's config beside the checkpoint), loaded;
  // an ensemble's other checkpoints each the same way
  const PluginInfo& plugin = *context.config().plugins.at(std::string(PolicyLearner::kKind)).info;
  std::vector<std::string> checkpoints = {s.checkpoint};
  checkpoints.insert(checkpoints.end(), s.ensemble.begin(), s.ensemble.end());
  std::vector<std::shared_ptr<PolicyLearner>> policies;
  std::string config_source;
  for (size_t k = 0; k < checkpoints.size(); ++k) {
    const std::string& checkpoint = checkpoints[k];
    const std::string key = k == 0 ? "eval.checkpoint" : "eval.ensemble[" + std::to_string(k - 1) + "]";
    if (k > 0 && !fs::exists(checkpoint, ec)) {
      return InvalidArgumentError(key + ": '" + checkpoint + "' does not exist (every ensemble member is a checkpoint a train "
                                  "run of " + plugin.name + " saved)");
    }
    DEMOGEN_ASSIGN_OR_RETURN(CheckpointConfig built,
                             ConfigForCheckpoint("eval", checkpoint, PolicyLearner::kKind, plugin.name, "--policy",
                                                 context.config().plugins.at(std::string(PolicyLearner::kKind)).config,
                                                 *section.GetBool("config_from_checkpoint")));
    if (k == 0) config_source = built.source;
    HostLog().Info("eval: " + plugin.name + " configured from " + built.source);
    auto host = std::make_shared<PluginHost>("plugin." + plugin.name, context.run_dir().path(), "");
    DEMOGEN_ASSIGN_OR_RETURN(auto policy, CreatePlugin<PolicyLearner>(context.registry(), plugin, built.config, host));
    if (Status loaded = policy->Load(checkpoint); !loaded.ok()) {
      return loaded.WithPrefix(key + ": " + plugin.name + " (configured from " + built.source + ") could not load " + checkpoint);
    }
    policies.push_back(policy);
  }
  DEMOGEN_ASSIGN_OR_RETURN(auto simulator, context.Create<Simulator>());
  const std::string backend = context.config().plugins.at(std::string(Simulator::kKind)).info->name;
  const fs::path videos = fs::path(context.run_dir().path()) / "videos";

  HostLog().Info("eval: " + plugin.name + " (" + s.checkpoint +
                 (s.ensemble.empty() ? "" : " and " + std::to_string(s.ensemble.size()) + " more, their actions averaged") + ") on " +
                 std::to_string(selected.size()) +
                 " tasks x " + std::to_string(s.episodes) + " episodes on " + backend + ", seeds " +
                 std::to_string(s.first_seed) + ".." + std::to_string(s.first_seed + s.episodes - 1));
  ordered_json results = {{"policy", {{"plugin", plugin.name}, {"version", plugin.version}, {"config", config_source}}},
                          {"checkpoint", fs::absolute(s.checkpoint, ec).string()},
                          {"ensemble", s.ensemble},
                          {"simulator", backend},
                          {"episodes_per_task", s.episodes},
                          {"first_seed", s.first_seed},
                          {"seeds", "episode i uses seed first_seed + i"},
                          {"threshold", s.threshold},
                          {"images", s.images},
                          {"config_hash", context.config().Hash()},
                          {"tasks", ordered_json::object()},
                          {"groups", ordered_json::object()}};
  std::ostringstream task_table;
  task_table << "| task | group | episodes | successes | rate | 95% interval | accomplished | median first success step |\n"
             << "|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << "task,group,episodes,successes,rate,wilson_low,wilson_high,accomplished,median_first_success\n";
  std::vector<std::string> group_order;
  std::map<std::string, Tally> groups;
  int total_episodes = 0, total_successes = 0;
  Progress progress("eval", static_cast<int64_t>(selected.size()) * s.episodes, "episodes");
  for (const tasks::TaskDefinition* task : selected) {
    DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskEnv env, tasks::TaskEnv::Create(*simulator, *task));
    std::vector<EpisodeOutcome> outcomes;
    for (int e = 0; e < s.episodes; ++e) {
      const uint64_t seed = s.first_seed + static_cast<uint64_t>(e);
      fs::path video;
      if (e < s.videos) {
        fs::create_directories(videos / task->info.name, ec);
        if (ec) return UnavailableError("cannot create '" + (videos / task->info.name).string() + "': " + ec.message());
        video = videos / task->info.name / ("episode_" + std::to_string(e) + ".mp4");
      }
      auto outcome = RunEpisode(env, policies, s, plugin.name, seed, video);
      if (!outcome.ok()) return outcome.status().WithPrefix(task->info.name + " episode " + std::to_string(e));
      if (!video.empty()) outcome->video = fs::relative(video, context.run_dir().path()).string();
      outcomes.push_back(*outcome);
      progress.Tick(1, task->info.name);
    }
    // the task's rate, interval and median first success
    int successes = 0;
    std::vector<int> firsts;
    ordered_json per_episode = ordered_json::array();
    ordered_json video_list = ordered_json::array();
    for (const auto& o : outcomes) {
      successes += o.success ? 1 : 0;
      if (o.first_success > 0) firsts.push_back(o.first_success);
      ordered_json path = ordered_json::array();
      for (const auto& h : o.hand_path) path.push_back({h[0], h[1], h[2]});
      per_episode.push_back({{"seed", o.seed},
                             {"success", o.success},
                             {"first_success", o.first_success},
                             {"steps", o.steps},
                             {"nearest_distance", o.nearest},
                             {"final_distance", o.final_distance},
                             {"hand_every_" + std::to_string(kPathStride) + "_steps", path}});
      if (!o.video.empty()) video_list.push_back(o.video);
    }
    std::sort(firsts.begin(), firsts.end());
    const size_t n = firsts.size();
    const double median = n == 0 ? -1 : (n % 2 ? firsts[n / 2] : 0.5 * (firsts[n / 2 - 1] + firsts[n / 2]));
    const int episodes = static_cast<int>(outcomes.size());
    const double rate = episodes ? static_cast<double>(successes) / episodes : 0;
    const Interval ci = WilsonInterval(successes, episodes);
    const bool accomplished = rate >= s.threshold;
    results["tasks"][task->info.name] = {{"group", task->info.group},
                                         {"instruction", task->info.instruction},
                                         {"episodes", episodes},
                                         {"successes", successes},
                                         {"rate", rate},
                                         {"wilson95", {ci.low, ci.high}},
                                         {"accomplished", accomplished},
                                         {"median_first_success", median},
                                         {"videos", video_list},
                                         {"per_episode", per_episode}};
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %s | %d | %d | %s | %s | %g |\n", task->info.name.c_str(),
                  task->info.group.c_str(), episodes, successes, Rate(rate, ci).c_str(), accomplished ? "✓" : "✗", median);
    task_table << line;
    std::snprintf(line, sizeof line, "%s,%s,%d,%d,%.4f,%.4f,%.4f,%d,%g\n", task->info.name.c_str(),
                  task->info.group.c_str(), episodes, successes, rate, ci.low, ci.high, accomplished ? 1 : 0, median);
    csv << line;
    if (!groups.count(task->info.group)) group_order.push_back(task->info.group);
    Tally& g = groups[task->info.group];
    g.tasks.push_back(task->info.name);
    g.episodes += episodes;
    g.successes += successes;
    total_episodes += episodes;
    total_successes += successes;
    ordered_json metric = {{"event", "eval.task"}, {"task", task->info.name}, {"episodes", episodes},
                           {"successes", successes}, {"rate", rate}};
    DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(metric.dump()));
  }
  progress.Finish();

  // per group: the pooled rate of its tasks, accomplished at the threshold
  std::ostringstream group_table;
  group_table << "| group | tasks | episodes | successes | rate | 95% interval | accomplished |\n"
              << "|---|---|---|---|---|---|---|\n";
  int accomplished_groups = 0;
  for (const std::string& name : group_order) {
    const Tally& g = groups[name];
    const double rate = g.episodes ? static_cast<double>(g.successes) / g.episodes : 0;
    const Interval ci = WilsonInterval(g.successes, g.episodes);
    const bool accomplished = rate >= s.threshold;
    accomplished_groups += accomplished ? 1 : 0;
    results["groups"][name] = {{"tasks", g.tasks},     {"episodes", g.episodes},         {"successes", g.successes},
                               {"rate", rate},         {"wilson95", {ci.low, ci.high}}, {"accomplished", accomplished}};
    std::string task_list;
    for (const auto& t : g.tasks) task_list += (task_list.empty() ? "" : ", ") + t;
    group_table << "| " << name << " | " << task_list << " | " << g.episodes << " | " << g.successes << " | "
                << Rate(rate, ci) << " | " << (accomplished ? "✓" : "✗") << " |\n";
  }
  const double total_rate = total_episodes ? static_cast<double>(total_successes) / total_episodes : 0;
  results["total"] = {{"episodes", total_episodes},
                      {"successes", total_successes},
                      {"rate", total_rate},
                      {"groups_accomplished", accomplished_groups},
                      {"groups", group_order.size()}};
  char header[512];
  std::snprintf(header, sizeof header,
                "%s on %s, %d episodes per task (seeds %llu..%llu), success at any step within the horizon; "
                "accomplished at rate >= %.2f\n\n",
                plugin.name.c_str(), backend.c_str(), s.episodes, static_cast<unsigned long long>(s.first_seed),
                static_cast<unsigned long long>(s.first_seed + s.episodes - 1), s.threshold);
  const std::string md = std::string(header) + "Checkpoint: " + s.checkpoint +
                         (s.ensemble.empty() ? std::string() : " (an ensemble with " + std::to_string(s.ensemble.size()) + " more, actions averaged)") +
                         "\n\n" + group_table.str() + "\n" +
                         task_table.str() + "\ntotal: " + std::to_string(total_successes) + "/" +
                         std::to_string(total_episodes) + ", groups accomplished: " +
                         std::to_string(accomplished_groups) + "/" + std::to_string(group_order.size()) + "\n";
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.json", results.dump(2) + "\n"));
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.csv", csv.str()));
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.md", md));
  std::printf("\n%s\nresults: %s\n", md.c_str(), context.run_dir().File("results.json").c_str());
  return OkStatus();
}

Job EvalJob() {
  Job job;
  job.name = "eval";
  job.doc = "Evaluate a trained policy on a task set: seeded episodes, per-task rates, per-group verdicts";
  job.required_kinds = {std::string(PolicyLearner::kKind), std::string(Simulator::kKind)};
  job.run = RunEvalJob;
  job.default_config = "eval.toml";
  job.flags = {
      {"policy", "policy_learner.plugin", "policy learner plugin (policy-bc, ...)", false},
      {"checkpoint", "eval.checkpoint", "the checkpoint a train run saved (runs/train-<time>/checkpoint)", false},
      {"simulator", "simulator.plugin", "simulator plugin (simulator-mujoco, simulator-bullet, ...)", false},
      {"tasks", "eval.tasks", "comma-separated task or set names (fold1, fold2, door-group, ...)", true},
      {"episodes", "eval.episodes", "seeded episodes per task", false},
      {"first-seed", "eval.first_seed", "seed of episode 0 (episode i uses it + i)", false},
      {"threshold", "eval.threshold", "success rate at which a group counts as accomplished", false},
      {"videos", "eval.videos", "rollout videos per task", false},
      {"images", "eval.images", "render frames for the policy (true|false)", false},
  };
  return job;
}

std::string EvalSchema() { return TaskSetSchema() + kSchema + CameraSchema(); }

}  // namespace demogen::core
