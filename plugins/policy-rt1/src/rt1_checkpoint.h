// policy-rt1: the checkpoint's header, a small JSON file next to the weights that says what
// network they belong to. A checkpoint is a directory:
//   <dir>/policy-rt1.json   this header
//   <dir>/weights.pt        the parameters (torch::serialize::OutputArchive)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/status.h"

namespace demogen::policy_rt1 {

inline constexpr const char* kArchitectureName = "policy-rt1/film-cnn-tokenlearner-causal-transformer";
inline constexpr int kCheckpointVersion = 1;
inline constexpr const char* kHeaderFile = "policy-rt1.json";
inline constexpr const char* kWeightsFile = "weights.pt";

/// Everything about a trained policy except its weights. Copyable.
struct CheckpointHeader {
  std::string architecture = kArchitectureName;
  int version = kCheckpointVersion;
  std::string plugin_version;
  // inputs
  std::string camera;
  int64_t image_size = 0;
  std::string image_normalisation = "rgb/255, (x - 0.5) / 0.5";
  int64_t history = 0;
  std::string encoder = "bag-of-words";
  std::vector<std::string> vocabulary;
  // network
  int64_t tokens_per_frame = 0;
  std::vector<int64_t> channels;
  int64_t embedding_dim = 0;
  int64_t model_dim = 0;
  int64_t layers = 0;
  int64_t heads = 0;
  // outputs
  int64_t action_dim = 0;
  int64_t action_bins = 0;
  // training
  int64_t trained_steps = 0;
  double best_val_loss = -1;  // -1: trained without validation
};

/// Writes `<dir>/policy-rt1.json`, creating `dir`.
Status WriteHeader(const std::string& dir, const CheckpointHeader& header);
/// Reads and checks the shape of `<dir>/policy-rt1.json`; errors name the file. A header of
/// another architecture is returned with only `architecture` and `version` read.
Expected<CheckpointHeader> ReadHeader(const std::string& dir);

}  // namespace demogen::policy_rt1
