// policy-rt1: reading and writing the checkpoint header.
#include "rt1_checkpoint.h"

#include <nlohmann/json.hpp>

#include "demogen/policy_common/checkpoint_file.h"

namespace demogen::policy_rt1 {

Status WriteHeader(const std::string& dir, const CheckpointHeader& h) {
  nlohmann::ordered_json j = {{"architecture", h.architecture},
                              {"version", h.version},
                              {"plugin_version", h.plugin_version},
                              {"camera", h.camera},
                              {"image_size", h.image_size},
                              {"image_normalisation", h.image_normalisation},
                              {"history", h.history},
                              {"encoder", h.encoder},
                              {"vocabulary", h.vocabulary},
                              {"tokens_per_frame", h.tokens_per_frame},
                              {"channels", h.channels},
                              {"embedding_dim", h.embedding_dim},
                              {"model_dim", h.model_dim},
                              {"layers", h.layers},
                              {"heads", h.heads},
                              {"action_dim", h.action_dim},
                              {"action_bins", h.action_bins},
                              {"trained_steps", h.trained_steps},
                              {"best_val_loss", h.best_val_loss}};
  return policy_common::WriteCheckpointHeader("policy-rt1", dir, kHeaderFile, j);
}

Expected<CheckpointHeader> ReadHeader(const std::string& dir) {
  std::string path = dir + "/" + kHeaderFile;
  DEMOGEN_ASSIGN_OR_RETURN(nlohmann::json j, policy_common::ReadCheckpointHeader("policy-rt1", dir, kHeaderFile, kWeightsFile));
  CheckpointHeader h;
  try {
    h.architecture = j.at("architecture").get<std::string>();
    h.version = j.at("version").get<int>();
    if (h.architecture != kArchitectureName) return h;  // the caller names the mismatch
    h.plugin_version = j.value("plugin_version", "");
    h.camera = j.value("camera", "");
    h.image_size = j.at("image_size").get<int64_t>();
    h.image_normalisation = j.at("image_normalisation").get<std::string>();
    h.history = j.at("history").get<int64_t>();
    h.encoder = j.at("encoder").get<std::string>();
    h.vocabulary = j.at("vocabulary").get<std::vector<std::string>>();
    h.tokens_per_frame = j.at("tokens_per_frame").get<int64_t>();
    h.channels = j.at("channels").get<std::vector<int64_t>>();
    h.embedding_dim = j.at("embedding_dim").get<int64_t>();
    h.model_dim = j.at("model_dim").get<int64_t>();
    h.layers = j.at("layers").get<int64_t>();
    h.heads = j.at("heads").get<int64_t>();
    h.action_dim = j.at("action_dim").get<int64_t>();
    h.action_bins = j.at("action_bins").get<int64_t>();
    h.trained_steps = j.value("trained_steps", int64_t{0});
    h.best_val_loss = j.value("best_val_loss", -1.0);
  } catch (const std::exception& e) {
    return InvalidArgumentError("policy-rt1: " + path + " is not a valid checkpoint header: " + e.what());
  }
  // the shape must be one this plugin can rebuild
  auto bad = [&](const std::string& why) { return InvalidArgumentError("policy-rt1: " + path + ": " + why); };
  if (h.image_size <= 0 || h.history <= 0 || h.tokens_per_frame <= 0 || h.action_dim <= 0 || h.embedding_dim <= 0 ||
      h.model_dim <= 0 || h.layers <= 0 || h.heads <= 0) {
    return bad("non-positive dimensions");
  }
  if (h.model_dim % h.heads != 0) {
    return bad("model_dim " + std::to_string(h.model_dim) + " is not a multiple of heads " + std::to_string(h.heads));
  }
  if (h.channels.empty()) return bad("no convolution layers");
  for (int64_t c : h.channels) {
    if (c <= 0) return bad("a convolution of " + std::to_string(c) + " channels");
  }
  if (h.action_bins < 2) return bad("action_bins = " + std::to_string(h.action_bins));
  if (h.encoder != "bag-of-words") return bad("instruction encoder '" + h.encoder + "' (this version has bag-of-words)");
  return h;
}

}  // namespace demogen::policy_rt1
