// The experiment job: the paper's experiment in one run. For each split (a few-shot task set
// and the zero-shot set evaluated against it):
//   1. collect   the few-shot tasks' scripted experts (frames included)
//   2. train     the configured dynamics labeler on those experts only
//   3. generate  demos of every zero-shot task from its sentence, the planner shown the
//                few-shot tasks' examples only
//   4. label     each zero-shot task's generated frames with the trained labeler
//   5. train     the configured policy (a) on the few-shot experts only (the paper's baseline,
//                experiment.baseline) and (b) on the experts plus the labelled generated demos
//                (experiment.generated; false skips 2-4 and (b))
//   6. eval      each policy on the zero-shot tasks (and on the few-shot tasks)
// Every stage is the engine's own job (`demogen run` of a stage config, in a child process),
// so a stage is exactly what its verb does by hand.
//
// The stage cache: a stage's config (its job's table and only the plugin sections that job
// uses, with its inputs' folders) is hashed; the stage runs in <cache_dir>/<stage>-<hash>/ and
// is complete only when stage.json is written there (atomically, after the job succeeded).
// An unchanged stage is taken from the cache; a folder without stage.json (a killed or failed
// run) is emptied and run again. The inputs' folders carry their own hashes, so changing one
// plugin's config re-runs that stage and what is downstream of it, nothing else. Stages take
// a lock (<stage>-<hash>.lock) so two experiments sharing a cache never run one stage twice.
//
// What it writes into the run directory:
//   stages.json   every stage: what it is, its job, folder, hash, cached or run, wall seconds
//   results.json  per split: the groups accomplished and per-task rates (Wilson 95%) of each
//                 policy on the few-shot and zero-shot tasks, the generated demos' counts,
//                 the provenance (labeler, planner, generator, policy, simulator; oracle or not)
//   results.md    the same as tables (the paper's Table 4 and per-task rates)
#include "experiment_job.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "demogen/core/config_file.h"
#include "demogen/core/job.h"
#include "demogen/core/logging.h"
#include "demogen/core/paths.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/plan_derivation.h"
#include "demogen/core/text.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/plugin_abi.h"
#include "demogen/policy_learner.h"
#include "child_process.h"
#include "experiment_report.h"
#include "experts_job.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSchema = R"schema(
[few_shot]
type = "string[]"
doc = "one entry per split: the few-shot tasks whose experts are collected (task or set names, comma-separated within an entry: \"fold2\", \"drawer-open,door-open\")"
default = ["fold2", "fold1"]

[zero_shot]
type = "string[]"
doc = "one entry per split, paired with few_shot: the tasks planned, generated and evaluated zero-shot (no expert of them is collected)"
default = ["fold1", "fold2"]

[experts]
type = "int"
doc = "expert demos collected per few-shot task (train holds train.validation_episodes of them out for validation)"
default = 22
min = 1

[demos]
type = "int"
doc = "demos generated per zero-shot task"
default = 20
min = 1

[generate_first_seed]
type = "int"
doc = "seed of generated demo 0 (demo i uses it + i)"
default = 100
min = 0

[eval_episodes]
type = "int"
doc = "seeded evaluation episodes per task"
default = 50
min = 1

[eval_first_seed]
type = "int"
doc = "seed of evaluation episode 0 (episode i uses it + i)"
default = 2000000
min = 0

[width]
type = "int"
doc = "frame width of the expert demos, the generated videos and the evaluation renders"
default = 128
min = 16
max = 1024

[height]
type = "int"
doc = "frame height of the expert demos, the generated videos and the evaluation renders"
default = 128
min = 16
max = 1024

[labeler_play]
type = "int"
doc = "task-agnostic robot play for the labeler: episodes per few-shot task of `demogen collect --set collect.policy=\"play\"` (random reaches and gripper motions in the few-shot scenes, after a prefix of their experts), added to the labeler's training data only (never to the policy's); 0: the labeler learns from the experts alone"
default = 0
min = 0

[labeler_play_scenes]
type = "int"
doc = "task-agnostic robot play for the labeler in scenes assembled at random from the asset library: episodes in all of `demogen collect --set collect.policy=\"play\" --set collect.scenes=\"random\"` (a fixture of configs/tasks/common moved, turned and opened, an object placed; no task file is read), added to the labeler's training data only; 0: none. Independent of labeler_play"
default = 0
min = 0

[labeler_time_limit_s]
type = "float"
doc = "train.time_limit_s of the labeler's training (0: the labeler's own step budget only)"
default = 1800.0
min = 0.0

[policy_time_limit_s]
type = "float"
doc = "train.time_limit_s of each policy's training (0: the policy's own step budget only); a step budget (e.g. policy_learner.config.max_steps) compares rows whatever loads the machine"
default = 3600.0
min = 0.0

[baseline]
type = "bool"
doc = "also train and evaluate the paper's baseline: the policy on the few-shot experts only"
default = true

[few_shot_data]
type = "string"
doc = "what the policy trained with the generated demos learns of the few-shot tasks: \"experts\", their scripted experts (beside the zero-shot tasks' labelled demos); \"generated\", demos generated from their sentences (seeds generate_first_seed..) and labelled by the learned labeler like the zero-shot tasks', so that every action the policy learns is a label of one labeler (the paper: the pipeline 'uses the generated demonstrations, covering both few-shot and zero-shot tasks'); \"both\", the experts and those demos. The baseline learns from the experts whatever this says; with generated = false it says nothing"
default = "experts"
choices = ["experts", "generated", "both"]

[generated]
type = "bool"
doc = "generate, label and train on the zero-shot tasks' demos (the paper's pipeline); false: the experts-only baseline alone (no labeler, no generation; needs baseline = true), e.g. for a state policy no labeler can feed"
default = true

[policy_seeds]
type = "int"
doc = "train each policy this many times, the first with [policy_learner.config]'s seed and each other with the next seed (policy_learner.config.seed + 1, + 2, ...); the evaluation acts with the mean of their actions (eval.ensemble). 1: one policy"
default = 1
min = 1
max = 16

[evaluate_few_shot]
type = "bool"
doc = "evaluate each policy on the few-shot tasks too (else on the zero-shot tasks only)"
default = true

[record_oracle_actions]
type = "bool"
doc = "the generator records the executed actions and the true hand (video_generator.config.record_oracle_actions), against which the label job measures the labels (the report's Table 5); the label job gives them to an ORACLE labeler only, never to a learned one. Forced on for an ORACLE labeler, which needs them"
default = true

[generate_simulator]
type = "string"
doc = "simulator plugin the demos are generated in (e.g. simulator-bullet, to evaluate in another backend than the one that generated); empty: [simulator]'s"
default = ""

[validate]
type = "bool"
doc = "validate the labelled demos (`demogen validate`: replay the labels in the simulator, judge the replay from the prompt and the scene) and train on the accepted ones only; the experiment file's [validate] table sets the judge (validate.judge = \"predicate\" is an ORACLE ablation). Off by default: the open-loop replay of learned labels rarely redoes the demo although the labels still teach the policy (README, \"Validation\")"
default = false

