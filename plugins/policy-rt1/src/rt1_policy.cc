// policy-rt1: an RT-1-like language-conditioned image policy (the PolicyLearner kind).
//
// The policy sees the last `history` frames of one camera. Train plans the episodes from their
// Info (length, video), then reads them with video, resizes each frame once to image_size and
// keeps the uint8 frames: all of them when they fit in cache_mib, else a shuffled chunk of
// episodes at a time, re-read every epoch. Each action is one window (its frame and the
// history - 1 before it, the episode's first frame repeated before its start), fitted with
// cross-entropy over the action's bins by Adam; validation after every epoch keeps the best
// weights. Act keeps the episode's frames (BeginEpisode clears them; the first frame is
// repeated until the history is full). The checkpoint is a directory with a JSON header
// (shape, vocabulary, image size and normalisation) and the weights.
#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <memory>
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
#include "rt1_checkpoint.h"
#include "rt1_config.h"
#include "rt1_net.h"

namespace demogen::policy_rt1 {
namespace {

using policy_common::EpisodeName;
using policy_common::EpisodePlan;
using policy_common::EpisodeRef;
using policy_common::Vocabulary;

constexpr const char* kPluginVersion = "0.1.0";
constexpr int64_t kActionDim = 4;

// the windows of some episodes, in memory (CPU)
struct Chunk {
  torch::Tensor frames;       // [N, 3, S, S] uint8: the frame of every window's action
  torch::Tensor history;      // [N, T] int64: rows of `frames` in each window, oldest first
  torch::Tensor actions;      // [N, 4] float
  torch::Tensor instruction;  // [N] int64
  int64_t size = 0;
};

class Rt1Policy final : public PolicyLearner {
 public:
  static Expected<std::unique_ptr<Rt1Policy>> Create(HostContext& host, PolicyRt1Config config) {
    if (config.action_bins < 2) {
      return InvalidArgumentError("policy-rt1: action_bins = " + std::to_string(config.action_bins) +
                                  " but RT-1 predicts discrete action tokens; set action_bins >= 2 (RT-1: 256, the authors' code: 3)");
    }
    if (config.channels.empty()) return InvalidArgumentError("policy-rt1: channels is empty; give at least one convolution's channels");
    if (config.model_dim % config.heads != 0) {
      return InvalidArgumentError("policy-rt1: model_dim = " + std::to_string(config.model_dim) + " is not a multiple of heads = " +
                                  std::to_string(config.heads));
    }
    if (config.camera.empty()) return InvalidArgumentError("policy-rt1: camera is empty; name the camera Act reads (\"agentview\")");
    if (config.device == "cuda" && !torch::cuda::is_available()) {
      return UnavailableError("policy-rt1: device = \"cuda\" but this libtorch sees no CUDA device; use device = \"cpu\"");
    }
    policy_common::TuneAllocatorOnce();  // training steps would page-fault their activations anew otherwise
    int threads = policy_common::SetThreadsOnce(config.threads);
    if (threads != config.threads) {
      host.logger().Warn("policy-rt1: threads = " + std::to_string(config.threads) + " asked, but libtorch already runs " +
                         std::to_string(threads) + " intra-op threads in this process (set once per process)");
    }
    return std::unique_ptr<Rt1Policy>(new Rt1Policy(host, std::move(config)));
  }

  Status Train(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) override {
    try {
      return TrainImpl(demos, validation, monitor);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("policy-rt1: training failed in libtorch: " + what.substr(0, what.find('\n')));
    }
  }

  Status BeginEpisode(const std::string& instruction) override {
    // embedded at the first Act, by whatever network is loaded then
    instruction_ = instruction;
    begun_ = true;
    history_.clear();
    episode_embedding_ = torch::Tensor();
    return OkStatus();
  }

