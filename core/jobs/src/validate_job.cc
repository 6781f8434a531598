// The validate job: generated demos checked before a policy learns from them (the step the
// paper names as missing; MimicGen and VideoAgent have one). Each demo's labelled actions are
// replayed in the simulator from the demo's initial state (its task's scene at its seed), and
// the replay is judged from the expanded prompt and the scene alone
// (demogen/core/tasks/demo_judge.h): physical laws, accomplishment, consistency, the automatic
// analogue of the paper's Table 3. Accepted demos are copied into a dataset a policy trains on.
//
// The judge never reads the task's success predicate. The predicate is run on the replay only
// to measure the judge (its precision and recall in validation.json); validate.judge =
// "predicate" accepts by it instead: an ORACLE ablation, never a DemoGen result.
//
// What it writes into the run directory:
//   dataset.hdf5      the accepted demos, as the label job wrote them (DatasetWriter, atomic)
//   validation.json   per demo: the three verdicts, the faults, the judge's reasoning, the
//                     predicate on the replay; totals, rates, precision and recall
#include "validate_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "demogen/core/data/dataset_reader.h"
#include "demogen/core/data/dataset_writer.h"
#include "demogen/core/host.h"
#include "demogen/core/logging.h"
#include "demogen/core/progress.h"
#include "demogen/core/run_dir.h"
#include "demogen/core/tasks/demo_judge.h"
#include "demogen/core/tasks/recording_simulator.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"
#include "experts_job.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSchema = R"schema(
[dataset]
type = "string"
doc = "the labelled demos: dataset.hdf5 of a `demogen label` run"
default = ""

[records]
type = "string"
doc = "the generate run's records/ folder (each demo's expanded prompt and generator metadata); empty: the folder the label run's frames came from"
default = ""

[judge]
type = "string"
doc = "\"scene\": judged from the prompt and the scene (the DemoGen judge); \"predicate\": accepted when the task's success predicate held on the replay (an ORACLE ablation); \"none\": every demo accepted (the verdicts still measured)"
default = "scene"

[require]
type = "string[]"
doc = "the verdicts a demo needs to be accepted: any of \"physical\", \"consistent\", \"accomplished\""
default = ["physical", "consistent", "accomplished"]

[progress]
type = "float"
doc = "accomplished: a jointed part at least this share of the way to the other end of its range (scenes without a goal marker)"
default = 0.15
min = 0.0
max = 1.0

[goal_progress]
type = "float"
doc = "accomplished: a jointed part at least this share of the way to the joint value that brings it nearest the goal marker"
default = 0.5
min = 0.0
max = 1.0

[goal_fraction]
type = "float"
doc = "accomplished: the object or hand ends within this share of its starting distance from the goal marker"
default = 0.35
min = 0.0
max = 1.0

[goal_radius_m]
type = "float"
doc = "accomplished: ... and within this distance of the goal marker (metres)"
default = 0.1
min = 0.0

[penetration_m]
type = "float"
doc = "physical: geometry of a free object, or a fingertip, deeper than this inside fixed geometry is a fault (metres)"
default = 0.015
min = 0.0

[joint_limit_fraction]
type = "float"
doc = "physical: a joint beyond its range by more than this share of its span is a fault. MuJoCo's limits are soft: the executed actions of fold 1's few-shot generation take drawer-open's slide 17% and door-lock's hinge 40% of their span past their stops"
default = 0.5
min = 0.0

[max_step_motion_m]
type = "float"
doc = "physical: a body or the hand moving more than this in one control step is a fault (metres)"
default = 0.05
min = 0.0

[steps_per_action]
type = "int"
doc = "control steps each labelled action is held for; 0: from the generator's metadata (executed steps / transitions), else 1"
default = 0
min = 0

[images]
type = "bool"
doc = "copy the demos' frames into the accepted dataset (an image policy reads them)"
default = true

[camera]
type = "string"
doc = "camera name of the frames: obs/<camera>_image"
default = "agentview"
)schema";

Expected<nlohmann::json> ReadJsonFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path.string() + ": cannot be read");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgumentError(path.string() + ": not a JSON object");
  return j;
}

std::vector<std::string> Strings(const nlohmann::json& j) {
  std::vector<std::string> out;
  if (j.is_array()) {
    for (const auto& v : j) {
      if (v.is_string()) out.push_back(v.get<std::string>());
    }
  }
  return out;
}

struct Record {
  ExpandedPrompt prompt;
  int64_t executed_steps = -1;
};

