// labeler-idm: the paper's inverse dynamics model as a DynamicsLabeler (libtorch).
//
// Train streams the EpisodeSource (video, states, actions), turns every frame into an edge map
// once per episode (kept in a cache of cache_mb, or made again per block when the dataset is
// larger), cuts each episode into windows of `window` frames, shuffles them with the seed and
// fits the network: cross-entropy over action bins (or MSE on continuous actions) plus the
// weighted MSE of the standardised states. With validation episodes it keeps the weights of
// the lowest validation loss and stops early after `patience` epochs without one; without,
// the weights of the lowest epoch training loss. Label slides the window over the whole video
// one frame at a time and averages, per transition and per frame, what every window covering
// it predicts.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <ATen/Parallel.h>
#include <torch/cuda.h>
#include <torch/nn.h>
#include <torch/optim/adamw.h>
#include <torch/nn/utils/clip_grad.h>
#include <torch/utils.h>

#include "demogen/dynamics_labeler.h"
#include "demogen/plugin.h"
#include "demogen/policy_common/torch_common.h"
#include "edge_preprocess.h"
#include "idm_checkpoint.h"
#include "idm_config.h"
#include "idm_metrics.h"
#include "idm_model.h"

namespace demogen::labeler_idm {
namespace {

// torch's thread pools are process-wide; inter-op can be set once, before any parallel work
void SetThreads(int threads) {
  at::set_num_threads(threads);
  static std::once_flag interop;
  std::call_once(interop, [] {
    try {
      at::set_num_interop_threads(1);
    } catch (const std::exception&) {  // another library started parallel work first; harmless
    }
  });
}

std::string Describe(const EpisodeInfo& info, size_t index) {
  return "episode " + std::to_string(index) + " (" + (info.task.name.empty() ? "no task" : info.task.name) +
         ", seed " + std::to_string(info.seed) + ")";
}

// one episode ready for training: edge maps and targets, per frame and per transition
struct PreparedEpisode {
  size_t frames = 0;
  std::vector<uint8_t> maps;        // frames * S * S
  std::vector<float> actions;       // (frames - 1) * A, the true values
  std::vector<int64_t> bins;        // (frames - 1) * A, when discrete
  std::vector<float> states;        // frames * state_dims, standardised
  std::vector<uint8_t> has_state;   // frames
};

struct Window {
  size_t episode = 0;  // index into the source
  size_t start = 0;    // first frame
};

// a batch on the device
struct Batch {
  int64_t windows = 0;
  torch::Tensor maps;           // [B * W, C, S, S]: C = 2 (the frame, the next) with motion_input
  torch::Tensor padding;        // [B, W] bool
  torch::Tensor action_target;  // [B, W-1, A] long (bins) or float
  torch::Tensor action_valid;   // [B, W-1] bool
  torch::Tensor states;         // [B, W, Sd]
  torch::Tensor state_valid;    // [B, W] bool
};

struct LossParts {
  torch::Tensor total;
  double action = 0, state = 0;
  int64_t correct = 0, counted = 0;  // (transition, dimension) pairs in the right bin, compared
  double abs_error = 0;              // continuous mode: sum |predicted - true| over counted
};

class IdmLabeler final : public DynamicsLabeler {
 public:
  static Expected<std::unique_ptr<IdmLabeler>> Create(HostContext& host, IdmConfig config) {
    if (config.model_dim % config.heads != 0) {
      return InvalidArgumentError("heads (" + std::to_string(config.heads) + ") must divide model_dim (" +
                                  std::to_string(config.model_dim) + ")");
    }
    if (config.canny_low > config.canny_high) {
      return InvalidArgumentError("canny_low (" + std::to_string(config.canny_low) + ") is above canny_high (" +
                                  std::to_string(config.canny_high) + ")");
    }
    if (config.conv_channels.empty()) return InvalidArgumentError("conv_channels is empty: give at least one convolution");
    for (int64_t c : config.conv_channels) {
      if (c < 1 || c > 1024) return InvalidArgumentError("conv_channels: " + std::to_string(c) + " is outside [1, 1024]");
    }
    for (int64_t d : config.reverse_negates) {
      if (d < 0) return InvalidArgumentError("reverse_negates: " + std::to_string(d) + " is negative");
    }
    for (int64_t i : config.state_indices) {
      if (i < 0) return InvalidArgumentError("state_indices: " + std::to_string(i) + " is negative");
    }
    if (config.device == "cuda" && !torch::cuda::is_available()) {
      return FailedPreconditionError(
          "device = \"cuda\" but torch sees no CUDA device (no GPU, or a CPU-only libtorch); use device = \"cpu\"");
    }
    policy_common::TuneAllocatorOnce();  // training steps would page-fault their activations anew otherwise
    SetThreads(config.threads);
    return std::unique_ptr<IdmLabeler>(new IdmLabeler(host, std::move(config)));
  }

