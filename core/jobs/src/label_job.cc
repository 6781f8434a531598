// The label job: a trained DynamicsLabeler turns the frames of generated demonstrations
// (`demogen generate`'s frames.hdf5) into a robomimic dataset a policy can train on (the
// paper's Algorithm 2, line 5). The generated demos reach the dataset only as the labeler's
// output: actions are its labels, obs/state its labelled states.
//
// An ORACLE labeler (labeler-oracle, which reads the generator's recorded actions) is refused
// unless label.allow_oracle = true (`--oracle`); its dataset's provenance then says so.
//
// What it writes into the run directory:
//   dataset.hdf5     robomimic layout (DatasetWriter, atomic): per frames demo one demo with
//                    actions = the labels (frames - 1), obs/state = the labelled states (the
//                    state before each action; the last frame's state ends next_obs/state),
//                    obs/<camera>_image = the frames before each action (label.images),
//                    rewards and successes 0 (not judged), the frames demo's task,
//                    instruction and seed; root provenance "generated+<labeler>"
//   label.json       per demo: frames, transitions, states width; totals, provenance, inputs;
//                    `accuracy` when the generator recorded its ground truth
//                    (record_oracle_actions): per-dimension agreement with the executed
//                    actions and the hand error, measured after labelling
//
// A learned labeler is never given the generator's ground truth: the "oracle_*" keys are
// taken out of the metadata it receives.
#include "label_job.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "demogen/core/data/camera_metadata.h"
#include "demogen/core/data/dataset_layout.h"
#include "demogen/core/data/dataset_writer.h"
#include "demogen/core/data/frames_file.h"
#include "demogen/core/host.h"
#include "demogen/core/jobs/trained_plugin.h"
#include "demogen/core/logging.h"
#include "demogen/core/progress.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/plugin_abi.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSchema = R"schema(
[checkpoint]
type = "string"
doc = "the labeler checkpoint to load: what `demogen train --labeler ...` saved (runs/train-<time>/checkpoint)"
default = ""

[frames]
type = "string"
doc = "the frames file of a `demogen generate` run (runs/generate-<time>/frames.hdf5)"
default = ""

[records]
type = "string"
doc = "folder of the generate run's records/demo_<i>.json (generator metadata for each demo); empty: records/ beside the frames file"
default = ""

[config_from_checkpoint]
type = "bool"
doc = "build the labeler with the [dynamics_labeler.config] of the train run that saved the checkpoint (its config.resolved.toml), so the architecture matches; false, or no such file: this run's config"
default = true

[allow_oracle]
type = "bool"
doc = "accept a labeler flagged ORACLE (labeler-oracle reads the generator's recorded actions): an ablation, never a DemoGen result"
default = false

[missing_states]
type = "string"
doc = "when the labeler returns no states (labeler-oracle): \"refuse\", or \"placeholder\" (obs/state is one zero column and the root attribute labelled_states = \"none\": for image policies only)"
default = "refuse"

[images]
type = "bool"
doc = "store the frames as obs/<camera>_image (an image policy reads them; a state policy needs none)"
default = true

[camera]
type = "string"
doc = "camera name of the stored frames: the dataset key is obs/<camera>_image"
default = "agentview"

[compression_level]
type = "int"
doc = "deflate level of the image datasets (0 none ... 9 smallest)"
default = 4
min = 0
max = 9
)schema";

// the generator metadata of one demo from records/<demo>.json, "" when there is no record
Expected<std::string> GeneratorMetadata(const fs::path& records, const std::string& demo) {
  const fs::path path = records / (demo + ".json");
  if (!fs::exists(path)) return std::string();
  std::ifstream in(path);
  nlohmann::json record = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (record.is_discarded() || !record.is_object()) {
    return InvalidArgumentError(path.string() + ": not a JSON object (a record written by `demogen generate`)");
  }
  auto meta = record.find("generator_metadata");
  if (meta == record.end() || meta->is_null()) return std::string();
  return meta->dump();
}

