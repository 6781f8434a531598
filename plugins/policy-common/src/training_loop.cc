// policy-common: the training loop of the policy plugins.
#include "demogen/policy_common/training_loop.h"

#include <numeric>
#include <utility>

#include <torch/optim/adam.h>
#include <torch/optim/adamw.h>
#include <torch/optim/optimizer.h>
#include <torch/types.h>

namespace demogen::policy_common {

std::unique_ptr<torch::optim::Optimizer> MakeAdam(const std::vector<at::Tensor>& params, double learning_rate, double weight_decay) {
  if (weight_decay > 0) {
    return std::make_unique<torch::optim::AdamW>(params, torch::optim::AdamWOptions(learning_rate).weight_decay(weight_decay));
  }
  return std::make_unique<torch::optim::Adam>(params, torch::optim::AdamOptions(learning_rate));
}

TrainingLoop::TrainingLoop(TrainingOptions options, torch::optim::Optimizer& optimizer, TrainingMonitor& monitor, Logger& logger)
    : options_(std::move(options)),
      optimizer_(optimizer),
      monitor_(monitor),
      logger_(logger),
      best_(options_.patience),
      // the constant the plugins drew their shuffles with before the loop was shared: a seed
      // keeps training as it did
      rng_(static_cast<uint64_t>(options_.seed) ^ 0x9e3779b97f4a7c15ull),
      window_start_(std::chrono::steady_clock::now()) {}

void TrainingLoop::TrainInOrder(const at::Tensor& order, const BatchLoss& loss) {
  const int64_t size = order.size(0);
  for (int64_t start = 0; start < size && step_ < options_.total; start += options_.batch) {
    // asked before every step, so that a stop ends training within one
    if (monitor_.StopRequested()) {
      stop_ = true;
      return;
    }
    auto index = order.narrow(0, start, std::min(options_.batch, size - start));
    auto batch_loss = loss(index);
    optimizer_.zero_grad();
    batch_loss.backward();
    optimizer_.step();
    ++step_;
    window_loss_ += batch_loss.item<double>();
    window_samples_ += index.size(0);
    ++window_steps_;
    if (step_ % options_.report_every == 0 || step_ == options_.total) {
      double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - window_start_).count();
      monitor_.Report(step_, options_.total,
                      {{"loss", window_loss_ / window_steps_}, {"samples_per_s", window_samples_ / std::max(seconds, 1e-9)}});
      window_loss_ = 0;
      window_samples_ = 0;
      window_steps_ = 0;
      window_start_ = std::chrono::steady_clock::now();
    }
  }
}

void TrainingLoop::TrainShuffled(int64_t size, const BatchLoss& loss) {
  std::vector<int64_t> order(static_cast<size_t>(size));
  std::iota(order.begin(), order.end(), int64_t{0});
  std::shuffle(order.begin(), order.end(), rng_);
  TrainInOrder(torch::from_blob(order.data(), {size}, torch::kInt64).clone(), loss);
}

Status TrainingLoop::Run(const EpochTraining& train_epoch, const Validation& validate, const std::vector<at::Tensor>& params) {
  for (int epoch = 0; epoch < options_.epochs && !done(); ++epoch) {
    DEMOGEN_RETURN_IF_ERROR(train_epoch());
    // an epoch cut short by a stop request is not validated: its loss would not compare
    if (stop_ || !validate) continue;
    // validation at the end of every complete epoch: keep the best, stop when it stalls
    DEMOGEN_ASSIGN_OR_RETURN(double val_loss, validate());
    monitor_.Report(step_, options_.total, {{"val_loss", val_loss}, {"epoch", epoch + 1}});
    if (best_.Update(val_loss, params)) {
      logger_.Info(options_.plugin + ": early stop after epoch " + std::to_string(epoch + 1) + ", best val_loss " +
                   std::to_string(best_.loss()));
      break;
    }
  }

  // back to the best validated weights
  best_.Restore(params);
  if (window_steps_ > 0) monitor_.Report(step_, options_.total, {{"loss", window_loss_ / window_steps_}});
  logger_.Info(options_.plugin + ": trained " + std::to_string(step_) + " steps" + (stop_ ? " (stop requested)" : "") +
               (best_.empty() ? "" : ", best val_loss " + std::to_string(best_.loss())));
  return OkStatus();
}

}  // namespace demogen::policy_common
