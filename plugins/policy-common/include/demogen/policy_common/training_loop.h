// policy-common: the training loop every policy plugin runs, so that they differ only in what
// they compute: shuffled optimiser steps with windowed "loss" / "samples_per_s" reports, stop
// requests, epochs each followed by validation ("val_loss", "epoch"), the best weights and
// early stopping. For the image policies, whose frames may not fit in memory, TrainingLoop::Run
// also takes training and validation episodes read a chunk at a time (ChunkedEpisodes).
//
// A libtorch header, like torch_common.h: only the plugins' torch translation units include it.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <ATen/ATen.h>

#include "demogen/learning.h"
#include "demogen/logger.h"
#include "demogen/policy_common/torch_common.h"
#include "demogen/status.h"

namespace torch::optim {
class Optimizer;
}  // namespace torch::optim

namespace demogen::policy_common {

/// The optimiser of a policy's training run over `params`: AdamW with decoupled `weight_decay`
/// when it is > 0, else plain Adam, at `learning_rate` and libtorch's other defaults.
std::unique_ptr<torch::optim::Optimizer> MakeAdam(const std::vector<at::Tensor>& params, double learning_rate, double weight_decay);

/// The numbers of one training run, from the plugin's config.
struct TrainingOptions {
  std::string plugin;        // names the plugin in the log lines: "policy-rt1"
  int epochs = 1;            // passes over the training samples at most
  int64_t batch = 1;         // samples an optimiser step (a chunk's last step may have fewer)
  int64_t total = 0;         // optimiser steps at most, over all epochs
  int64_t report_every = 1;  // steps between the reports of "loss" and "samples_per_s" (>= 1)
  int64_t patience = 0;      // epochs without a lower validation loss before stopping; 0: none
  int64_t seed = 0;          // of every shuffle (the plugin's config seed)
};

/// The mean loss, with gradients, of the samples `index` ([B] int64) of whatever data the
/// caller binds; the network in training mode.
using BatchLoss = std::function<at::Tensor(const at::Tensor& index)>;
/// One epoch's optimiser steps, through TrainingLoop::TrainInOrder or TrainShuffled.
using EpochTraining = std::function<Status()>;
/// The validation loss after an epoch: the mean over every validation sample.
using Validation = std::function<Expected<double>()>;

class TrainingLoop;

/// The mean loss, with gradients, of samples `index` ([B] int64, on the CPU) of `chunk`.
template <typename Chunk>
using ChunkLoss = std::function<at::Tensor(const Chunk& chunk, const at::Tensor& index)>;
/// Adds the summed loss of every sample of `chunk` (without gradients) to *sum and their number
/// to *count; the validation loss is the sum over all chunks over the count.
template <typename Chunk>
using ChunkEvaluation = std::function<void(const Chunk& chunk, double* sum, int64_t* count)>;

/// Consecutive runs of `episodes` holding at most `budget` samples each (at least one
/// episode each: an episode larger than the budget is a run of its own).
template <typename Ref>
std::vector<std::vector<Ref>> GroupEpisodes(const std::vector<Ref>& episodes, int64_t Ref::*samples, int64_t budget) {
  std::vector<std::vector<Ref>> groups;
  int64_t held = 0;
  for (const Ref& e : episodes) {
    if (groups.empty() || (held + e.*samples > budget && held > 0)) {
      groups.emplace_back();
      held = 0;
    }
    groups.back().push_back(e);
    held += e.*samples;
  }
  return groups;
}

/// The training and validation episodes of the image policies, whose frames may not fit in
/// memory: the training set is held in memory (read once, before training) when its samples
/// fit `budget`, the validation set when it fits what the training set leaves; a set that does
/// not is read `budget` samples (a chunk of episodes) at a time whenever it is used.
/// `Ref` is the plugin's reference to an episode of a source, `samples` its field of the
/// episode's samples; `Chunk` is the plugin's type holding some episodes' samples in memory,
/// with a field `int64_t size`. TrainingLoop::Run trains on it.
template <typename Ref, typename Chunk>
class ChunkedEpisodes {
 public:
  /// Reads `episodes` of `source`, in this order, into one chunk; `what` names the set in
  /// errors ("training", "validation").
  using Reader = std::function<Expected<Chunk>(const EpisodeSource& source, const std::vector<Ref>& episodes, const std::string& what)>;