// the generate run's records, by task and seed
Expected<std::map<std::pair<std::string, uint64_t>, Record>> ReadRecords(const fs::path& dir) {
  std::map<std::pair<std::string, uint64_t>, Record> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return NotFoundError("validate.records: " + dir.string() +
                         " is not a folder; give the records/ folder of the `demogen generate` run the demos came from");
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    DEMOGEN_ASSIGN_OR_RETURN(nlohmann::json r, ReadJsonFile(entry.path()));
    if (!r.contains("prompt") || !r["prompt"].is_object() || !r.contains("seed") || !r["seed"].is_number_unsigned() ||
        !r.contains("task") || !r["task"].is_string()) {
      return InvalidArgumentError(entry.path().string() +
                                  ": a record of `demogen generate` has 'prompt' (an object), 'seed' and 'task'");
    }
    Record rec;
    const auto& p = r["prompt"];
    rec.prompt.instruction = p.value("instruction", "");
    rec.prompt.text = p.value("text", "");
    rec.prompt.objects = Strings(p.value("objects", nlohmann::json::array()));
    rec.prompt.actions = Strings(p.value("actions", nlohmann::json::array()));
    rec.prompt.context = Strings(p.value("context", nlohmann::json::array()));
    rec.prompt.task = p.value("task", "");
    if (r.contains("generator_metadata") && r["generator_metadata"].is_object() &&
        r["generator_metadata"].contains("executed_steps") && r["generator_metadata"]["executed_steps"].is_number()) {
      rec.executed_steps = r["generator_metadata"]["executed_steps"].get<int64_t>();
    }
    out[{r["task"].get<std::string>(), r["seed"].get<uint64_t>()}] = rec;
  }
  return out;
}

struct Rates {
  int64_t n = 0, physical = 0, consistent = 0, accomplished = 0, accepted = 0, truth = 0, accepted_and_truth = 0;

  void Add(const tasks::DemoVerdict& v, bool accepted, bool truth) {
    ++n;
    physical += v.physical;
    consistent += v.consistent;
    accomplished += v.accomplished;
    this->accepted += accepted;
    this->truth += truth;
    accepted_and_truth += accepted && truth;
  }
  ordered_json Json() const {
    auto rate = [&](int64_t k) { return n > 0 ? ordered_json(static_cast<double>(k) / n) : ordered_json(nullptr); };
    return {{"demos", n},
            {"physical", physical},
            {"consistent", consistent},
            {"accomplished", accomplished},
            {"accepted", accepted},
            {"predicate_on_replay", truth},
            {"accepted_and_predicate", accepted_and_truth},
            {"physical_rate", rate(physical)},
            {"consistent_rate", rate(consistent)},
            {"accomplished_rate", rate(accomplished)},
            {"acceptance_rate", rate(accepted)},
            {"predicate_rate", rate(truth)},
            // of the accepted demos, the share the predicate holds on; of those it holds on, the share accepted
            {"precision", accepted > 0 ? ordered_json(static_cast<double>(accepted_and_truth) / accepted) : ordered_json(nullptr)},
            {"recall", truth > 0 ? ordered_json(static_cast<double>(accepted_and_truth) / truth) : ordered_json(nullptr)}};
  }
};

