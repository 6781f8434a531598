// policy-common: action loss and decoding, threads, the allocator.
#include "demogen/policy_common/torch_common.h"

#include <dlfcn.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <exception>
#include <mutex>

#include <ATen/Parallel.h>

namespace demogen::policy_common {

at::Tensor BinIndices(const at::Tensor& actions, int64_t bins) {
  return at::round((actions.clamp(-1, 1) + 1) * (0.5 * static_cast<double>(bins - 1))).to(at::kLong).reshape({-1});
}

at::Tensor ActionLoss(const at::Tensor& outputs, const at::Tensor& actions, int64_t bins) {
  if (bins == 0) return at::mse_loss(outputs, actions);
  return at::cross_entropy_loss(outputs.reshape({-1, bins}), BinIndices(actions, bins));
}

at::Tensor DecodeActions(const at::Tensor& outputs, int64_t bins) {
  if (bins == 0) return outputs.clamp(-1, 1);
  auto best = outputs.reshape({outputs.size(0), -1, bins}).argmax(2).to(at::kFloat);
  return best * (2.0 / static_cast<double>(bins - 1)) - 1.0;
}

at::Tensor RandomShift(const at::Tensor& images, int64_t pad, std::mt19937_64& rng) {
  at::Tensor floats = images.to(at::kFloat);
  if (pad <= 0) return floats;
  const int64_t height = images.size(2), width = images.size(3);
  at::Tensor padded = at::replication_pad2d(floats, {pad, pad, pad, pad});
  std::uniform_int_distribution<int64_t> offset(0, 2 * pad);
  std::vector<at::Tensor> crops;
  crops.reserve(static_cast<size_t>(images.size(0)));
  for (int64_t i = 0; i < images.size(0); ++i) {
    const int64_t dy = offset(rng), dx = offset(rng);
    crops.push_back(padded[i].narrow(1, dy, height).narrow(2, dx, width));
  }
  return at::stack(crops);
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

bool TuneAllocatorOnce() {
#if defined(__GLIBC__)
  static const bool tuned = [] {
    // 32 MiB is glibc's largest mmap threshold on 64-bit systems (kTunedAllocatorEnvironment
    // names the same two values)
    bool heap = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
    bool kept = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
    return heap && kept;
  }();
  return tuned;
#else
  return false;
#endif
}

bool BestWeights::Update(double val_loss, const std::vector<at::Tensor>& params) {
  if (val_loss < loss_) {
    loss_ = val_loss;
    since_best_ = 0;
    at::NoGradGuard no_grad;
    kept_.clear();
    for (const auto& p : params) kept_.push_back(p.detach().clone());
    return false;
  }
  return patience_ > 0 && ++since_best_ >= patience_;
}

bool BestWeights::Restore(const std::vector<at::Tensor>& params) const {
  if (kept_.empty()) return false;
  at::NoGradGuard no_grad;
  for (size_t i = 0; i < params.size() && i < kept_.size(); ++i) params[i].copy_(kept_[i]);
  return true;
}

}  // namespace demogen::policy_common