// The generator metadata a labeler is given: an ORACLE labeler gets it whole; a learned one
// without the generator's ground truth (the "oracle_*" keys record_oracle_actions adds), which
// only measures labels after labelling.
std::string MetadataForLabeler(const std::string& metadata, bool oracle) {
  if (oracle || metadata.empty()) return metadata;
  nlohmann::json meta = nlohmann::json::parse(metadata, nullptr, false);
  if (!meta.is_object()) return metadata;
  for (auto it = meta.begin(); it != meta.end();) {
    if (it.key().rfind("oracle_", 0) == 0) {
      it = meta.erase(it);
    } else {
      ++it;
    }
  }
  return meta.dump();
}

// The labels against the generator's ground truth, when it was recorded: per dimension, the
// transitions whose labelled action falls in the executed action's class (< -0.1, |a| <= 0.1,
// > 0.1; tools/label_table's agreement), and the labelled hand's distance from the true one.
struct LabelAccuracy {
  int64_t transitions = 0;
  std::vector<int64_t> agree;
  double hand_cm_sum = 0;
  int64_t hand_frames = 0;
  bool unaligned = false;  // a demo whose executed actions do not match its transitions

  static int Class(double a) { return a < -0.1 ? 0 : (a > 0.1 ? 2 : 1); }

  // false when `metadata` holds no oracle_actions
  bool Add(const std::string& metadata, const Labels& labels, bool placeholder_states) {
    nlohmann::json meta = nlohmann::json::parse(metadata.empty() ? "{}" : metadata, nullptr, false);
    if (!meta.is_object() || !meta.contains("oracle_actions") || !meta["oracle_actions"].is_array()) return false;
    const auto& truth = meta["oracle_actions"];
    // one executed action per labelled transition, or the two cannot be compared (a video
    // sampled every few control steps: full_rate = false)
    if (truth.size() != labels.actions.size()) {
      unaligned = true;
      return true;
    }
    for (size_t t = 0; t < truth.size(); ++t) {
      const auto& executed = truth[t];
      const auto& labelled = labels.actions[t];
      if (!executed.is_array()) continue;
      const size_t dims = std::min<size_t>(executed.size(), labelled.size());
      if (agree.size() < dims) agree.resize(dims, 0);
      for (size_t d = 0; d < dims; ++d) {
        if (!executed[d].is_number()) continue;
        agree[d] += Class(executed[d].get<double>()) == Class(labelled[d]) ? 1 : 0;
      }
      ++transitions;
    }
    if (!placeholder_states && meta.contains("oracle_hand") && meta["oracle_hand"].is_array() &&
        meta["oracle_hand"].size() == labels.states.size()) {
      const auto& hand = meta["oracle_hand"];
      for (size_t t = 0; t < hand.size(); ++t) {
        if (labels.states[t].size() < 3 || !hand[t].is_array() || hand[t].size() < 3) continue;
        double d2 = 0;
        bool numbers = true;
        for (int k = 0; k < 3; ++k) {
          if (!hand[t][static_cast<size_t>(k)].is_number()) numbers = false;
        }
        if (!numbers) continue;
        for (int k = 0; k < 3; ++k) {
          const double d = labels.states[t][static_cast<size_t>(k)] - hand[t][static_cast<size_t>(k)].get<double>();
          d2 += d * d;
        }
        hand_cm_sum += std::sqrt(d2) * 100.0;
        ++hand_frames;
      }
    }
    return true;
  }

  ordered_json Json() const {
    if (unaligned) {
      return {{"measured_against", "the generator's recorded actions and hand (record_oracle_actions)"},
              {"not_measured", "the generator recorded one action per control step and the video has fewer frames "
                               "(full_rate = false): labels and executed actions are not aligned"}};
    }
    ordered_json out = {{"measured_against", "the generator's recorded actions and hand (record_oracle_actions)"},
                        {"transitions", transitions}};
    std::vector<double> rates;
    double mean = 0;
    for (int64_t a : agree) {
      rates.push_back(transitions ? static_cast<double>(a) / static_cast<double>(transitions) : 0.0);
      mean += rates.back();
    }
    out["agreement"] = rates;  // x, y, z, grip
    out["agreement_mean"] = rates.empty() ? 0.0 : mean / static_cast<double>(rates.size());
    if (hand_frames > 0) out["hand_error_cm"] = hand_cm_sum / static_cast<double>(hand_frames);
    return out;
  }
};

}  // namespace