  Status Train(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) override;
  Expected<Labels> Label(const Video& video, const std::string& metadata_json) override;
  Status Save(const std::string& path) const override;
  Status Load(const std::string& path) override;

 private:
  IdmLabeler(HostContext& host, IdmConfig config)
      : host_(host), config_(std::move(config)), device_(config_.device == "cuda" ? torch::kCUDA : torch::kCPU) {}

  // how frames become the network's input: what the checkpoint header (or, training, the
  // header built from this config) says, so that training and labelling agree by construction
  static EdgeSettings Edges(const CheckpointHeader& h) {
    return {h.architecture.image_size, h.canny_low, h.canny_high, h.preprocess == "canny"};
  }
  // what this configuration needs of a checkpoint (dimensions learned from data left open)
  CheckpointHeader ExpectedHeader() const;
  Status Scan(const EpisodeSource& source, bool training, CheckpointHeader& header, size_t& frame_bytes) const;
  Expected<PreparedEpisode> Prepare(const EpisodeSource& source, size_t index, const CheckpointHeader& header) const;
  std::vector<Window> Windows(const std::map<size_t, PreparedEpisode>& block) const;
  Batch MakeBatch(const std::vector<Window>& windows, size_t from, size_t to,
                  const std::map<size_t, PreparedEpisode>& block, const CheckpointHeader& header, bool augment,
                  std::mt19937_64& rng) const;
  LossParts Loss(IdmNet& net, const Batch& batch) const;
  Expected<std::pair<double, double>> Evaluate(IdmNet& net, const EpisodeSource& source,
                                               std::map<size_t, PreparedEpisode>* cache,
                                               const CheckpointHeader& header) const;

