// policy-rt1: the network (instruction encoder, FiLM-conditioned CNN per frame, TokenLearner-
// style token pooling, a causal transformer over the history's tokens, per-dimension action-bin
// logits) and its initialisation, in libtorch. Shared by the plugin and its benchmark; with
// rt1_policy.cc the only code of the plugin that includes torch.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "demogen/policy_common/vocabulary.h"

namespace demogen::policy_rt1 {

/// The shape of a network: everything needed to rebuild it before loading its weights.
/// Copyable.
struct Rt1Architecture {
  int64_t image_size = 64;
  int64_t history = 6;
  int64_t tokens_per_frame = 8;
  int64_t action_bins = 256;
  int64_t action_dim = 4;
  std::vector<int64_t> channels{16, 32, 64};
  int64_t embedding_dim = 32;
  int64_t model_dim = 64;
  int64_t layers = 2;
  int64_t heads = 4;
};

/// Turns instructions into one vector each, which conditions every convolution (FiLM). The
/// learned bag of words below is the default; a pretrained sentence encoder (RT-1's Universal
/// Sentence Encoder) can replace it behind this interface. Not copyable.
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
  BagOfWordsEncoder(policy_common::Vocabulary vocabulary, int64_t dim);
  torch::Tensor Embed(const std::vector<std::string>& instructions) override;
  int64_t dim() const override { return dim_; }
  const policy_common::Vocabulary& vocabulary() const { return vocabulary_; }

 private:
  policy_common::Vocabulary vocabulary_;
  int64_t dim_;
  torch::nn::EmbeddingBag bag_{nullptr};
};

/// One pre-norm transformer block: causal self-attention and a GELU MLP, each residual.
class CausalBlockImpl : public torch::nn::Module {
 public:
  CausalBlockImpl(int64_t dim, int64_t heads);
  /// x [L, N, dim], mask [L, L] additive (-inf where attention is not allowed).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask);

 private:
  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
  torch::nn::MultiheadAttention attention_{nullptr};
  torch::nn::Linear up_{nullptr}, down_{nullptr};
};
TORCH_MODULE(CausalBlock);

/// The RT-1-like policy: every frame of the history (RGB scaled to [-1, 1] plus x and y
/// coordinate planes) through 3x3 stride-2 convolutions, each FiLM-modulated by the instruction
/// embedding and ReLU; K spatial softmax maps (RT-1's TokenLearner: LayerNorm and an MLP per
/// position) pool the last map into K tokens per frame; the T * K tokens with learned
/// positions go through pre-norm transformer blocks in which a token sees its own frame's and
/// earlier frames' tokens; the current frame's tokens, averaged, give the per-dimension bin
/// logits. Not copyable.
class Rt1Net final : public torch::nn::Module {
 public:
  Rt1Net(const Rt1Architecture& architecture, std::shared_ptr<InstructionEncoder> encoder);
  /// frames [B, T, 3, S, S] uint8 (T <= history, the last one current; S = image_size) +
  /// instruction embeddings [B, encoder dim] -> logits [B, action_dim * action_bins].
  torch::Tensor forward(const torch::Tensor& frames, const torch::Tensor& embeddings);
  InstructionEncoder& encoder() { return *encoder_; }
  const Rt1Architecture& architecture() const { return architecture_; }

 private:
  Rt1Architecture architecture_;
  std::shared_ptr<InstructionEncoder> encoder_;
  std::vector<torch::nn::Conv2d> convs_;
  std::vector<torch::nn::Linear> films_;        // embedding -> (gamma, beta) of each conv's channels
  // TokenLearner: LayerNorm and an MLP per position give one spatial softmax map per token
  torch::nn::LayerNorm token_norm_{nullptr};
  torch::nn::Linear token_hidden_{nullptr}, token_maps_{nullptr};
  torch::nn::Linear token_proj_{nullptr};
  torch::Tensor position_;  // [T * K, model_dim] learned
  std::vector<CausalBlock> blocks_;
  torch::nn::LayerNorm final_norm_{nullptr};
  torch::nn::Linear head_{nullptr};
  torch::Tensor mask_;  // [T * K, T * K]: a token sees the tokens of its frame and earlier frames
};

/// Fills every parameter from a seeded generator of its own, so initialisation depends on the
/// seed only, not on torch's process-wide generator (which libtorch seeds from the operating
/// system's entropy in every process): weights U(+-1/sqrt(fan_in)) (attention input
/// projections Xavier-uniform), biases after their weight's bound (attention biases 0), layer
/// norms 1 and 0, word embeddings N(0, 1) with the <unk> row 0, positions N(0, 0.02), and the
/// FiLM projections 0, so that every FiLM starts as the identity (as in RT-1; with random
/// FiLM weights the instruction scrambles the features before it means anything, and
/// training stalls for some seeds).
void InitParameters(torch::nn::Module& module, uint64_t seed);

}  // namespace demogen::policy_rt1