  Expected<Action> Act(const Observation& observation) override {
    if (!net_) return FailedPreconditionError("policy-rt1: Act before Train or Load");
    if (!begun_) return FailedPreconditionError("policy-rt1: Act before BeginEpisode");
    auto image = observation.images.find(config_.camera);
    if (image == observation.images.end()) {
      std::string have;
      for (const auto& [name, frame] : observation.images) have += (have.empty() ? "" : ", ") + name;
      return InvalidArgumentError("policy-rt1: the observation has no image from camera '" + config_.camera + "' (it has " +
                                  (have.empty() ? std::string("none") : have) +
                                  "); policy-rt1 acts on images: evaluate with eval.images = true and eval.camera = '" +
                                  config_.camera + "', or set camera to the one rendered");
    }
    const int64_t side = header_.image_size;
    auto frame = torch::empty({3, side, side}, torch::kUInt8);  // every byte written by ResizeToPlanes
    DEMOGEN_RETURN_IF_ERROR(policy_common::ResizeToPlanes(image->second, static_cast<int>(side), frame.data_ptr<uint8_t>(),
                                                          "policy-rt1: the '" + config_.camera + "' image"));
    try {
      // the history: the first frame fills it, later frames push the oldest out
      if (history_.empty()) {
        history_.assign(static_cast<size_t>(header_.history), frame);
      } else {
        history_.pop_front();
        history_.push_back(frame);
      }
      torch::NoGradGuard no_grad;
      if (!episode_embedding_.defined()) {
        net_->eval();
        episode_embedding_ = net_->encoder().Embed({instruction_});
      }
      auto frames = torch::stack(std::vector<torch::Tensor>(history_.begin(), history_.end())).unsqueeze(0).to(device_);
      auto action = policy_common::DecodeActions(net_->forward(frames, episode_embedding_), header_.action_bins).to(torch::kCPU).contiguous();
      const float* a = action.data_ptr<float>();
      Action out(static_cast<size_t>(kActionDim));
      for (int64_t k = 0; k < kActionDim; ++k) out[static_cast<size_t>(k)] = std::clamp(static_cast<double>(a[k]), -1.0, 1.0);
      return out;
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("policy-rt1: inference failed: " + what.substr(0, what.find('\n')));
    }
  }

  Status Save(const std::string& path) const override {
    if (!net_) return FailedPreconditionError("policy-rt1: Save before Train or Load");
    DEMOGEN_RETURN_IF_ERROR(WriteHeader(path, header_));
    std::string weights = path + "/" + kWeightsFile;
    try {
      torch::serialize::OutputArchive archive;
      net_->save(archive);
      archive.save_to(weights);
    } catch (const std::exception& e) {
      return UnavailableError("policy-rt1: cannot write " + weights + ": " + e.what());
    }
    return OkStatus();
  }

  Status Load(const std::string& path) override {
    DEMOGEN_ASSIGN_OR_RETURN(CheckpointHeader h, ReadHeader(path));
    if (h.architecture != kArchitectureName || h.version != kCheckpointVersion) {
      return InvalidArgumentError("policy-rt1: " + path + " holds a checkpoint of architecture '" + h.architecture + "' version " +
                                  std::to_string(h.version) + "; this plugin reads '" + kArchitectureName + "' version " +
                                  std::to_string(kCheckpointVersion));
    }
    // what the config fixes must match: the action tokens and what the policy sees
    auto refuse = [&](const std::string& key, int64_t found, int64_t wanted) {
      return InvalidArgumentError("policy-rt1: " + path + " was trained with " + key + " = " + std::to_string(found) +
                                  " but the config says " + key + " = " + std::to_string(wanted) + "; set " + key + " = " +
                                  std::to_string(found) + " to load it");
    };
    if (h.action_bins != config_.action_bins) return refuse("action_bins", h.action_bins, config_.action_bins);
    if (h.history != config_.history) return refuse("history", h.history, config_.history);
    if (h.image_size != config_.image_size) return refuse("image_size", h.image_size, config_.image_size);
    if (h.action_dim != kActionDim) {
      return InvalidArgumentError("policy-rt1: " + path + " has " + std::to_string(h.action_dim) + "-D actions; expected " +
                                  std::to_string(kActionDim));
    }
    Vocabulary vocabulary;
    if (!Vocabulary::FromWords(h.vocabulary, &vocabulary)) {
      return InvalidArgumentError("policy-rt1: " + path + "/" + kHeaderFile + ": the vocabulary must start with " +
                                  Vocabulary::kUnknown + " and hold each word once");
    }
    if (h.tokens_per_frame != config_.tokens_per_frame || h.channels != config_.channels || h.model_dim != config_.model_dim ||
        h.layers != config_.layers || h.heads != config_.heads || h.embedding_dim != config_.embedding_dim) {
      host_.logger().Info("policy-rt1: " + path + " has another network shape than the config (tokens_per_frame " +
                          std::to_string(h.tokens_per_frame) + ", model_dim " + std::to_string(h.model_dim) + ", layers " +
                          std::to_string(h.layers) + "); the checkpoint's shape is used, not the config's");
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
      return DataLossError("policy-rt1: cannot read the weights " + weights + " for the shape in " + kHeaderFile + ": " +
                           what.substr(0, what.find('\n')));
    }
    header_ = std::move(h);
    history_.clear();
    episode_embedding_ = torch::Tensor();
    return OkStatus();
  }

 private:
  Rt1Policy(HostContext& host, PolicyRt1Config config)
      : host_(host), config_(std::move(config)), device_(config_.device == "cuda" ? torch::kCUDA : torch::kCPU) {}