Status RunValidateJob(JobContext& context) {
  const auto wall_start = std::chrono::steady_clock::now();
  const RunConfig& config = context.config();
  DEMOGEN_ASSIGN_OR_RETURN(Config section, config.Section("validate"));
  const fs::path dataset_path = *section.GetString("dataset");
  const std::string judge = *section.GetString("judge");
  const std::vector<std::string> require = *section.GetStringArray("require");
  const std::string camera = *section.GetString("camera");
  const bool images = *section.GetBool("images");
  const int64_t steps_setting = *section.GetInt("steps_per_action");
  if (judge != "scene" && judge != "predicate" && judge != "none") {
    return InvalidArgumentError("validate.judge = \"" + judge + "\"; give \"scene\", \"predicate\" (an ORACLE ablation) or \"none\"");
  }
  for (const auto& r : require) {
    if (r != "physical" && r != "consistent" && r != "accomplished") {
      return InvalidArgumentError("validate.require names \"" + r + "\"; give any of \"physical\", \"consistent\", \"accomplished\"");
    }
  }
  auto required = [&](const char* verdict) { return std::find(require.begin(), require.end(), verdict) != require.end(); };
  tasks::JudgeSettings settings;
  settings.progress = *section.GetDouble("progress");
  settings.goal_progress = *section.GetDouble("goal_progress");
  settings.goal_fraction = *section.GetDouble("goal_fraction");
  settings.goal_radius_m = *section.GetDouble("goal_radius_m");
  settings.penetration_m = *section.GetDouble("penetration_m");
  settings.joint_limit_fraction = *section.GetDouble("joint_limit_fraction");
  settings.max_step_motion_m = *section.GetDouble("max_step_motion_m");
  if (dataset_path.empty()) {
    return InvalidArgumentError("validate.dataset is empty: give the labelled demos, e.g. --dataset runs/label-<time>/dataset.hdf5");
  }
  auto opened = data::DatasetReader::Open(dataset_path);
  if (!opened.ok()) return opened.status().WithPrefix("validate.dataset");
  data::DatasetReader reader = std::move(*opened);
  std::string records_setting = *section.GetString("records");
  fs::path records_dir = records_setting;
  if (records_dir.empty()) {
    const auto& attrs = reader.attributes();
    auto frames = attrs.find("frames_file");
    if (frames == attrs.end()) {
      return InvalidArgumentError("validate.records is empty and " + dataset_path.string() +
                                  " does not name the frames file it was labelled from; give --records "
                                  "runs/generate-<time>/records");
    }
    records_dir = fs::path(frames->second).parent_path() / "records";
  }
  DEMOGEN_ASSIGN_OR_RETURN(auto records, ReadRecords(records_dir));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(Config{}));
  DEMOGEN_ASSIGN_OR_RETURN(auto simulator, context.Create<Simulator>());
  tasks::RecordingSimulator recorder(*simulator);  // the readouts of every replay, for the judge
  const PluginInfo& simulator_info = *config.plugins.at("simulator").info;

  data::DatasetInfo info;
  info.env_args = reader.env_args();
  info.fps = reader.fps();
  for (const auto& [key, value] : reader.attributes()) {
    if (key != "provenance" && key != "demogen_version" && key != "created" && key != "complete") info.attributes[key] = value;
  }
  const auto provenance = reader.attributes().find("provenance");
  info.provenance = provenance != reader.attributes().end() ? provenance->second : "generated";
  info.attributes["validated_from"] = fs::absolute(dataset_path).string();
  info.attributes["validation_judge"] = judge;
  info.attributes["config_hash"] = config.Hash();
  if (judge == "predicate") info.attributes["oracle_ablation"] = "true";
  const fs::path out_path = context.run_dir().File("dataset.hdf5");
  DEMOGEN_ASSIGN_OR_RETURN(data::DatasetWriter writer, data::DatasetWriter::Create(out_path, info));

  std::string built_task;
  std::optional<tasks::TaskEnv> env;
  Rates total;
  std::map<std::string, Rates> per_task;
  ordered_json demos = ordered_json::array();
  Progress progress("validate", static_cast<int64_t>(reader.demos().size()), "demos");
  for (const std::string& name : reader.demos()) {
    const std::string where = dataset_path.string() + ": " + name;
    DEMOGEN_ASSIGN_OR_RETURN(Episode episode, reader.ReadEpisode(name));
    DEMOGEN_ASSIGN_OR_RETURN(const tasks::TaskDefinition* task, suite.Find(episode.task.name));
    auto record = records.find({episode.task.name, episode.seed});
    if (record == records.end()) {
      return NotFoundError(where + " (task " + episode.task.name + ", seed " + std::to_string(episode.seed) +
                           ") has no record in " + records_dir.string() + "; give the records of the generate run it came from");
    }
    if (built_task != task->info.name) {
      DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskEnv created, tasks::TaskEnv::Create(recorder, *task));
      env.emplace(std::move(created));
      built_task = task->info.name;
    }
    int steps_per_action = static_cast<int>(steps_setting);
    if (steps_per_action == 0) {
      const int64_t executed = record->second.executed_steps;
      const int64_t n = static_cast<int64_t>(episode.actions.size());
      steps_per_action = executed > 0 && n > 0 ? static_cast<int>(std::max<int64_t>(1, std::llround(double(executed) / n))) : 1;
    }
    // the replay, from the demo's initial state
    DEMOGEN_RETURN_IF_ERROR(env->Reset(episode.seed).status().WithPrefix(where + ": replay"));
    std::vector<Action> replayed;
    bool cut = false;
    for (const Action& a : episode.actions) {
      Action clean = a;
      clean.resize(4, 0.0);
      for (double& v : clean) v = std::isfinite(v) ? v : 0.0;
      if (env->steps() + steps_per_action > task->horizon) {
        cut = true;
        break;
      }
      for (int k = 0; k < steps_per_action; ++k) {
        auto stepped = env->Step(clean);
        if (!stepped.ok()) return stepped.status().WithPrefix(where + ": replay");
      }
      replayed.push_back(a);
    }
    const std::vector<Readout>& readouts = recorder.readouts();
    DEMOGEN_ASSIGN_OR_RETURN(tasks::DemoVerdict verdict,
                             tasks::JudgeDemo(env->scene(), task->goal_site, record->second.prompt, readouts, replayed,
                                              steps_per_action, settings));
    // the predicate on the replay: the judge's measure, never its input (except the ORACLE ablation)
    DEMOGEN_ASSIGN_OR_RETURN(tasks::Judgement truth, tasks::Judge(*task, env->episode(), readouts));
    bool accepted = true;
    if (judge == "scene") {
      accepted = (!required("physical") || verdict.physical) && (!required("consistent") || verdict.consistent) &&
                 (!required("accomplished") || verdict.accomplished);
    } else if (judge == "predicate") {
      accepted = truth.accomplished;
    }
    total.Add(verdict, accepted, truth.accomplished);
    per_task[task->info.name].Add(verdict, accepted, truth.accomplished);
    std::string written;
    if (accepted) {
      if (images) {
        auto shape = reader.Frames(name, camera);
        if (!shape.ok()) return shape.status().WithPrefix(where + " (validate.images = true copies the frames)");
        for (int64_t t = 0; t < shape->frames; ++t) {
          DEMOGEN_ASSIGN_OR_RETURN(Image frame, reader.ReadFrame(name, camera, t));
          episode.video.frames.push_back(std::move(frame));
        }
      }
      DEMOGEN_ASSIGN_OR_RETURN(written, writer.Append(episode, camera));
    }
    demos.push_back({{"demo", name},
                     {"task", task->info.name},
                     {"seed", episode.seed},
                     {"physical", verdict.physical},
                     {"consistent", verdict.consistent},
                     {"accomplished", verdict.accomplished},
                     {"accepted", accepted},
                     {"accepted_as", written.empty() ? ordered_json(nullptr) : ordered_json(written)},
                     {"predicate_on_replay", truth.accomplished},
                     {"faults", verdict.faults},
                     {"subject", verdict.subject},
                     {"why", verdict.why},
                     {"measure", verdict.measure},
                     {"steps_per_action", steps_per_action},
                     {"cut_at_horizon", cut}});
    progress.Tick(1, name + (accepted ? " accepted" : " rejected"));
  }
  progress.Finish();
  DEMOGEN_RETURN_IF_ERROR(writer.Commit());

  ordered_json tasks_json = ordered_json::object();
  for (const auto& [task, rates] : per_task) tasks_json[task] = rates.Json();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ordered_json summary = {{"dataset", fs::absolute(dataset_path).string()},
                          {"records", records_dir.string()},
                          {"accepted_dataset", out_path.string()},
                          {"judge", judge},
                          {"oracle", judge == "predicate"},
                          {"require", require},
                          {"simulator", simulator_info.name + " " + simulator_info.version},
                          {"settings", {{"progress", settings.progress}, {"goal_progress", settings.goal_progress},
                                        {"goal_fraction", settings.goal_fraction},
                                        {"goal_radius_m", settings.goal_radius_m}, {"penetration_m", settings.penetration_m},
                                        {"joint_limit_fraction", settings.joint_limit_fraction},
                                        {"max_step_motion_m", settings.max_step_motion_m}}},
                          {"total", total.Json()},
                          {"tasks", tasks_json},
                          {"demos", demos},
                          {"wall_s", wall_s},
                          {"config_hash", config.Hash()}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("validation.json", summary.dump(2) + "\n"));
  std::printf("validated %lld demos (judge %s%s): physical %lld, consistent %lld, accomplished %lld, accepted %lld; "
              "the predicate holds on %lld replays\naccepted: %s\nsummary: %s\n",
              static_cast<long long>(total.n), judge.c_str(), judge == "predicate" ? ", ORACLE ablation" : "",
              static_cast<long long>(total.physical), static_cast<long long>(total.consistent),
              static_cast<long long>(total.accomplished), static_cast<long long>(total.accepted),
              static_cast<long long>(total.truth), out_path.c_str(), context.run_dir().File("validation.json").c_str());
  return OkStatus();
}

}  // namespace

Job ValidateJob() {
  Job job;
  job.name = "validate";
  job.doc = "Replay labelled generated demos in the simulator and keep those the judge accepts (physical, consistent, accomplished)";
  job.required_kinds = {"simulator"};
  job.run = RunValidateJob;
  job.default_config = "validate.toml";
  job.flags = {
      {"dataset", "validate.dataset", "dataset.hdf5 of a label run", false},
      {"records", "validate.records", "the generate run's records/ folder (default: from the dataset's frames_file)", false},
      {"judge", "validate.judge", "scene (default), predicate (ORACLE ablation) or none", false},
  };
  return job;
}

std::string ValidateSchema() { return kSchema; }

}  // namespace demogen::core
