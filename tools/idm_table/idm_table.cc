// idm-table: how well a trained dynamics labeler recovers the actions of expert demos it never
// trained on (the paper's Table 5). For every task of the datasets it labels the episodes that
// were held out of training (a few-shot task: the last train.validation_episodes expert
// episodes, the train run's validation split) or every episode (a task the labeler never
// trained on: zero-shot), and compares label transition t with the executed action t.
//
// Printed per task and pooled per mode: per-dimension bin accuracy with 3 bins uniform on
// [-1, 1] (the figure), and for a model of more bins (256) the exact-bin and +-8-bin
// accuracy and the MAE of the decoded actions. Beside them, for comparison with the paper's Table
// 5, the authors' own metric: their asymmetric 3 bins (negative, [0, 1), exactly +1), averaged
// over the 4 dimensions and every frame of 12-frame windows, padded frames included (which
// inflates it by the padding's share). When the labeler returns states that start with
// the hand (labeler-idm with its default state_indices, labeler-pose), the labelled states too:
// the hand's position error in cm (obs/state[0:3]) and the finger opening's mean absolute error
// (obs/state[3]), the states a state policy trains on.
//
//   idm-table --checkpoint runs/train-<time>/checkpoint --datasets runs/collect-<time>/datasets
//             [--tasks fold1] [--max-episodes N] [--json FILE] [--plugin-path DIR]
//
// The labeler and its config are read from the train run (config.resolved.toml and train.json
// beside the checkpoint), so it is built exactly as it was trained.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "demogen/core/config_file.h"
#include "demogen/core/data/episode_source.h"
#include "demogen/core/data/label_metrics.h"
#include "demogen/core/host.h"
#include "demogen/core/jobs/trained_plugin.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/dynamics_labeler.h"

