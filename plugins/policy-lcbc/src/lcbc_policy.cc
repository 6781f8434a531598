// policy-lcbc: the LCBC-like image policy (the PolicyLearner kind): camera frame + instruction
// (+ optionally the 39-D state) -> action, fused by a transformer encoder.
//
// Train plans the episodes from their Info (length, video), then reads them with video,
// resizes each frame once to image_size and keeps the uint8 frames: all of them when they fit
// in cache_mib, else a shuffled chunk at a time, re-read every epoch. It fits the action with
// Adam, validates after every epoch and keeps the best weights. The checkpoint is a directory
// with a JSON header (shape, vocabulary, image size, normalisation) and the weights.
#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "demogen/plugin.h"
#include "demogen/policy_common/episode_plan.h"
#include "demogen/policy_common/frames.h"
#include "demogen/policy_common/torch_common.h"
#include "demogen/policy_common/training_loop.h"
#include "demogen/policy_common/vocabulary.h"
#include "demogen/policy_learner.h"
#include "lcbc_checkpoint.h"
#include "lcbc_config.h"
#include "lcbc_net.h"
#include "pauses.h"

namespace demogen::policy_lcbc {
namespace {

using policy_common::EpisodeName;
using policy_common::EpisodePlan;
using policy_common::EpisodeRef;
using policy_common::Vocabulary;

constexpr const char* kPluginVersion = "0.1.0";
constexpr int64_t kActionDim = 4;

// whether a state of `size` values holds what a state token of `dims` values reads (`leading`:
// the first `dims` of a state at least that long; else exactly `dims`), and what it needs
bool StateFits(size_t size, size_t dims, bool leading) { return leading ? size >= dims : size == dims; }
std::string StateWanted(size_t dims, bool leading) {
  return leading ? "at least " + std::to_string(dims) + " (the token reads the leading state_dims)" : std::to_string(dims);
}

// frame-action pairs of some episodes, in memory (CPU)
struct Chunk {
  torch::Tensor images;       // [N, 3, S, S] uint8
  torch::Tensor states;       // [N, state_dim] float, normalised (undefined without use_state)
  torch::Tensor actions;      // [N, 4 * chunk_size] float: the pair's action and the next ones
  torch::Tensor instruction;  // [N] int64
  int64_t size = 0;
};

class LcbcPolicy final : public PolicyLearner {
 public:
  static Expected<std::unique_ptr<LcbcPolicy>> Create(HostContext& host, PolicyLcbcConfig config) {
    if (config.action_bins == 1) {
      return InvalidArgumentError("policy-lcbc: action_bins = 1 cannot express an action; use 0 (continuous) or >= 2");
    }
    if (config.conv_channels.empty()) {
      return InvalidArgumentError("policy-lcbc: conv_channels is empty; give at least one convolution's channels");
    }
    if (config.model_dim % config.heads != 0) {
      return InvalidArgumentError("policy-lcbc: heads = " + std::to_string(config.heads) + " does not divide model_dim = " +
                                  std::to_string(config.model_dim));
    }
    if (2 * config.augment_shift >= config.image_size) {
      return InvalidArgumentError("policy-lcbc: augment_shift = " + std::to_string(config.augment_shift) +
                                  " moves a " + std::to_string(config.image_size) + "-pixel frame by half its side or more; "
                                  "use less than image_size / 2 (e.g. 4 for 64), or 0 for no shift");
    }
    if (config.camera.empty()) return InvalidArgumentError("policy-lcbc: camera is empty; name the camera Act reads (\"agentview\")");
    if (config.device == "cuda" && !torch::cuda::is_available()) {
      return UnavailableError("policy-lcbc: device = \"cuda\" but this libtorch sees no CUDA device; use device = \"cpu\"");
    }
    policy_common::TuneAllocatorOnce();  // training steps would page-fault their activations anew otherwise
    int threads = policy_common::SetThreadsOnce(config.threads);
    if (threads != config.threads) {
      host.logger().Warn("policy-lcbc: threads = " + std::to_string(config.threads) + " asked, but libtorch already runs " +
                         std::to_string(threads) + " intra-op threads in this process (set once per process)");
    }
    return std::unique_ptr<LcbcPolicy>(new LcbcPolicy(host, std::move(config)));
  }

