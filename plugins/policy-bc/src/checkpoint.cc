// policy-bc: reading and writing the checkpoint header.
#include "checkpoint.h"

#include <nlohmann/json.hpp>

#include "demogen/policy_common/checkpoint_file.h"

namespace demogen::policy_bc {

Status WriteHeader(const std::string& dir, const CheckpointHeader& h) {
  nlohmann::ordered_json j = {{"architecture", h.architecture},
                              {"version", h.version},
                              {"plugin_version", h.plugin_version},
                              {"state_dim", h.state_dim},
                              {"action_dim", h.action_dim},
                              {"hidden_sizes", h.hidden_sizes},
                              {"embedding_dim", h.embedding_dim},
                              {"action_bins", h.action_bins},
                              {"encoder", h.encoder},
                              {"vocabulary", h.vocabulary},
                              {"state_mean", h.state_mean},
                              {"state_std", h.state_std},
                              {"trained_steps", h.trained_steps},
                              {"best_val_loss", h.best_val_loss}};
  return policy_common::WriteCheckpointHeader("policy-bc", dir, kHeaderFile, j);
}

Expected<CheckpointHeader> ReadHeader(const std::string& dir) {
  std::string path = dir + "/" + kHeaderFile;
  DEMOGEN_ASSIGN_OR_RETURN(nlohmann::json j, policy_common::ReadCheckpointHeader("policy-bc", dir, kHeaderFile, kWeightsFile));
  CheckpointHeader h;
  try {
    h.architecture = j.at("architecture").get<std::string>();
    h.version = j.at("version").get<int>();
    if (h.architecture != kArchitectureName) return h;  // the caller names the mismatch
    h.plugin_version = j.value("plugin_version", "");
    h.state_dim = j.at("state_dim").get<int64_t>();
    h.action_dim = j.at("action_dim").get<int64_t>();
    h.hidden_sizes = j.at("hidden_sizes").get<std::vector<int64_t>>();
    h.embedding_dim = j.at("embedding_dim").get<int64_t>();
    h.action_bins = j.at("action_bins").get<int64_t>();
    h.encoder = j.at("encoder").get<std::string>();
    h.vocabulary = j.at("vocabulary").get<std::vector<std::string>>();
    h.state_mean = j.at("state_mean").get<std::vector<double>>();
    h.state_std = j.at("state_std").get<std::vector<double>>();
    h.trained_steps = j.value("trained_steps", int64_t{0});
    h.best_val_loss = j.value("best_val_loss", -1.0);
  } catch (const std::exception& e) {
    return InvalidArgumentError("policy-bc: " + path + " is not a valid checkpoint header: " + e.what());
  }
  // the shape must be one this plugin can rebuild
  auto bad = [&](const std::string& why) { return InvalidArgumentError("policy-bc: " + path + ": " + why); };
  if (h.state_dim <= 0 || h.action_dim <= 0 || h.embedding_dim <= 0) return bad("non-positive dimensions");
  if (h.hidden_sizes.empty()) return bad("no hidden layers");
  for (int64_t w : h.hidden_sizes) {
    if (w <= 0) return bad("a hidden layer of width " + std::to_string(w));
  }
  if (h.action_bins < 0 || h.action_bins == 1) return bad("action_bins = " + std::to_string(h.action_bins));
  if (static_cast<int64_t>(h.state_mean.size()) != h.state_dim || static_cast<int64_t>(h.state_std.size()) != h.state_dim) {
    return bad("normalisation of " + std::to_string(h.state_mean.size()) + "/" + std::to_string(h.state_std.size()) +
               " values for state_dim " + std::to_string(h.state_dim));
  }
  if (h.encoder != "bag-of-words") return bad("instruction encoder '" + h.encoder + "' (this version has bag-of-words)");
  return h;
}

}  // namespace demogen::policy_bc