namespace {

namespace fs = std::filesystem;
using demogen::Action;
using demogen::core::data::LabelMetrics;
using demogen::core::data::LabelTally;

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

[[noreturn]] void Die(const std::string& message) {
  std::cerr << "idm-table: " << message << "\n";
  std::exit(1);
}

template <typename T>
T OrDie(demogen::Expected<T> value, const std::string& what) {
  if (!value.ok()) Die(what + ": " + value.status().ToString());
  return std::move(*value);
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    size_t comma = s.find(',', start);
    if (comma == std::string::npos) comma = s.size();
    if (comma > start) out.push_back(s.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

// the figures of one row: 3-bin accuracy always, the model's own bins (+-8) when it has more
struct Row {
  Row(std::string t, std::string m, int bins) : task(std::move(t)), mode(std::move(m)), fine(bins, 8) {}
  std::string task, mode;
  int episodes = 0;
  LabelTally coarse{3, 0};
  LabelTally fine;  // the model's own bins, +-8
  // the paper authors' Table 5 metric: their 3 bins int((a + 1) / 2 * 2) (negative, [0, 1), exactly
  // +1), argmax == label over the 4 dimensions of every frame of 12-frame windows, the padding of
  // an episode's last window counted as they count it (it always matches)
  double authors_correct = 0, authors_counted = 0;
  // labelled states against the recorded ones, frame by frame (when the labeler returns the hand)
  size_t state_frames = 0;

  void AddAuthors(const std::vector<Action>& predicted, const std::vector<Action>& truth) {
    auto bin = [](double a) { return std::clamp(static_cast<int>((a + 1) / 2 * 2), 0, 2); };
    for (size_t t = 0; t < predicted.size(); ++t) {
      for (size_t d = 0; d < 4 && d < predicted[t].size(); ++d) authors_correct += bin(predicted[t][d]) == bin(truth[t][d]);
    }
    constexpr size_t kWindow = 12;
    const size_t padded = (kWindow - predicted.size() % kWindow) % kWindow;
    authors_correct += 4.0 * static_cast<double>(padded);
    authors_counted += 4.0 * static_cast<double>(predicted.size() + padded);
  }
  double hand_error_m = 0, finger_error = 0;  // sums

  void AddStates(const std::vector<std::vector<double>>& labelled, const std::vector<std::vector<double>>& truth) {
    const size_t n = std::min(labelled.size(), truth.size());
    // the hand (obs[0:3]) and the gripper openness (obs[3]), whether the labeler returns the whole
    // state vector or only those
    for (size_t t = 0; t < n; ++t) {
      if (labelled[t].size() < 4 || truth[t].size() < 4) return;
    }
    for (size_t t = 0; t < n; ++t) {
      const double dx = labelled[t][0] - truth[t][0], dy = labelled[t][1] - truth[t][1], dz = labelled[t][2] - truth[t][2];
      hand_error_m += std::sqrt(dx * dx + dy * dy + dz * dz);
      finger_error += std::abs(labelled[t][3] - truth[t][3]);
    }
    state_frames += n;
  }
  void MergeStates(const Row& other) {
    state_frames += other.state_frames;
    authors_correct += other.authors_correct;
    authors_counted += other.authors_counted;
    hand_error_m += other.hand_error_m;
    finger_error += other.finger_error;
  }
};

void PrintHeader(bool fine) {
  std::printf("%-26s %-9s %4s %7s | %6s %6s %6s %6s %6s | %7s", "task", "mode", "eps", "trans", "x", "y", "z", "grip", "mean",
              "authors");
  if (fine) std::printf(" | %6s %6s %6s", "exact", "+-8", "MAE");
  std::printf(" | %7s %6s\n", "hand cm", "finger");
}

nlohmann::ordered_json PrintRow(const Row& r, bool fine) {
  nlohmann::ordered_json j = {{"task", r.task}, {"mode", r.mode}, {"episodes", r.episodes}};
  auto coarse = r.coarse.Metrics();
  if (!coarse.ok()) {
    std::printf("%-26s %-9s %4d %7s   (no transitions)\n", r.task.c_str(), r.mode.c_str(), r.episodes, "0");
    return j;
  }
  std::printf("%-26s %-9s %4d %7zu |", r.task.c_str(), r.mode.c_str(), r.episodes, coarse->transitions);
  for (size_t d = 0; d < 4; ++d) {
    if (d < coarse->bin_accuracy.size()) {
      std::printf(" %6.3f", coarse->bin_accuracy[d]);
    } else {
      std::printf(" %6s", "-");
    }
  }
  std::printf(" %6.3f", coarse->exact_accuracy);
  const double authors = r.authors_correct / std::max(r.authors_counted, 1.0);
  std::printf(" | %7.3f", authors);
  j["authors_accuracy"] = authors;
  j["transitions"] = coarse->transitions;
  j["bin3_accuracy"] = coarse->bin_accuracy;
  j["bin3_mean"] = coarse->exact_accuracy;
  if (fine) {
    LabelMetrics f = *r.fine.Metrics();
    std::printf(" | %6.3f %6.3f %6.3f", f.exact_accuracy, f.tolerance_accuracy, f.mean_mae);
    j["bins"] = f.bins;
    j["exact_accuracy"] = f.bin_accuracy;
    j["within_8_accuracy"] = f.within_tolerance;
    j["mae"] = f.mae;
    j["exact_mean"] = f.exact_accuracy;
    j["within_8_mean"] = f.tolerance_accuracy;
    j["mae_mean"] = f.mean_mae;
  } else {
    j["mae"] = coarse->mae;
    j["mae_mean"] = coarse->mean_mae;
  }
  if (r.state_frames > 0) {
    const double hand_cm = 100.0 * r.hand_error_m / static_cast<double>(r.state_frames);
    const double finger = r.finger_error / static_cast<double>(r.state_frames);
    std::printf(" | %7.2f %6.3f", hand_cm, finger);
    j["state_frames"] = r.state_frames;
    j["hand_error_cm"] = hand_cm;
    j["finger_mae"] = finger;
  } else {
    std::printf(" | %7s %6s", "-", "-");
  }
  std::printf("\n");
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace demogen;
  std::string checkpoint, datasets, tasks_arg, json_path;
  std::vector<std::string> plugin_paths = {DEMOGEN_PLUGIN_DIR};
  int max_episodes = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--checkpoint" && v) {
      checkpoint = v, ++i;
    } else if (a == "--datasets" && v) {
      datasets = v, ++i;
    } else if (a == "--tasks" && v) {
      tasks_arg = v, ++i;
    } else if (a == "--json" && v) {
      json_path = v, ++i;
    } else if (a == "--max-episodes" && v) {
      max_episodes = std::atoi(v), ++i;
    } else if (a == "--plugin-path" && v) {
      plugin_paths.insert(plugin_paths.begin(), v), ++i;
    } else {
      std::cerr << "usage: idm-table --checkpoint RUN/checkpoint --datasets FILES_OR_FOLDERS [--tasks SETS] "
                   "[--max-episodes N per task] [--json FILE] [--plugin-path DIR]\n";
      return 2;
    }
  }
  if (checkpoint.empty() || datasets.empty()) Die("give --checkpoint and --datasets (see --help)");

  // the labeler as it was trained, and what it trained on
  core::TrainedPlugin trained = OrDie(core::ReadTrainedPlugin(checkpoint, DynamicsLabeler::kKind), "--checkpoint");
  const fs::path run = fs::path(checkpoint).parent_path();
  core::ConfigDocument train_config = OrDie(core::LoadConfigFile(trained.resolved_config.string()), "train config");
  const int validation_episodes = static_cast<int>(train_config.table["train"]["validation_episodes"].value_or(int64_t{2}));
  const std::string camera = train_config.table["train"]["camera"].value_or(std::string("agentview"));
  std::ifstream summary_in(run / "train.json");
  nlohmann::json summary = nlohmann::json::parse(summary_in, nullptr, /*allow_exceptions=*/false);
  if (summary.is_discarded() || !summary.contains("tasks")) Die((run / "train.json").string() + ": missing or not a train summary");
  std::set<std::string> trained_tasks;
  for (const auto& [task, v] : summary["tasks"].items()) trained_tasks.insert(task);
  const int model_bins = static_cast<int>(trained.config.GetInt("action_bins").ok() ? *trained.config.GetInt("action_bins") : 0);
  const bool fine = model_bins > 3;

  core::PluginRegistry registry;
  registry.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs(plugin_paths));
  const core::PluginInfo* info = OrDie(registry.Find(std::string(DynamicsLabeler::kKind), trained.plugin), "labeler");
  auto labeler = OrDie(core::CreatePlugin<DynamicsLabeler>(registry, *info, trained.config, std::make_shared<ToolHost>()),
                       trained.plugin);
  if (Status s = labeler->Load(checkpoint); !s.ok()) Die(checkpoint + ": " + s.ToString());

