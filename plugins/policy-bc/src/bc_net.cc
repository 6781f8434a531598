// policy-bc: the instruction encoder, the network and its initialisation.
#include "bc_net.h"

#include <cmath>
#include <random>
#include <utility>

namespace demogen::policy_bc {

BagOfWordsEncoder::BagOfWordsEncoder(Vocabulary vocabulary, int64_t dim)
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

BcNet::BcNet(const Architecture& architecture, std::shared_ptr<InstructionEncoder> encoder)
    : architecture_(architecture), encoder_(register_module("encoder", std::move(encoder))) {
  int64_t in = architecture_.state_dim + encoder_->dim();
  for (int64_t width : architecture_.hidden_sizes) {
    mlp_->push_back(torch::nn::Linear(in, width));
    mlp_->push_back(torch::nn::ReLU());
    in = width;
  }
  mlp_->push_back(torch::nn::Linear(in, architecture_.outputs()));
  register_module("mlp", mlp_);
}

torch::Tensor BcNet::forward(const torch::Tensor& states, const torch::Tensor& embeddings) {
  return mlp_->forward(torch::cat({states, embeddings}, 1));
}

void InitParameters(torch::nn::Module& module, uint64_t seed) {
  std::mt19937_64 rng(seed);
  torch::NoGradGuard no_grad;
  double bound = 1.0;  // of the last weight seen: a bias follows its weight
  for (auto& item : module.named_parameters(/*recurse=*/true)) {
    torch::Tensor& p = item.value();
    std::vector<float> values(static_cast<size_t>(p.numel()));
    bool embedding = item.key().find("bag") != std::string::npos;
    if (embedding) {
      std::normal_distribution<float> normal(0.0f, 1.0f);
      for (float& v : values) v = normal(rng);
    } else {
      if (p.dim() >= 2) bound = 1.0 / std::sqrt(static_cast<double>(p.size(1)));
      std::uniform_real_distribution<float> uniform(static_cast<float>(-bound), static_cast<float>(bound));
      for (float& v : values) v = uniform(rng);
    }
    p.copy_(torch::from_blob(values.data(), p.sizes(), torch::kFloat32));
  }
}

}  // namespace demogen::policy_bc
