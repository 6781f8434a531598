// policy-lcbc: the network (image encoder, instruction encoder, transformer fusion, action
// head) in libtorch. Shared by the plugin and its benchmark; with lcbc_policy.cc the only code
// of the plugin that includes torch.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "demogen/policy_common/vocabulary.h"

namespace demogen::policy_lcbc {

/// The shape of a network: everything needed to rebuild it before loading its weights.
/// Copyable.
struct LcbcArchitecture {
  int64_t image_size = 64;
  std::vector<int64_t> conv_channels{16, 32, 64};
  int64_t model_dim = 64;
  int64_t layers = 2;
  int64_t heads = 4;
  int64_t feedforward_dim = 128;
  int64_t max_words = 16;
  int64_t state_dim = 0;  // 0: no state token
  int64_t action_dim = 4;
  int64_t action_bins = 0;  // 0 = continuous
  bool film = false;        // the instruction scales and shifts every convolution's channels
  int64_t keypoints = 0;    // spatial-softmax keypoints of the last feature map, one token each (0: none)
  double dropout = 0.0;
  /// side of the last feature map: image_size halved (rounding up) once per convolution
  int64_t grid() const;
  /// outputs of the head: action_dim, or action_dim * action_bins
  int64_t outputs() const { return action_bins > 0 ? action_dim * action_bins : action_dim; }
};

/// An instruction as a sequence of token vectors and which of them are padding.
struct InstructionTokens {
  torch::Tensor embeddings;  // [n, words, dim]
  torch::Tensor padding;     // [n, words] bool: true where there is no (known) word
};

/// Turns instructions into token sequences the transformer attends to. The learned word
/// embeddings below are the default; a pretrained text encoder (the paper's T5) can replace
/// them behind this interface. Not copyable.
class InstructionEncoder : public torch::nn::Module {
 public:
  /// One sequence per instruction, on the module's device, differentiable when trained with
  /// the policy.
  virtual InstructionTokens Encode(const std::vector<std::string>& instructions) = 0;
  virtual int64_t dim() const = 0;
};

/// Learned embeddings of the instruction's first `max_words` words plus a learned position
/// per word. Words not in the vocabulary (<unk>) are padding: the policy does not attend to
/// them.
class WordTokenEncoder final : public InstructionEncoder {
 public:
  WordTokenEncoder(policy_common::Vocabulary vocabulary, int64_t dim, int64_t max_words);
  InstructionTokens Encode(const std::vector<std::string>& instructions) override;
  int64_t dim() const override { return dim_; }
  const policy_common::Vocabulary& vocabulary() const { return vocabulary_; }

 private:
  policy_common::Vocabulary vocabulary_;
  int64_t dim_, max_words_;
  torch::nn::Embedding words_{nullptr};
  torch::Tensor position_;
};

/// The LCBC-like policy: a stride-2 CNN over the normalised RGB frame (plus x and y coordinate
/// planes, CoordConv) whose last feature map's cells become tokens (plus a learned position each; with keypoints, also one token
/// per spatial-softmax keypoint of that map), the instruction's word tokens, the
/// normalised state as one token when state_dim > 0, and a learned action token; a transformer
/// encoder fuses them, and the action token's output gives the action (or per-dimension bin
/// logits).
class LcbcNet final : public torch::nn::Module {
 public:
  LcbcNet(const LcbcArchitecture& architecture, std::shared_ptr<InstructionEncoder> encoder);
  /// images [B, 3, S, S] uint8 (S = image_size), states [B, state_dim] normalised (undefined
  /// when state_dim == 0), instruction tokens with B rows -> [B, outputs].
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& states, const InstructionTokens& instruction);
  InstructionEncoder& encoder() { return *encoder_; }
  const LcbcArchitecture& architecture() const { return architecture_; }

 private:
  // the last convolution's feature map [B, C, g, g] (FiLM-conditioned with film)
  torch::Tensor ConvFeatures(torch::Tensor x, const InstructionTokens& instruction);
  // keypoint tokens [B, keypoints, D] of a feature map
  torch::Tensor KeypointTokens(const torch::Tensor& features);

  LcbcArchitecture architecture_;
  std::shared_ptr<InstructionEncoder> encoder_;
  torch::nn::Sequential cnn_{nullptr};  // holds convs_ and projection_ (the parameters' names); forward runs them one by one
  torch::Tensor cell_position_, action_token_;
  torch::nn::Linear state_token_{nullptr};
  torch::nn::TransformerEncoder fusion_{nullptr};
  torch::nn::LayerNorm head_norm_{nullptr};
  torch::nn::Linear head_{nullptr};
  std::vector<torch::nn::Conv2d> convs_;  // the 3x3 convolutions of cnn_
  torch::nn::Conv2d projection_{nullptr};  // cnn_'s last, 1x1
  torch::nn::ModuleList film_{nullptr};    // with film: per convolution, pooled instruction -> [scale, shift]
  torch::nn::Conv2d keypoint_maps_{nullptr};  // with keypoints: last convolution's channels -> one map per keypoint
  torch::nn::Linear keypoint_token_{nullptr};  // a keypoint's expected (x, y) -> its token
  torch::Tensor keypoint_embedding_;          // [keypoints, D]: which keypoint a token is
};

/// Rows `index` [B] of per-instruction tokens (Encode of every distinct instruction once).
InstructionTokens SelectRows(const InstructionTokens& tokens, const torch::Tensor& index);

/// Fills every parameter from a seeded generator of its own, so initialisation depends on the
/// seed only, not on torch's process-wide one: weights U(+-1/sqrt(fan_in)) (attention input
/// projections Xavier-uniform), biases after their weight's bound (attention biases 0), layer
/// norms 1 and 0, word embeddings N(0, 1), positions and the action token N(0, 0.02).
void InitParameters(torch::nn::Module& module, uint64_t seed);

}  // namespace demogen::policy_lcbc
