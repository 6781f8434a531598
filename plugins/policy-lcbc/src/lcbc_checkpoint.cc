// policy-lcbc: reading and writing the checkpoint header.
#include "lcbc_checkpoint.h"

#include <nlohmann/json.hpp>

#include "demogen/policy_common/checkpoint_file.h"

namespace demogen::policy_lcbc {

Status WriteHeader(const std::string& dir, const CheckpointHeader& h) {
  nlohmann::ordered_json j = {{"architecture", h.architecture},
                              {"version", h.version},
                              {"plugin_version", h.plugin_version},
                              {"image_size", h.image_size},
                              {"image_normalisation", h.image_normalisation},
                              {"use_state", h.use_state},
                              {"state_dim", h.state_dim},
                              {"state_leading", h.state_leading},
                              {"state_mean", h.state_mean},
                              {"state_std", h.state_std},
                              {"encoder", h.encoder},
                              {"vocabulary", h.vocabulary},
                              {"max_words", h.max_words},
                              {"conv_channels", h.conv_channels},
                              {"model_dim", h.model_dim},
                              {"layers", h.layers},
                              {"heads", h.heads},
                              {"feedforward_dim", h.feedforward_dim},
                              {"film", h.film},
                             {"keypoints", h.keypoints},
                              {"action_dim", h.action_dim},
                              {"action_bins", h.action_bins},
                              {"chunk_size", h.chunk_size},
                              {"trained_steps", h.trained_steps},
                              {"best_val_loss", h.best_val_loss}};
  return policy_common::WriteCheckpointHeader("policy-lcbc", dir, kHeaderFile, j);
}

Expected<CheckpointHeader> ReadHeader(const std::string& dir) {
  std::string path = dir + "/" + kHeaderFile;
  DEMOGEN_ASSIGN_OR_RETURN(nlohmann::json j, policy_common::ReadCheckpointHeader("policy-lcbc", dir, kHeaderFile, kWeightsFile));
  CheckpointHeader h;
  try {
    h.architecture = j.at("architecture").get<std::string>();
    h.version = j.at("version").get<int>();
    if (h.architecture != kArchitectureName) return h;  // the caller names the mismatch
    h.plugin_version = j.value("plugin_version", "");
    h.image_size = j.at("image_size").get<int64_t>();
    h.image_normalisation = j.at("image_normalisation").get<std::string>();
    h.use_state = j.at("use_state").get<bool>();
    h.state_dim = j.at("state_dim").get<int64_t>();
    h.state_leading = j.value("state_leading", false);
    h.state_mean = j.at("state_mean").get<std::vector<double>>();
    h.state_std = j.at("state_std").get<std::vector<double>>();
    h.encoder = j.at("encoder").get<std::string>();
    h.vocabulary = j.at("vocabulary").get<std::vector<std::string>>();
    h.max_words = j.at("max_words").get<int64_t>();
    h.conv_channels = j.at("conv_channels").get<std::vector<int64_t>>();
    h.model_dim = j.at("model_dim").get<int64_t>();
    h.layers = j.at("layers").get<int64_t>();
    h.heads = j.at("heads").get<int64_t>();
    h.feedforward_dim = j.at("feedforward_dim").get<int64_t>();
    h.film = j.value("film", false);
    h.keypoints = j.value("keypoints", int64_t{0});
    h.action_dim = j.at("action_dim").get<int64_t>();
    h.action_bins = j.at("action_bins").get<int64_t>();
    h.chunk_size = j.value("chunk_size", int64_t{1});
    h.trained_steps = j.value("trained_steps", int64_t{0});
    h.best_val_loss = j.value("best_val_loss", -1.0);
  } catch (const std::exception& e) {
    return InvalidArgumentError("policy-lcbc: " + path + " is not a valid checkpoint header: " + e.what());
  }
  // the shape must be one this plugin can rebuild
  auto bad = [&](const std::string& why) { return InvalidArgumentError("policy-lcbc: " + path + ": " + why); };
  if (h.image_size <= 0 || h.model_dim <= 0 || h.layers <= 0 || h.heads <= 0 || h.feedforward_dim <= 0 ||
      h.max_words <= 0 || h.action_dim <= 0) {
    return bad("non-positive dimensions");
  }
  if (h.model_dim % h.heads != 0) return bad("heads = " + std::to_string(h.heads) + " does not divide model_dim = " + std::to_string(h.model_dim));
  if (h.conv_channels.empty()) return bad("no convolution layers");
  for (int64_t c : h.conv_channels) {
    if (c <= 0) return bad("a convolution of " + std::to_string(c) + " channels");
  }
  if (h.action_bins < 0 || h.action_bins == 1) return bad("action_bins = " + std::to_string(h.action_bins));
  if (h.chunk_size < 1) return bad("chunk_size = " + std::to_string(h.chunk_size));
  if (h.use_state != (h.state_dim > 0)) return bad("use_state and state_dim disagree");
  if (static_cast<int64_t>(h.state_mean.size()) != h.state_dim || static_cast<int64_t>(h.state_std.size()) != h.state_dim) {
    return bad("normalisation of " + std::to_string(h.state_mean.size()) + "/" + std::to_string(h.state_std.size()) +
               " values for state_dim " + std::to_string(h.state_dim));
  }
  if (h.encoder != "word-tokens") return bad("instruction encoder '" + h.encoder + "' (this version has word-tokens)");
  return h;
}

}  // namespace demogen::policy_lcbc