  // the episodes: few-shot tasks' held-out ones, zero-shot tasks' all
  core::data::EpisodeSourceOptions options;
  options.camera = camera;
  if (!tasks_arg.empty() && tasks_arg != "all") {
    auto suite = OrDie(core::tasks::TaskSuite::Load(), "task suite");
    for (const std::string& set : Split(tasks_arg)) {
      for (const std::string& t : OrDie(suite.ResolveSet(set), "--tasks " + set)) options.tasks.push_back(t);
    }
  }
  std::vector<fs::path> paths;
  for (const std::string& p : Split(datasets)) paths.emplace_back(p);
  auto source = OrDie(core::data::DatasetEpisodeSource::Open(paths, options), "--datasets");
  std::set<std::string> present;
  for (size_t i = 0; i < source.size(); ++i) present.insert(OrDie(source.Info(i), "episode").task.name);
  std::vector<std::string> unseen;
  for (const auto& t : present) {
    if (!trained_tasks.count(t)) unseen.push_back(t);
  }
  auto split = OrDie(core::data::SplitValidation(source, validation_episodes, unseen), "split");
  std::vector<std::pair<const core::data::DatasetEpisodeSource*, size_t>> chosen;
  for (size_t i = 0; i < split.validation.size(); ++i) chosen.emplace_back(&split.validation, i);
  for (size_t i = 0; i < source.size(); ++i) {
    if (!trained_tasks.count(OrDie(source.Info(i), "episode").task.name)) chosen.emplace_back(&source, i);
  }
  std::printf("idm-table: %s (%s, %d bins) from %s; %zu episodes (few-shot: the last %d of each trained task; "
              "zero-shot: every episode of %zu unseen tasks), camera %s\n",
              trained.plugin.c_str(), info->version.c_str(), model_bins, checkpoint.c_str(), chosen.size(),
              validation_episodes, unseen.size(), camera.c_str());
  std::fflush(stdout);

