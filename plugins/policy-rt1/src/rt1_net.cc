// policy-rt1: the instruction encoder, the network and its initialisation.
#include "rt1_net.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <ATen/CPUGeneratorImpl.h>

namespace demogen::policy_rt1 {

namespace F = torch::nn::functional;

constexpr int64_t kTokenHidden = 64;  // RT-1's TokenLearner bottleneck

BagOfWordsEncoder::BagOfWordsEncoder(policy_common::Vocabulary vocabulary, int64_t dim)
    : vocabulary_(std::move(vocabulary)), dim_(dim) {
  bag_ = register_module(
      "bag", torch::nn::EmbeddingBag(torch::nn::EmbeddingBagOptions(vocabulary_.size(), dim).mode(torch::kMean).padding_idx(0)));
}

torch::Tensor BagOfWordsEncoder::Embed(const std::vector<std::string>& instructions) {
  // the words of all instructions in one flat list, with where each one starts
  std::vector<int64_t> ids, offsets;
  for (const std::string& s : instructions) {
    offsets.push_back(static_cast<int64_t>(ids.size()));
    for (int64_t id : vocabulary_.Ids(s)) ids.push_back(id);
  }
  auto device = bag_->weight.device();
  // copied: autograd keeps the indices for the backward pass
  auto to_tensor = [&](std::vector<int64_t>& v) {
    return torch::from_blob(v.data(), {static_cast<int64_t>(v.size())}, torch::kInt64).to(device, /*non_blocking=*/false, /*copy=*/true);
  };
  return bag_->forward(to_tensor(ids), to_tensor(offsets));
}

CausalBlockImpl::CausalBlockImpl(int64_t dim, int64_t heads) {
  norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  attention_ = register_module("attention", torch::nn::MultiheadAttention(torch::nn::MultiheadAttentionOptions(dim, heads)));
  norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  up_ = register_module("up", torch::nn::Linear(dim, 4 * dim));
  down_ = register_module("down", torch::nn::Linear(4 * dim, dim));
}

torch::Tensor CausalBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  auto h = norm1_->forward(x);
  auto attended = std::get<0>(attention_->forward(h, h, h, /*key_padding_mask=*/{}, /*need_weights=*/false, mask));
  auto y = x + attended;
  return y + down_->forward(F::gelu(up_->forward(norm2_->forward(y))));
}

