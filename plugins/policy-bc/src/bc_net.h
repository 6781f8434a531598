// policy-bc: the network (instruction encoder + MLP), its loss and action decoding, in
// libtorch. Shared by the plugin and its benchmark; the only header of the plugin that
// includes torch.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "demogen/policy_common/torch_common.h"
#include "demogen/policy_common/vocabulary.h"

namespace demogen::policy_bc {

using policy_common::Tokenize;
using policy_common::Vocabulary;

/// The shape of a network: everything needed to rebuild it before loading its weights.
/// Copyable.
struct Architecture {
  int64_t state_dim = 39;
  int64_t action_dim = 4;
  std::vector<int64_t> hidden_sizes{256, 256};
  int64_t embedding_dim = 32;
  int64_t action_bins = 0;  // 0 = continuous
  /// outputs of the last layer: action_dim, or action_dim * action_bins
  int64_t outputs() const { return action_bins > 0 ? action_dim * action_bins : action_dim; }
};

/// Turns instructions into vectors. The learned bag of words below is the default; a
/// pretrained sentence encoder can replace it behind this interface. Not copyable.
class InstructionEncoder : public torch::nn::Module {
 public:
  /// One row per instruction, [n, dim()], on the module's device, differentiable when the
  /// encoder is trained with the policy.
  virtual torch::Tensor Embed(const std::vector<std::string>& instructions) = 0;
  virtual int64_t dim() const = 0;
};

/// Mean of learned word embeddings over the training vocabulary. Unseen words are <unk>, which
/// is left out of the mean (padding_idx): a sentence of unseen words only embeds to zeros.
class BagOfWordsEncoder final : public InstructionEncoder {
 public:
  BagOfWordsEncoder(Vocabulary vocabulary, int64_t dim);
  torch::Tensor Embed(const std::vector<std::string>& instructions) override;
  int64_t dim() const override { return dim_; }
  const Vocabulary& vocabulary() const { return vocabulary_; }

 private:
  Vocabulary vocabulary_;
  int64_t dim_;
  torch::nn::EmbeddingBag bag_{nullptr};
};

/// [normalised state, instruction embedding] -> MLP -> action (or per-dimension bin logits).
class BcNet final : public torch::nn::Module {
 public:
  BcNet(const Architecture& architecture, std::shared_ptr<InstructionEncoder> encoder);
  /// states [B, state_dim] already normalised, embeddings [B, encoder dim] -> [B, outputs].
  torch::Tensor forward(const torch::Tensor& states, const torch::Tensor& embeddings);
  InstructionEncoder& encoder() { return *encoder_; }
  const Architecture& architecture() const { return architecture_; }

 private:
  Architecture architecture_;
  std::shared_ptr<InstructionEncoder> encoder_;
  torch::nn::Sequential mlp_;
};

// the loss (MSE, the paper's L3, or per-dimension cross-entropy over bins), decoding and threads
// are the policy plugins' shared ones (plugins/policy-common)
using policy_common::ActionLoss;
using policy_common::DecodeActions;
using policy_common::SetThreadsOnce;

/// Fills every parameter from a seeded std::mt19937_64 (PyTorch's default ranges: linear
/// layers U(+-1/sqrt(fan_in)), embeddings N(0, 1)), so initialisation depends on the seed only,
/// not on torch's process-wide generator.
void InitParameters(torch::nn::Module& module, uint64_t seed);

}  // namespace demogen::policy_bc
