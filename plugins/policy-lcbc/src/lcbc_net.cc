// policy-lcbc: the network and its initialisation.
#include "lcbc_net.h"

#include <cmath>
#include <utility>

#include <ATen/CPUGeneratorImpl.h>

namespace demogen::policy_lcbc {

int64_t LcbcArchitecture::grid() const {
  int64_t side = image_size;
  for (size_t i = 0; i < conv_channels.size(); ++i) side = (side - 1) / 2 + 1;
  return side;
}

WordTokenEncoder::WordTokenEncoder(policy_common::Vocabulary vocabulary, int64_t dim, int64_t max_words)
    : vocabulary_(std::move(vocabulary)), dim_(dim), max_words_(max_words) {
  words_ = register_module("words", torch::nn::Embedding(torch::nn::EmbeddingOptions(vocabulary_.size(), dim).padding_idx(0)));
  position_ = register_parameter("position", torch::zeros({max_words, dim}));
}

InstructionTokens WordTokenEncoder::Encode(const std::vector<std::string>& instructions) {
  // word rows, padded with 0 (<unk>) to the longest instruction (at most max_words)
  std::vector<std::vector<int64_t>> rows;
  int64_t width = 1;
  for (const std::string& s : instructions) {
    std::vector<int64_t> ids = vocabulary_.Ids(s);
    if (static_cast<int64_t>(ids.size()) > max_words_) ids.resize(static_cast<size_t>(max_words_));
    width = std::max<int64_t>(width, static_cast<int64_t>(ids.size()));
    rows.push_back(std::move(ids));
  }
  const auto n = static_cast<int64_t>(rows.size());
  std::vector<int64_t> flat(static_cast<size_t>(n * width), 0);
  for (int64_t i = 0; i < n; ++i) std::copy(rows[i].begin(), rows[i].end(), flat.begin() + i * width);
  auto device = words_->weight.device();
  auto ids = torch::from_blob(flat.data(), {n, width}, torch::kInt64).to(device, /*non_blocking=*/false, /*copy=*/true);
  InstructionTokens out;
  out.embeddings = words_->forward(ids) + position_.slice(0, 0, width).unsqueeze(0);
  out.padding = ids.eq(0);
  return out;
}

LcbcNet::LcbcNet(const LcbcArchitecture& architecture, std::shared_ptr<InstructionEncoder> encoder)
    : architecture_(architecture), encoder_(register_module("encoder", std::move(encoder))) {
  const LcbcArchitecture& a = architecture_;
  // image encoder: 3x3 stride-2 convolutions over RGB and two coordinate planes, then a 1x1
  // projection of each cell to a token
  cnn_ = torch::nn::Sequential();
  int64_t channels = 5;
  for (int64_t c : a.conv_channels) {
    convs_.emplace_back(torch::nn::Conv2dOptions(channels, c, 3).stride(2).padding(1));
    cnn_->push_back(convs_.back());
    cnn_->push_back(torch::nn::ReLU());
    channels = c;
  }
  projection_ = torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, a.model_dim, 1));
  cnn_->push_back(projection_);
  cnn_ = register_module("cnn", cnn_);
  cell_position_ = register_parameter("cell_position", torch::zeros({a.grid() * a.grid(), a.model_dim}));
  action_token_ = register_parameter("action_token", torch::zeros({1, 1, a.model_dim}));
  if (a.state_dim > 0) state_token_ = register_module("state_token", torch::nn::Linear(a.state_dim, a.model_dim));
  // fusion
  auto layer = torch::nn::TransformerEncoderLayer(torch::nn::TransformerEncoderLayerOptions(a.model_dim, a.heads)
                                                      .dim_feedforward(a.feedforward_dim)
                                                      .dropout(a.dropout));
  fusion_ = register_module("fusion", torch::nn::TransformerEncoder(layer, a.layers));
  head_norm_ = register_module("head_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({a.model_dim})));
  head_ = register_module("head", torch::nn::Linear(a.model_dim, a.outputs()));
  // registered last, so that without FiLM the parameters (and their seeded initial values) are
  // exactly those of a network without the option
  if (a.film) {
    film_ = torch::nn::ModuleList();
    for (int64_t c : a.conv_channels) film_->push_back(torch::nn::Linear(a.model_dim, 2 * c));
    film_ = register_module("film", film_);
  }
  // the same for the keypoints (after FiLM: a network with both initialises FiLM as before)
  if (a.keypoints > 0) {
    keypoint_maps_ = register_module("keypoint_maps", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, a.keypoints, 1)));
    keypoint_token_ = register_module("keypoint_token", torch::nn::Linear(2, a.model_dim));
    keypoint_embedding_ = register_parameter("keypoint_embedding_position", torch::zeros({a.keypoints, a.model_dim}));
  }
}

// the convolutions (cnn_ without its projection). With FiLM (Perez et al. 2018; BC-Z's and
// RT-1's language conditioning of the image encoder) each convolution's output channels are
// scaled by 1 + gamma and shifted by beta, both linear in the mean of the instruction's known
// word tokens; zero-initialised, so training starts from the unconditioned encoder
torch::Tensor LcbcNet::ConvFeatures(torch::Tensor x, const InstructionTokens& instruction) {
  if (!architecture_.film) {
    for (auto& conv : convs_) x = torch::relu(conv->forward(x));
    return x;
  }
  auto known = instruction.padding.logical_not().to(torch::kFloat32).unsqueeze(2);  // [B, W, 1]
  auto pooled = (instruction.embeddings * known).sum(1) / known.sum(1).clamp_min(1.0);
  for (size_t l = 0; l < convs_.size(); ++l) {
    auto modulation = film_[l]->as<torch::nn::Linear>()->forward(pooled);  // [B, 2C]
    const int64_t c = modulation.size(1) / 2;
    auto gamma = modulation.narrow(1, 0, c).unsqueeze(2).unsqueeze(3), beta = modulation.narrow(1, c, c).unsqueeze(2).unsqueeze(3);
    x = torch::relu(convs_[l]->forward(x) * (1 + gamma) + beta);
  }
  return x;
}

