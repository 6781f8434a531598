// labeler-oracle: a DynamicsLabeler that reads ground truth instead of frames.
//
// The video generator knows the actions it executed; generator-render writes them into its
// metadata under "oracle_actions" when (and only when) record_oracle_actions = true. This
// labeler returns them as the labels, which bounds from above what a learned labeler can give
// the policy. It is flagged ORACLE: a result made with it is an ablation, never a DemoGen row.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demogen/dynamics_labeler.h"
#include "demogen/plugin.h"

namespace demogen::labeler_oracle {
namespace {

constexpr const char* kPluginName = "labeler-oracle";
constexpr const char* kMarker = "demogen labeler-oracle checkpoint v1";
constexpr const char* kNoActions =
    "this video's generator recorded no actions; set generator-render's record_oracle_actions = "
    "true for an oracle ablation";

// every frame non-empty, of the first frame's size, with as many pixels as its size says
Status CheckFrames(const Video& video) {
  if (video.frames.empty()) return InvalidArgumentError("the video has no frames");
  const Image& first = video.frames.front();
  for (size_t i = 0; i < video.frames.size(); ++i) {
    const Image& f = video.frames[i];
    const std::string which = "frame " + std::to_string(i) + ": ";
    if (f.width <= 0 || f.height <= 0 || f.channels <= 0) return InvalidArgumentError(which + "empty image");
    if (f.width != first.width || f.height != first.height || f.channels != first.channels) {
      return InvalidArgumentError(which + std::to_string(f.width) + "x" + std::to_string(f.height) + "x" +
                                  std::to_string(f.channels) + ", frame 0 is " + std::to_string(first.width) +
                                  "x" + std::to_string(first.height) + "x" + std::to_string(first.channels));
    }
    if (f.pixels.size() != static_cast<size_t>(f.width) * f.height * f.channels) {
      return InvalidArgumentError(which + std::to_string(f.pixels.size()) + " bytes for a " +
                                  std::to_string(f.width) + "x" + std::to_string(f.height) + "x" +
                                  std::to_string(f.channels) + " image");
    }
  }
  return OkStatus();
}

// a JSON array of equally long arrays of finite numbers
Expected<std::vector<std::vector<double>>> ReadRows(const nlohmann::json& rows, const std::string& key) {
  if (!rows.is_array()) return InvalidArgumentError("metadata \"" + key + "\" is not an array");
  std::vector<std::vector<double>> out;
  out.reserve(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string where = "metadata \"" + key + "\"[" + std::to_string(i) + "]";
    if (!rows[i].is_array() || rows[i].empty()) return InvalidArgumentError(where + " is not a non-empty array of numbers");
    std::vector<double> row;
    for (const auto& v : rows[i]) {
      if (!v.is_number()) return InvalidArgumentError(where + " holds a non-number");
      double x = v.get<double>();
      if (!std::isfinite(x)) return InvalidArgumentError(where + " holds a non-finite value");
      row.push_back(x);
    }
    if (!out.empty() && row.size() != out.front().size()) {
      return InvalidArgumentError(where + " has " + std::to_string(row.size()) + " values, the first has " +
                                  std::to_string(out.front().size()));
    }
    out.push_back(std::move(row));
  }
  return out;
}

/// Reads recorded actions from the generator's metadata. Train learns nothing (there is
/// nothing to learn) and returns OK; Save/Load write and check a marker file. States cannot
/// be recovered from actions: Label returns them only when the metadata carries
/// "oracle_states" (one per frame), otherwise an empty states vector.
class OracleLabeler final : public DynamicsLabeler {
 public:
  OracleLabeler(HostContext& host, NoConfig) : host_(host) {}

  Status Train(const EpisodeSource&, const EpisodeSource*, TrainingMonitor&) override { return OkStatus(); }

  Expected<Labels> Label(const Video& video, const std::string& metadata_json) override {
    DEMOGEN_RETURN_IF_ERROR(CheckFrames(video));
    const size_t transitions = video.frames.size() - 1;
    if (metadata_json.empty()) return FailedPreconditionError(std::string(kNoActions) + " (the video has no metadata)");
    nlohmann::json meta = nlohmann::json::parse(metadata_json, nullptr, /*allow_exceptions=*/false);
    if (meta.is_discarded() || !meta.is_object()) return InvalidArgumentError("the generator metadata is not a JSON object");
    auto found = meta.find("oracle_actions");
    if (found == meta.end()) return FailedPreconditionError(std::string(kNoActions) + " (no \"oracle_actions\" in the metadata)");
    DEMOGEN_ASSIGN_OR_RETURN(auto actions, ReadRows(*found, "oracle_actions"));
    if (actions.size() != transitions) {
      return FailedPreconditionError(
          "the metadata records " + std::to_string(actions.size()) + " oracle_actions but the video has " +
          std::to_string(video.frames.size()) + " frames (" + std::to_string(transitions) +
          " transitions); the oracle needs one action per frame transition: generate with generator-render's "
          "full_rate = true (a sampled clip skips actions)");
    }
    Labels labels;
    labels.actions = std::move(actions);
    if (auto states = meta.find("oracle_states"); states != meta.end()) {
      DEMOGEN_ASSIGN_OR_RETURN(labels.states, ReadRows(*states, "oracle_states"));
      if (labels.states.size() != video.frames.size()) {
        return FailedPreconditionError("the metadata records " + std::to_string(labels.states.size()) +
                                       " oracle_states but the video has " + std::to_string(video.frames.size()) +
                                       " frames");
      }
    }
    return labels;
  }

  Status Save(const std::string& path) const override {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << kMarker << "\n";
    out.close();
    if (!out) return UnavailableError("cannot write the labeler-oracle checkpoint " + path);
    return OkStatus();
  }

  Status Load(const std::string& path) override {
    std::ifstream in(path, std::ios::binary);
    if (!in) return NotFoundError("cannot open the checkpoint " + path);
    std::string line;
    std::getline(in, line);
    if (line != kMarker) {
      return InvalidArgumentError(path + " is not a labeler-oracle checkpoint (its first line is not \"" +
                                  std::string(kMarker) + "\")");
    }
    host_.logger().Debug("loaded the oracle marker " + path);
    return OkStatus();
  }

 private:
  HostContext& host_;
};

}  // namespace
}  // namespace demogen::labeler_oracle

DEMOGEN_PLUGIN(demogen::labeler_oracle::OracleLabeler, demogen::DynamicsLabeler, demogen::NoConfig, "labeler-oracle",
               "0.1.0", "Labels a video with the actions its generator recorded (ORACLE: ablations only)",
               DEMOGEN_PLUGIN_FLAG_ORACLE | DEMOGEN_PLUGIN_FLAG_DETERMINISTIC | DEMOGEN_PLUGIN_FLAG_THREAD_SAFE);
DEMOGEN_PLUGIN_LIBRARY();
