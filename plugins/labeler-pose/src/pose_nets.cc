// labeler-pose: the hand detector and the trajectory -> action model.
#include "pose_nets.h"

namespace demogen::labeler_pose {

namespace nn = torch::nn;

HandDetectorImpl::HandDetectorImpl(int64_t image_size, int64_t channels) {
  const int64_t c = channels, c2 = 2 * channels;
  auto conv = [](int64_t in, int64_t out, int64_t k, int64_t stride, int64_t pad, int64_t dilation = 1) {
    return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).dilation(dilation));
  };
  // two stride-2 stages to a quarter of the input, then dilated layers for context
  features_ = register_module("features", nn::Sequential(conv(3, c, 5, 2, 2), nn::ReLU(), conv(c, c, 3, 1, 1), nn::ReLU(),
                                                          conv(c, c2, 3, 2, 1), nn::ReLU(), conv(c2, c2, 3, 1, 1), nn::ReLU(),
                                                          conv(c2, c2, 3, 1, 2, 2), nn::ReLU()));
  head_ = register_module("head", conv(c2, 3, 1, 1, 0));
  // the cells of the output grid, centred in input pixels
  const int64_t cells = (image_size + 3) / 4;
  const double pitch = static_cast<double>(image_size) / static_cast<double>(cells);
  torch::Tensor centres = (torch::arange(cells, torch::kFloat) + 0.5) * pitch;
  cell_x_ = register_buffer("cell_x", centres.repeat({cells}));
  cell_y_ = register_buffer("cell_y", centres.repeat_interleave(cells));
}

DetectorOutput HandDetectorImpl::forward(const torch::Tensor& x) {
  torch::Tensor maps = head_->forward(features_->forward(x));  // [B, 3, h, w]
  const int64_t b = maps.size(0);
  DetectorOutput out;
  out.logits = maps.select(1, 0).reshape({b, -1});
  torch::Tensor p = torch::softmax(out.logits, -1);
  out.u = (p * cell_x_).sum(-1);
  out.v = (p * cell_y_).sum(-1);
  out.depth = (p * maps.select(1, 1).reshape({b, -1})).sum(-1);
  out.openness = (p * maps.select(1, 2).reshape({b, -1})).sum(-1);
  return out;
}

ResponseNetImpl::ResponseNetImpl(int64_t inputs, int64_t hidden, int64_t actions) {
  mlp_ = register_module("mlp", nn::Sequential(nn::Linear(inputs, hidden), nn::ReLU(), nn::Linear(hidden, hidden), nn::ReLU(),
                                                nn::Linear(hidden, actions)));
}

torch::Tensor ResponseNetImpl::forward(const torch::Tensor& features) { return mlp_->forward(features); }

}  // namespace demogen::labeler_pose