[cache_dir]
type = "string"
doc = "folder of the stage cache (relative to the working directory); empty: <engine.runs_dir>/stages"
default = ""
)schema";

// what a policy was trained on
constexpr const char* kExpertOnly = "expert_only";
constexpr const char* kGenerated = "expert_generated";

struct Stage {
  std::string label;  // for people: "fold1 · label drawer-close"
  std::string job;    // the engine job it runs
  toml::table doc;    // its run config
  std::string key;    // SHA-256 of what it depends on
  fs::path dir;       // where it runs (in the cache)
  bool cached = false;
  double wall_s = 0;
};

// `value` at the dotted `path` of `table`, creating tables on the way
template <typename T>
void SetPath(toml::table* table, const std::string& path, T value) {
  std::stringstream parts(path);
  std::vector<std::string> keys;
  for (std::string k; std::getline(parts, k, '.');) keys.push_back(k);
  toml::table* t = table;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    if (!t->get_as<toml::table>(keys[i])) t->insert_or_assign(keys[i], toml::table{});
    t = t->get_as<toml::table>(keys[i]);
  }
  t->insert_or_assign(keys.back(), std::move(value));
}

toml::array StringArray(const std::vector<std::string>& items) {
  toml::array a;
  for (const auto& s : items) a.push_back(s);
  return a;
}

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    size_t b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

// the run config of one stage: the experiment's [engine], a [run] naming `job`, only the
// plugin sections in `kinds`, and the experiment file's table of `job` (if any) as its base
Stage BaseStage(const RunConfig& experiment, const std::string& job, const std::vector<std::string>& kinds) {
  const toml::table& root = experiment.doc.table;
  Stage stage;
  stage.job = job;
  stage.doc.insert_or_assign("name", job);
  toml::table engine = *root.get_as<toml::table>("engine");
  // the command line's --plugin-path directories first, as this process searched them
  std::vector<std::string> paths = PluginRegistry::CommandLineDirs();
  paths.insert(paths.end(), experiment.plugin_paths.begin(), experiment.plugin_paths.end());
  engine.insert_or_assign("plugin_paths", StringArray(paths));
  stage.doc.insert_or_assign("engine", std::move(engine));
  stage.doc.insert_or_assign("run", toml::table{{"job", job}});
  for (const auto& kind : kinds) {
    if (const auto* section = root.get_as<toml::table>(kind)) stage.doc.insert_or_assign(kind, *section);
  }
  if (const auto* section = root.get_as<toml::table>(job)) stage.doc.insert_or_assign(job, *section);
  return stage;
}

// SHA-256 of a file's bytes ("" when unreadable), each file hashed once per process
std::string FileHash(const std::string& path) {
  static std::map<std::string, std::string> hashes;
  auto it = hashes.find(path);
  if (it != hashes.end()) return it->second;
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return hashes[path] = in ? Sha256Hex(bytes.str()) : std::string();
}

// SHA-256 of every file under `dir` (relative names and contents) but its documentation (*.md):
// the task suite as it shapes results
std::string TreeHash(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() != ".md") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  std::string text;
  for (const auto& f : files) text += fs::relative(f, dir).string() + " " + FileHash(f) + "\n";
  return Sha256Hex(text);
}

// The hash of what a stage's result depends on: its config (not how it logs, where the engine
// keeps runs or where it searched for plugins), each plugin it loads (name, version and the
// library's bytes) and the task suite's files. The engine's own job code is not hashed: after
// upgrading the engine, clear the stage cache.
Status Seal(PluginRegistry& registry, const std::string& tasks_hash, const fs::path& cache, const std::string& slug,
            Stage* stage) {
  toml::table keyed = stage->doc;
  if (auto* engine = keyed.get_as<toml::table>("engine")) {
    engine->erase("log_level");
    engine->erase("runs_dir");
    engine->erase("plugin_paths");
  }
  std::string text = CanonicalToml(keyed) + "\n# tasks " + tasks_hash;
  // generated demos depend on the plans the engine derives from the few-shot experts
  if (stage->job == "generate") text += "\n# plan derivation " + std::to_string(tasks::kDerivationRevision);
  for (const auto& kind : {"simulator", "prompt_expander", "video_generator", "dynamics_labeler", "policy_learner"}) {
    const toml::table* section = keyed.get_as<toml::table>(kind);
    if (section == nullptr) continue;
    auto info = registry.Find(kind, (*section)["plugin"].value_or(std::string()), (*section)["library"].value_or(std::string()));
    if (!info.ok()) return info.status().WithPrefix("experiment: stage '" + stage->label + "'");
    text += "\n# " + std::string(kind) + " " + (*info)->name + " " + (*info)->version + " " + FileHash((*info)->library_path);
  }
  stage->key = Sha256Hex(text);
  stage->dir = cache / (slug + "-" + stage->key.substr(0, 16));
  return OkStatus();
}

// "4.2 s", "12m05s"
std::string FormatSeconds(double seconds) {
  char buf[32];
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", seconds);
  } else {
    const long s = static_cast<long>(seconds + 0.5);
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  }
  return buf;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// an exclusive lock on `path` held while the object lives (not inherited by children)
class FileLock {
 public:
  explicit FileLock(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0) {
      status_ = UnavailableError("cannot open the stage lock '" + path.string() + "': " + std::strerror(errno));
    } else if (::flock(fd_, LOCK_EX) != 0) {
      status_ = UnavailableError("cannot lock '" + path.string() + "' (" + std::strerror(errno) +
                                 "): the stage cache needs a filesystem with flock; set experiment.cache_dir to a local "
                                 "folder");
    }
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  const Status& status() const { return status_; }

 private:
  int fd_;
  Status status_;
};