  HostContext& host_;
  IdmConfig config_;
  torch::Device device_;
  IdmNet net_{nullptr};      // null until trained or loaded
  CheckpointHeader header_;  // of net_
};

CheckpointHeader IdmLabeler::ExpectedHeader() const {
  CheckpointHeader h;
  IdmArchitecture& a = h.architecture;
  a.image_size = config_.image_size;
  a.conv_channels = config_.conv_channels;
  a.encoder = config_.encoder;
  a.motion_input = config_.motion_input;
  a.motion_stride = config_.motion_stride;
  a.model_dim = config_.model_dim;
  a.layers = config_.layers;
  a.heads = config_.heads;
  a.feedforward_dim = config_.feedforward_dim;
  a.window = config_.window;
  a.action_bins = config_.action_bins;
  a.state_dims = config_.state_loss_weight > 0 ? (config_.state_indices.empty() ? -1 : static_cast<int>(config_.state_indices.size())) : 0;
  h.canny_low = config_.canny_low;
  h.canny_high = config_.canny_high;
  h.preprocess = config_.preprocess;
  h.state_indices = config_.state_loss_weight > 0 ? config_.state_indices : std::vector<int64_t>{};
  return h;
}

// first pass, without video: shapes, validity, and (training) the state standardisation
Status IdmLabeler::Scan(const EpisodeSource& source, bool training, CheckpointHeader& h, size_t& frame_bytes) const {
  const bool want_states = h.architecture.state_dims != 0;
  std::vector<double> sum, sum_sq;
  double counted = 0;
  const size_t area = static_cast<size_t>(config_.image_size) * config_.image_size;
  frame_bytes = 0;
  for (size_t i = 0; i < source.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
    const std::string which = Describe(info, i);
    if (!info.has_video) return InvalidArgumentError(which + " has no video; labeler-idm trains on episodes with video, states and actions");
    if (!info.has_actions) return InvalidArgumentError(which + " has no actions; labeler-idm trains on episodes with video, states and actions");
    if (h.frame_width == 0) {
      h.frame_width = info.width;
      h.frame_height = info.height;
    } else if (info.width != h.frame_width || info.height != h.frame_height) {
      return InvalidArgumentError(which + " has " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                                  " frames, earlier episodes " + std::to_string(h.frame_width) + "x" +
                                  std::to_string(h.frame_height) + "; labeler-idm learns one frame size");
    }
    frame_bytes += (info.length + 1) * area;
    DEMOGEN_ASSIGN_OR_RETURN(Episode e, source.Read(i, /*with_video=*/false));
    for (size_t t = 0; t < e.actions.size(); ++t) {
      if (h.architecture.action_dims == 0) h.architecture.action_dims = static_cast<int>(e.actions[t].size());
      if (e.actions[t].size() != static_cast<size_t>(h.architecture.action_dims) || e.actions[t].empty()) {
        return InvalidArgumentError(which + ": action " + std::to_string(t) + " has " + std::to_string(e.actions[t].size()) +
                                    " dimensions, earlier actions " + std::to_string(h.architecture.action_dims));
      }
      for (double v : e.actions[t]) {
        if (!std::isfinite(v)) return InvalidArgumentError(which + ": action " + std::to_string(t) + " is not finite");
      }
    }
    if (!want_states) continue;
    if (e.states.empty()) {
      return InvalidArgumentError(which + " has no states; labeler-idm regresses them (set state_loss_weight = 0 "
                                  "to learn actions only)");
    }
    const size_t dims = e.states.front().size();
    if (training && h.state_indices.empty()) {
      h.state_indices.resize(dims);
      std::iota(h.state_indices.begin(), h.state_indices.end(), 0);
    }
    for (size_t t = 0; t < e.states.size(); ++t) {
      for (int64_t k : h.state_indices) {
        if (static_cast<size_t>(k) >= e.states[t].size()) {
          return InvalidArgumentError(which + ": state " + std::to_string(t) + " has " + std::to_string(e.states[t].size()) +
                                      " dimensions, state_indices names " + std::to_string(k));
        }
      }
      if (!training) continue;
      sum.resize(h.state_indices.size(), 0);
      sum_sq.resize(h.state_indices.size(), 0);
      for (size_t k = 0; k < h.state_indices.size(); ++k) {
        const double v = e.states[t][h.state_indices[k]];
        if (!std::isfinite(v)) return InvalidArgumentError(which + ": state " + std::to_string(t) + " is not finite");
        sum[k] += v;
        sum_sq[k] += v * v;
      }
      counted += 1;
    }
  }
  if (training && want_states) {
    h.architecture.state_dims = static_cast<int>(h.state_indices.size());
    h.state_mean.assign(sum.size(), 0);
    h.state_std.assign(sum.size(), 1);
    for (size_t k = 0; k < sum.size() && counted > 0; ++k) {
      h.state_mean[k] = sum[k] / counted;
      const double var = sum_sq[k] / counted - h.state_mean[k] * h.state_mean[k];
      h.state_std[k] = var > 1e-12 ? std::sqrt(var) : 1.0;  // a constant dimension stays as it is
    }
  }
  return OkStatus();
}

Expected<PreparedEpisode> IdmLabeler::Prepare(const EpisodeSource& source, size_t index, const CheckpointHeader& h) const {
  DEMOGEN_ASSIGN_OR_RETURN(Episode e, source.Read(index, /*with_video=*/true));
  EpisodeInfo info;
  info.task = e.task;
  info.seed = e.seed;
  const std::string which = Describe(info, index);
  Status video_ok = CheckVideo(e.video);
  if (!video_ok.ok()) return video_ok.WithPrefix(which);
  const size_t frames = e.video.frames.size();
  // frames follow the states: one per action plus the one after the last (or, in a
  // robomimic-style episode, one per action: the last action's outcome is not seen)
  if (frames != e.actions.size() + 1 && frames != e.actions.size()) {
    return InvalidArgumentError(which + ": " + std::to_string(frames) + " frames for " + std::to_string(e.actions.size()) +
                                " actions; frames must be actions + 1 (or actions)");
  }
  const Image& f0 = e.video.frames.front();
  if (f0.width != h.frame_width || f0.height != h.frame_height) {
    return InvalidArgumentError(which + ": " + std::to_string(f0.width) + "x" + std::to_string(f0.height) +
                                " frames, the training videos are " + std::to_string(h.frame_width) + "x" +
                                std::to_string(h.frame_height));
  }
  PreparedEpisode p;
  p.frames = frames;
  p.maps = EdgeMaps(e.video, Edges(h));
  const size_t dims = h.architecture.action_dims;
  for (size_t t = 0; t + 1 < frames; ++t) {
    if (e.actions[t].size() != dims) {
      return InvalidArgumentError(which + ": action " + std::to_string(t) + " has " + std::to_string(e.actions[t].size()) +
                                  " dimensions, the model " + std::to_string(dims));
    }
    for (double v : e.actions[t]) {
      p.actions.push_back(static_cast<float>(v));
      if (h.architecture.action_bins > 0) p.bins.push_back(ActionBin(v, h.architecture.action_bins));
    }
  }
  const size_t sd = h.architecture.state_dims;
  if (sd > 0) {
    p.states.assign(frames * sd, 0.f);
    p.has_state.assign(frames, 0);
    for (size_t t = 0; t < frames && t < e.states.size(); ++t) {
      for (size_t k = 0; k < sd; ++k) {
        const size_t at = h.state_indices[k];
        if (at >= e.states[t].size()) return InvalidArgumentError(which + ": state " + std::to_string(t) + " is too short");
        p.states[t * sd + k] = static_cast<float>((e.states[t][at] - h.state_mean[k]) / h.state_std[k]);
      }
      p.has_state[t] = 1;
    }
  }
  return p;
}

// windows of `window` frames every train_stride frames, the last one ending at the last frame
std::vector<Window> IdmLabeler::Windows(const std::map<size_t, PreparedEpisode>& block) const {
  std::vector<Window> out;
  const size_t w = config_.window;
  for (const auto& [index, p] : block) {
    if (p.frames < 2) continue;
    if (p.frames <= w) {
      out.push_back({index, 0});
      continue;
    }
    size_t start = 0;
    for (; start + w <= p.frames; start += config_.train_stride) out.push_back({index, start});
    if (start - config_.train_stride + w < p.frames) out.push_back({index, p.frames - w});
  }
  return out;
}

Batch IdmLabeler::MakeBatch(const std::vector<Window>& windows, size_t from, size_t to,
                            const std::map<size_t, PreparedEpisode>& block, const CheckpointHeader& h, bool augment,
                            std::mt19937_64& rng) const {
  const int64_t b = static_cast<int64_t>(to - from), w = config_.window, s = config_.image_size;
  const int64_t a = h.architecture.action_dims, sd = h.architecture.state_dims;
  const bool discrete = h.architecture.action_bins > 0;
  const size_t area = static_cast<size_t>(s * s);
  const int64_t c = h.architecture.motion_input ? 2 : 1;  // channels: the frame (and the next)
  std::vector<uint8_t> maps(static_cast<size_t>(b * w * c) * area, 0);
  std::vector<uint8_t> padding(b * w, 1), action_valid(b * (w - 1), 0), state_valid(b * w, 0);
  std::vector<int64_t> bins(b * (w - 1) * a, 0);
  std::vector<float> values(b * (w - 1) * a, 0.f), states(b * w * std::max<int64_t>(sd, 1), 0.f);
  std::bernoulli_distribution noisy(config_.noise_probability), reversed(config_.reverse_probability);
  std::vector<uint8_t> negated(a, 0);
  for (int64_t d : config_.reverse_negates) {
    if (d < a) negated[static_cast<size_t>(d)] = 1;
  }
  for (int64_t i = 0; i < b; ++i) {
    const Window& win = windows[from + i];
    const PreparedEpisode& p = block.at(win.episode);
    // a reversed window (training only) plays its frames backwards: frame f is the window's
    // frame n-1-f, its motion partner the frame motion_stride steps earlier, transition f the
    // original transition n-2-f with the dimensions of reverse_negates negated
    const size_t n = std::min<size_t>(w, p.frames - win.start);
    const bool reverse = augment && config_.reverse_probability > 0 && reversed(rng);
    const auto frame_at = [&](int64_t f) { return reverse ? win.start + n - 1 - f : win.start + f; };
    for (int64_t f = 0; f < w; ++f) {
      if (static_cast<size_t>(f) >= n) break;
      const size_t frame = frame_at(f);
      for (int64_t k = 0; k < c; ++k) {
        const size_t step = static_cast<size_t>(k * h.architecture.motion_stride);
        const size_t source = reverse ? (frame >= step ? frame - step : 0) : std::min(frame + step, p.frames - 1);
        uint8_t* dst = maps.data() + static_cast<size_t>((i * w + f) * c + k) * area;
        std::memcpy(dst, p.maps.data() + source * area, area);
        if (augment && config_.noise_amount > 0 && noisy(rng)) InjectNoise(dst, area, config_.noise_amount, rng);
      }
      padding[i * w + f] = 0;
      if (sd > 0 && p.has_state[frame]) {
        state_valid[i * w + f] = 1;
        std::copy_n(p.states.data() + frame * sd, sd, states.data() + (i * w + f) * sd);
      }
      if (f + 1 < w && static_cast<size_t>(f) + 1 < n) {
        action_valid[i * (w - 1) + f] = 1;
        const size_t transition = reverse ? frame - 1 : frame;  // between frames `frame` and the next shown
        for (int64_t d = 0; d < a; ++d) {
          float v = p.actions[transition * a + d];
          if (reverse && negated[d]) v = -v;
          values[(i * (w - 1) + f) * a + d] = v;
          if (discrete) {
            bins[(i * (w - 1) + f) * a + d] =
                reverse && negated[d] ? ActionBin(v, h.architecture.action_bins) : p.bins[transition * a + d];
          }
        }
      }
    }
  }
  auto bytes = torch::TensorOptions().dtype(torch::kUInt8);
  Batch out;
  out.windows = b;
  out.maps = torch::from_blob(maps.data(), {b * w, c, s, s}, bytes).to(device_).to(torch::kFloat).div_(255.0);
  out.padding = torch::from_blob(padding.data(), {b, w}, bytes).to(device_).to(torch::kBool);
  out.action_valid = torch::from_blob(action_valid.data(), {b, w - 1}, bytes).to(device_).to(torch::kBool);
  out.state_valid = torch::from_blob(state_valid.data(), {b, w}, bytes).to(device_).to(torch::kBool);
  if (discrete) {
    out.action_target = torch::from_blob(bins.data(), {b, w - 1, a}, torch::kLong).to(device_);
  } else {
    out.action_target = torch::from_blob(values.data(), {b, w - 1, a}, torch::kFloat).to(device_);
  }
  if (sd > 0) out.states = torch::from_blob(states.data(), {b, w, sd}, torch::kFloat).to(device_);
  // .to(device) copies only across devices: keep the host buffers' contents alive on CPU
  if (device_.is_cpu()) {
    out.maps = out.maps.clone();
    out.padding = out.padding.clone();
    out.action_valid = out.action_valid.clone();
    out.state_valid = out.state_valid.clone();
    out.action_target = out.action_target.clone();
    if (sd > 0) out.states = out.states.clone();
  }
  return out;
}

LossParts IdmLabeler::Loss(IdmNet& net, const Batch& batch) const {
  const IdmArchitecture& a = net->architecture();
  const int64_t b = batch.windows, w = a.window;
  IdmOutput out = net->Predict(net->Embed(batch.maps).view({b, w, a.model_dim}), batch.padding);
  LossParts parts;
  // actions: every valid (transition, dimension) pair counts once
  torch::Tensor valid = batch.action_valid.unsqueeze(-1).expand({b, w - 1, a.action_dims}).reshape({-1}).to(torch::kFloat);
  const torch::Tensor count = valid.sum().clamp_min(1);
  torch::Tensor action_loss;
  if (a.action_bins > 0) {
    torch::Tensor logits = out.actions.reshape({-1, a.action_bins});
    torch::Tensor target = batch.action_target.reshape({-1});
    torch::Tensor ce = torch::nn::functional::cross_entropy(
        logits, target, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kNone));
    action_loss = (ce * valid).sum() / count;
    parts.correct = ((logits.argmax(-1) == target).to(torch::kFloat) * valid).sum().item<double>();
  } else {
    torch::Tensor diff = (out.actions.reshape({-1}) - batch.action_target.reshape({-1}));
    action_loss = (diff * diff * valid).sum() / count;
    parts.abs_error = (diff.abs() * valid).sum().item<double>();
  }
  parts.counted = static_cast<int64_t>(valid.sum().item<double>());
  parts.total = action_loss;
  parts.action = action_loss.item<double>();
  // states, standardised
  if (a.state_dims > 0) {
    torch::Tensor sv = batch.state_valid.unsqueeze(-1).to(torch::kFloat);
    torch::Tensor diff = out.states - batch.states;
    torch::Tensor state_loss = (diff * diff * sv).sum() / (sv.sum() * a.state_dims).clamp_min(1);
    parts.total = parts.total + config_.state_loss_weight * state_loss;
    parts.state = state_loss.item<double>();
  }
  return parts;
}

// validation loss and bin accuracy (MAE when continuous) over every window at train_stride
Expected<std::pair<double, double>> IdmLabeler::Evaluate(IdmNet& net, const EpisodeSource& source,
                                                          std::map<size_t, PreparedEpisode>* cache,
                                                          const CheckpointHeader& h) const {
  torch::NoGradGuard no_grad;
  net->eval();
  std::mt19937_64 unused(0);
  double loss = 0, windows = 0, correct = 0, counted = 0, abs_error = 0;
  for (size_t i = 0; i < source.size(); ++i) {
    // the episode from the cache (moved out and back) or prepared now
    std::map<size_t, PreparedEpisode> one;
    auto found = cache != nullptr ? cache->find(i) : std::map<size_t, PreparedEpisode>::iterator();
    if (cache != nullptr && found != cache->end()) {
      one.emplace(i, std::move(found->second));
    } else {
      DEMOGEN_ASSIGN_OR_RETURN(PreparedEpisode p, Prepare(source, i, h));
      one.emplace(i, std::move(p));
    }
    const std::vector<Window> windows_of_one = Windows(one);
    for (size_t from = 0; from < windows_of_one.size(); from += config_.batch_size) {
      const size_t to = std::min(windows_of_one.size(), from + config_.batch_size);
      LossParts parts = Loss(net, MakeBatch(windows_of_one, from, to, one, h, /*augment=*/false, unused));
      loss += parts.total.item<double>() * static_cast<double>(to - from);
      windows += static_cast<double>(to - from);
      correct += parts.correct;
      counted += parts.counted;
      abs_error += parts.abs_error;
    }
    if (cache != nullptr) (*cache)[i] = std::move(one.at(i));
  }
  if (windows == 0) return InvalidArgumentError("the validation episodes hold no transitions");
  const double score = h.architecture.action_bins > 0 ? correct / std::max(counted, 1.0) : abs_error / std::max(counted, 1.0);
  return std::make_pair(loss / windows, score);
}

Status IdmLabeler::Train(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) {
  SetThreads(config_.threads);
  if (episodes.size() == 0) return InvalidArgumentError("no training episodes");
  // first pass: shapes and the state standardisation
  CheckpointHeader h = ExpectedHeader();
  size_t train_bytes = 0, val_bytes = 0;
  DEMOGEN_RETURN_IF_ERROR(Scan(episodes, /*training=*/true, h, train_bytes).WithPrefix("training episodes"));
  if (validation != nullptr && validation->size() == 0) validation = nullptr;
  if (validation != nullptr) {
    CheckpointHeader vh = h;
    DEMOGEN_RETURN_IF_ERROR(Scan(*validation, /*training=*/false, vh, val_bytes).WithPrefix("validation episodes"));
  }
  const size_t budget = static_cast<size_t>(config_.cache_mb) << 20;
  const bool cache_all = train_bytes <= budget;
  const bool cache_val = validation != nullptr && train_bytes + val_bytes <= budget;
  host_.logger().Info("training on " + std::to_string(episodes.size()) + " episodes (" +
                      std::to_string(train_bytes >> 20) + " MiB of edge maps, " +
                      (cache_all ? "cached" : "streamed in blocks of cache_mb") + ")" +
                      (validation ? ", validating on " + std::to_string(validation->size()) : std::string()));

  torch::manual_seed(static_cast<uint64_t>(config_.seed));
  std::mt19937_64 rng(static_cast<uint64_t>(config_.seed));
  IdmNet net(h.architecture, config_.dropout);
  net->to(device_);
  torch::optim::AdamW optimizer(net->parameters(),
                                torch::optim::AdamWOptions(config_.learning_rate).weight_decay(config_.weight_decay));

  // the steps of an epoch, estimated from the episode lengths (frames = actions + 1)
  int64_t windows_per_epoch = 0;
  for (size_t i = 0; i < episodes.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, episodes.Info(i));
    const int64_t frames = static_cast<int64_t>(info.length) + 1;
    if (frames < 2) continue;
    windows_per_epoch += frames <= config_.window ? 1 : (frames - config_.window) / config_.train_stride + 2;
  }
  const int64_t total_steps = config_.epochs * ((windows_per_epoch + config_.batch_size - 1) / config_.batch_size);