// spatial softmax (Levine et al. 2016; robomimic's image encoders): each keypoint map is a
// distribution over the cells, and the keypoint is its expected cell centre in [-1, 1]^2, a
// position finer than a cell that the gradient can move toward what the action depends on
torch::Tensor LcbcNet::KeypointTokens(const torch::Tensor& features) {
  const int64_t batch = features.size(0), side = features.size(2);
  auto maps = keypoint_maps_->forward(features).flatten(2);  // [B, K, g*g]
  auto p = torch::softmax(maps, -1);
  auto ramp = torch::linspace(-1.0, 1.0, side, torch::TensorOptions().dtype(torch::kFloat32).device(features.device()));
  auto cell_x = ramp.view({1, side}).expand({side, side}).reshape({1, 1, side * side});
  auto cell_y = ramp.view({side, 1}).expand({side, side}).reshape({1, 1, side * side});
  auto xy = torch::stack({(p * cell_x).sum(-1), (p * cell_y).sum(-1)}, -1);  // [B, K, 2]
  return keypoint_token_->forward(xy) + keypoint_embedding_.unsqueeze(0).expand({batch, architecture_.keypoints, architecture_.model_dim});
}

torch::Tensor LcbcNet::forward(const torch::Tensor& images, const torch::Tensor& states, const InstructionTokens& instruction) {
  const int64_t batch = images.size(0);
  // normalised frames and where each pixel is (CoordConv: content times position reaches the
  // cells' features through the ReLUs, so even an average of cells tells where things are)
  const int64_t side = images.size(2);
  auto ramp = torch::linspace(-1.0, 1.0, side, torch::TensorOptions().dtype(torch::kFloat32).device(images.device()));
  auto coords = torch::stack({ramp.view({1, side}).expand({side, side}), ramp.view({side, 1}).expand({side, side})})
                    .unsqueeze(0)
                    .expand({batch, 2, side, side});
  auto x = torch::cat({images.to(torch::kFloat32).mul(2.0 / 255.0).sub(1.0), coords}, 1);
  // -> cell tokens [B, cells, D]
  auto maps = ConvFeatures(x, instruction);
  auto cells = projection_->forward(maps).flatten(2).transpose(1, 2) + cell_position_.unsqueeze(0);
  if (architecture_.keypoints > 0) cells = torch::cat({cells, KeypointTokens(maps)}, 1);
  // [action token, cells (and keypoints), words, state]
  std::vector<torch::Tensor> tokens = {action_token_.expand({batch, 1, architecture_.model_dim}), cells, instruction.embeddings};
  auto keep = torch::zeros({batch, 1 + cells.size(1)}, torch::TensorOptions().dtype(torch::kBool).device(images.device()));
  std::vector<torch::Tensor> padding = {keep, instruction.padding};
  if (architecture_.state_dim > 0) {
    tokens.push_back(state_token_->forward(states).unsqueeze(1));
    padding.push_back(keep.narrow(1, 0, 1));
  }
  // the C++ TransformerEncoder takes [T, B, D]
  auto fused = fusion_->forward(torch::cat(tokens, 1).transpose(0, 1), /*src_mask=*/torch::Tensor(),
                                /*src_key_padding_mask=*/torch::cat(padding, 1));
  return head_->forward(head_norm_->forward(fused[0]));
}

InstructionTokens SelectRows(const InstructionTokens& tokens, const torch::Tensor& index) {
  return {tokens.embeddings.index_select(0, index), tokens.padding.index_select(0, index)};
}

void InitParameters(torch::nn::Module& module, uint64_t seed) {
  auto generator = at::make_generator<at::CPUGeneratorImpl>(seed);
  torch::NoGradGuard no_grad;
  double bound = 1.0;  // of the last weight seen: a bias follows its weight
  for (auto& item : module.named_parameters(/*recurse=*/true)) {
    const std::string& name = item.key();
    torch::Tensor& p = item.value();
    auto ends_with = [&](const std::string& suffix) {
      return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    auto values = torch::empty(p.sizes(), torch::kFloat32);
    if (name.rfind("film.", 0) == 0) {
      values.zero_();  // FiLM starts as the identity
    } else if (name.find("norm") != std::string::npos) {
      values.fill_(ends_with("weight") ? 1.0 : 0.0);
    } else if (ends_with("in_proj_bias") || ends_with("out_proj.bias")) {
      values.zero_();
    } else if (ends_with("words.weight")) {
      values.normal_(0.0, 1.0, generator);
      values[0].zero_();  // <unk>, the padding row
    } else if (ends_with("position") || ends_with("action_token")) {
      values.normal_(0.0, 0.02, generator);
    } else if (ends_with("in_proj_weight")) {
      bound = std::sqrt(6.0 / static_cast<double>(p.size(0) + p.size(1)));
      values.uniform_(-bound, bound, generator);
    } else {
      if (p.dim() >= 2) bound = 1.0 / std::sqrt(static_cast<double>(p.numel() / p.size(0)));
      values.uniform_(-bound, bound, generator);
    }
    p.copy_(values);
  }
}

}  // namespace demogen::policy_lcbc