// runs a stage unless the cache holds it complete
Status RunStage(Stage* stage, size_t index, size_t count) {
  const std::string prefix = "experiment [" + std::to_string(index) + "/" + std::to_string(count) + "] " + stage->label;
  std::error_code ec;
  fs::create_directories(stage->dir.parent_path(), ec);
  if (ec) return UnavailableError("cannot create the stage cache '" + stage->dir.parent_path().string() + "': " + ec.message());
  FileLock lock(stage->dir.string() + ".lock");
  DEMOGEN_RETURN_IF_ERROR(lock.status());
  const fs::path marker = stage->dir / "stage.json";
  if (fs::exists(marker)) {
    auto done = nlohmann::json::parse(ReadText(marker), nullptr, false);
    if (!done.is_discarded() && done.value("key", "") == stage->key) {
      stage->cached = true;
      stage->wall_s = done.value("wall_s", 0.0);
      HostLog().Info(prefix + ": cached (" + stage->dir.string() + ")");
      return OkStatus();
    }
  }
  // a folder without its marker is what a killed or failed run left: nothing in it is kept
  if (fs::exists(stage->dir)) fs::remove_all(stage->dir, ec);
  fs::create_directories(stage->dir, ec);
  if (ec) return UnavailableError("cannot create '" + stage->dir.string() + "': " + ec.message());
  const fs::path config = stage->dir / "stage.toml";
  DEMOGEN_RETURN_IF_ERROR(WriteFileAtomic(config.string(), CanonicalToml(stage->doc)));
  DEMOGEN_ASSIGN_OR_RETURN(const std::string demogen, DemogenExecutable());
  HostLog().Info(prefix + ": running in " + stage->dir.string());
  FlushLogs();
  const auto start = std::chrono::steady_clock::now();
  DEMOGEN_ASSIGN_OR_RETURN(pid_t pid, SpawnChild({demogen, "run", config.string(), "--out", stage->dir.string()},
                                                 stage->dir / "stdout.txt", /*stderr_too=*/false));
  DEMOGEN_ASSIGN_OR_RETURN(int code, WaitChild(pid));
  stage->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (code != 0) {
    return InternalError("stage '" + stage->label + "' (demogen run " + config.string() + ") " + ExitText(code) +
                         "; its log is " + (stage->dir / "run.log").string() + ", which ends:\n" +
                         Tail(stage->dir / "run.log", 8));
  }
  ordered_json done = {{"label", stage->label}, {"job", stage->job}, {"key", stage->key}, {"wall_s", stage->wall_s}};
  DEMOGEN_RETURN_IF_ERROR(WriteFileAtomic(marker.string(), done.dump(2) + "\n"));
  HostLog().Info(prefix + ": done in " + FormatSeconds(stage->wall_s));
  return OkStatus();
}

Expected<nlohmann::json> ReadJson(const fs::path& path) {
  auto parsed = nlohmann::json::parse(ReadText(path), nullptr, false);
  if (parsed.is_discarded()) return DataLossError("'" + path.string() + "' is not readable JSON");
  return parsed;
}

// one policy's evaluation on one task set, as the report keeps it
ordered_json EvalSummary(const nlohmann::json& results, const fs::path& dir) {
  ordered_json out = {{"run", dir.string()}};
  const auto& total = results.at("total");
  out["episodes"] = total.at("episodes");
  out["successes"] = total.at("successes");
  out["groups_accomplished"] = total.at("groups_accomplished");
  out["groups"] = total.at("groups");
  ordered_json groups = ordered_json::object();
  for (const auto& [name, g] : results.at("groups").items()) {
    groups[name] = {{"tasks", g.at("tasks")},
                    {"successes", g.at("successes")},
                    {"episodes", g.at("episodes")},
                    {"rate", g.at("rate")},
                    {"accomplished", g.at("accomplished")}};
  }
  out["group_results"] = groups;
  ordered_json tasks = ordered_json::object();
  for (const auto& [name, t] : results.at("tasks").items()) {
    tasks[name] = {{"group", t.at("group")},           {"successes", t.at("successes")},
                   {"episodes", t.at("episodes")},     {"rate", t.at("rate")},
                   {"wilson95", t.at("wilson95")},     {"accomplished", t.at("accomplished")}};
  }
  out["tasks"] = tasks;
  return out;
}

std::string Cell(const ordered_json* eval, const std::string& group) {
  if (eval == nullptr) return "–";
  const auto& groups = (*eval)["group_results"];
  if (!groups.contains(group)) return "–";
  const auto& g = groups[group];
  return std::string(g["accomplished"].get<bool>() ? "✓" : "✗") + " " + Fixed(g["rate"].get<double>(), 2);
}

std::string Count(const ordered_json* eval) {
  if (eval == nullptr) return "–";
  return std::to_string((*eval)["groups_accomplished"].get<int>()) + "/" + std::to_string((*eval)["groups"].get<int>()) +
         " (" + std::to_string((*eval)["successes"].get<int>()) + "/" + std::to_string((*eval)["episodes"].get<int>()) + ")";
}

std::string TaskCell(const ordered_json* eval, const std::string& task) {
  if (eval == nullptr || !(*eval)["tasks"].contains(task)) return "– | –";
  const auto& t = (*eval)["tasks"][task];
  return std::to_string(t["successes"].get<int>()) + "/" + std::to_string(t["episodes"].get<int>()) + " | [" +
         Fixed(t["wilson95"][0].get<double>(), 2) + ", " + Fixed(t["wilson95"][1].get<double>(), 2) + "]";
}

const ordered_json* Find(const ordered_json& split, const std::string& policy, const std::string& set) {
  if (!split["policies"].contains(policy) || !split["policies"][policy].contains(set)) return nullptr;
  return &split["policies"][policy][set];
}

// the paper's Table 5 for one split: the labels of the generated demos against what the
// generator executed, per zero-shot task and pooled
std::string LabelTable(const ordered_json& split) {
  std::ostringstream md;
  md << "Labels of the generated demos against the actions the generator executed (the paper's Table 5): per "
        "dimension, the share of transitions whose labelled action falls in the executed action's class "
        "(< -0.1, |a| <= 0.1, > 0.1); hand error: mean distance of the labelled hand from the true one.\n\n";
  bool any = false;
  std::vector<double> pooled(4, 0.0);
  double pooled_n = 0, hand_sum = 0, hand_n = 0;
  std::ostringstream rows;
  for (const auto& [task, a] : split["labels"].items()) {
    if (a.is_null() || !a.contains("agreement")) {
      if (!a.is_null() && a.contains("not_measured")) {
        rows << "| " << task << " | not measured: " << a["not_measured"].get<std::string>() << " | – | – |\n";
      }
      continue;
    }
    any = true;
    const auto& agreement = a["agreement"];
    const double n = a["transitions"].get<double>();
    std::vector<std::string> cells;
    for (size_t d = 0; d < agreement.size(); ++d) {
      cells.push_back(Fixed(agreement[d].get<double>(), 2));
      if (d < pooled.size()) pooled[d] += agreement[d].get<double>() * n;
    }
    pooled_n += n;
    std::string hand = "–";
    if (a.contains("hand_error_cm")) {
      hand = Fixed(a["hand_error_cm"].get<double>(), 2) + " cm";
      hand_sum += a["hand_error_cm"].get<double>() * n;
      hand_n += n;
    }
    rows << "| " << task << " | " << Join(cells, " / ") << " (" << Fixed(a["agreement_mean"].get<double>(), 2) << ") | "
         << hand << " | " << static_cast<int64_t>(n) << " |\n";
  }
  if (!any) {
    return md.str() + "Not measured: the generator recorded no executed actions (experiment.record_oracle_actions = false).\n";
  }
  md << "| task | agreement x / y / z / grip (mean) | hand error | transitions |\n|---|---|---|---|\n" << rows.str();
  std::vector<std::string> cells;
  double mean = 0;
  for (double v : pooled) {
    cells.push_back(Fixed(v / std::max(1.0, pooled_n), 2));
    mean += v / std::max(1.0, pooled_n);
  }
  md << "| **all** | " << Join(cells, " / ") << " (" << Fixed(mean / 4, 2) << ") | "
     << (hand_n > 0 ? Fixed(hand_sum / hand_n, 2) + " cm" : std::string("–")) << " | " << static_cast<int64_t>(pooled_n)
     << " |\n";
  return md.str();
}