  std::map<std::string, Row> rows;
  std::map<std::string, int> counted;
  for (const auto& [src, index] : chosen) {
    EpisodeInfo ei = OrDie(src->Info(index), "episode");
    if (max_episodes > 0 && counted[ei.task.name] >= max_episodes) continue;
    ++counted[ei.task.name];
    Episode e = OrDie(src->Read(index, /*with_video=*/true), src->Describe(index));
    if (e.video.frames.size() < 2) Die(src->Describe(index) + ": no 'obs/" + camera + "_image' frames to label");
    Labels labels = OrDie(labeler->Label(e.video, ""), src->Describe(index));
    // label transition t (frame t -> t+1) against action t; the last action has no next frame
    const size_t n = std::min(labels.actions.size(), e.actions.size());
    std::vector<Action> predicted(labels.actions.begin(), labels.actions.begin() + n);
    std::vector<Action> truth(e.actions.begin(), e.actions.begin() + n);
    const std::string mode = trained_tasks.count(ei.task.name) ? "few-shot" : "zero-shot";
    Row& row = rows.try_emplace(ei.task.name, ei.task.name, mode, fine ? model_bins : 1).first->second;
    ++row.episodes;
    if (Status s = row.coarse.Add(predicted, truth); !s.ok()) Die(src->Describe(index) + ": " + s.ToString());
    if (fine) {
      if (Status s = row.fine.Add(predicted, truth); !s.ok()) Die(src->Describe(index) + ": " + s.ToString());
    }
    row.AddAuthors(predicted, truth);
    row.AddStates(labels.states, e.states);
    std::fprintf(stderr, "  %s: %zu transitions\n", src->Describe(index).c_str(), n);
  }

  // per task, then pooled per mode
  nlohmann::ordered_json out = {{"checkpoint", checkpoint}, {"labeler", trained.plugin}, {"bins", model_bins},
                                {"rows", nlohmann::ordered_json::array()}};
  PrintHeader(fine);
  std::map<std::string, Row> pooled;
  for (const std::string mode : {"few-shot", "zero-shot"}) {
    for (const auto& [task, row] : rows) {
      if (row.mode != mode) continue;
      out["rows"].push_back(PrintRow(row, fine));
      Row& p = pooled.try_emplace(mode, "pooled", mode, fine ? model_bins : 1).first->second;
      p.episodes += row.episodes;
      if (Status s = p.coarse.Merge(row.coarse); !s.ok()) Die(s.ToString());
      if (fine) {
        if (Status s = p.fine.Merge(row.fine); !s.ok()) Die(s.ToString());
      }
      p.MergeStates(row);
    }
  }
  for (const auto& [mode, p] : pooled) out["pooled"][mode] = PrintRow(p, fine);
  if (!json_path.empty()) {
    std::ofstream(json_path) << out.dump(2) << "\n";
    std::printf("json: %s\n", json_path.c_str());
  }
  return 0;
}