  Status Train(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) override {
    try {
      return TrainImpl(demos, validation, monitor);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("policy-lcbc: training failed in libtorch: " + what.substr(0, what.find('\n')));
    }
  }

  Status BeginEpisode(const std::string& instruction) override {
    // encoded at the first Act, by whatever network is loaded then
    instruction_ = instruction;
    begun_ = true;
    episode_tokens_ = InstructionTokens{};
    predictions_.clear();
    step_ = 0;
    return OkStatus();
  }

  Expected<Action> Act(const Observation& observation) override {
    if (!net_) return FailedPreconditionError("policy-lcbc: Act before Train or Load");
    if (!begun_) return FailedPreconditionError("policy-lcbc: Act before BeginEpisode");
    auto image = observation.images.find(config_.camera);
    if (image == observation.images.end()) {
      std::string have;
      for (const auto& [name, frame] : observation.images) have += (have.empty() ? "" : ", ") + name;
      return InvalidArgumentError("policy-lcbc: the observation has no image from camera '" + config_.camera + "' (it has " +
                                  (have.empty() ? std::string("none") : have) +
                                  "); policy-lcbc acts on images: evaluate with eval.images = true and eval.camera = '" +
                                  config_.camera + "', or set camera to the one rendered");
    }
    const int64_t side = header_.image_size;
    std::vector<uint8_t> planes(static_cast<size_t>(3 * side * side));
    DEMOGEN_RETURN_IF_ERROR(policy_common::ResizeToPlanes(image->second, static_cast<int>(side), planes.data(),
                                                          "policy-lcbc: the '" + config_.camera + "' image"));
    std::vector<float> state;
    if (header_.use_state) {
      const auto& s = observation.state;
      if (!StateFits(s.size())) {
        return InvalidArgumentError("policy-lcbc: observation state has " + std::to_string(s.size()) +
                                    " values; the policy was trained on " + StateWanted());
      }
      for (size_t i = 0; i < static_cast<size_t>(header_.state_dim); ++i) {
        if (!std::isfinite(s[i])) return InvalidArgumentError("policy-lcbc: observation state[" + std::to_string(i) + "] is not finite");
        state.push_back(static_cast<float>((s[i] - header_.state_mean[i]) / header_.state_std[i]));
      }
    }
    try {
      torch::NoGradGuard no_grad;
      if (!episode_tokens_.embeddings.defined()) {
        net_->eval();
        episode_tokens_ = net_->encoder().Encode({instruction_});
      }
      auto images = torch::from_blob(planes.data(), {1, 3, side, side}, torch::kUInt8).to(device_);
      torch::Tensor states;
      if (header_.use_state) states = torch::from_blob(state.data(), {1, header_.state_dim}, torch::kFloat32).to(device_);
      auto outputs = net_->forward(images, states, episode_tokens_);
      auto action = policy_common::DecodeActions(outputs, header_.action_bins).to(torch::kCPU).contiguous();
      const float* a = action.data_ptr<float>();
      return Ensemble(std::vector<float>(a, a + kActionDim * header_.chunk_size));
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("policy-lcbc: inference failed: " + what.substr(0, what.find('\n')));
    }
  }

  Status Save(const std::string& path) const override {
    if (!net_) return FailedPreconditionError("policy-lcbc: Save before Train or Load");
    DEMOGEN_RETURN_IF_ERROR(WriteHeader(path, header_));
    std::string weights = path + "/" + kWeightsFile;
    try {
      torch::serialize::OutputArchive archive;
      net_->save(archive);
      archive.save_to(weights);
    } catch (const std::exception& e) {
      return UnavailableError("policy-lcbc: cannot write " + weights + ": " + e.what());
    }
    return OkStatus();
  }

