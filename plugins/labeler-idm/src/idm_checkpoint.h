// labeler-idm: what a checkpoint holds besides the weights, and its file layout.
//
// A checkpoint file is one line "demogen labeler-idm checkpoint v1", one line with the byte
// length of the header, the header (JSON), then the weights as a torch archive. The header
// says everything Load must agree on before it touches the weights.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/status.h"

namespace demogen::labeler_idm {

/// The shape of the network and of its inputs and outputs. Copyable.
struct IdmArchitecture {
  std::string name = "edge-cnn-transformer-v1";
  int image_size = 64;
  std::string encoder = "flatten";  // "flatten" or "keypoints" (spatial soft-argmax)
  bool motion_input = false;        // each frame's input also holds the next frame's edges
  int motion_stride = 1;            // ... of the frame this many steps later
  std::vector<int64_t> conv_channels;
  int model_dim = 128;
  int layers = 2;
  int heads = 4;
  int feedforward_dim = 256;
  int window = 12;
  int action_bins = 256;  // 0 = continuous
  int action_dims = 4;    // from the training actions
  int state_dims = 0;     // regressed state dimensions, 0 = no state head
};

/// Everything a checkpoint records besides the weights. Copyable.
struct CheckpointHeader {
  IdmArchitecture architecture;
  double canny_low = 50;
  double canny_high = 150;
  std::string preprocess = "canny";  // "canny" edge maps or "gray" images
  int frame_width = 0;   // of the training videos; Label takes frames of this size only
  int frame_height = 0;
  std::vector<int64_t> state_indices;  // into the episode state vector, one per regressed dim
  std::vector<double> state_mean;      // standardisation of the regressed states
  std::vector<double> state_std;
};

/// Writes `header` and the serialised weights to `path`.
Status WriteCheckpoint(const std::string& path, const CheckpointHeader& header, const std::string& weights);

/// A checkpoint read back: its header and the serialised weights.
struct CheckpointFile {
  CheckpointHeader header;
  std::string weights;
};

/// Reads `path`; NotFound when it cannot be opened, InvalidArgument naming the path when it
/// is not a labeler-idm checkpoint or is truncated.
Expected<CheckpointFile> ReadCheckpoint(const std::string& path);

/// OK when a network configured as `expected` (with this labeler's preprocessing) can use the
/// checkpoint `found` read from `path`; InvalidArgument naming the path and both values of the
/// first field that differs otherwise. The dimensions learned from data (action_dims,
/// state_dims, frame size) are the checkpoint's and not compared.
Status CheckCompatible(const CheckpointHeader& expected, const CheckpointHeader& found, const std::string& path);

}  // namespace demogen::labeler_idm