  std::map<size_t, PreparedEpisode> cached, val_cache;
  std::vector<torch::Tensor> best;
  double best_loss = INFINITY;
  int stale_epochs = 0;
  int64_t steps = 0;
  bool stopped = false;
  auto snapshot = [&] {
    best.clear();
    for (const auto& p : net->parameters()) best.push_back(p.detach().clone());
  };
  for (int epoch = 0; epoch < config_.epochs && !stopped; ++epoch) {
    // blocks of episodes whose edge maps fit the cache (one block kept for good when all fit)
    std::vector<std::vector<size_t>> blocks;
    std::vector<size_t> order(episodes.size());
    std::iota(order.begin(), order.end(), 0);
    if (cache_all) {
      blocks.push_back(order);
    } else {
      std::shuffle(order.begin(), order.end(), rng);
      size_t bytes = 0;
      for (size_t i : order) {
        DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, episodes.Info(i));
        const size_t need = (info.length + 1) * config_.image_size * config_.image_size;
        if (blocks.empty() || bytes + need > budget) {
          blocks.emplace_back();
          bytes = 0;
        }
        blocks.back().push_back(i);
        bytes += need;
      }
    }
    double epoch_loss = 0, epoch_windows = 0, epoch_correct = 0, epoch_counted = 0;
    double report_loss = 0, report_windows = 0, report_correct = 0, report_counted = 0, report_abs = 0;
    auto report_start = std::chrono::steady_clock::now();
    for (const std::vector<size_t>& block_indices : blocks) {
      if (!cache_all) cached.clear();
      for (size_t i : block_indices) {
        if (cached.count(i)) continue;
        DEMOGEN_ASSIGN_OR_RETURN(PreparedEpisode p, Prepare(episodes, i, h));
        cached.emplace(i, std::move(p));
      }
      std::vector<Window> windows = Windows(cached);
      std::shuffle(windows.begin(), windows.end(), rng);
      for (size_t from = 0; from < windows.size(); from += config_.batch_size) {
        if (monitor.StopRequested()) {
          stopped = true;
          break;
        }
        const size_t to = std::min(windows.size(), from + config_.batch_size);
        net->train();
        LossParts parts = Loss(net, MakeBatch(windows, from, to, cached, h, /*augment=*/true, rng));
        optimizer.zero_grad();
        parts.total.backward();
        torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
        optimizer.step();
        ++steps;
        const double n = static_cast<double>(to - from), loss = parts.total.item<double>();
        epoch_loss += loss * n;
        epoch_windows += n;
        epoch_correct += parts.correct;
        epoch_counted += parts.counted;
        report_loss += loss * n;
        report_windows += n;
        report_correct += parts.correct;
        report_counted += parts.counted;
        report_abs += parts.abs_error;
        if (steps % config_.report_every == 0) {
          const double seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - report_start).count();
          Metrics m = {{"epoch", epoch}, {"loss", report_loss / report_windows}};
          if (h.architecture.action_bins > 0) {
            m.emplace_back("bin_accuracy", report_correct / std::max(report_counted, 1.0));
          } else {
            m.emplace_back("mae", report_abs / std::max(report_counted, 1.0));
          }
          m.emplace_back("samples_per_s", report_windows / std::max(seconds, 1e-9));
          monitor.Report(steps, total_steps, m);
          report_loss = report_windows = report_correct = report_counted = report_abs = 0;
          report_start = std::chrono::steady_clock::now();
        }
      }
      if (stopped) break;
    }
    if (stopped || epoch_windows == 0) break;

    // the epoch's end: validation, the best weights, early stopping
    Metrics m = {{"epoch", epoch + 1}, {"loss", epoch_loss / epoch_windows}};
    if (h.architecture.action_bins > 0) m.emplace_back("bin_accuracy", epoch_correct / std::max(epoch_counted, 1.0));
    double score = epoch_loss / epoch_windows;
    if (validation != nullptr) {
      DEMOGEN_ASSIGN_OR_RETURN(auto val, Evaluate(net, *validation, cache_val ? &val_cache : nullptr, h));
      score = val.first;
      m.emplace_back("val_loss", val.first);
      m.emplace_back(h.architecture.action_bins > 0 ? "val_bin_accuracy" : "val_mae", val.second);
    }
    monitor.Report(steps, total_steps, m);
    if (score < best_loss) {
      best_loss = score;
      stale_epochs = 0;
      snapshot();
    } else if (validation != nullptr && ++stale_epochs >= config_.patience) {
      host_.logger().Info("early stop after epoch " + std::to_string(epoch + 1) + ": no lower validation loss in " +
                          std::to_string(config_.patience) + " epochs");
      break;
    }
  }
  if (steps == 0) {
    host_.logger().Info("stopped before the first optimiser step; the labeler is unchanged");
    return OkStatus();
  }
  // keep the best weights seen (a stop inside the first epoch keeps the weights so far)
  if (!best.empty()) {
    torch::NoGradGuard no_grad;
    auto params = net->parameters();
    for (size_t i = 0; i < params.size(); ++i) params[i].copy_(best[i]);
  }
  net->eval();
  net_ = net;
  header_ = h;
  return OkStatus();
}

