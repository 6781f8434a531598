// policy-bc: the checkpoint's header, a small JSON file next to the weights that says what
// network they belong to. A checkpoint is a directory:
//   <dir>/policy-bc.json   this header
//   <dir>/weights.pt       the parameters (torch::serialize::OutputArchive)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/status.h"

namespace demogen::policy_bc {

inline constexpr const char* kArchitectureName = "policy-bc/state-mlp";
inline constexpr int kCheckpointVersion = 1;
inline constexpr const char* kHeaderFile = "policy-bc.json";
inline constexpr const char* kWeightsFile = "weights.pt";

/// Everything about a trained policy except its weights. Copyable.
struct CheckpointHeader {
  std::string architecture = kArchitectureName;
  int version = kCheckpointVersion;
  std::string plugin_version;
  int64_t state_dim = 0;
  int64_t action_dim = 0;
  std::vector<int64_t> hidden_sizes;
  int64_t embedding_dim = 0;
  int64_t action_bins = 0;
  std::string encoder = "bag-of-words";
  std::vector<std::string> vocabulary;
  std::vector<double> state_mean;
  std::vector<double> state_std;
  int64_t trained_steps = 0;
  double best_val_loss = -1;  // -1: trained without validation
};

/// Writes `<dir>/policy-bc.json`, creating `dir`.
Status WriteHeader(const std::string& dir, const CheckpointHeader& header);
/// Reads and checks the shape of `<dir>/policy-bc.json`; errors name the file.
Expected<CheckpointHeader> ReadHeader(const std::string& dir);

}  // namespace demogen::policy_bc