  /// The sets (no validation when `validation` is null or `validation_episodes` empty), with
  /// what stays in memory read now. The sources must outlive the result.
  static Expected<ChunkedEpisodes> Open(const EpisodeSource& train, std::vector<Ref> train_episodes, const EpisodeSource* validation,
                                        std::vector<Ref> validation_episodes, int64_t Ref::*samples, int64_t budget, Reader read);

  /// True when all training samples are in memory.
  bool train_resident() const { return train_.has_value(); }
  bool validates() const { return !val_episodes_.empty(); }

  /// One epoch through `loop`: the resident training set, or its episodes in a shuffled order
  /// (one shuffle of loop.rng()) read a chunk at a time until loop.done(); every chunk's samples
  /// in a shuffled order of their own (TrainingLoop::TrainShuffled).
  Status TrainEpoch(TrainingLoop& loop, const ChunkLoss<Chunk>& loss) const;
  /// The validation loss: over the resident validation set, or its episodes in their order
  /// read a chunk at a time.
  Expected<double> Validate(const ChunkEvaluation<Chunk>& evaluate) const;

 private:
  const EpisodeSource* train_source_ = nullptr;
  const EpisodeSource* val_source_ = nullptr;
  std::vector<Ref> train_episodes_, val_episodes_;
  int64_t Ref::*samples_ = nullptr;
  int64_t budget_ = 1;
  Reader read_;
  std::optional<Chunk> train_, val_;  // the sets held in memory
};

/// One training run: counts the optimiser steps, reports the training loss averaged over the
/// steps since the last report (with samples/s) every report_every steps and at the last
/// step, honours the monitor's stop requests before every step, validates after every
/// complete epoch and keeps the best weights. One generator, seeded from options.seed, draws
/// every shuffle in the order the run needs them, so a seed gives the same run.
///   TrainingLoop loop(options, *optimizer, monitor, host.logger());
///   DEMOGEN_RETURN_IF_ERROR(loop.Run(train_epoch, validate, net->parameters()));
///   if (!loop.best().empty()) header.best_val_loss = loop.best().loss();
///   header.trained_steps = loop.steps();
class TrainingLoop {
 public:
  TrainingLoop(TrainingOptions options, torch::optim::Optimizer& optimizer, TrainingMonitor& monitor, Logger& logger);

  /// The generator of the run's shuffles (for a plugin's own epoch order).
  std::mt19937_64& rng() { return rng_; }
  /// True once no more steps are to be taken: `total` reached or a stop requested.
  bool done() const { return stop_ || step_ >= options_.total; }

  /// Optimiser steps over the samples `order` ([N] int64, on any device), `batch` at a time in
  /// this order, until they or the run's steps are used up or a stop is requested.
  void TrainInOrder(const at::Tensor& order, const BatchLoss& loss);
  /// TrainInOrder over samples 0 ... size - 1 in a fresh shuffled order (one shuffle drawn).
  void TrainShuffled(int64_t size, const BatchLoss& loss);

  /// The run: train_epoch() for each epoch until `epochs` or done(); after each epoch not cut
  /// by a stop request, validate() (when given) is reported, its best weights kept, and
  /// `patience` epochs without a better one end training ("early stop after epoch N" logged).
  /// Then the best weights are copied back into `params`, the loss of the steps since the last
  /// report is reported, and "trained N steps" logged. An error of train_epoch or validate is
  /// returned at once, without any of that.
  Status Run(const EpochTraining& train_epoch, const Validation& validate, const std::vector<at::Tensor>& params);

  /// Run over chunks of episodes: ChunkedEpisodes::TrainEpoch every epoch, Validate after it.
  /// (Ref and Chunk come from `data` alone, so that lambdas convert to the callbacks.)
  template <typename Ref, typename Chunk>
  Status Run(const ChunkedEpisodes<Ref, Chunk>& data, const std::type_identity_t<ChunkLoss<Chunk>>& loss,
             const std::type_identity_t<ChunkEvaluation<Chunk>>& evaluate, const std::vector<at::Tensor>& params) {
    Validation validate;
    if (data.validates()) validate = [&] { return data.Validate(evaluate); };
    return Run([&] { return data.TrainEpoch(*this, loss); }, validate, params);
  }