  Status Load(const std::string& path) override {
    DEMOGEN_ASSIGN_OR_RETURN(CheckpointHeader h, ReadHeader(path));
    if (h.architecture != kArchitectureName || h.version != kCheckpointVersion) {
      return InvalidArgumentError("policy-lcbc: " + path + " holds a checkpoint of architecture '" + h.architecture + "' version " +
                                  std::to_string(h.version) + "; this plugin reads '" + kArchitectureName + "' version " +
                                  std::to_string(kCheckpointVersion));
    }
    // what the config promises about inputs and outputs must hold for the checkpoint
    auto refuse = [&](const std::string& key, const std::string& found, const std::string& wanted) {
      return InvalidArgumentError("policy-lcbc: " + path + " was trained with " + key + " = " + found + " but the config says " +
                                  key + " = " + wanted + "; set " + key + " = " + found + " to load it");
    };
    if (h.action_bins != config_.action_bins) {
      return refuse("action_bins", std::to_string(h.action_bins), std::to_string(config_.action_bins));
    }
    if (h.chunk_size != config_.chunk_size) {
      return refuse("chunk_size", std::to_string(h.chunk_size), std::to_string(config_.chunk_size));
    }
    if (h.image_size != config_.image_size) {
      return refuse("image_size", std::to_string(h.image_size), std::to_string(config_.image_size));
    }
    if (h.use_state != config_.use_state) {
      return refuse("use_state", h.use_state ? "true" : "false", config_.use_state ? "true" : "false");
    }
    if (const int64_t leading = h.state_leading ? h.state_dim : 0; h.use_state && leading != config_.state_dims) {
      return refuse("state_dims", std::to_string(leading), std::to_string(config_.state_dims));
    }
    if (h.action_dim != kActionDim) {
      return InvalidArgumentError("policy-lcbc: " + path + " has " + std::to_string(h.action_dim) + "-D actions; expected " +
                                  std::to_string(kActionDim));
    }
    Vocabulary vocabulary;
    if (!Vocabulary::FromWords(h.vocabulary, &vocabulary)) {
      return InvalidArgumentError("policy-lcbc: " + path + "/" + kHeaderFile + ": the vocabulary must start with " +
                                  Vocabulary::kUnknown + " and hold each word once");
    }
    if (h.conv_channels != config_.conv_channels || h.model_dim != config_.model_dim || h.layers != config_.layers ||
        h.heads != config_.heads || h.feedforward_dim != config_.feedforward_dim || h.max_words != config_.max_words ||
        h.film != config_.film || h.keypoints != config_.keypoints) {
      host_.logger().Info("policy-lcbc: " + path + " has another network shape than the config (model_dim " +
                          std::to_string(h.model_dim) + ", layers " + std::to_string(h.layers) + ", film " +
                          (h.film ? "true" : "false") + ", keypoints " + std::to_string(h.keypoints) +
                          "); the checkpoint's shape is used, not the config's");
    }
    std::string weights = path + "/" + kWeightsFile;
    try {
      auto net = MakeNet(h, std::move(vocabulary));
      torch::serialize::InputArchive archive;
      archive.load_from(weights, device_);
      net->load(archive);
      net->eval();
      net_ = std::move(net);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return DataLossError("policy-lcbc: cannot read the weights " + weights + " for the shape in " + kHeaderFile + ": " +
                           what.substr(0, what.find('\n')));
    }
    header_ = std::move(h);
    episode_tokens_ = InstructionTokens{};
    predictions_.clear();
    return OkStatus();
  }

 private:
  LcbcPolicy(HostContext& host, PolicyLcbcConfig config)
      : host_(host), config_(std::move(config)), device_(config_.device == "cuda" ? torch::kCUDA : torch::kCPU) {
    pause_rule_.steps = config_.pause_steps;
    pause_rule_.radius_m = config_.pause_cm / 100.0;
    pause_rule_.openness = config_.pause_openness;
  }

  // the state checks against the trained header
  bool StateFits(size_t size) const {
    return policy_lcbc::StateFits(size, static_cast<size_t>(header_.state_dim), header_.state_leading);
  }
  std::string StateWanted() const {
    return policy_lcbc::StateWanted(static_cast<size_t>(header_.state_dim), header_.state_leading);
  }

