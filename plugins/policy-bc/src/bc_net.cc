// policy-bc: the network, its loss and decoding, initialisation and threads.
#include "bc_net.h"

#include <dlfcn.h>

#include <cmath>
#include <mutex>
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

namespace {

// per-dimension bin indices of actions in [-1, 1]: [B * action_dim]
torch::Tensor BinIndices(const torch::Tensor& actions, int64_t bins) {
  return torch::round((actions.clamp(-1, 1) + 1) * (0.5 * static_cast<double>(bins - 1))).to(torch::kInt64).reshape({-1});
}

}  // namespace

torch::Tensor BcLoss(const torch::Tensor& outputs, const torch::Tensor& actions, int64_t bins) {
  if (bins == 0) return torch::mse_loss(outputs, actions);
  return torch::nn::functional::cross_entropy(outputs.reshape({-1, bins}), BinIndices(actions, bins));
}

torch::Tensor DecodeActions(const torch::Tensor& outputs, int64_t bins) {
  if (bins == 0) return outputs.clamp(-1, 1);
  auto best = outputs.reshape({outputs.size(0), -1, bins}).argmax(2).to(torch::kFloat32);
  return best * (2.0 / static_cast<double>(bins - 1)) - 1.0;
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

int SetThreadsOnce(int threads) {
  static std::once_flag once;
  std::call_once(once, [threads] {
    // OpenBLAS threads on top of torch's oversubscribe the cores; torch does not set them
    for (const char* lib : {"libopenblas.so.0", "libblas.so.3"}) {
      void* handle = dlopen(lib, RTLD_LAZY | RTLD_NOLOAD);
      if (handle == nullptr) continue;
      auto set = reinterpret_cast<void (*)(int)>(dlsym(handle, "openblas_set_num_threads"));
      if (set != nullptr) set(1);
      dlclose(handle);
    }
    at::set_num_threads(threads);
    try {
      at::set_num_interop_threads(threads);
    } catch (const std::exception&) {
      // the process already ran inter-op work (another torch user set it first)
    }
  });
  return at::get_num_threads();
}

}  // namespace demogen::policy_bc