// Table 3's automatic analogue: the validate stages' verdicts per zero-shot task, pooled
std::string ValidationTable(const ordered_json& split) {
  if (!split.contains("validation") || split["validation"].empty()) return "";
  std::ostringstream md;
  // every validate stage of an experiment runs with the same [validate] table
  const ordered_json& any = split["validation"].begin().value();
  const std::string judge = any.value("judge", "scene");
  std::string require;
  for (const auto& r : any.value("require", ordered_json::array())) require += (require.empty() ? "" : ", ") + r.get<std::string>();
  md << "Validation of the labelled generated demos (the paper's Table 3, judged automatically): each demo's labels "
        "replayed in the simulator from its initial state; *physical*: no action out of range, joint beyond its range, "
        "penetration or jump; *consistent*: what the prompt names moved the way it says; *accomplished*: far enough; "
        "*accepted*: "
     << (require.empty() ? std::string("by the judge below") : require) << " (judge: "
     << judge << (judge == "predicate" ? ", an ORACLE ablation" : judge == "none" ? ", every demo accepted" : ", the prompt and the scene only")
     << "). *Predicate*: the task's success test on the replay, never shown to the judge; precision and recall of "
        "acceptance against it.\n\n";
  md << "| task | demos | physical | consistent | accomplished | accepted | predicate on replay | precision | recall |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  int64_t n = 0, physical = 0, consistent = 0, accomplished = 0, accepted = 0, truth = 0, both = 0;
  auto pct = [](const ordered_json& v) { return v.is_null() ? std::string("–") : Fixed(v.get<double>(), 2); };
  for (const auto& [task, v] : split["validation"].items()) {
    md << "| " << task << " | " << v["demos"].get<int64_t>() << " | " << v["physical"].get<int64_t>() << " | "
       << v["consistent"].get<int64_t>() << " | " << v["accomplished"].get<int64_t>() << " | "
       << v["accepted"].get<int64_t>() << " | " << v["predicate_on_replay"].get<int64_t>() << " | "
       << pct(v["precision"]) << " | " << pct(v["recall"]) << " |\n";
    n += v["demos"].get<int64_t>();
    physical += v["physical"].get<int64_t>();
    consistent += v["consistent"].get<int64_t>();
    accomplished += v["accomplished"].get<int64_t>();
    accepted += v["accepted"].get<int64_t>();
    truth += v["predicate_on_replay"].get<int64_t>();
    both += v["accepted_and_predicate"].get<int64_t>();
  }
  auto share = [&](int64_t k) { return std::to_string(k) + " (" + Fixed(n > 0 ? double(k) / n : 0.0, 2) + ")"; };
  md << "| **all** | " << n << " | " << share(physical) << " | " << share(consistent) << " | " << share(accomplished)
     << " | " << share(accepted) << " | " << share(truth) << " | "
     << (accepted > 0 ? Fixed(double(both) / accepted, 2) : std::string("–")) << " | "
     << (truth > 0 ? Fixed(double(both) / truth, 2) : std::string("–")) << " |\n";
  return md.str();
}

std::string ReportMarkdown(const ordered_json& results) {
  std::ostringstream md;
  const auto& p = results["provenance"];
  // under every table: who labelled, planned and learned, and whether an ORACLE did
  const std::string provenance =
      "*Provenance: labeler " + p["labeler"].get<std::string>() +
      (p["labeler_oracle"].get<bool>() ? " (ORACLE ablation)" : " (learned)") + "; planner " +
      p["planner"].get<std::string>() + "; policy " + p["policy"].get<std::string>() + "; generated in " +
      p["generate_simulator"].get<std::string>() + ".*\n\n";
  // the policy beside the baseline: what it learned from (older results name none: the experts + zero-shot demos)
  const std::string gen = p.value("generated_policy", std::string("experts + generated demos"));
  const std::string data = p.value("few_shot_data", std::string("experts"));
  const std::string gen_doc =
      !p.value("generated", true) ? "not trained"
      : data == "experts"          ? "on those plus the labelled generated demos of the zero-shot tasks"
      : data == "generated" ? "on the labelled generated demos of every task, few-shot and zero-shot (no expert action)"
                            : "on those plus the labelled generated demos of every task, few-shot and zero-shot";
  md << "# " << results["name"].get<std::string>() << ": the paper's experiment\n\n";
  md << "Provenance: " << p["line"].get<std::string>() << "\n\n";
  for (const auto& split : results["splits"]) {
    const std::string zero = split["zero_shot"].get<std::string>(), few = split["few_shot"].get<std::string>();
    md << "## Zero-shot " << zero << " (few-shot: " << few << ")\n\n";
    md << "Groups accomplished (success rate >= " << Fixed(results["threshold"].get<double>(), 2)
       << "); the paper's Table 4. Expert only: the policy trained on the few-shot experts only (the "
          "paper's baseline); "
       << gen << ": " << gen_doc << ".\n\n";
    md << "| group | zero-shot: expert only | zero-shot: " << gen << " | few-shot: expert only | few-shot: " << gen << " |\n";
    md << "|---|---|---|---|---|\n";
    std::set<std::string> group_names;
    std::vector<std::string> order;
    for (const char* set : {"zero_shot", "few_shot"}) {
      for (const char* policy : {kExpertOnly, kGenerated}) {
        if (const auto* e = Find(split, policy, set)) {
          for (const auto& [g, unused] : (*e)["group_results"].items()) {
            if (group_names.insert(g).second) order.push_back(g);
          }
        }
      }
    }
    for (const auto& g : order) {
      md << "| " << g << " | " << Cell(Find(split, kExpertOnly, "zero_shot"), g) << " | "
         << Cell(Find(split, kGenerated, "zero_shot"), g) << " | " << Cell(Find(split, kExpertOnly, "few_shot"), g)
         << " | " << Cell(Find(split, kGenerated, "few_shot"), g) << " |\n";
    }
    md << "| **groups (episodes)** | " << Count(Find(split, kExpertOnly, "zero_shot")) << " | "
       << Count(Find(split, kGenerated, "zero_shot")) << " | " << Count(Find(split, kExpertOnly, "few_shot")) << " | "
       << Count(Find(split, kGenerated, "few_shot")) << " |\n\n" << provenance;
    md << "Per task: successes and Wilson 95% interval.\n\n";
    md << "| task | set | generated demos accomplished | expert only | 95% | " << gen << " | 95% |\n";
    md << "|---|---|---|---|---|---|---|\n";
    for (const char* set : {"zero_shot", "few_shot"}) {
      if (!Find(split, kExpertOnly, set) && !Find(split, kGenerated, set)) continue;  // not evaluated
      for (const auto& task : split[std::string(set) + "_tasks"]) {
        const std::string name = task.get<std::string>();
        std::string generated = "–";
        if (split["generated"].contains(name)) {
          const auto& g = split["generated"][name];
          generated = std::to_string(g["accomplished"].get<int>()) + "/" + std::to_string(g["demos"].get<int>());
        }
        md << "| " << name << " | " << (std::string(set) == "zero_shot" ? "zero-shot" : "few-shot") << " | " << generated
           << " | " << TaskCell(Find(split, kExpertOnly, set), name) << " | " << TaskCell(Find(split, kGenerated, set), name)
           << " |\n";
      }
    }
    md << "\n" << provenance << LabelTable(split) << "\n" << provenance;
    if (const std::string table = ValidationTable(split); !table.empty()) md << table << "\n" << provenance;
  }
  md << "Generated demos accomplished: the generator's own rollout judged by the task's success test; reported "
        "only ("
     << (results["provenance"].value("validate", false) ? "the policy trains on the labelled demos validation accepted"
                                                         : "every generated demo is labelled and trained on")
     << ").\n\n";
  md << "## Stages\n\n| stage | job | cached | wall |\n|---|---|---|---|\n";
  for (const auto& s : results["stages"]) {
    md << "| " << s["label"].get<std::string>() << " | " << s["job"].get<std::string>() << " | "
       << (s["cached"].get<bool>() ? "yes" : "no") << " | " << FormatSeconds(s["wall_s"].get<double>()) << " |\n";
  }
  md << "\nWall time: " << FormatSeconds(results["wall_s"].get<double>()) << " (stages run now: "
     << FormatSeconds(results["stages_run_wall_s"].get<double>()) << ")\n";
  return md.str();
}