Expected<Labels> IdmLabeler::Label(const Video& video, const std::string&) {
  DEMOGEN_RETURN_IF_ERROR(CheckVideo(video));
  if (net_.is_empty()) return FailedPreconditionError("labeler-idm has no model: Train it or Load a checkpoint first");
  const Image& f0 = video.frames.front();
  if (f0.width != header_.frame_width || f0.height != header_.frame_height) {
    return InvalidArgumentError("frames are " + std::to_string(f0.width) + "x" + std::to_string(f0.height) +
                                ", the model was trained on " + std::to_string(header_.frame_width) + "x" +
                                std::to_string(header_.frame_height) + " frames");
  }
  SetThreads(config_.threads);
  torch::NoGradGuard no_grad;
  net_->eval();
  const IdmArchitecture& a = header_.architecture;
  const int64_t frames = static_cast<int64_t>(video.frames.size()), w = a.window, s = a.image_size;
  const int64_t transitions = frames - 1, dims = a.action_dims;

  // every frame embedded once (with motion_input, next to the frame after it; the last one
  // next to itself)
  std::vector<uint8_t> maps = EdgeMaps(video, Edges(header_));
  const torch::Tensor all = torch::from_blob(maps.data(), {frames, 1, s, s}, torch::kUInt8);
  std::vector<torch::Tensor> chunks;
  constexpr int64_t kChunk = 256;
  for (int64_t from = 0; from < frames; from += kChunk) {
    const int64_t n = std::min(kChunk, frames - from);
    torch::Tensor x = all.slice(0, from, from + n);
    if (a.motion_input) {
      const int64_t k = a.motion_stride;
      torch::Tensor next = all.slice(0, std::min(from + k, frames - 1), std::min(from + n + k, frames));
      if (next.size(0) < n) {  // the last frames' partners: the last frame
        next = torch::cat({next, all.slice(0, frames - 1, frames).expand({n - next.size(0), 1, s, s})}, 0);
      }
      x = torch::cat({x, next}, 1);
    }
    chunks.push_back(net_->Embed(x.to(device_, torch::kFloat).div_(255.0)));
  }
  const torch::Tensor embeddings = torch::cat(chunks, 0);  // [F, D]

  // every window, one frame apart; short videos get one padded window
  std::vector<int64_t> starts;
  for (int64_t start = 0; start + w <= frames; ++start) starts.push_back(start);
  if (starts.empty()) starts.push_back(0);
  const int64_t out_width = a.action_bins > 0 ? a.action_bins : 1;
  torch::Tensor action_sum = torch::zeros({std::max<int64_t>(transitions, 1), dims, out_width});
  torch::Tensor state_sum = torch::zeros({frames, std::max(a.state_dims, 1)});
  std::vector<double> action_count(std::max<int64_t>(transitions, 1), 0), state_count(frames, 0);
  const int64_t batch = std::max(1, config_.batch_size);
  for (size_t from = 0; from < starts.size(); from += batch) {
    const int64_t b = std::min<int64_t>(batch, static_cast<int64_t>(starts.size() - from));
    std::vector<int64_t> index(b * w);
    std::vector<uint8_t> padding(b * w);
    for (int64_t i = 0; i < b; ++i) {
      for (int64_t f = 0; f < w; ++f) {
        const int64_t frame = starts[from + i] + f;
        index[i * w + f] = std::min(frame, frames - 1);
        padding[i * w + f] = frame >= frames;
      }
    }
    torch::Tensor idx = torch::from_blob(index.data(), {b * w}, torch::kLong).to(device_);
    torch::Tensor pad = torch::from_blob(padding.data(), {b, w}, torch::kUInt8).to(device_, torch::kBool);
    IdmOutput out = net_->Predict(embeddings.index_select(0, idx).view({b, w, a.model_dim}), pad);
    torch::Tensor act = a.action_bins > 0 ? torch::softmax(out.actions, -1) : out.actions.unsqueeze(-1);
    act = act.to(torch::kCPU, torch::kFloat);
    torch::Tensor st = a.state_dims > 0 ? out.states.to(torch::kCPU, torch::kFloat) : torch::Tensor();
    for (int64_t i = 0; i < b; ++i) {
      const int64_t start = starts[from + i];
      const int64_t nt = std::min(w - 1, transitions - start), nf = std::min(w, frames - start);
      if (nt > 0) {
        action_sum.slice(0, start, start + nt).add_(act[i].slice(0, 0, nt));
        for (int64_t t = 0; t < nt; ++t) action_count[start + t] += 1;
      }
      if (a.state_dims > 0) {
        state_sum.slice(0, start, start + nf).add_(st[i].slice(0, 0, nf));
        for (int64_t f = 0; f < nf; ++f) state_count[start + f] += 1;
      }
    }
  }

  // the average of the windows, decoded
  Labels labels;
  action_sum = action_sum.contiguous();
  const float* act = action_sum.data_ptr<float>();
  labels.actions.reserve(transitions);
  for (int64_t t = 0; t < transitions; ++t) {
    Action action(dims);
    for (int64_t d = 0; d < dims; ++d) {
      const float* row = act + (t * dims + d) * out_width;
      if (a.action_bins > 0) {
        action[d] = BinCenter(static_cast<int>(std::max_element(row, row + out_width) - row), a.action_bins);
      } else {
        action[d] = std::clamp(row[0] / action_count[t], -1.0, 1.0);
      }
    }
    labels.actions.push_back(std::move(action));
  }
  if (a.state_dims > 0) {
    state_sum = state_sum.contiguous();
    const float* st = state_sum.data_ptr<float>();
    labels.states.reserve(frames);
    for (int64_t f = 0; f < frames; ++f) {
      std::vector<double> state(a.state_dims);
      for (int k = 0; k < a.state_dims; ++k) {
        state[k] = st[f * a.state_dims + k] / state_count[f] * header_.state_std[k] + header_.state_mean[k];
      }
      labels.states.push_back(std::move(state));
    }
  }
  return labels;
}

