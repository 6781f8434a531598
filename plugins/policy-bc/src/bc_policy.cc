// policy-bc: language-conditioned behaviour cloning on the 39-D state (the PolicyLearner kind).
//
// Train streams the episodes once into tensors of state-action pairs (states only, never the
// video), normalises states with the training statistics, and fits [state, instruction
// embedding] -> action with Adam. The checkpoint is a directory with a JSON header (shape,
// vocabulary, normalisation) and the weights.
#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "bc_config.h"
#include "bc_net.h"
#include "checkpoint.h"
#include "demogen/plugin.h"
#include "demogen/policy_common/training_loop.h"
#include "demogen/policy_learner.h"

namespace demogen::policy_bc {
namespace {

constexpr const char* kPluginName = "policy-bc";
constexpr const char* kPluginVersion = "0.1.0";
constexpr int64_t kActionDim = 4;

// the state-action pairs of a dataset, as tensors on the training device
struct Pairs {
  torch::Tensor states;       // [N, state_dim] float, raw (normalised once statistics are known)
  torch::Tensor actions;      // [N, 4] float
  torch::Tensor instruction;  // [N] int64: row of `instructions`
  std::vector<std::string> instructions;
  int64_t size = 0;
  size_t episodes = 0;
};

// reads every episode with actions, without video; `state_dim` 0 = take the first episode's
Expected<Pairs> ReadPairs(const EpisodeSource& source, const std::string& what, int64_t* state_dim) {
  std::vector<float> states, actions;
  std::vector<int64_t> instruction;
  std::map<std::string, int64_t> rows;
  Pairs pairs;
  for (size_t i = 0; i < source.size(); ++i) {
    auto info = source.Info(i);
    if (!info.ok()) return info.status().WithPrefix(what + " episode " + std::to_string(i));
    if (!info->has_actions) continue;
    auto episode = source.Read(i, /*with_video=*/false);
    if (!episode.ok()) return episode.status().WithPrefix(what + " episode " + std::to_string(i));
    const Episode& e = *episode;
    auto where = [&] { return what + " episode " + std::to_string(i) + " (" + e.task.name + ")"; };
    if (e.states.empty() && !e.actions.empty()) {
      return InvalidArgumentError("policy-bc: " + where() + " has no states (its dataset was labelled without "
                                  "them, labelled_states = \"none\"); policy-bc learns from states: label the "
                                  "videos with a labeler that predicts states (labeler-idm), or train an image "
                                  "policy on this dataset (policy-lcbc)");
    }
    if (e.states.size() < e.actions.size()) {
      return InvalidArgumentError("policy-bc: " + where() + " has " + std::to_string(e.states.size()) +
                                  " states for " + std::to_string(e.actions.size()) + " actions");
    }
    auto [row, added] = rows.emplace(e.task.instruction, static_cast<int64_t>(pairs.instructions.size()));
    if (added) pairs.instructions.push_back(e.task.instruction);
    for (size_t t = 0; t < e.actions.size(); ++t) {
      const auto& s = e.states[t];
      const auto& a = e.actions[t];
      if (*state_dim == 0) *state_dim = static_cast<int64_t>(s.size());
      if (static_cast<int64_t>(s.size()) != *state_dim || static_cast<int64_t>(a.size()) != kActionDim) {
        return InvalidArgumentError("policy-bc: " + where() + " step " + std::to_string(t) + " has a " +
                                    std::to_string(s.size()) + "-D state and a " + std::to_string(a.size()) +
                                    "-D action; expected " + std::to_string(*state_dim) + " and " +
                                    std::to_string(kActionDim));
      }
      for (double x : s) {
        if (!std::isfinite(x)) return InvalidArgumentError("policy-bc: " + where() + " step " + std::to_string(t) + " has a non-finite state");
        states.push_back(static_cast<float>(x));
      }
      for (double x : a) {
        if (!std::isfinite(x)) return InvalidArgumentError("policy-bc: " + where() + " step " + std::to_string(t) + " has a non-finite action");
        actions.push_back(static_cast<float>(x));
      }
      instruction.push_back(row->second);
    }
    ++pairs.episodes;
  }
  pairs.size = static_cast<int64_t>(instruction.size());
  int64_t dim = std::max<int64_t>(*state_dim, 1);
  pairs.states = torch::from_blob(states.data(), {pairs.size, dim}, torch::kFloat32).clone();
  pairs.actions = torch::from_blob(actions.data(), {pairs.size, kActionDim}, torch::kFloat32).clone();
  pairs.instruction = torch::from_blob(instruction.data(), {pairs.size}, torch::kInt64).clone();
  return pairs;
}

std::string Join(const std::vector<int64_t>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

class BcPolicy final : public PolicyLearner {
 public:
  static Expected<std::unique_ptr<BcPolicy>> Create(HostContext& host, PolicyBcConfig config) {
    if (config.action_bins == 1) {
      return InvalidArgumentError("policy-bc: action_bins = 1 cannot express an action; use 0 (continuous) or >= 2");
    }
    if (config.hidden_sizes.empty()) return InvalidArgumentError("policy-bc: hidden_sizes is empty; give at least one layer width");
    if (config.device == "cuda" && !torch::cuda::is_available()) {
      return UnavailableError("policy-bc: device = \"cuda\" but this libtorch sees no CUDA device; use device = \"cpu\"");
    }
    int threads = SetThreadsOnce(config.threads);
    if (threads != config.threads) {
      host.logger().Warn("policy-bc: threads = " + std::to_string(config.threads) + " asked, but libtorch already runs " +
                         std::to_string(threads) + " intra-op threads in this process (set once per process)");
    }
    return std::unique_ptr<BcPolicy>(new BcPolicy(host, std::move(config)));
  }

  Status Train(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) override {
    try {
      return TrainImpl(demos, validation, monitor);
    } catch (const std::exception& e) {
      return InternalError(std::string("policy-bc: training failed in libtorch: ") + e.what());
    }
  }

  Status BeginEpisode(const std::string& instruction) override {
    // embedded at the first Act, by whatever network is loaded then
    instruction_ = instruction;
    begun_ = true;
    episode_embedding_ = torch::Tensor();
    return OkStatus();
  }

  Expected<Action> Act(const Observation& observation) override {
    if (!net_) return FailedPreconditionError("policy-bc: Act before Train or Load");
    if (!begun_) return FailedPreconditionError("policy-bc: Act before BeginEpisode");
    const auto& s = observation.state;
    if (static_cast<int64_t>(s.size()) != header_.state_dim) {
      return InvalidArgumentError("policy-bc: observation state has " + std::to_string(s.size()) + " values; the policy was trained on " +
                                  std::to_string(header_.state_dim));
    }
    std::vector<float> x(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      if (!std::isfinite(s[i])) return InvalidArgumentError("policy-bc: observation state[" + std::to_string(i) + "] is not finite");
      x[i] = static_cast<float>((s[i] - header_.state_mean[i]) / header_.state_std[i]);
    }
    try {
      torch::NoGradGuard no_grad;
      if (!episode_embedding_.defined()) {
        net_->eval();
        episode_embedding_ = net_->encoder().Embed({instruction_});
      }
      auto state = torch::from_blob(x.data(), {1, header_.state_dim}, torch::kFloat32).to(device_);
      auto action = DecodeActions(net_->forward(state, episode_embedding_), header_.action_bins).to(torch::kCPU).contiguous();
      const float* a = action.data_ptr<float>();
      Action out(static_cast<size_t>(kActionDim));
      for (int64_t k = 0; k < kActionDim; ++k) out[k] = std::clamp(static_cast<double>(a[k]), -1.0, 1.0);
      return out;
    } catch (const std::exception& e) {
      return InternalError(std::string("policy-bc: inference failed: ") + e.what());
    }
  }

  Status Save(const std::string& path) const override {
    if (!net_) return FailedPreconditionError("policy-bc: Save before Train or Load");
    DEMOGEN_RETURN_IF_ERROR(WriteHeader(path, header_));
    std::string weights = path + "/" + kWeightsFile;
    try {
      torch::serialize::OutputArchive archive;
      net_->save(archive);
      archive.save_to(weights);
    } catch (const std::exception& e) {
      return UnavailableError("policy-bc: cannot write " + weights + ": " + e.what());
    }
    return OkStatus();
  }

  Status Load(const std::string& path) override {
    DEMOGEN_ASSIGN_OR_RETURN(CheckpointHeader h, ReadHeader(path));
    if (h.architecture != kArchitectureName || h.version != kCheckpointVersion) {
      return InvalidArgumentError("policy-bc: " + path + " holds a checkpoint of architecture '" + h.architecture + "' version " +
                                  std::to_string(h.version) + "; this plugin reads '" + kArchitectureName + "' version " +
                                  std::to_string(kCheckpointVersion));
    }
    if (h.action_bins != config_.action_bins) {
      return InvalidArgumentError("policy-bc: " + path + " was trained with action_bins = " + std::to_string(h.action_bins) +
                                  " but the config says action_bins = " + std::to_string(config_.action_bins) +
                                  "; set action_bins = " + std::to_string(h.action_bins) + " to load it");
    }
    if (h.action_dim != kActionDim) {
      return InvalidArgumentError("policy-bc: " + path + " has " + std::to_string(h.action_dim) + "-D actions; expected " +
                                  std::to_string(kActionDim));
    }
    Vocabulary vocabulary;
    if (!Vocabulary::FromWords(h.vocabulary, &vocabulary)) {
      return InvalidArgumentError("policy-bc: " + path + "/" + kHeaderFile + ": the vocabulary must start with " +
                                  Vocabulary::kUnknown + " and hold each word once");
    }
    if (h.hidden_sizes != config_.hidden_sizes || h.embedding_dim != config_.embedding_dim) {
      host_.logger().Info("policy-bc: " + path + " has hidden_sizes " + Join(h.hidden_sizes) + ", embedding_dim " +
                          std::to_string(h.embedding_dim) + "; the checkpoint's shape is used, not the config's");
    }
    std::string weights = path + "/" + kWeightsFile;
    try {
      auto net = MakeNet(h, std::move(vocabulary));
      torch::serialize::InputArchive archive;
      archive.load_from(weights, device_);
      net->load(archive);
      net_ = std::move(net);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return DataLossError("policy-bc: cannot read the weights " + weights + " for the shape in " + kHeaderFile + ": " +
                           what.substr(0, what.find('\n')));
    }
    header_ = std::move(h);
    episode_embedding_ = torch::Tensor();
    return OkStatus();
  }

 private:
  BcPolicy(HostContext& host, PolicyBcConfig config)
      : host_(host), config_(std::move(config)), device_(config_.device == "cuda" ? torch::kCUDA : torch::kCPU) {}

  std::shared_ptr<BcNet> MakeNet(const CheckpointHeader& h, Vocabulary vocabulary) const {
    Architecture arch;
    arch.state_dim = h.state_dim;
    arch.action_dim = h.action_dim;
    arch.hidden_sizes = h.hidden_sizes;
    arch.embedding_dim = h.embedding_dim;
    arch.action_bins = h.action_bins;
    auto encoder = std::make_shared<BagOfWordsEncoder>(std::move(vocabulary), h.embedding_dim);
    auto net = std::make_shared<BcNet>(arch, std::move(encoder));
    InitParameters(*net, static_cast<uint64_t>(config_.seed));
    net->to(device_);
    return net;
  }

  // mean loss over a dataset, in chunks, without gradients
  double Evaluate(BcNet& net, const Pairs& data) {
    torch::NoGradGuard no_grad;
    net.eval();
    auto embeddings = net.encoder().Embed(data.instructions);
    double sum = 0;
    constexpr int64_t kChunk = 8192;
    for (int64_t start = 0; start < data.size; start += kChunk) {
      int64_t n = std::min(kChunk, data.size - start);
      auto out = net.forward(data.states.narrow(0, start, n), embeddings.index_select(0, data.instruction.narrow(0, start, n)));
      sum += ActionLoss(out, data.actions.narrow(0, start, n), header_.action_bins).item<double>() * static_cast<double>(n);
    }
    net.train();
    return sum / static_cast<double>(data.size);
  }

  Status TrainImpl(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) {
    // the pairs, read once without video
    int64_t state_dim = 0;
    DEMOGEN_ASSIGN_OR_RETURN(Pairs train, ReadPairs(demos, "training", &state_dim));
    if (train.size == 0) {
      return InvalidArgumentError("policy-bc: the " + std::to_string(demos.size()) +
                                  " training episodes hold no state-action pairs (episodes without actions are skipped)");
    }
    Pairs val;
    if (validation != nullptr && validation->size() > 0) {
      DEMOGEN_ASSIGN_OR_RETURN(val, ReadPairs(*validation, "validation", &state_dim));
    }
    bool validate = val.size > 0;

    // normalisation from the training states; constant dimensions are left unscaled
    CheckpointHeader h;
    h.plugin_version = kPluginVersion;
    h.state_dim = state_dim;
    h.action_dim = kActionDim;
    h.hidden_sizes = config_.hidden_sizes;
    h.embedding_dim = config_.embedding_dim;
    h.action_bins = config_.action_bins;
    auto mean = train.states.to(torch::kFloat64).mean(0);
    auto stdev = train.states.to(torch::kFloat64).std(0, /*unbiased=*/false);
    stdev = torch::where(stdev < 1e-6, torch::ones_like(stdev), stdev);
    h.state_mean.assign(mean.data_ptr<double>(), mean.data_ptr<double>() + state_dim);
    h.state_std.assign(stdev.data_ptr<double>(), stdev.data_ptr<double>() + state_dim);
    auto normalise = [&](Pairs& p) {
      p.states = ((p.states - mean.to(torch::kFloat32)) / stdev.to(torch::kFloat32)).to(device_);
      p.actions = p.actions.to(device_);
      p.instruction = p.instruction.to(device_);
    };
    normalise(train);
    if (validate) normalise(val);

    Vocabulary vocabulary = Vocabulary::Build(train.instructions);
    h.vocabulary = vocabulary.words();
    header_ = h;
    auto net = MakeNet(h, std::move(vocabulary));
    net->train();
    auto optimizer = policy_common::MakeAdam(net->parameters(), config_.learning_rate, config_.weight_decay);

    int64_t batch = std::min<int64_t>(config_.batch_size, train.size);
    int64_t steps_per_epoch = (train.size + batch - 1) / batch;
    int64_t total = steps_per_epoch * config_.epochs;
    if (config_.max_steps > 0) total = std::min<int64_t>(total, config_.max_steps);
    host_.logger().Info("policy-bc: " + std::to_string(train.size) + " pairs from " + std::to_string(train.episodes) +
                        " episodes, " + std::to_string(train.instructions.size()) + " instructions, " +
                        std::to_string(h.vocabulary.size()) + " words; " + std::to_string(val.size) +
                        " validation pairs; " + std::to_string(total) + " steps");

    // the loop is policy-common's; policy-bc's part is the loss of a batch of pairs, an
    // epoch's order and the validation loss (Evaluate)
    policy_common::TrainingLoop loop({kPluginName, config_.epochs, batch, total, config_.report_every, config_.patience, config_.seed},
                                     *optimizer, monitor, host_.logger());
    auto batch_loss = [&](const torch::Tensor& idx) {
      auto embeddings = net->encoder().Embed(train.instructions).index_select(0, train.instruction.index_select(0, idx));
      return ActionLoss(net->forward(train.states.index_select(0, idx), embeddings), train.actions.index_select(0, idx), h.action_bins);
    };
    // every epoch shuffles the previous epoch's order again (kept, not 0 ... N - 1 anew as the
    // image policies' chunks are, so that a seed trains as it did); it goes to the pairs' device
    std::vector<int64_t> order(static_cast<size_t>(train.size));
    std::iota(order.begin(), order.end(), int64_t{0});
    auto train_epoch = [&]() -> Status {
      std::shuffle(order.begin(), order.end(), loop.rng());
      loop.TrainInOrder(torch::from_blob(order.data(), {train.size}, torch::kInt64).to(device_, false, /*copy=*/true), batch_loss);
      return OkStatus();
    };
    policy_common::Validation validate_epoch;
    if (validate) validate_epoch = [&]() -> Expected<double> { return Evaluate(*net, val); };
    DEMOGEN_RETURN_IF_ERROR(loop.Run(train_epoch, validate_epoch, net->parameters()));

    // the best validated weights are back in net
    if (!loop.best().empty()) header_.best_val_loss = loop.best().loss();
    header_.trained_steps = loop.steps();
    net->eval();
    net_ = std::move(net);
    episode_embedding_ = torch::Tensor();
    return OkStatus();
  }

  HostContext& host_;
  PolicyBcConfig config_;
  torch::Device device_;
  CheckpointHeader header_;
  std::shared_ptr<BcNet> net_;
  std::string instruction_;          // of the current episode
  bool begun_ = false;
  torch::Tensor episode_embedding_;  // [1, dim] of instruction_ by net_, once computed
};

}  // namespace
}  // namespace demogen::policy_bc

DEMOGEN_PLUGIN(demogen::policy_bc::BcPolicy, demogen::PolicyLearner, demogen::policy_bc::PolicyBcConfig, "policy-bc",
               "0.2.0",
               "Language-conditioned behaviour cloning: an MLP over the normalised 39-D state and a learned "
               "instruction embedding, continuous (MSE, the paper's L3) or binned actions, libtorch",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC | DEMOGEN_PLUGIN_FLAG_STATE_POLICY);
DEMOGEN_PLUGIN_LIBRARY();