std::string PluginLine(const RunConfig& config, const std::string& kind) {
  const auto& p = config.plugins.at(kind);
  return p.info->name + " " + p.info->version;
}

Status RunExperimentJob(JobContext& context) {
  const auto wall_start = std::chrono::steady_clock::now();
  const RunConfig& config = context.config();
  DEMOGEN_ASSIGN_OR_RETURN(Config section, config.Section("experiment"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(Config{}));
  const auto few_entries = *section.GetStringArray("few_shot");
  const auto zero_entries = *section.GetStringArray("zero_shot");
  if (few_entries.empty() || few_entries.size() != zero_entries.size()) {
    return InvalidArgumentError("experiment.few_shot and experiment.zero_shot pair up one entry per split; got " +
                                std::to_string(few_entries.size()) + " and " + std::to_string(zero_entries.size()) +
                                " entries. Fix: e.g. few_shot = [\"fold2\", \"fold1\"], zero_shot = [\"fold1\", \"fold2\"]");
  }
  for (size_t i = 0; i < zero_entries.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (zero_entries[i] == zero_entries[j]) {
        return InvalidArgumentError("experiment.zero_shot names '" + zero_entries[i] + "' twice (entries " +
                                    std::to_string(j) + " and " + std::to_string(i) +
                                    "); a report's splits are told apart by it. Fix: one split per zero-shot set");
      }
    }
  }
  const int experts = static_cast<int>(*section.GetInt("experts"));
  const int demos = static_cast<int>(*section.GetInt("demos"));
  const int64_t generate_first_seed = *section.GetInt("generate_first_seed");
  const int eval_episodes = static_cast<int>(*section.GetInt("eval_episodes"));
  const int64_t eval_first_seed = *section.GetInt("eval_first_seed");
  const int64_t width = *section.GetInt("width"), height = *section.GetInt("height");
  const bool baseline = *section.GetBool("baseline");
  const bool evaluate_few_shot = *section.GetBool("evaluate_few_shot");
  const int policy_seeds = static_cast<int>(*section.GetInt("policy_seeds"));
  // the first policy's seed: [policy_learner.config]'s, else 0
  const int64_t policy_seed = config.doc.table[std::string(PolicyLearner::kKind)]["config"]["seed"].value_or(int64_t{0});
  const bool validate = *section.GetBool("validate");
  const bool generate_demos = *section.GetBool("generated");
  const std::string few_shot_data = *section.GetString("few_shot_data");
  // with generated = false there is no policy beside the baseline, and nothing for it to say
  const bool few_shot_experts = few_shot_data != "generated", few_shot_generated = few_shot_data != "experts";
  const std::string labeler = config.plugins.at(std::string(DynamicsLabeler::kKind)).info->name;
  const uint64_t labeler_flags = config.plugins.at(std::string(DynamicsLabeler::kKind)).info->flags;
  const bool oracle = (labeler_flags & DEMOGEN_PLUGIN_FLAG_ORACLE) != 0;
  const auto& policy_info = *config.plugins.at(std::string(PolicyLearner::kKind)).info;
  // what the policy beside the baseline learns from, for people
  const std::string generated_name = few_shot_data == "experts"    ? "experts + generated demos"
                                     : few_shot_data == "generated" ? "generated demos only"
                                                                    : "experts + generated demos of every task";
  if (!generate_demos && !baseline) {
    return InvalidArgumentError("experiment: generated = false and baseline = false leave nothing to train. Fix: "
                                "experiment.baseline = true (the experts-only baseline), or generated = true");
  }
  // before any stage runs: a state policy trains on the labelled demos' obs/state, which must be
  // the whole observation vector; a labeler that reads video gives only what the frames show
  if (generate_demos && (policy_info.flags & DEMOGEN_PLUGIN_FLAG_STATE_POLICY) != 0 &&
      (labeler_flags & DEMOGEN_PLUGIN_FLAG_LABELS_STATE) == 0) {
    return InvalidArgumentError(
        "experiment: " + policy_info.name + " learns from the simulator's observation vector (obs/state), and " + labeler +
        " does not label it from the generated videos (it does not declare DEMOGEN_PLUGIN_FLAG_LABELS_STATE: "
        "`demogen plugins info " + labeler + "` says what its states hold), so training on the labelled demos "
        "would fail after generation. Fix: an image policy (policy_learner.plugin = \"policy-lcbc\"), a labeler "
        "that labels the whole state, or experiment.generated = false for the experts-only baseline alone");
  }
  const auto& generator_keys = config.plugins.at("video_generator").info->schema.keys();
  const bool can_record = std::find(generator_keys.begin(), generator_keys.end(), "record_oracle_actions") != generator_keys.end();
  if (oracle && !can_record) {
    return InvalidArgumentError("experiment: the ORACLE labeler " + labeler + " reads the generator's recorded actions, and " +
                                config.plugins.at("video_generator").info->name +
                                " has no record_oracle_actions setting. Fix: a generator that records them (generator-render)");
  }
  const bool record_oracle = can_record && (oracle || *section.GetBool("record_oracle_actions"));
  std::string cache_text = *section.GetString("cache_dir");
  const fs::path cache = fs::absolute(cache_text.empty() ? fs::path(config.runs_dir) / "stages" : fs::path(cache_text))
                             .lexically_normal();
  const std::string simulator = config.plugins.at("simulator").info->name;
  const std::string generate_simulator = *section.GetString("generate_simulator");
  if (!generate_simulator.empty()) {
    auto found = context.registry().Find("simulator", generate_simulator, "");
    if (!found.ok()) return found.status().WithPrefix("experiment.generate_simulator");
  }
  const std::vector<std::string> generate_kinds = {"simulator", "prompt_expander", "video_generator"};

  struct Split {
    std::string few_label, zero_label;
    std::vector<std::string> few, zero;
    std::map<std::string, size_t> generate;  // task -> stage index
    std::map<std::string, size_t> label;     // task -> stage index
    std::map<std::string, size_t> validate;  // task -> stage index (when validating)
    std::map<std::string, std::map<std::string, size_t>> evals;  // policy -> set -> stage index
  };
  std::vector<Split> splits;
  std::vector<Stage> stages;
  const std::string tasks_hash = TreeHash(fs::path(ConfigsDir()) / "tasks");
  Status sealed;
  auto add = [&](Stage stage, const std::string& slug) {
    if (Status s = Seal(context.registry(), tasks_hash, cache, slug, &stage); !s.ok() && sealed.ok()) sealed = s;
    stages.push_back(std::move(stage));
    return stages.size() - 1;
  };
  auto names_of = [&](const std::string& entry) -> Expected<std::vector<std::string>> {
    DEMOGEN_ASSIGN_OR_RETURN(auto selected, SelectTasks(suite, SplitComma(entry)));
    std::vector<std::string> names;
    for (const auto* t : selected) names.push_back(t->info.name);
    return names;
  };

  for (size_t i = 0; i < few_entries.size(); ++i) {
    Split split;
    split.few_label = few_entries[i];
    split.zero_label = zero_entries[i];
    auto few = names_of(few_entries[i]);
    if (!few.ok()) return few.status().WithPrefix("experiment.few_shot[" + std::to_string(i) + "]");
    auto zero = names_of(zero_entries[i]);
    if (!zero.ok()) return zero.status().WithPrefix("experiment.zero_shot[" + std::to_string(i) + "]");
    split.few = *few;
    split.zero = *zero;
    for (const auto& t : split.zero) {
      if (std::find(split.few.begin(), split.few.end(), t) != split.few.end()) {
        return InvalidArgumentError("experiment: task '" + t + "' is in both few_shot[" + std::to_string(i) +
                                    "] and zero_shot[" + std::to_string(i) +
                                    "]; a zero-shot task's experts must not be collected. Fix: list it in one of them");
      }
    }
    const std::string tag = split.zero_label;

    Stage collect = BaseStage(config, "collect", {"simulator"});
    collect.label = tag + " · collect the few-shot experts (" + split.few_label + ")";
    SetPath(&collect.doc, "collect.tasks", StringArray(split.few));
    SetPath(&collect.doc, "collect.episodes", int64_t{experts});
    SetPath(&collect.doc, "collect.width", width);
    SetPath(&collect.doc, "collect.height", height);
    SetPath(&collect.doc, "collect.videos", false);
    const fs::path experts_dir = stages[add(std::move(collect), "collect")].dir / "datasets";
    std::vector<std::string> labeler_data = {experts_dir.string()};
    if (const int64_t play = *section.GetInt("labeler_play"); play > 0 && generate_demos) {
      Stage collect_play = BaseStage(config, "collect", {"simulator"});
      collect_play.label = tag + " · collect robot play in the few-shot scenes (" + split.few_label + ")";
      SetPath(&collect_play.doc, "collect.tasks", StringArray(split.few));
      SetPath(&collect_play.doc, "collect.episodes", play);
      SetPath(&collect_play.doc, "collect.policy", std::string("play"));
      SetPath(&collect_play.doc, "collect.first_seed", int64_t{1000000});  // layouts apart from the experts'
      SetPath(&collect_play.doc, "collect.width", width);
      SetPath(&collect_play.doc, "collect.height", height);
      SetPath(&collect_play.doc, "collect.videos", false);
      labeler_data.push_back((stages[add(std::move(collect_play), "collect-play")].dir / "datasets").string());
    }
    if (const int64_t play = *section.GetInt("labeler_play_scenes"); play > 0 && generate_demos) {
      Stage collect_scenes = BaseStage(config, "collect", {"simulator"});
      collect_scenes.label = tag + " · collect robot play in scenes assembled from the asset library";
      SetPath(&collect_scenes.doc, "collect.episodes", play);
      SetPath(&collect_scenes.doc, "collect.policy", std::string("play"));
      SetPath(&collect_scenes.doc, "collect.scenes", std::string("random"));
      SetPath(&collect_scenes.doc, "collect.first_seed", int64_t{1000000});
      SetPath(&collect_scenes.doc, "collect.width", width);
      SetPath(&collect_scenes.doc, "collect.height", height);
      SetPath(&collect_scenes.doc, "collect.videos", false);
      labeler_data.push_back((stages[add(std::move(collect_scenes), "collect-play-scenes")].dir / "datasets").string());
    }

    fs::path labeler_checkpoint;  // the baseline alone (generated = false): no labeler, no demos to label
    if (generate_demos) {
      Stage train_labeler = BaseStage(config, "train", {std::string(DynamicsLabeler::kKind)});
      train_labeler.label = tag + " · train " + labeler + " on the few-shot experts" +
                              (labeler_data.size() > 1 ? " and robot play" : "");
      SetPath(&train_labeler.doc, "train.datasets", StringArray(labeler_data));
      SetPath(&train_labeler.doc, "train.tasks", StringArray(split.few));
      SetPath(&train_labeler.doc, "train.zero_shot_tasks", StringArray(split.zero));
      SetPath(&train_labeler.doc, "train.time_limit_s", *section.GetDouble("labeler_time_limit_s"));
      labeler_checkpoint = stages[add(std::move(train_labeler), "train-labeler")].dir / "checkpoint";
    }

    std::vector<std::string> labelled;
    std::vector<std::string> generated_tasks;
    if (generate_demos) {
      if (few_shot_generated) generated_tasks = split.few;
      generated_tasks.insert(generated_tasks.end(), split.zero.begin(), split.zero.end());
    }
    for (const auto& task : generated_tasks) {
      const tasks::TaskDefinition* definition = *suite.Find(task);
      const bool few_task = std::find(split.few.begin(), split.few.end(), task) != split.few.end();
      Stage generate = BaseStage(config, "generate", generate_kinds);
      generate.label = tag + " · generate " + task + (few_task ? " (few-shot)" : "") + " from \"" +
                       definition->info.instruction + "\"";
      SetPath(&generate.doc, "generate.sentence", definition->info.instruction);
      SetPath(&generate.doc, "generate.demos", int64_t{demos});
      SetPath(&generate.doc, "generate.first_seed", generate_first_seed);
      SetPath(&generate.doc, "generate.examples", StringArray(split.few));
      SetPath(&generate.doc, "generate.width", width);
      SetPath(&generate.doc, "generate.height", height);
      if (record_oracle) SetPath(&generate.doc, "video_generator.config.record_oracle_actions", true);
      if (!generate_simulator.empty() && generate_simulator != simulator) {
        generate.doc.insert_or_assign("simulator", toml::table{{"plugin", generate_simulator}});
      }
      size_t g = add(std::move(generate), "generate-" + task);
      split.generate[task] = g;

      Stage label = BaseStage(config, "label", {std::string(DynamicsLabeler::kKind)});
      label.label = tag + " · label " + task + " with " + labeler;
      SetPath(&label.doc, "label.frames", (stages[g].dir / "frames.hdf5").string());
      SetPath(&label.doc, "label.checkpoint", labeler_checkpoint.string());
      const size_t l = add(std::move(label), "label-" + task);
      split.label[task] = l;
      if (!validate) {
        labelled.push_back((stages[l].dir / "dataset.hdf5").string());
        continue;
      }
      Stage check = BaseStage(config, "validate", {"simulator"});
      check.label = tag + " · validate " + task + "'s labelled demos";
      SetPath(&check.doc, "validate.dataset", (stages[l].dir / "dataset.hdf5").string());
      SetPath(&check.doc, "validate.records", (stages[g].dir / "records").string());
      if (!generate_simulator.empty() && generate_simulator != simulator) {
        // replayed in the simulator that generated them, from the same initial state
        check.doc.insert_or_assign("simulator", toml::table{{"plugin", generate_simulator}});
      }
      const size_t v = add(std::move(check), "validate-" + task);
      split.validate[task] = v;
      labelled.push_back((stages[v].dir / "dataset.hdf5").string());
    }

    std::vector<std::string> both = split.few;
    both.insert(both.end(), split.zero.begin(), split.zero.end());
    const std::string policy = config.plugins.at(std::string(PolicyLearner::kKind)).info->name;
    for (const char* trained_on : {kExpertOnly, kGenerated}) {
      const bool generated = std::string(trained_on) == kGenerated;
      if ((!generated && !baseline) || (generated && !generate_demos)) continue;
      // the policy, or an ensemble of policy_seeds of it (the first stage is the single policy's,
      // so its cache serves both)
      std::vector<std::string> datasets;
      if (!generated || few_shot_experts) datasets.push_back(experts_dir.string());
      if (generated) datasets.insert(datasets.end(), labelled.begin(), labelled.end());
      std::vector<std::string> members;
      for (int k = 0; k < policy_seeds; ++k) {
        Stage train = BaseStage(config, "train", {std::string(PolicyLearner::kKind)});
        train.label = tag + " · train " + policy + (generated ? " on " + generated_name : " on experts only") +
                      (k > 0 ? " (seed " + std::to_string(policy_seed + k) + ")" : "");
        SetPath(&train.doc, "train.datasets", StringArray(datasets));
        SetPath(&train.doc, "train.tasks", StringArray(generated ? both : split.few));
        SetPath(&train.doc, "train.zero_shot_tasks", StringArray(split.zero));
        SetPath(&train.doc, "train.time_limit_s", *section.GetDouble("policy_time_limit_s"));
        if (k > 0) SetPath(&train.doc, std::string(PolicyLearner::kKind) + ".config.seed", policy_seed + k);
        members.push_back((stages[add(std::move(train), std::string("train-") + trained_on)].dir / "checkpoint").string());
      }
      const fs::path checkpoint = members.front();
      members.erase(members.begin());
      for (const char* set : {"zero_shot", "few_shot"}) {
        const bool zero_set = std::string(set) == "zero_shot";
        if (!zero_set && !evaluate_few_shot) continue;
        Stage eval = BaseStage(config, "eval", {"simulator", std::string(PolicyLearner::kKind)});
        eval.label = tag + " · evaluate " + policy + (members.empty() ? "" : " ensemble") +
                     (generated ? " (" + generated_name + ")" : " (experts only)") +
                     " on the " + (zero_set ? "zero-shot" : "few-shot") + " tasks";
        SetPath(&eval.doc, "eval.checkpoint", checkpoint.string());
        if (!members.empty()) SetPath(&eval.doc, "eval.ensemble", StringArray(members));
        SetPath(&eval.doc, "eval.tasks", StringArray(zero_set ? split.zero : split.few));
        SetPath(&eval.doc, "eval.episodes", int64_t{eval_episodes});
        SetPath(&eval.doc, "eval.first_seed", eval_first_seed);
        SetPath(&eval.doc, "eval.width", width);
        SetPath(&eval.doc, "eval.height", height);
        split.evals[trained_on][set] = add(std::move(eval), std::string("eval-") + trained_on + "-" + set);
      }
    }
    splits.push_back(std::move(split));
  }

  DEMOGEN_RETURN_IF_ERROR(sealed);
  // every stage's config is valid before the first one runs
  for (const auto& stage : stages) {
    auto doc = LoadConfigText(CanonicalToml(stage.doc), (stage.dir / "stage.toml").string());
    if (!doc.ok()) return doc.status().WithPrefix("experiment: stage '" + stage.label + "'");
    PluginRegistry registry;
    auto resolved = ResolveRunConfigForJob(std::move(*doc), &registry, /*for_run=*/true);
    if (!resolved.ok()) return resolved.status().WithPrefix("experiment: stage '" + stage.label + "'");
  }
  HostLog().Info("experiment: " + std::to_string(splits.size()) + " split(s), " + std::to_string(stages.size()) +
                 " stages; " + (generate_demos ? "labeler " + labeler + (oracle ? " (ORACLE ablation)" : "") : std::string("the experts-only baseline alone")) + "; stage cache " + cache.string());
  double run_wall = 0;
  for (size_t i = 0; i < stages.size(); ++i) {
    DEMOGEN_RETURN_IF_ERROR(RunStage(&stages[i], i + 1, stages.size()));
    if (!stages[i].cached) run_wall += stages[i].wall_s;
  }

  // the report
  ordered_json stage_list = ordered_json::array();
  for (const auto& s : stages) {
    stage_list.push_back({{"label", s.label}, {"job", s.job}, {"dir", s.dir.string()}, {"key", s.key},
                          {"cached", s.cached}, {"wall_s", s.wall_s}});
  }
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("stages.json", stage_list.dump(2) + "\n"));

  const auto& expander = config.plugins.at("prompt_expander");
  ordered_json provenance = {
      {"labeler", PluginLine(config, std::string(DynamicsLabeler::kKind))},
      {"labeler_oracle", oracle},
      {"planner", PluginLine(config, "prompt_expander")},
      {"planner_examples", "the split's few-shot tasks"},
      {"generator", PluginLine(config, "video_generator")},
      {"policy", PluginLine(config, std::string(PolicyLearner::kKind)) +
                     (policy_seeds > 1 ? " (an ensemble of " + std::to_string(policy_seeds) + " training seeds, actions averaged)" : "")},
      {"simulator", PluginLine(config, "simulator")},
      {"generate_simulator", generate_simulator.empty() ? simulator : generate_simulator},
      {"record_oracle_actions", record_oracle},
      {"validate", validate},
      {"generated", generate_demos},
      // without generated demos no policy learns from them: say so rather than the config's unused choice
      {"few_shot_data", generate_demos ? few_shot_data : std::string("experts")},
      {"generated_policy", generate_demos ? generated_name : std::string("none (experiment.generated = false)")}};
  std::string line = (generate_demos ? "labeler " + provenance["labeler"].get<std::string>() +
                                           (oracle ? " (ORACLE ablation: not a learned labeler)" : " (learned)")
                                     : std::string("no labeler (experiment.generated = false)")) +
                     "; planner " +
                     expander.info->name + " " + expander.info->version + " shown the few-shot tasks' examples; generator " +
                     provenance["generator"].get<std::string>() +
                     (generate_simulator.empty() || generate_simulator == simulator ? "" : " in " + generate_simulator) + "; policy " + provenance["policy"].get<std::string>() +
                     "; simulator " + provenance["simulator"].get<std::string>() + "; " + std::to_string(experts) +
                     " expert demos per few-shot task" +
                     (generate_demos && !few_shot_experts ? " (for the labeler and the baseline: the other policy learns from labels alone)" : "") +
                     ", " +
                     (generate_demos ? std::to_string(demos) + " generated demos per " +
                                           (few_shot_generated ? "task, few-shot and zero-shot" : "zero-shot task") +
                                           " (seeds " + std::to_string(generate_first_seed) + "..), "
                                     : std::string("no generated demos (experiment.generated = false), ")) +
                     std::to_string(eval_episodes) +
                     " evaluation episodes per task (seeds " + std::to_string(eval_first_seed) + "..), " +
                     std::to_string(width) + "x" + std::to_string(height) + " frames; " +
                     (validate ? "labelled demos validated before training" : "no validation of the labelled demos");
  provenance["line"] = line;

  ordered_json split_list = ordered_json::array();
  double threshold = 0.5;
  for (const auto& split : splits) {
    ordered_json s = {{"few_shot", split.few_label}, {"zero_shot", split.zero_label},
                      {"few_shot_tasks", split.few}, {"zero_shot_tasks", split.zero}};
    ordered_json generated = ordered_json::object();
    for (const auto& [task, index] : split.generate) {
      DEMOGEN_ASSIGN_OR_RETURN(auto summary, ReadJson(stages[index].dir / "summary.json"));
      generated[task] = {{"demos", summary.at("n")}, {"accomplished", summary.at("accomplished")},
                         {"run", stages[index].dir.string()}};
    }
    s["generated"] = generated;
    ordered_json labels = ordered_json::object();
    for (const auto& [task, index] : split.label) {
      DEMOGEN_ASSIGN_OR_RETURN(auto summary, ReadJson(stages[index].dir / "label.json"));
      labels[task] = summary.contains("accuracy") ? summary["accuracy"] : nlohmann::json(nullptr);
    }
    s["labels"] = labels;
    ordered_json validation = ordered_json::object();
    for (const auto& [task, index] : split.validate) {
      DEMOGEN_ASSIGN_OR_RETURN(auto summary, ReadJson(stages[index].dir / "validation.json"));
      validation[task] = summary.at("total");
      validation[task]["judge"] = summary.at("judge");
      validation[task]["require"] = summary.at("require");
    }
    s["validation"] = validation;
    ordered_json policies = ordered_json::object();
    for (const auto& [trained_on, sets] : split.evals) {
      for (const auto& [set, index] : sets) {
        DEMOGEN_ASSIGN_OR_RETURN(auto results, ReadJson(stages[index].dir / "results.json"));
        threshold = results.value("threshold", threshold);
        policies[trained_on][set] = EvalSummary(results, stages[index].dir);
      }
    }
    s["policies"] = policies;
    split_list.push_back(s);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ordered_json results = {{"name", config.name}, {"provenance", provenance}, {"threshold", threshold},
                          {"splits", split_list}, {"stages", stage_list}, {"wall_s", wall_s},
                          {"stages_run_wall_s", run_wall}, {"config_hash", config.Hash()}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.json", results.dump(2) + "\n"));
  const std::string md = ReportMarkdown(results);
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("results.md", md));
  // the plots, and one HTML file holding the tables, the plots and a few demo and rollout videos
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<Plot> plots, WriteReportPlots(results, fs::path(context.run_dir().path()) / "plots"));
  std::vector<ReportVideo> videos;
  for (const auto& split : splits) {
    int shown = 0;
    for (const auto& task : split.zero) {
      if (shown++ >= 2) break;
      if (auto g = split.generate.find(task); g != split.generate.end()) {
        const fs::path demo = stages[g->second].dir / "videos" / "demo_0.mp4";
        if (fs::exists(demo)) videos.push_back({demo, "generated demo 0 of " + task + " (zero-shot " + split.zero_label + ")"});
      }
      auto evals = split.evals.find(kGenerated);
      if (evals == split.evals.end() || !evals->second.count("zero_shot")) continue;
      const fs::path rollout = stages[evals->second.at("zero_shot")].dir / "videos" / task / "episode_0.mp4";
      if (fs::exists(rollout)) {
        videos.push_back({rollout, "evaluation episode 0 of " + task + ", the policy on " + generated_name});
      }
    }
  }
  DEMOGEN_ASSIGN_OR_RETURN(std::string html, ReportHtml(config.name + ": the paper's experiment", md, plots, videos));
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("report.html", html));

  std::printf("%s\n", line.c_str());
  for (const auto& s : split_list) {
    const std::string zero = s["zero_shot"].get<std::string>();
    std::printf("zero-shot %s:", zero.c_str());
    if (Find(s, kGenerated, "zero_shot")) {
      std::printf(" %s %s groups", generated_name.c_str(), Count(Find(s, kGenerated, "zero_shot")).c_str());
    }
    if (Find(s, kExpertOnly, "zero_shot")) {
      std::printf("%s experts only %s", Find(s, kGenerated, "zero_shot") ? "," : "",
                  Count(Find(s, kExpertOnly, "zero_shot")).c_str());
    }
    std::printf("\n");
  }
  std::printf("report: %s (and %s)\n", context.run_dir().File("results.md").c_str(),
              context.run_dir().File("report.html").c_str());
  return OkStatus();
}

}  // namespace

Job ExperimentJob() {
  Job job;
  job.name = "experiment";
  job.doc = "The paper's experiment: per split, collect few-shot experts, train the labeler, generate, label, "
            "train the policy with and without the generated demos, evaluate; stages cached";
  job.required_kinds = {"simulator", "prompt_expander", "video_generator", std::string(DynamicsLabeler::kKind),
                        std::string(PolicyLearner::kKind)};
  job.run = RunExperimentJob;
  return job;
}

std::string ExperimentSchema() { return kSchema; }

}  // namespace demogen::core