  int64_t steps() const { return step_; }
  bool stop_requested() const { return stop_; }
  /// The lowest validation loss (empty when never validated); its weights are back after Run.
  const BestWeights& best() const { return best_; }

 private:
  TrainingOptions options_;
  torch::optim::Optimizer& optimizer_;
  TrainingMonitor& monitor_;
  Logger& logger_;
  BestWeights best_;
  std::mt19937_64 rng_;
  int64_t step_ = 0;
  bool stop_ = false;
  // the steps since the last report
  double window_loss_ = 0;
  int64_t window_samples_ = 0;
  int window_steps_ = 0;
  std::chrono::steady_clock::time_point window_start_;
};

template <typename Ref, typename Chunk>
Expected<ChunkedEpisodes<Ref, Chunk>> ChunkedEpisodes<Ref, Chunk>::Open(const EpisodeSource& train, std::vector<Ref> train_episodes,
                                                                       const EpisodeSource* validation,
                                                                       std::vector<Ref> validation_episodes, int64_t Ref::*samples,
                                                                       int64_t budget, Reader read) {
  ChunkedEpisodes d;
  d.train_source_ = &train;
  d.val_source_ = validation;
  d.train_episodes_ = std::move(train_episodes);
  if (validation != nullptr) d.val_episodes_ = std::move(validation_episodes);
  d.samples_ = samples;
  d.budget_ = budget;
  d.read_ = std::move(read);
  auto sum = [samples](const std::vector<Ref>& episodes) {
    int64_t n = 0;
    for (const Ref& e : episodes) n += e.*samples;
    return n;
  };
  // training samples first: every epoch reads all of them, validation only after it
  const int64_t train_samples = sum(d.train_episodes_);
  const bool train_resident = train_samples <= budget;
  const bool val_resident = d.validates() && (train_resident ? train_samples : 0) + sum(d.val_episodes_) <= budget;
  if (train_resident) {
    DEMOGEN_ASSIGN_OR_RETURN(d.train_, d.read_(train, d.train_episodes_, "training"));
  }
  if (val_resident) {
    DEMOGEN_ASSIGN_OR_RETURN(d.val_, d.read_(*validation, d.val_episodes_, "validation"));
  }
  return d;
}

template <typename Ref, typename Chunk>
Status ChunkedEpisodes<Ref, Chunk>::TrainEpoch(TrainingLoop& loop, const ChunkLoss<Chunk>& loss) const {
  auto train_chunk = [&](const Chunk& chunk) {
    loop.TrainShuffled(chunk.size, [&](const at::Tensor& index) { return loss(chunk, index); });
  };
  if (train_) {
    train_chunk(*train_);
    return OkStatus();
  }
  // a shuffled episode order, read a chunk at a time
  std::vector<Ref> order = train_episodes_;
  std::shuffle(order.begin(), order.end(), loop.rng());
  for (const auto& group : GroupEpisodes(order, samples_, budget_)) {
    if (loop.done()) break;
    DEMOGEN_ASSIGN_OR_RETURN(Chunk chunk, read_(*train_source_, group, "training"));
    train_chunk(chunk);
  }
  return OkStatus();
}

template <typename Ref, typename Chunk>
Expected<double> ChunkedEpisodes<Ref, Chunk>::Validate(const ChunkEvaluation<Chunk>& evaluate) const {
  double sum = 0;
  int64_t count = 0;
  if (val_) {
    evaluate(*val_, &sum, &count);
  } else {
    for (const auto& group : GroupEpisodes(val_episodes_, samples_, budget_)) {
      DEMOGEN_ASSIGN_OR_RETURN(Chunk chunk, read_(*val_source_, group, "validation"));
      evaluate(chunk, &sum, &count);
    }
  }
  return sum / static_cast<double>(std::max<int64_t>(count, 1));
}

}  // namespace demogen::policy_common