  std::shared_ptr<Rt1Net> MakeNet(const CheckpointHeader& h, Vocabulary vocabulary) const {
    Rt1Architecture a;
    a.image_size = h.image_size;
    a.history = h.history;
    a.tokens_per_frame = h.tokens_per_frame;
    a.action_bins = h.action_bins;
    a.action_dim = h.action_dim;
    a.channels = h.channels;
    a.embedding_dim = h.embedding_dim;
    a.model_dim = h.model_dim;
    a.layers = h.layers;
    a.heads = h.heads;
    auto encoder = std::make_shared<BagOfWordsEncoder>(std::move(vocabulary), h.embedding_dim);
    auto net = std::make_shared<Rt1Net>(a, std::move(encoder));
    InitParameters(*net, static_cast<uint64_t>(config_.seed));
    net->to(device_);
    return net;
  }

  // reads the episodes with video into resized uint8 frames, each action's window, actions
  Expected<Chunk> ReadChunk(const EpisodeSource& source, const std::vector<EpisodeRef>& episodes, const std::string& what) const {
    int64_t n = 0;
    for (const EpisodeRef& e : episodes) n += e.samples;
    const int64_t side = header_.image_size, frame = 3 * side * side, history = header_.history;
    Chunk c;
    c.frames = torch::empty({n, 3, side, side}, torch::kUInt8);  // every byte written by ResizeToPlanes
    std::vector<float> actions;
    std::vector<int64_t> windows, instruction;
    actions.reserve(static_cast<size_t>(n * kActionDim));
    windows.reserve(static_cast<size_t>(n * history));
    instruction.reserve(static_cast<size_t>(n));
    uint8_t* pixels = c.frames.data_ptr<uint8_t>();
    int64_t at = 0;
    for (const EpisodeRef& ref : episodes) {
      auto episode = source.Read(ref.index, /*with_video=*/true);
      if (!episode.ok()) return episode.status().WithPrefix("policy-rt1: " + what + " episode " + std::to_string(ref.index));
      const Episode& e = *episode;
      const std::string where = EpisodeName(what, ref.index, e.task.name);
      if (static_cast<int64_t>(e.actions.size()) != ref.samples || e.video.frames.size() < e.actions.size()) {
        return InvalidArgumentError("policy-rt1: " + where + " has " + std::to_string(e.actions.size()) + " actions and " +
                                    std::to_string(e.video.frames.size()) + " frames; expected " + std::to_string(ref.samples) +
                                    " actions and a frame before each");
      }
      const int64_t first = at;  // row of the episode's first frame
      for (size_t t = 0; t < e.actions.size(); ++t, ++at) {
        const std::string step = where + " step " + std::to_string(t);
        DEMOGEN_RETURN_IF_ERROR(policy_common::ResizeToPlanes(e.video.frames[t], static_cast<int>(side), pixels + at * frame,
                                                              "policy-rt1: the frame of " + step));
        const Action& a = e.actions[t];
        if (static_cast<int64_t>(a.size()) != kActionDim) {
          return InvalidArgumentError("policy-rt1: " + step + " has a " + std::to_string(a.size()) + "-D action; expected " +
                                      std::to_string(kActionDim));
        }
        for (double x : a) {
          if (!std::isfinite(x)) return InvalidArgumentError("policy-rt1: " + step + " has a non-finite action");
          actions.push_back(static_cast<float>(x));
        }
        // frames t - history + 1 ... t, the episode's first one before its start
        for (int64_t k = history - 1; k >= 0; --k) windows.push_back(std::max(first, at - k));
        instruction.push_back(ref.instruction);
      }
    }
    c.size = n;
    c.history = torch::from_blob(windows.data(), {n, history}, torch::kInt64).clone();
    c.actions = torch::from_blob(actions.data(), {n, kActionDim}, torch::kFloat32).clone();
    c.instruction = torch::from_blob(instruction.data(), {n}, torch::kInt64).clone();
    return c;
  }

  // the frames of windows `index` [B] of a chunk: [B, T, 3, S, S] uint8 on the device
  torch::Tensor WindowFrames(const Chunk& data, const torch::Tensor& index) const {
    const int64_t side = header_.image_size;
    auto rows = data.history.index_select(0, index).reshape({-1});
    return data.frames.index_select(0, rows).reshape({index.size(0), header_.history, 3, side, side}).to(device_);
  }

