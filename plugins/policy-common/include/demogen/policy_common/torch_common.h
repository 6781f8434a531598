// policy-common: the libtorch pieces every policy network shares: threads, the allocator, the
// binned or continuous action loss and its decoding.
#pragma once

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <ATen/ATen.h>

namespace demogen::policy_common {

/// The training loss of actions [B, action_dim] in [-1, 1]: the mean squared error (the
/// paper's L3) when bins == 0, else the cross-entropy of each dimension's bin among `bins`
/// uniform bins over [-1, 1]; outputs are [B, action_dim] or [B, action_dim * bins].
at::Tensor ActionLoss(const at::Tensor& outputs, const at::Tensor& actions, int64_t bins);

/// Network outputs -> actions [B, action_dim] in [-1, 1] (bins: the centre of the likeliest).
at::Tensor DecodeActions(const at::Tensor& outputs, int64_t bins);

/// Per-dimension bin indices of actions in [-1, 1], flattened: [B * action_dim].
at::Tensor BinIndices(const at::Tensor& actions, int64_t bins);

/// Random-shift augmentation of images [B, C, H, W] (any dtype; the result is float): each
/// image padded by `pad` pixels on every side with its edge pixels repeated, then cropped back
/// to H x W at an offset drawn from `rng`, uniformly in [0, 2 * pad] along each axis, so its
/// content moves by up to `pad` pixels either way. pad 0 returns `images` as float, unmoved.
at::Tensor RandomShift(const at::Tensor& images, int64_t pad, std::mt19937_64& rng);

/// Sets libtorch's intra-op and inter-op threads and OpenBLAS's threads (to 1) the first time
/// it is called in the process; later calls change nothing. Returns the intra-op threads in
/// effect.
int SetThreadsOnce(int threads);

/// Tunes glibc's allocator for training loops, the first time it is called in the process (later
/// calls change nothing): blocks up to 32 MiB come from the heap rather than from fresh mmaps,
/// and freed heap memory up to 1 GiB is kept for reuse rather than handed back to the system.
/// By default glibc hands the heap's top back whenever a step frees its activations, so every
/// optimiser step page-faults them in anew (2-4x slower steps on small CPU networks); the cost
/// is that the process keeps its peak heap until it exits. Returns false where the allocator
/// is not glibc's (nothing is changed).
bool TuneAllocatorOnce();

/// TuneAllocatorOnce's settings as glibc's environment variables, for a process started with
/// them in front of its command line (a benchmark's Python side): "MALLOC_..._=N ... ".
inline constexpr const char* kTunedAllocatorEnvironment =
    "MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=1073741824 ";

/// The weights of the lowest validation loss seen in a training run, and early stopping:
///   BestWeights best(config.patience);
///   ... end of an epoch: if (best.Update(val_loss, net->parameters())) break;
///   ... after training:  if (best.Restore(net->parameters())) header.best_val_loss = best.loss();
class BestWeights {
 public:
  explicit BestWeights(int64_t patience) : patience_(patience) {}
  /// Records an epoch's validation loss and keeps a copy of `params` when it is the lowest so
  /// far. True when training should stop: `patience` (> 0) epochs in a row without a lower one.
  bool Update(double val_loss, const std::vector<at::Tensor>& params);
  /// Copies the kept weights back into `params`; false (nothing changed) when none was kept.
  bool Restore(const std::vector<at::Tensor>& params) const;
  bool empty() const { return kept_.empty(); }
  double loss() const { return loss_; }

 private:
  int64_t patience_ = 0, since_best_ = 0;
  double loss_ = std::numeric_limits<double>::infinity();
  std::vector<at::Tensor> kept_;
};

}  // namespace demogen::policy_common