  // the action of the current step from this step's chunk and the chunks of the steps before
  // it that still cover it (temporal ensembling, oldest first weighted exp(-decay * i)); with
  // chunk_size 1 the prediction itself
  Action Ensemble(std::vector<float> chunk) {
    const int64_t k = header_.chunk_size;
    predictions_.emplace_back(step_, std::move(chunk));
    while (step_ - predictions_.front().first >= k) predictions_.pop_front();
    Action out(static_cast<size_t>(kActionDim), 0.0);
    double total = 0;
    int64_t i = 0;
    for (const auto& [start, p] : predictions_) {
      const double w = std::exp(-config_.ensemble_decay * static_cast<double>(i++));
      const int64_t offset = (step_ - start) * kActionDim;
      for (int64_t d = 0; d < kActionDim; ++d) out[d] += w * p[offset + d];
      total += w;
    }
    for (double& x : out) x = std::clamp(x / total, -1.0, 1.0);
    ++step_;
    return out;
  }

  std::shared_ptr<LcbcNet> MakeNet(const CheckpointHeader& h, Vocabulary vocabulary) const {
    LcbcArchitecture a;
    a.image_size = h.image_size;
    a.conv_channels = h.conv_channels;
    a.model_dim = h.model_dim;
    a.layers = h.layers;
    a.heads = h.heads;
    a.feedforward_dim = h.feedforward_dim;
    a.max_words = h.max_words;
    a.state_dim = h.state_dim;
    a.action_dim = h.action_dim * h.chunk_size;
    a.action_bins = h.action_bins;
    a.film = h.film;
    a.keypoints = h.keypoints;
    a.dropout = config_.dropout;
    auto encoder = std::make_shared<WordTokenEncoder>(std::move(vocabulary), h.model_dim, h.max_words);
    auto net = std::make_shared<LcbcNet>(a, std::move(encoder));
    InitParameters(*net, static_cast<uint64_t>(config_.seed));
    net->to(device_);
    return net;
  }