  // adds the summed loss of a chunk's windows to *sum and their number to *count, without gradients
  void Evaluate(Rt1Net& net, const Chunk& data, const std::vector<std::string>& instructions, double* sum, int64_t* count) {
    torch::NoGradGuard no_grad;
    net.eval();
    auto embeddings = net.encoder().Embed(instructions);
    const int64_t chunk = config_.batch_size;
    for (int64_t start = 0; start < data.size; start += chunk) {
      int64_t n = std::min(chunk, data.size - start);
      auto index = torch::arange(start, start + n, torch::kInt64);
      auto out = net.forward(WindowFrames(data, index), embeddings.index_select(0, data.instruction.narrow(0, start, n).to(device_)));
      *sum += policy_common::ActionLoss(out, data.actions.narrow(0, start, n).to(device_), header_.action_bins).item<double>() *
              static_cast<double>(n);
      *count += n;
    }
    net.train();
  }

  Status TrainImpl(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) {
    // the episodes from their Info; instructions of training first (the vocabulary's)
    DEMOGEN_ASSIGN_OR_RETURN(policy_common::TrainingPlan plan, policy_common::PlanTraining("policy-rt1", demos, validation, "actions"));
    const EpisodePlan &train = plan.train, &val = plan.validation;
    const std::vector<std::string>& instructions = plan.instructions;
    const size_t training_instructions = plan.training_instructions;

    CheckpointHeader h;
    h.plugin_version = kPluginVersion;
    h.camera = config_.camera;
    h.image_size = config_.image_size;
    h.history = config_.history;
    h.tokens_per_frame = config_.tokens_per_frame;
    h.channels = config_.channels;
    h.embedding_dim = config_.embedding_dim;
    h.model_dim = config_.model_dim;
    h.layers = config_.layers;
    h.heads = config_.heads;
    h.action_dim = kActionDim;
    h.action_bins = config_.action_bins;
    Vocabulary vocabulary =
        Vocabulary::Build(std::vector<std::string>(instructions.begin(), instructions.begin() + static_cast<long>(training_instructions)));
    h.vocabulary = vocabulary.words();
    header_ = h;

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
    host_.logger().Info("policy-rt1: " + std::to_string(train.samples) + " windows of " + std::to_string(config_.history) +
                        " frames from " + std::to_string(train.episodes.size()) + " episodes, " +
                        std::to_string(training_instructions) + " instructions, " + std::to_string(h.vocabulary.size()) +
                        " words; " + std::to_string(val.samples) + " validation windows; " + std::to_string(config_.image_size) +
                        "x" + std::to_string(config_.image_size) + " frames " +
                        (chunks.train_resident() ? "cached" : "streamed in chunks of " + std::to_string(budget)) + "; " +
                        std::to_string(total) + " steps");

    // the loop is policy-common's; policy-rt1's part is the loss of a batch of windows, a chunk's
    // summed loss (Evaluate) and reading chunks (ReadChunk, above)
    policy_common::TrainingLoop loop({"policy-rt1", config_.epochs, batch, total, config_.report_every, config_.patience, config_.seed},
                                     *optimizer, monitor, host_.logger());
    auto loss = [&](const Chunk& chunk, const torch::Tensor& idx) {
      auto embeddings = net->encoder().Embed(instructions).index_select(0, chunk.instruction.index_select(0, idx).to(device_));
      return policy_common::ActionLoss(net->forward(WindowFrames(chunk, idx), embeddings), chunk.actions.index_select(0, idx).to(device_),
                                       h.action_bins);
    };
    auto evaluate = [&](const Chunk& chunk, double* sum, int64_t* count) { Evaluate(*net, chunk, instructions, sum, count); };
    DEMOGEN_RETURN_IF_ERROR(loop.Run(chunks, loss, evaluate, net->parameters()));

    // the best validated weights are back in net
    if (!loop.best().empty()) header_.best_val_loss = loop.best().loss();
    header_.trained_steps = loop.steps();
    net->eval();
    net_ = std::move(net);
    history_.clear();
    episode_embedding_ = torch::Tensor();
    return OkStatus();
  }

  HostContext& host_;
  PolicyRt1Config config_;
  torch::Device device_;
  CheckpointHeader header_;
  std::shared_ptr<Rt1Net> net_;
  std::string instruction_;  // of the current episode
  bool begun_ = false;
  std::deque<torch::Tensor> history_;  // [3, S, S] uint8 frames of the current episode, oldest first
  torch::Tensor episode_embedding_;    // [1, dim] of instruction_ by net_, once computed
};

}  // namespace
}  // namespace demogen::policy_rt1

DEMOGEN_PLUGIN(demogen::policy_rt1::Rt1Policy, demogen::PolicyLearner, demogen::policy_rt1::PolicyRt1Config, "policy-rt1", "0.1.0",
               "RT-1-like language-conditioned image policy: a history of frames, each through a FiLM-conditioned CNN and "
               "TokenLearner-style pooling to a few tokens, a causal transformer, discretised action tokens "
               "(cross-entropy over action_bins per dimension), libtorch",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
