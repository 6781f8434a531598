// labeler-idm: the network (libtorch). Included by the plugin's two torch translation units.
//
// Per frame, a small CNN of stride-2 convolutions turns the edge map into an embedding; a
// transformer encoder attends over the window's frames in both directions (a transition is
// read from the frames before and after it); per transition t an MLP on the embeddings of
// frames t and t+1 gives the action (per dimension, logits over the bins or one value), and
// per frame a linear head gives the standardised state.
#pragma once

#include <string>

#include <torch/nn.h>

#include "demogen/status.h"
#include "idm_checkpoint.h"

namespace demogen::labeler_idm {

/// What the network predicts for a batch of windows.
struct IdmOutput {
  torch::Tensor actions;  // [B, W-1, A, bins] logits, or [B, W-1, A] values when continuous
  torch::Tensor states;   // [B, W, state_dims] standardised; undefined without a state head
};

class IdmNetImpl : public torch::nn::Module {
 public:
  explicit IdmNetImpl(const IdmArchitecture& architecture, double dropout);

  /// Frame embeddings of edge maps `maps` [N, 1, S, S] scaled to [0, 1] ([N, 2, S, S] with
  /// motion_input: each frame and the one after it): [N, model_dim].
  torch::Tensor Embed(const torch::Tensor& maps);

  /// Predictions for windows of frame embeddings [B, W, model_dim]; `padding` [B, W] bool is
  /// true at frames past the end of a short video (they are not attended to).
  IdmOutput Predict(const torch::Tensor& embeddings, const torch::Tensor& padding);

  const IdmArchitecture& architecture() const { return architecture_; }

 private:
  IdmArchitecture architecture_;
  bool keypoints_ = false;
  torch::nn::Sequential encoder_{nullptr};
  torch::Tensor grid_x_, grid_y_, temperature_;  // the keypoint encoder's
  torch::nn::Linear project_{nullptr};
  torch::nn::LayerNorm embed_norm_{nullptr};
  torch::Tensor position_;
  torch::nn::TransformerEncoder temporal_{nullptr};
  torch::nn::Sequential action_head_{nullptr};
  torch::nn::Linear state_head_{nullptr};
};
TORCH_MODULE(IdmNet);

/// The weights of `net` as bytes (a torch archive), and back. Load fails with
/// InvalidArgument naming `path` when the archive does not fit the network.
std::string SerializeWeights(IdmNet& net);
Status DeserializeWeights(IdmNet& net, const std::string& bytes, const torch::Device& device, const std::string& path);

}  // namespace demogen::labeler_idm
