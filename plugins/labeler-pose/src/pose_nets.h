// labeler-pose: the two networks (libtorch). Only the plugin's torch translation units include
// this header.
//
// HandDetector is fully convolutional: two stride-2 stages and dilated 3x3 layers (a receptive
// field of about 37 input pixels, a hand and its surroundings, not the scene) end in three maps
// at a quarter of the input resolution: a heatmap of the hand origin, and the hand's depth and
// gripper openness read where the heatmap puts the hand. A network that can only look locally
// must find the hand where it is; a global regressor could read the answer off the scene.
//
// ResponseNet is an MLP from a window of the hand's trajectory to the action of its middle
// transition: how the mocap-driven hand responds to [dx, dy, dz, grip], inverted.
#pragma once

#include <cstdint>

#include <torch/nn.h>

namespace demogen::labeler_pose {

/// The detector's outputs for a batch: expected image position (input pixels), depth and
/// openness (as trained: standardised depth, raw openness) and the heatmap's logits.
struct DetectorOutput {
  torch::Tensor u, v, depth, openness;  // [B]
  torch::Tensor logits;                 // [B, cells]
};

class HandDetectorImpl : public torch::nn::Module {
 public:
  HandDetectorImpl(int64_t image_size, int64_t channels);
  /// x: [B, 3, S, S] float in about [-2, 2].
  DetectorOutput forward(const torch::Tensor& x);
  /// Cell centres in input pixels, x then y: [cells] each.
  const torch::Tensor& cell_x() const { return cell_x_; }
  const torch::Tensor& cell_y() const { return cell_y_; }

 private:
  torch::nn::Sequential features_{nullptr};
  torch::nn::Conv2d head_{nullptr};
  torch::Tensor cell_x_, cell_y_;
};
TORCH_MODULE(HandDetector);

class ResponseNetImpl : public torch::nn::Module {
 public:
  ResponseNetImpl(int64_t inputs, int64_t hidden, int64_t actions);
  /// features standardised [B, inputs] -> actions [B, actions] (unclipped).
  torch::Tensor forward(const torch::Tensor& features);

 private:
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(ResponseNet);

}  // namespace demogen::labeler_pose