Rt1Net::Rt1Net(const Rt1Architecture& architecture, std::shared_ptr<InstructionEncoder> encoder)
    : architecture_(architecture), encoder_(register_module("encoder", std::move(encoder))) {
  const Rt1Architecture& a = architecture_;
  if (a.model_dim % a.heads != 0) throw std::invalid_argument("model_dim must be a multiple of heads");
  // the FiLM-conditioned CNN: 3x3 stride-2 convolutions over RGB and two coordinate planes
  // (pooled tokens keep where things are only if the features say it)
  int64_t in = 5;
  for (size_t i = 0; i < a.channels.size(); ++i) {
    int64_t out = a.channels[i];
    convs_.push_back(register_module("conv" + std::to_string(i),
                                     torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(2).padding(1))));
    films_.push_back(register_module("film" + std::to_string(i), torch::nn::Linear(encoder_->dim(), 2 * out)));
    in = out;
  }
  // TokenLearner (RT-1's: LayerNorm, an MLP of kTokenHidden, one softmax map over the
  // positions per token), each map pooling the feature map into one token
  token_norm_ = register_module("token_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({in})));
  token_hidden_ = register_module("token_hidden", torch::nn::Linear(in, kTokenHidden));
  token_maps_ = register_module("token_maps", torch::nn::Linear(kTokenHidden, a.tokens_per_frame));
  token_proj_ = register_module("token_proj", torch::nn::Linear(in, a.model_dim));
  int64_t length = a.history * a.tokens_per_frame;
  position_ = register_parameter("position", torch::zeros({length, a.model_dim}));
  for (int64_t i = 0; i < a.layers; ++i) {
    blocks_.push_back(register_module("block" + std::to_string(i), CausalBlock(a.model_dim, a.heads)));
  }
  final_norm_ = register_module("final_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({a.model_dim})));
  head_ = register_module("head", torch::nn::Linear(a.model_dim, a.action_dim * a.action_bins));
  // frame-causal mask: token i (of frame i / K) sees token j when frame j <= frame i
  auto frame = torch::arange(length, torch::kInt64).div(a.tokens_per_frame, "floor");
  auto blocked = frame.unsqueeze(0) > frame.unsqueeze(1);
  mask_ = register_buffer("mask", torch::zeros({length, length}).masked_fill(blocked, -std::numeric_limits<float>::infinity()));
}

torch::Tensor Rt1Net::forward(const torch::Tensor& frames, const torch::Tensor& embeddings) {
  const Rt1Architecture& a = architecture_;
  const int64_t batch = frames.size(0), steps = frames.size(1);
  const int64_t h = frames.size(3), w = frames.size(4);
  // frames scaled to [-1, 1] and where each pixel is (CoordConv)
  auto x = frames.reshape({batch * steps, 3, h, w}).to(torch::kFloat32).mul(2.0 / 255.0).sub(1.0);
  auto options = torch::TensorOptions().dtype(torch::kFloat32).device(frames.device());
  auto xs = torch::linspace(-1, 1, w, options).view({1, 1, 1, w}).expand({batch * steps, 1, h, w});
  auto ys = torch::linspace(-1, 1, h, options).view({1, 1, h, 1}).expand({batch * steps, 1, h, w});
  x = torch::cat({x, xs, ys}, 1);
  // every frame sees its window's instruction
  auto e = embeddings.unsqueeze(1).expand({batch, steps, embeddings.size(1)}).reshape({batch * steps, -1});
  for (size_t i = 0; i < convs_.size(); ++i) {
    x = convs_[i]->forward(x);
    auto gamma_beta = films_[i]->forward(e).unsqueeze(-1).unsqueeze(-1).chunk(2, 1);
    x = torch::relu(x * (1 + gamma_beta[0]) + gamma_beta[1]);
  }
  // [BT, C, h, w] -> K tokens [BT, K, C] by attention pooling over the h * w positions
  auto cells = x.flatten(2).transpose(1, 2);  // [BT, hw, C]
  auto maps = token_maps_->forward(F::gelu(token_hidden_->forward(token_norm_->forward(cells)))).transpose(1, 2).softmax(-1);
  auto tokens = torch::bmm(maps, cells);
  auto seq = token_proj_->forward(tokens).reshape({batch, steps * a.tokens_per_frame, a.model_dim});
  seq = (seq + position_.narrow(0, 0, steps * a.tokens_per_frame)).transpose(0, 1);  // [L, B, D]
  auto mask = mask_.narrow(0, 0, seq.size(0)).narrow(1, 0, seq.size(0));
  for (auto& block : blocks_) seq = block->forward(seq, mask);
  seq = final_norm_->forward(seq);
  // the action is read from the current frame's tokens
  auto last = seq.narrow(0, seq.size(0) - a.tokens_per_frame, a.tokens_per_frame).mean(0);
  return head_->forward(last);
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
    // drawn on the CPU, then copied to wherever the parameter is
    auto values = torch::empty(p.sizes(), torch::kFloat32);
    if (name.find("film") != std::string::npos) {
      values.zero_();  // gamma = beta = 0: every FiLM starts as the identity (RT-1)
    } else if (name.find("norm") != std::string::npos) {
      values.fill_(ends_with("weight") ? 1.0 : 0.0);
    } else if (ends_with("in_proj_bias") || ends_with("out_proj.bias")) {
      values.zero_();
    } else if (ends_with("bag.weight")) {
      values.normal_(0.0, 1.0, generator);
      values[0].zero_();  // <unk>, the padding row
    } else if (ends_with("position")) {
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

}  // namespace demogen::policy_rt1