  // reads the episodes with video into resized uint8 frames, states and actions
  Expected<Chunk> ReadChunk(const EpisodeSource& source, const std::vector<EpisodeRef>& episodes, const std::string& what) const {
    int64_t n = 0;
    for (const EpisodeRef& e : episodes) n += e.samples;
    const int64_t side = header_.image_size, frame = 3 * side * side, sd = header_.state_dim;
    Chunk c;
    c.images = torch::empty({n, 3, side, side}, torch::kUInt8);
    const int64_t k = header_.chunk_size;
    std::vector<float> states, actions, episode_actions;
    std::vector<int64_t> instruction;
    states.reserve(static_cast<size_t>(n * sd));
    actions.reserve(static_cast<size_t>(n * kActionDim * k));
    uint8_t* pixels = c.images.data_ptr<uint8_t>();
    int64_t at = 0;
    for (const EpisodeRef& ref : episodes) {
      auto episode = source.Read(ref.index, /*with_video=*/true);
      if (!episode.ok()) return episode.status().WithPrefix("policy-lcbc: " + what + " episode " + std::to_string(ref.index));
      const Episode& e = *episode;
      const std::string where = EpisodeName(what, ref.index, e.task.name);
      if (static_cast<int64_t>(e.actions.size()) != ref.samples || e.video.frames.size() < e.actions.size()) {
        return InvalidArgumentError("policy-lcbc: " + where + " has " + std::to_string(e.actions.size()) + " actions and " +
                                    std::to_string(e.video.frames.size()) + " frames; expected " + std::to_string(ref.samples) +
                                    " actions and a frame before each");
      }
      if (sd > 0 && e.states.empty() && !e.actions.empty()) {
        return InvalidArgumentError("policy-lcbc: " + where + " has no states (its dataset was labelled without "
                                    "them, labelled_states = \"none\"); set policy_learner.config.use_state = "
                                    "false to train on its frames alone");
      }
      if (sd > 0 && e.states.size() < e.actions.size()) {
        return InvalidArgumentError("policy-lcbc: " + where + " has " + std::to_string(e.states.size()) + " states for " +
                                    std::to_string(e.actions.size()) + " actions");
      }
      episode_actions.clear();
      for (size_t t = 0; t < e.actions.size(); ++t, ++at) {
        const std::string step = where + " step " + std::to_string(t);
        DEMOGEN_RETURN_IF_ERROR(policy_common::ResizeToPlanes(e.video.frames[t], static_cast<int>(side), pixels + at * frame,
                                                              "policy-lcbc: the frame of " + step));
        const Action& a = e.actions[t];
        if (static_cast<int64_t>(a.size()) != kActionDim) {
          return InvalidArgumentError("policy-lcbc: " + step + " has a " + std::to_string(a.size()) + "-D action; expected " +
                                      std::to_string(kActionDim));
        }
        for (double x : a) {
          if (!std::isfinite(x)) return InvalidArgumentError("policy-lcbc: " + step + " has a non-finite action");
          episode_actions.push_back(static_cast<float>(x));
        }
        if (sd > 0) {
          const auto& s = e.states[t];
          if (!StateFits(s.size())) {
            return InvalidArgumentError("policy-lcbc: " + step + " has a " + std::to_string(s.size()) + "-D state; expected " +
                                        StateWanted());
          }
          for (int64_t k = 0; k < sd; ++k) {
            if (!std::isfinite(s[k])) return InvalidArgumentError("policy-lcbc: " + step + " has a non-finite state");
            states.push_back(static_cast<float>((s[k] - header_.state_mean[k]) / header_.state_std[k]));
          }
        }
        instruction.push_back(ref.instruction);
      }
      // each pair's target: its action and the next chunk_size - 1 (the episode's last repeated),
      // with pause_steps > 0 read past the pauses the hand leaves later (a pair in such a pause
      // is given the actions that end it)
      const int64_t length = static_cast<int64_t>(e.actions.size());
      const std::vector<int64_t> kept = KeptSteps(e.states, e.actions.size(), pause_rule_);
      paused_pairs_ += length - static_cast<int64_t>(kept.size());
      read_pairs_ += length;
      for (int64_t t = 0; t < length; ++t) {
        for (int64_t step : TargetSteps(kept, t, k)) {
          const float* a = episode_actions.data() + step * kActionDim;
          actions.insert(actions.end(), a, a + kActionDim);
        }
      }
    }
    c.size = n;
    c.actions = torch::from_blob(actions.data(), {n, kActionDim * k}, torch::kFloat32).clone();
    c.instruction = torch::from_blob(instruction.data(), {n}, torch::kInt64).clone();
    if (sd > 0) c.states = torch::from_blob(states.data(), {n, sd}, torch::kFloat32).clone();
    return c;
  }

  // the state statistics of the training episodes (read without video)
  Status StateStatistics(const EpisodeSource& source, const EpisodePlan& plan, CheckpointHeader* h) const {
    std::vector<double> sum, sum_sq;
    int64_t count = 0;
    for (const EpisodeRef& ref : plan.episodes) {
      auto episode = source.Read(ref.index, /*with_video=*/false);
      if (!episode.ok()) return episode.status().WithPrefix("policy-lcbc: training episode " + std::to_string(ref.index));
      for (size_t t = 0; t < episode->actions.size() && t < episode->states.size(); ++t) {
        const auto& s = episode->states[t];
        const bool leading = config_.state_dims > 0;
        if (sum.empty()) {
          const size_t dims = leading ? static_cast<size_t>(config_.state_dims) : s.size();
          sum.assign(dims, 0), sum_sq.assign(dims, 0);
        }
        if (!policy_lcbc::StateFits(s.size(), sum.size(), leading)) {
          return InvalidArgumentError("policy-lcbc: " + EpisodeName("training", ref.index, episode->task.name) + " step " +
                                      std::to_string(t) + " has a " + std::to_string(s.size()) + "-D state; expected " +
                                      policy_lcbc::StateWanted(sum.size(), leading) +
                                      (leading ? "" : " (the first training state's size)"));
        }
        for (size_t k = 0; k < sum.size(); ++k) sum[k] += s[k], sum_sq[k] += s[k] * s[k];
        ++count;
      }
    }
    if (count == 0) return InvalidArgumentError("policy-lcbc: use_state = true but the training episodes hold no states (their "
                                                "dataset was labelled without them, labelled_states = \"none\"); set "
                                                "policy_learner.config.use_state = false to train on frames alone");
    h->state_dim = static_cast<int64_t>(sum.size());
    h->state_leading = config_.state_dims > 0;
    for (size_t k = 0; k < sum.size(); ++k) {
      double mean = sum[k] / count, var = std::max(0.0, sum_sq[k] / count - mean * mean);
      double sd = std::sqrt(var);
      h->state_mean.push_back(mean);
      h->state_std.push_back(sd < 1e-6 || !std::isfinite(sd) ? 1.0 : sd);  // constant dimensions are left unscaled
    }
    return OkStatus();
  }

