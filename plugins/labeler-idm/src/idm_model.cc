// labeler-idm: the network and its weights' serialisation.
#include "idm_model.h"

#include <sstream>

#include <torch/serialize.h>

namespace demogen::labeler_idm {

IdmNetImpl::IdmNetImpl(const IdmArchitecture& architecture, double dropout) : architecture_(architecture) {
  const IdmArchitecture& a = architecture_;
  // per-frame CNN: stride-2 convolutions, 5x5 then 3x3 (the keypoint encoder's last one keeps
  // stride 1, so its soft-argmax has a finer grid)
  keypoints_ = a.encoder == "keypoints";
  encoder_ = torch::nn::Sequential();
  int64_t channels = a.motion_input ? 2 : 1, side = a.image_size;
  for (size_t i = 0; i < a.conv_channels.size(); ++i) {
    const int64_t kernel = i == 0 ? 5 : 3;
    const int64_t stride = keypoints_ && i + 1 == a.conv_channels.size() ? 1 : 2;
    encoder_->push_back(torch::nn::Conv2d(
        torch::nn::Conv2dOptions(channels, a.conv_channels[i], kernel).stride(stride).padding(kernel / 2)));
    encoder_->push_back(torch::nn::ReLU());
    channels = a.conv_channels[i];
    if (stride == 2) side = (side - 1) / 2 + 1;
  }
  if (keypoints_) {
    // a spatial soft-argmax: per channel its expected (x, y) over the grid and its mean
    // activation, projected to the model width
    grid_x_ = register_buffer("grid_x", torch::linspace(-1, 1, side).repeat({side}));
    grid_y_ = register_buffer("grid_y", torch::linspace(-1, 1, side).repeat_interleave(side));
    temperature_ = register_parameter("temperature", torch::ones({1}));
    project_ = register_module("project", torch::nn::Linear(3 * channels, a.model_dim));
  } else {
    // flattened: every position its own weights
    encoder_->push_back(torch::nn::Flatten());
    encoder_->push_back(torch::nn::Linear(channels * side * side, a.model_dim));
  }
  encoder_ = register_module("encoder", encoder_);
  embed_norm_ = register_module("embed_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({a.model_dim})));
  position_ = register_parameter("position", torch::randn({a.window, a.model_dim}) * 0.02);

  // temporal encoder over the window, bidirectional
  auto layer = torch::nn::TransformerEncoderLayer(torch::nn::TransformerEncoderLayerOptions(a.model_dim, a.heads)
                                                      .dim_feedforward(a.feedforward_dim)
                                                      .dropout(dropout));
  temporal_ = register_module("temporal", torch::nn::TransformerEncoder(layer, a.layers));

  // heads
  const int64_t action_out = a.action_bins > 0 ? int64_t{a.action_dims} * a.action_bins : a.action_dims;
  action_head_ = register_module(
      "action_head", torch::nn::Sequential(torch::nn::Linear(3 * a.model_dim, a.model_dim), torch::nn::ReLU(),
                                           torch::nn::Linear(a.model_dim, action_out)));
  if (a.state_dims > 0) state_head_ = register_module("state_head", torch::nn::Linear(a.model_dim, a.state_dims));
}

torch::Tensor IdmNetImpl::Embed(const torch::Tensor& maps) {
  torch::Tensor x = maps;
  // (this frame, the next) -> (this frame, the next minus this one)
  if (architecture_.motion_input) x = torch::cat({maps.slice(1, 0, 1), maps.slice(1, 1, 2) - maps.slice(1, 0, 1)}, 1);
  x = encoder_->forward(x);
  if (keypoints_) {
    torch::Tensor features = x.flatten(2);  // [N, C, H*W]
    torch::Tensor attention = torch::softmax(features / temperature_.clamp_min(1e-2), -1);
    torch::Tensor ex = (attention * grid_x_).sum(-1), ey = (attention * grid_y_).sum(-1);
    x = project_(torch::cat({ex, ey, features.mean(-1)}, 1));
  }
  return embed_norm_(x);
}

IdmOutput IdmNetImpl::Predict(const torch::Tensor& embeddings, const torch::Tensor& padding) {
  const IdmArchitecture& a = architecture_;
  const int64_t batch = embeddings.size(0), frames = embeddings.size(1);
  // the C++ TransformerEncoder takes [W, B, D]
  torch::Tensor x = (embeddings + position_.slice(0, 0, frames).unsqueeze(0)).transpose(0, 1);
  x = temporal_->forward(x, /*src_mask=*/torch::Tensor(), /*src_key_padding_mask=*/padding).transpose(0, 1);
  // a transition reads the frames on both sides of it and their difference
  torch::Tensor before = x.slice(1, 0, frames - 1), after = x.slice(1, 1, frames);
  torch::Tensor pairs = torch::cat({before, after, after - before}, /*dim=*/2);
  IdmOutput out;
  out.actions = action_head_->forward(pairs);
  if (a.action_bins > 0) out.actions = out.actions.view({batch, frames - 1, a.action_dims, a.action_bins});
  if (a.state_dims > 0) out.states = state_head_(x);
  return out;
}

std::string SerializeWeights(IdmNet& net) {
  torch::serialize::OutputArchive archive;
  net->save(archive);
  std::ostringstream bytes;
  archive.save_to(bytes);
  return bytes.str();
}

Status DeserializeWeights(IdmNet& net, const std::string& bytes, const torch::Device& device, const std::string& path) {
  try {
    std::istringstream stream(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(stream, device);
    net->load(archive);
  } catch (const std::exception& e) {
    return InvalidArgumentError("checkpoint " + path + ": the weights do not load into the network its header "
                                "describes (" + std::string(e.what()).substr(0, 300) + ")");
  }
  return OkStatus();
}

}  // namespace demogen::labeler_idm