Status IdmLabeler::Save(const std::string& path) const {
  if (net_.is_empty()) return FailedPreconditionError("labeler-idm has no model to save: Train it or Load a checkpoint first");
  IdmNet net = net_;
  return WriteCheckpoint(path, header_, SerializeWeights(net));
}

Status IdmLabeler::Load(const std::string& path) {
  DEMOGEN_ASSIGN_OR_RETURN(CheckpointFile file, ReadCheckpoint(path));
  DEMOGEN_RETURN_IF_ERROR(CheckCompatible(ExpectedHeader(), file.header, path));
  IdmNet net(file.header.architecture, config_.dropout);
  net->to(device_);
  DEMOGEN_RETURN_IF_ERROR(DeserializeWeights(net, file.weights, device_, path));
  net->eval();
  net_ = net;
  header_ = file.header;
  host_.logger().Info("loaded " + path + " (" + file.header.architecture.name + ", " + file.header.architecture.encoder +
                      " encoder on " + file.header.preprocess +
                      (file.header.architecture.motion_input
                           ? " motion input (stride " + std::to_string(file.header.architecture.motion_stride) + ")"
                           : "") +
                      ", window " +
                      std::to_string(file.header.architecture.window) + ", " +
                      std::to_string(file.header.architecture.action_bins) + " action bins)");
  return OkStatus();
}

}  // namespace
}  // namespace demogen::labeler_idm

DEMOGEN_PLUGIN(demogen::labeler_idm::IdmLabeler, demogen::DynamicsLabeler, demogen::labeler_idm::IdmConfig,
               "labeler-idm", "0.1.0",
               "The paper's inverse dynamics model: Canny edge maps, a per-frame CNN and a transformer over a "
               "sliding window, actions as bins (or continuous) and states (libtorch)",
               0);
DEMOGEN_PLUGIN_LIBRARY();