  // adds the summed loss of a chunk's pairs to *sum and their number to *count, without gradients
  void Evaluate(LcbcNet& net, const Chunk& data, const std::vector<std::string>& instructions, double* sum, int64_t* count) {
    torch::NoGradGuard no_grad;
    net.eval();
    auto tokens = net.encoder().Encode(instructions);
    const int64_t chunk = 256;
    for (int64_t start = 0; start < data.size; start += chunk) {
      int64_t n = std::min(chunk, data.size - start);
      auto out = net.forward(data.images.narrow(0, start, n).to(device_),
                             data.states.defined() ? data.states.narrow(0, start, n).to(device_) : torch::Tensor(),
                             SelectRows(tokens, data.instruction.narrow(0, start, n).to(device_)));
      *sum += policy_common::ActionLoss(out, data.actions.narrow(0, start, n).to(device_), header_.action_bins).item<double>() *
              static_cast<double>(n);
      *count += n;
    }
    net.train();
  }

  Status TrainImpl(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) {
    // the episodes from their Info; instructions of training first (the vocabulary's)
    DEMOGEN_ASSIGN_OR_RETURN(policy_common::TrainingPlan plan, policy_common::PlanTraining("policy-lcbc", demos, validation, "frame-action pairs"));
    const EpisodePlan &train = plan.train, &val = plan.validation;
    const std::vector<std::string>& instructions = plan.instructions;
    const size_t training_instructions = plan.training_instructions;

    CheckpointHeader h;
    h.plugin_version = kPluginVersion;
    h.image_size = config_.image_size;
    h.use_state = config_.use_state;
    h.max_words = config_.max_words;
    h.conv_channels = config_.conv_channels;
    h.model_dim = config_.model_dim;
    h.layers = config_.layers;
    h.heads = config_.heads;
    h.feedforward_dim = config_.feedforward_dim;
    h.film = config_.film;
    h.keypoints = config_.keypoints;
    h.action_dim = kActionDim;
    h.action_bins = config_.action_bins;
    h.chunk_size = config_.chunk_size;
    if (config_.use_state) {
      DEMOGEN_RETURN_IF_ERROR(StateStatistics(demos, train, &h));
    }
    Vocabulary vocabulary =
        Vocabulary::Build(std::vector<std::string>(instructions.begin(), instructions.begin() + static_cast<long>(training_instructions)));
    h.vocabulary = vocabulary.words();
    header_ = h;
    paused_pairs_ = read_pairs_ = 0;

    // what stays in memory: training frames if they fit the cache, validation frames if the rest does
    const int64_t frame_bytes = 3 * int64_t{config_.image_size} * config_.image_size;
    const int64_t budget = std::max<int64_t>(1, int64_t{config_.cache_mib} * 1024 * 1024 / frame_bytes);
    auto read = [this](const EpisodeSource& source, const std::vector<EpisodeRef>& episodes, const std::string& what) {
      return ReadChunk(source, episodes, what);
    };
    DEMOGEN_ASSIGN_OR_RETURN(auto chunks, (policy_common::ChunkedEpisodes<EpisodeRef, Chunk>::Open(
                                            demos, train.episodes, validation, val.episodes, &EpisodeRef::samples, budget, read)));

    auto net = MakeNet(h, std::move(vocabulary));
    net->train();
    auto optimizer = policy_common::MakeAdam(net->parameters(), config_.learning_rate, config_.weight_decay);

    const int64_t batch = std::min<int64_t>(config_.batch_size, train.samples);
    int64_t total = (train.samples + batch - 1) / batch * config_.epochs;  // exact when resident
    if (config_.max_steps > 0) total = std::min<int64_t>(total, config_.max_steps);
    host_.logger().Info("policy-lcbc: " + std::to_string(train.samples) + " pairs from " + std::to_string(train.episodes.size()) +
                        " episodes, " + std::to_string(training_instructions) + " instructions, " +
                        std::to_string(h.vocabulary.size()) + " words; " + std::to_string(val.samples) + " validation pairs; " +
                        std::to_string(config_.image_size) + "x" + std::to_string(config_.image_size) + " frames " +
                        (chunks.train_resident() ? "cached" : "streamed in chunks of " + std::to_string(budget)) + "; " +
                        std::to_string(total) + " steps");

    // the loop is policy-common's; policy-lcbc's part is the loss of a batch of pairs, a chunk's
    // summed loss (Evaluate) and reading chunks (ReadChunk, above)
    policy_common::TrainingLoop loop({"policy-lcbc", config_.epochs, batch, total, config_.report_every, config_.patience, config_.seed},
                                     *optimizer, monitor, host_.logger());
    // the shift augmentation's own stream, so that augment_shift = 0 trains as before
    std::mt19937_64 shift_rng(static_cast<uint64_t>(config_.seed) ^ 0x5851f42d4c957f2dull);
    auto loss = [&](const Chunk& chunk, const torch::Tensor& idx) {
      auto tokens = SelectRows(net->encoder().Encode(instructions), chunk.instruction.index_select(0, idx).to(device_));
      auto images = chunk.images.index_select(0, idx);
      if (config_.augment_shift > 0) images = policy_common::RandomShift(images, config_.augment_shift, shift_rng);
      images = images.to(device_);
      auto states = chunk.states.defined() ? chunk.states.index_select(0, idx).to(device_) : torch::Tensor();
      return policy_common::ActionLoss(net->forward(images, states, tokens), chunk.actions.index_select(0, idx).to(device_),
                                       h.action_bins);
    };
    auto evaluate = [&](const Chunk& chunk, double* sum, int64_t* count) { Evaluate(*net, chunk, instructions, sum, count); };
    DEMOGEN_RETURN_IF_ERROR(loop.Run(chunks, loss, evaluate, net->parameters()));

    if (config_.pause_steps > 0) {
      host_.logger().Info("policy-lcbc: " + std::to_string(paused_pairs_) + " of " + std::to_string(read_pairs_) +
                          " pairs read lay in a pause the hand leaves later (pause_steps = " +
                          std::to_string(config_.pause_steps) + "); their targets are the actions that end it");
    }
    // the best validated weights are back in net
    if (!loop.best().empty()) header_.best_val_loss = loop.best().loss();
    header_.trained_steps = loop.steps();
    net->eval();
    net_ = std::move(net);
    episode_tokens_ = InstructionTokens{};
    return OkStatus();
  }

  HostContext& host_;
  PolicyLcbcConfig config_;
  torch::Device device_;
  CheckpointHeader header_;
  std::shared_ptr<LcbcNet> net_;
  std::string instruction_;  // of the current episode
  bool begun_ = false;
  InstructionTokens episode_tokens_;  // of instruction_ by net_, once computed
  PauseRule pause_rule_;                                      // of the config: which steps of a demo are pauses
  mutable int64_t paused_pairs_ = 0, read_pairs_ = 0;         // over every ReadChunk of a training run
  std::deque<std::pair<int64_t, std::vector<float>>> predictions_;  // (step, chunk) still covering the current step
  int64_t step_ = 0;                                                // of the current episode
};

}  // namespace
}  // namespace demogen::policy_lcbc

DEMOGEN_PLUGIN(demogen::policy_lcbc::LcbcPolicy, demogen::PolicyLearner, demogen::policy_lcbc::PolicyLcbcConfig, "policy-lcbc",
               "0.1.0",
               "LCBC-like image policy: a CNN over the camera frame and learned word tokens of the instruction (plus "
               "optionally the 39-D state) fused by a transformer encoder; continuous (MSE, the paper's L3) or binned "
               "actions, libtorch",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