Status RunLabelJob(JobContext& context) {
  const auto wall_start = std::chrono::steady_clock::now();
  const RunConfig& config = context.config();
  DEMOGEN_ASSIGN_OR_RETURN(Config section, config.Section("label"));
  const std::string checkpoint = *section.GetString("checkpoint");
  const fs::path frames_path = *section.GetString("frames");
  const bool allow_oracle = *section.GetBool("allow_oracle");
  const std::string missing_states = *section.GetString("missing_states");
  const bool images = *section.GetBool("images");
  const std::string camera = *section.GetString("camera");
  const int compression_level = static_cast<int>(*section.GetInt("compression_level"));
  const PluginInfo& plugin = *config.plugins.at(std::string(DynamicsLabeler::kKind)).info;
  if (missing_states != "refuse" && missing_states != "placeholder") {
    return InvalidArgumentError("label.missing_states is \"" + missing_states +
                                "\"; give \"refuse\" or \"placeholder\"");
  }
  if (frames_path.empty()) {
    return InvalidArgumentError(
        "label.frames is empty: give the generated frames, e.g. --frames runs/generate-<time>/frames.hdf5");
  }
  if (checkpoint.empty()) {
    return InvalidArgumentError(
        "label.checkpoint is empty: give the trained labeler, e.g. --checkpoint runs/train-<time>/checkpoint "
        "(from `demogen train --labeler " + plugin.name + "`)");
  }

  // the honesty rule: ground-truth actions only as a named ablation
  const bool oracle = (plugin.flags & DEMOGEN_PLUGIN_FLAG_ORACLE) != 0;
  if (oracle && !allow_oracle) {
    return InvalidArgumentError(
        "dynamics_labeler " + plugin.name + " (" + plugin.library_path +
        ") is flagged ORACLE: it reads ground-truth actions, not the frames, so its dataset is an ablation, never "
        "a DemoGen result. Fix: pass --oracle (label.allow_oracle = true) to run the ablation, or label with a "
        "learned labeler (--labeler labeler-idm)");
  }
  std::string provenance = "generated+" + plugin.name;
  if (oracle) provenance += " (oracle ablation)";

  // the frames: a committed file only (FramesReader refuses one that never completed)
  auto opened = data::FramesReader::Open(frames_path);
  if (!opened.ok()) {
    return opened.status().WithPrefix(
        "label.frames: " + frames_path.string() +
        " (give the frames.hdf5 of a finished `demogen generate` run; rerun generate when it did not finish)");
  }
  data::FramesReader frames = std::move(*opened);
  if (frames.demos().empty()) return InvalidArgumentError("label.frames: " + frames_path.string() + " holds no demos");
  std::string records_setting = *section.GetString("records");
  const fs::path records = records_setting.empty() ? frames_path.parent_path() / "records" : fs::path(records_setting);

  // the labeler, built as it was trained (the train run's config beside the checkpoint)
  DEMOGEN_ASSIGN_OR_RETURN(CheckpointConfig built,
                           ConfigForCheckpoint("label", checkpoint, DynamicsLabeler::kKind, plugin.name, "--labeler",
                                               config.plugins.at(std::string(DynamicsLabeler::kKind)).config,
                                               *section.GetBool("config_from_checkpoint")));
  const Config& labeler_config = built.config;
  const std::string& config_source = built.source;
  HostLog().Info("label: " + plugin.name + " configured from " + config_source);
  auto host = std::make_shared<PluginHost>("plugin." + plugin.name, context.run_dir().path(), "");
  DEMOGEN_ASSIGN_OR_RETURN(auto labeler, CreatePlugin<DynamicsLabeler>(context.registry(), plugin, labeler_config, host));
  if (Status loaded = labeler->Load(checkpoint); !loaded.ok()) {
    return loaded.WithPrefix("label.checkpoint: " + plugin.name + " (configured from " + config_source +
                             ") could not load " + checkpoint + "; the labeler must be built with the config it was "
                             "trained with (--set dynamics_labeler.config.KEY=VALUE, or label.config_from_checkpoint)");
  }

  // the dataset, written under a temporary name until every demo is in
  data::DatasetInfo info;
  info.provenance = provenance;
  info.compression_level = compression_level;
  const auto& attrs = frames.attributes();
  auto attr = [&](const std::string& k) { return attrs.count(k) ? attrs.at(k) : std::string(); };
  info.attributes = {{"labeler", plugin.name + " " + plugin.version},
                     {"labeler_checkpoint", checkpoint},
                     {"frames_file", fs::absolute(frames_path).string()},
                     {"frames_provenance", attr("provenance")},
                     {"sentence", attr("sentence")},
                     {"task", attr("task")},
                     {"config_hash", config.Hash()}};
  if (oracle) info.attributes["oracle_ablation"] = "true";
  // the camera of the frames, so what the label job writes can train a labeler in turn
  std::optional<Camera> frames_camera;
  if (attrs.count("camera")) {
    auto parsed = data::ParseCameraJson(attrs.at("camera"));
    if (!parsed.ok()) return parsed.status().WithPrefix("label.frames: " + frames_path.string() + ": attribute 'camera'");
    frames_camera = *parsed;
    nlohmann::json kwargs = {{"camera", nlohmann::json::parse(data::CameraJson(*parsed, camera))}};
    DEMOGEN_ASSIGN_OR_RETURN(info.env_args, data::MakeEnvArgs(attr("task"), data::kEnvTypeGym, kwargs.dump()));
  }
  const fs::path dataset_path = context.run_dir().File("dataset.hdf5");

  std::optional<data::DatasetWriter> writer;
  bool placeholder_states = false;
  int64_t transitions = 0;
  ordered_json demos = ordered_json::array();
  LabelAccuracy accuracy;
  bool measured = false;
  Progress progress("label", static_cast<int64_t>(frames.demos().size()), "demos");
  for (const std::string& name : frames.demos()) {
    const std::string where = frames_path.string() + ": " + name;
    DEMOGEN_ASSIGN_OR_RETURN(data::FramesDemoSummary summary, frames.Summary(name));
    if (summary.num_frames < 2) {
      return InvalidArgumentError(where + " has " + std::to_string(summary.num_frames) +
                                  " frame(s); labelling needs at least 2 (one transition)");
    }
    Video video;
    video.fps = summary.fps;
    video.camera = frames_camera;
    video.frames.reserve(static_cast<size_t>(summary.num_frames));
    for (int64_t t = 0; t < summary.num_frames; ++t) {
      DEMOGEN_ASSIGN_OR_RETURN(Image frame, frames.ReadFrame(name, t));
      video.frames.push_back(std::move(frame));
    }
    auto metadata = GeneratorMetadata(records, name);
    if (!metadata.ok()) return metadata.status().WithPrefix("label.records");
    auto labelled = labeler->Label(video, MetadataForLabeler(*metadata, oracle));
    if (!labelled.ok()) return labelled.status().WithPrefix(where + ": " + plugin.name + " Label");
    Labels& labels = *labelled;
    const size_t n = video.frames.size() - 1;
    if (labels.actions.size() != n) {
      return InternalError(where + ": " + plugin.name + " returned " + std::to_string(labels.actions.size()) +
                           " actions for " + std::to_string(video.frames.size()) + " frames (expected " +
                           std::to_string(n) + ", one per transition)");
    }
    if (labels.states.empty()) {
      if (missing_states == "refuse") {
        return FailedPreconditionError(
            where + ": " + plugin.name + " returned no states, so obs/state cannot be labelled and a state policy "
            "could not learn from this dataset. Fix: label with a labeler that regresses states (labeler-idm with "
            "state_loss_weight > 0), or set label.missing_states = \"placeholder\" for an image policy (obs/state "
            "becomes one zero column, the root attribute labelled_states = \"none\")");
      }
      labels.states.assign(video.frames.size(), std::vector<double>{0.0});
      placeholder_states = true;
    } else if (labels.states.size() != video.frames.size()) {
      return InternalError(where + ": " + plugin.name + " returned " + std::to_string(labels.states.size()) +
                           " states for " + std::to_string(video.frames.size()) + " frames (expected one per frame)");
    }
    if (!writer) {
      if (placeholder_states) info.attributes[std::string(data::kAttrLabelledStates)] = "none";
      auto created = data::DatasetWriter::Create(dataset_path, info);
      if (!created.ok()) return created.status().WithPrefix("label: creating " + dataset_path.string());
      writer.emplace(std::move(*created));
    }
    measured = accuracy.Add(*metadata, labels, placeholder_states) || measured;
    Episode episode;
    episode.task = summary.task;
    episode.seed = summary.seed;
    episode.provenance = provenance;
    episode.states = std::move(labels.states);
    episode.actions = std::move(labels.actions);
    episode.rewards.assign(n, 0.0);
    const size_t state_width = episode.states.front().size();
    if (images) {
      video.frames.pop_back();  // a frame per step: the one before its action
      episode.video = std::move(video);
    }
    auto written = writer->Append(episode, camera);
    if (!written.ok()) return written.status().WithPrefix(where + ": writing " + dataset_path.string());
    transitions += static_cast<int64_t>(n);
    demos.push_back({{"frames_demo", name},
                     {"dataset_demo", *written},
                     {"task", summary.task.name},
                     {"seed", summary.seed},
                     {"frames", summary.num_frames},
                     {"transitions", n},
                     {"state_width", placeholder_states ? 0 : state_width},
                     {"metadata", !metadata->empty()}});
    progress.Tick(1, name);
  }
  progress.Finish();
  DEMOGEN_RETURN_IF_ERROR(writer->Commit());

  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ordered_json summary = {
      {"labeler", {{"plugin", plugin.name}, {"version", plugin.version}, {"library", plugin.library_path},
                   {"oracle", oracle}}},
      {"checkpoint", checkpoint},
      {"labeler_config", config_source},
      {"frames", fs::absolute(frames_path).string()},
      {"records", records.string()},
      {"dataset", dataset_path.string()},
      {"provenance", provenance},
      {"labelled_states", !placeholder_states},
      {"demos", demos},
      {"transitions", transitions},
      {"accuracy", measured ? accuracy.Json() : ordered_json(nullptr)},
      {"wall_s", wall_s},
      {"config_hash", config.Hash()}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("label.json", summary.dump(2) + "\n"));
  ordered_json metric = {{"event", "label.done"}, {"demos", frames.demos().size()}, {"transitions", transitions},
                         {"provenance", provenance}, {"wall_s", wall_s}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(metric.dump()));
  if (placeholder_states) {
    HostLog().Warn("label: " + plugin.name + " labelled no states; obs/state of " + dataset_path.string() +
                   " is a zero placeholder (labelled_states = \"none\"): train an image policy on it, not a state policy");
  }
  std::printf("labelled %zu demos (%lld transitions) with %s%s in %.1f s\ndataset: %s\nsummary: %s\n",
              frames.demos().size(), static_cast<long long>(transitions), plugin.name.c_str(),
              oracle ? " (ORACLE ablation)" : "", wall_s, dataset_path.c_str(),
              context.run_dir().File("label.json").c_str());
  return OkStatus();
}

Job LabelJob() {
  Job job;
  job.name = "label";
  job.doc = "Label generated demonstration frames with a trained dynamics labeler into a robomimic dataset";
  job.required_kinds = {std::string(DynamicsLabeler::kKind)};
  job.run = RunLabelJob;
  job.default_config = "label.toml";
  job.flags = {
      {"labeler", "dynamics_labeler.plugin", "dynamics labeler plugin (labeler-idm, ...)", false},
      {"checkpoint", "label.checkpoint", "the labeler checkpoint (runs/train-<time>/checkpoint)", false},
      {"frames", "label.frames", "frames.hdf5 of a generate run", false},
      {"records", "label.records", "the generate run's records/ folder (default: beside the frames file)", false},
      {"missing-states", "label.missing_states", "refuse or placeholder when the labeler returns no states", false},
      {"oracle", "label.allow_oracle", "accept an ORACLE labeler (labeler-oracle): an ablation", false, false, true},
  };
  return job;
}

std::string LabelSchema() { return kSchema; }

}  // namespace demogen::core
