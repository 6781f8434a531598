// policy-lcbc: the checkpoint's header, a small JSON file next to the weights that says what
// network they belong to. A checkpoint is a directory:
//   <dir>/policy-lcbc.json   this header
//   <dir>/weights.pt         the parameters (torch::serialize::OutputArchive)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/status.h"

namespace demogen::policy_lcbc {

inline constexpr const char* kArchitectureName = "policy-lcbc/cnn-transformer";
inline constexpr int kCheckpointVersion = 1;
inline constexpr const char* kHeaderFile = "policy-lcbc.json";
inline constexpr const char* kWeightsFile = "weights.pt";

/// Everything about a trained policy except its weights. Copyable.
struct CheckpointHeader {
  std::string architecture = kArchitectureName;
  int version = kCheckpointVersion;
  std::string plugin_version;
  // inputs
  int64_t image_size = 0;
  std::string image_normalisation = "rgb/255, (x - 0.5) / 0.5";
  bool use_state = false;
  int64_t state_dim = 0;              // 0 without use_state
  bool state_leading = false;         // the state_dim leading dimensions of a longer state are read (state_dims > 0)
  std::vector<double> state_mean;     // state_dim values
  std::vector<double> state_std;
  std::string encoder = "word-tokens";
  std::vector<std::string> vocabulary;
  int64_t max_words = 0;
  // network
  std::vector<int64_t> conv_channels;
  int64_t model_dim = 0;
  int64_t layers = 0;
  int64_t heads = 0;
  int64_t feedforward_dim = 0;
  bool film = false;  // FiLM-conditioned convolutions; false in checkpoints without the key
  int64_t keypoints = 0;  // spatial-softmax keypoint tokens; 0 in checkpoints without the key
  // outputs
  int64_t action_dim = 0;
  int64_t action_bins = 0;
  int64_t chunk_size = 1;  // actions predicted per frame (action chunking); 1 in checkpoints without the key
  // training
  int64_t trained_steps = 0;
  double best_val_loss = -1;  // -1: trained without validation
};

/// Writes `<dir>/policy-lcbc.json`, creating `dir`.
Status WriteHeader(const std::string& dir, const CheckpointHeader& header);
/// Reads and checks the shape of `<dir>/policy-lcbc.json`; errors name the file. A header of
/// another architecture is returned with only `architecture` and `version` read.
Expected<CheckpointHeader> ReadHeader(const std::string& dir);

}  // namespace demogen::policy_lcbc
