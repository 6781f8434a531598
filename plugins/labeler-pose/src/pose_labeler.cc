// labeler-pose: a DynamicsLabeler that finds the hand, and its pose-oracle ablation (libtorch).
//
// labeler-pose: a fully convolutional detector finds the hand origin in every frame (a heatmap,
// its expected position) with its depth and gripper openness; the camera of the video lifts it
// to the world; a moving average smooths the trajectory; an MLP trained on the few-shot experts'
// true trajectories (noised as the detector errs) turns a window of it into the action of each
// transition (by default it predicts the mocap's lead on the hand, and the actions are those that
// keep a mocap started at the first frame there). Train fits the trajectory -> action model
// first (seconds), then the detector on every frame_stride-th frame of the training episodes,
// their true hand projected through the episode's camera as labels; with validation episodes it
// keeps the detector of the lowest validation loss and stops early.
//
// labeler-pose-oracle (ORACLE: ablations only): the same trajectory -> action model (trained on
// true trajectories, without noise) applied to the true hand trajectory the generator recorded
// ("oracle_hand"): the ceiling of any labeler that tracks the hand.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/cuda.h>
#include <torch/nn.h>
#include <torch/optim/adam.h>
#include <torch/serialize.h>

#include "demogen/camera_model.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/plugin.h"
#include "demogen/policy_common/checkpoint_file.h"
#include "demogen/policy_common/frames.h"
#include "demogen/policy_common/torch_common.h"
#include "demogen/policy_common/training_loop.h"
#include "hand_track.h"
#include "pose_config.h"
#include "pose_nets.h"

namespace demogen::labeler_pose {
namespace {

constexpr int kCheckpointVersion = 1;
constexpr int64_t kActionDim = 4;
constexpr const char* kHeaderFile = "labeler-pose.json";
constexpr const char* kDetectorFile = "detector.pt";
constexpr const char* kResponseFile = "response.pt";
constexpr int64_t kLabelBatch = 64;

// the 3-class agreement of the project's tables: < -0.1, |a| <= 0.1, > 0.1
int ActionClass(double a) { return a < -0.1 ? 0 : (a > 0.1 ? 2 : 1); }

nlohmann::json CameraToJson(const Camera& c) {
  return {{"width", c.width},   {"height", c.height}, {"azimuth", c.azimuth}, {"elevation", c.elevation},
          {"distance", c.distance}, {"lookat", c.lookat}, {"fovy", c.fovy},       {"high_quality", c.high_quality}};
}

Camera CameraFromJson(const nlohmann::json& j) {
  Camera c;
  c.width = j.at("width").get<int>();
  c.height = j.at("height").get<int>();
  c.azimuth = j.at("azimuth").get<double>();
  c.elevation = j.at("elevation").get<double>();
  c.distance = j.at("distance").get<double>();
  c.lookat = j.at("lookat").get<Vec3>();
  c.fovy = j.at("fovy").get<double>();
  c.high_quality = j.at("high_quality").get<bool>();
  return c;
}

bool SameCamera(const Camera& a, const Camera& b) {
  auto near = [](double x, double y) { return std::abs(x - y) < 1e-6; };
  return a.width == b.width && a.height == b.height && near(a.azimuth, b.azimuth) && near(a.elevation, b.elevation) &&
         near(a.distance, b.distance) && near(a.fovy, b.fovy) && near(a.lookat[0], b.lookat[0]) &&
         near(a.lookat[1], b.lookat[1]) && near(a.lookat[2], b.lookat[2]);
}

std::string CameraText(const Camera& c) { return CameraToJson(c).dump(); }

// every frame non-empty, of the first frame's size, with as many pixels as its size says
Status CheckFrames(const Video& video) {
  if (video.frames.size() < 2) return InvalidArgumentError("the video has " + std::to_string(video.frames.size()) + " frame(s); labelling needs at least 2");
  const Image& first = video.frames.front();
  for (size_t i = 0; i < video.frames.size(); ++i) {
    const Image& f = video.frames[i];
    if (f.width != first.width || f.height != first.height || f.channels != first.channels ||
        f.pixels.size() != static_cast<size_t>(f.width) * f.height * f.channels || f.width <= 0 || f.height <= 0) {
      return InvalidArgumentError("frame " + std::to_string(i) + " is " + std::to_string(f.width) + "x" +
                                  std::to_string(f.height) + "x" + std::to_string(f.channels) + " (" +
                                  std::to_string(f.pixels.size()) + " bytes) but frame 0 is " + std::to_string(first.width) +
                                  "x" + std::to_string(first.height) + "x" + std::to_string(first.channels));
    }
  }
  return OkStatus();
}

std::string Describe(const EpisodeInfo& info, size_t index) {
  return "episode " + std::to_string(index) + " (" + (info.task.name.empty() ? "no task" : info.task.name) + ", seed " +
         std::to_string(info.seed) + ")";
}

// what a checkpoint holds besides the weights
struct Header {
  std::string plugin;
  int version = kCheckpointVersion;
  // the detector (labeler-pose only)
  bool has_detector = false;
  int image_size = 0;
  int channels = 0;
  Camera camera;
  double depth_mean = 0, depth_std = 1;
  // the trajectory -> action model
  int window = 0;
  int history = 0;  // absent from checkpoints written before the history frames: 0
  int history_stride = 5;
  int smooth = 0;
  int response_hidden = 0;
  std::string target = "action";  // absent from checkpoints written before the mocap target: "action"
  double mocap_offset_cm = 3.0;
  bool lead_on_seen = false;  // how the lead was trained (for people; labelling is the same)
  ResponseShape shape() const { return {window, history, history_stride}; }
  bool symmetric = false;  // trained mirrored (mirror_xy): labels average the four mirrors
  std::vector<float> feature_mean, feature_std;
  nlohmann::json measured = nlohmann::json::object();  // validation figures, for people

  nlohmann::ordered_json ToJson() const {
    nlohmann::ordered_json j = {{"plugin", plugin},         {"version", version},   {"window", window},
                                {"history", history},       {"history_stride", history_stride},
                                {"smooth", smooth},         {"response_hidden", response_hidden},
                                {"symmetric", symmetric},   {"target", target},
                                {"mocap_offset_cm", mocap_offset_cm}, {"lead_on_seen", lead_on_seen},
                                {"feature_mean", feature_mean}, {"feature_std", feature_std}, {"has_detector", has_detector}};
    if (has_detector) {
      j["image_size"] = image_size;
      j["channels"] = channels;
      j["camera"] = CameraToJson(camera);
      j["depth_mean"] = depth_mean;
      j["depth_std"] = depth_std;
    }
    j["measured"] = measured;
    return j;
  }

  static Expected<Header> FromJson(const nlohmann::json& j, const std::string& where) {
    Header h;
    try {
      h.plugin = j.at("plugin").get<std::string>();
      h.version = j.at("version").get<int>();
      h.window = j.at("window").get<int>();
      h.history = j.value("history", 0);
      h.history_stride = j.value("history_stride", 5);
      h.smooth = j.at("smooth").get<int>();
      h.response_hidden = j.at("response_hidden").get<int>();
      h.symmetric = j.value("symmetric", false);
      h.target = j.value("target", std::string("action"));
      h.mocap_offset_cm = j.value("mocap_offset_cm", 3.0);
      h.lead_on_seen = j.value("lead_on_seen", false);
      h.feature_mean = j.at("feature_mean").get<std::vector<float>>();
      h.feature_std = j.at("feature_std").get<std::vector<float>>();
      h.has_detector = j.at("has_detector").get<bool>();
      if (h.has_detector) {
        h.image_size = j.at("image_size").get<int>();
        h.channels = j.at("channels").get<int>();
        h.camera = CameraFromJson(j.at("camera"));
        h.depth_mean = j.at("depth_mean").get<double>();
        h.depth_std = j.at("depth_std").get<double>();
      }
      if (j.contains("measured")) h.measured = j["measured"];
    } catch (const std::exception& e) {
      return InvalidArgumentError(where + ": not a labeler-pose checkpoint header: " + e.what());
    }
    if (!(h.mocap_offset_cm > 0)) {
      return InvalidArgumentError(where + ": mocap_offset_cm is " + std::to_string(h.mocap_offset_cm) + "; it must be positive");
    }
    if (h.target != "action" && h.target != "mocap") {
      return InvalidArgumentError(where + ": target is \"" + h.target + "\"; this version reads \"action\" or \"mocap\"");
    }
    if (h.history < 0 || h.history_stride < 1 ||
        static_cast<int64_t>(h.feature_mean.size()) != ResponseFeatureCount(h.shape()) ||
        h.feature_std.size() != h.feature_mean.size()) {
      return InvalidArgumentError(where + ": feature_mean/feature_std do not match window " + std::to_string(h.window) +
                                  " and history " + std::to_string(h.history));
    }
    return h;
  }
};

// the detector's training frames, resized, and their labels
struct FrameSet {
  torch::Tensor images;  // [N, 3, S, S] uint8
  torch::Tensor labels;  // [N, 4]: u, v (input pixels), depth (m), openness
  int64_t size = 0;
};

/// The trajectory -> action model and what both labelers share: training it, checkpoints.
class PoseLabelerBase : public DynamicsLabeler {
 public:
  Status Save(const std::string& path) const override {
    if (response_.is_empty()) return FailedPreconditionError(plugin_ + ": Save before Train or Load");
    DEMOGEN_RETURN_IF_ERROR(policy_common::WriteCheckpointHeader(plugin_, path, kHeaderFile, header_.ToJson()));
    try {
      torch::serialize::OutputArchive response;
      response_->save(response);
      response.save_to(path + "/" + kResponseFile);
      if (header_.has_detector) {
        torch::serialize::OutputArchive detector;
        detector_->save(detector);
        detector.save_to(path + "/" + kDetectorFile);
      }
    } catch (const std::exception& e) {
      return UnavailableError(plugin_ + ": cannot write the weights into " + path + ": " + e.what());
    }
    return OkStatus();
  }

  Status Load(const std::string& path) override {
    DEMOGEN_ASSIGN_OR_RETURN(nlohmann::json j, policy_common::ReadCheckpointHeader(plugin_, path, kHeaderFile, kResponseFile));
    DEMOGEN_ASSIGN_OR_RETURN(Header h, Header::FromJson(j, path + "/" + kHeaderFile));
    if (h.plugin != plugin_ || h.version != kCheckpointVersion) {
      return InvalidArgumentError(plugin_ + ": " + path + " holds a checkpoint of " + h.plugin + " version " +
                                  std::to_string(h.version) + "; this plugin reads " + plugin_ + " version " +
                                  std::to_string(kCheckpointVersion) + " (label with --labeler " + h.plugin + ")");
    }
    try {
      ResponseNet response(ResponseFeatureCount(h.shape()), h.response_hidden, kActionDim);
      torch::serialize::InputArchive archive;
      archive.load_from(path + "/" + kResponseFile, device_);
      response->load(archive);
      response->eval();
      HandDetector detector = h.has_detector ? ReadDetector(path, h) : HandDetector{nullptr};
      response_ = response;
      detector_ = detector;
    } catch (const std::exception& e) {
      std::string what = e.what();
      return DataLossError(plugin_ + ": cannot read the weights in " + path + " for the shapes in " + kHeaderFile + ": " +
                           what.substr(0, what.find('\n')));
    }
    header_ = std::move(h);
    host_.logger().Info(plugin_ + ": loaded " + path + " (" + header_.target + " target, window " + std::to_string(header_.window) + ", history " +
                        std::to_string(header_.history) + ", smooth " +
                        std::to_string(header_.smooth) +
                        (header_.has_detector ? ", detector at " + std::to_string(header_.image_size) + " px" : "") + ")");
    return OkStatus();
  }

 protected:
  PoseLabelerBase(HostContext& host, PoseConfig config, std::string plugin)
      : host_(host), config_(std::move(config)), plugin_(std::move(plugin)),
        device_(config_.device == "cuda" ? torch::kCUDA : torch::kCPU) {}

  static Status CheckConfig(const PoseConfig& config) {
    if (config.device == "cuda" && !torch::cuda::is_available()) {
      return FailedPreconditionError(
          "device = \"cuda\" but torch sees no CUDA device (no GPU, or a CPU-only libtorch); use device = \"cpu\"");
    }
    if (config.device != "cpu" && config.device != "cuda") {
      return InvalidArgumentError("device is \"" + config.device + "\"; give \"cpu\" or \"cuda\"");
    }
    policy_common::TuneAllocatorOnce();
    policy_common::SetThreadsOnce(config.threads);
    return OkStatus();
  }

  // the trajectory -> action model's input as the config sets it (a checkpoint's: header_.shape())
  ResponseShape ConfigShape() const { return {config_.window, config_.history, config_.history_stride}; }

  // the training transitions' features (with fresh detection noise when `noisy`) and actions
  Status ResponseData(const std::vector<HandTrack>& tracks, const std::vector<std::vector<Action>>& actions,
                      const std::vector<std::optional<Camera>>& cameras, bool noisy, bool mirror, std::mt19937_64& rng,
                      std::vector<float>* features, std::vector<float>* targets) const {
    const ResponseShape shape = ConfigShape();
    const int64_t width = ResponseFeatureCount(shape);
    features->clear();
    targets->clear();
    // the episodes as they are and, with mirror_xy, mirrored in x, y and both
    const std::vector<std::array<double, 2>> mirrors =
        mirror ? std::vector<std::array<double, 2>>{{1, 1}, {-1, 1}, {1, -1}, {-1, -1}} : std::vector<std::array<double, 2>>{{1, 1}};
    const bool mocap = config_.response_target == "mocap";
    for (size_t e = 0; e < tracks.size(); ++e) {
      for (const auto& [sx, sy] : mirrors) {
        const HandTrack track = Smooth(Mirrored(Noised(tracks[e], cameras[e], noisy, rng), sx, sy), config_.smooth);
        // the true mocap's lead (mirrored with the track) on the true hand or, with lead_on_seen, on
        // the track as the model reads it
        std::vector<Vec3> offsets;
        if (mocap) {
          std::vector<Action> mirrored = actions[e];
          for (Action& a : mirrored) a[0] *= sx, a[1] *= sy;
          const HandTrack truth = Mirrored(tracks[e], sx, sy);
          offsets = MocapOffsets(truth, config_.lead_on_seen ? track : truth, mirrored, config_.mocap_offset_cm);
        }
        for (size_t t = 0; t < actions[e].size(); ++t) {
          const size_t at = features->size();
          features->resize(at + static_cast<size_t>(width));
          ResponseFeatures(track, shape, t, features->data() + at);
          const double sign[kActionDim] = {sx, sy, 1, 1};
          for (int64_t d = 0; d < kActionDim; ++d) {
            targets->push_back(static_cast<float>(mocap && d < 3 ? offsets[t][d] : sign[d] * std::clamp(actions[e][t][d], -1.0, 1.0)));
          }
        }
      }
    }
    return OkStatus();
  }

  // a true track with the detector's errors added as the config sets them (as it is unless `noisy`)
  HandTrack Noised(const HandTrack& truth, const std::optional<Camera>& camera, bool noisy, std::mt19937_64& rng) const {
    HandTrack track = truth;
    if (noisy && (config_.lateral_noise_cm > 0 || config_.depth_noise_cm > 0)) {
      track = AddDetectionNoise(track, CameraModel(*camera), config_.lateral_noise_cm, config_.depth_noise_cm, rng);
    }
    if (noisy && (config_.depth_drift_cm > 0 || config_.openness_noise > 0)) {
      track = AddSceneBias(track, CameraModel(*camera), config_.depth_drift_cm, config_.drift_frames, config_.openness_noise, rng);
    }
    return track;
  }

  // reads the states, actions and camera of every episode of `source` (no frames)
  Status ReadTracks(const EpisodeSource& source, bool need_camera, bool with_play, std::vector<HandTrack>* tracks,
                    std::vector<std::vector<Action>>* actions, std::vector<std::optional<Camera>>* cameras) const {
    for (size_t i = 0; i < source.size(); ++i) {
      DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
      if (!with_play && info.provenance == "play") continue;
      if (!info.has_actions || !info.has_states) {
        return InvalidArgumentError(plugin_ + ": " + Describe(info, i) +
                                    " has no actions or no states; the labeler learns from expert episodes with both");
      }
      DEMOGEN_ASSIGN_OR_RETURN(Episode e, source.Read(i, /*with_video=*/false));
      if (e.states.size() != e.actions.size() || e.states.empty()) {
        return InvalidArgumentError(plugin_ + ": " + Describe(info, i) + " has " + std::to_string(e.states.size()) +
                                    " states for " + std::to_string(e.actions.size()) + " actions");
      }
      for (const auto& s : e.states) {
        if (s.size() < 4) {
          return InvalidArgumentError(plugin_ + ": " + Describe(info, i) + " has " + std::to_string(s.size()) +
                                      "-D states; the hand (obs[0:3]) and the gripper openness (obs[3]) are needed");
        }
      }
      for (const auto& a : e.actions) {
        if (static_cast<int64_t>(a.size()) != kActionDim) {
          return InvalidArgumentError(plugin_ + ": " + Describe(info, i) + " has " + std::to_string(a.size()) +
                                      "-D actions; expected [dx, dy, dz, grip]");
        }
      }
      if (need_camera && !e.video.camera) {
        return FailedPreconditionError(plugin_ + ": " + Describe(info, i) +
                                       " does not say which camera rendered its frames (env_args' env_kwargs.camera); "
                                       "collect the data again with this version of `demogen collect`");
      }
      tracks->push_back(TrackOfStates(e.states));
      actions->push_back(std::move(e.actions));
      cameras->push_back(e.video.camera);
    }
    return OkStatus();
  }

  // fits the trajectory -> action model; its validation agreement goes into the header
  Status TrainResponse(const EpisodeSource& episodes, const EpisodeSource* validation, bool noisy, TrainingMonitor& monitor) {
    std::vector<HandTrack> tracks, val_tracks;
    std::vector<std::vector<Action>> actions, val_actions;
    std::vector<std::optional<Camera>> cameras, val_cameras;
    DEMOGEN_RETURN_IF_ERROR(ReadTracks(episodes, noisy, config_.response_play, &tracks, &actions, &cameras));
    if (tracks.empty()) {
      return InvalidArgumentError(plugin_ + ": every training episode is robot play and response_play = false leaves "
                                  "the trajectory -> action model nothing to learn from; add demonstrations or set "
                                  "response_play = true");
    }
    if (validation != nullptr) {
      DEMOGEN_RETURN_IF_ERROR(ReadTracks(*validation, noisy, /*with_play=*/true, &val_tracks, &val_actions, &val_cameras));
    }
    std::mt19937_64 rng(static_cast<uint64_t>(config_.seed));
    torch::manual_seed(config_.seed);
    const int64_t width = ResponseFeatureCount(ConfigShape());
    std::vector<float> features, targets;
    DEMOGEN_RETURN_IF_ERROR(ResponseData(tracks, actions, cameras, noisy, config_.mirror_xy, rng, &features, &targets));
    const int64_t n = static_cast<int64_t>(targets.size()) / kActionDim;
    if (n == 0) return InvalidArgumentError(plugin_ + ": the training episodes hold no transitions");

    // standardisation from the first pass's features
    torch::Tensor x = torch::from_blob(features.data(), {n, width}, torch::kFloat).clone();
    torch::Tensor mean = x.mean(0), std = x.std(0).clamp_min(1e-4);
    header_.window = config_.window;
    header_.history = config_.history;
    header_.history_stride = config_.history_stride;
    header_.smooth = config_.smooth;
    header_.response_hidden = config_.response_hidden;
    header_.symmetric = config_.mirror_xy;
    header_.target = config_.response_target;
    header_.mocap_offset_cm = config_.mocap_offset_cm;
    header_.lead_on_seen = config_.lead_on_seen;
    header_.feature_mean.assign(mean.data_ptr<float>(), mean.data_ptr<float>() + width);
    header_.feature_std.assign(std.data_ptr<float>(), std.data_ptr<float>() + width);

    ResponseNet net(width, config_.response_hidden, kActionDim);
    net->to(device_);
    auto optimizer = policy_common::MakeAdam(net->parameters(), config_.learning_rate, 0);
    const int64_t batch = 256;
    const auto start = std::chrono::steady_clock::now();
    for (int epoch = 0; epoch < config_.response_epochs; ++epoch) {
      if (monitor.StopRequested()) break;
      if (epoch > 0) {
        DEMOGEN_RETURN_IF_ERROR(ResponseData(tracks, actions, cameras, noisy, config_.mirror_xy, rng, &features, &targets));
      }
      torch::Tensor xs = ((torch::from_blob(features.data(), {n, width}, torch::kFloat) - mean) / std).to(device_);
      torch::Tensor ys = torch::from_blob(targets.data(), {n, kActionDim}, torch::kFloat).to(device_);
      torch::Tensor order = torch::randperm(n, torch::TensorOptions().dtype(torch::kLong));
      double sum = 0;
      for (int64_t from = 0; from < n; from += batch) {
        torch::Tensor idx = order.slice(0, from, std::min(n, from + batch)).to(device_);
        torch::Tensor loss = torch::mse_loss(net->forward(xs.index_select(0, idx)), ys.index_select(0, idx));
        optimizer->zero_grad();
        loss.backward();
        optimizer->step();
        sum += loss.item<double>() * static_cast<double>(idx.size(0));
      }
      host_.logger().Debug(plugin_ + ": trajectory -> action model epoch " + std::to_string(epoch + 1) + " loss " +
                           std::to_string(sum / static_cast<double>(n)));
    }
    net->eval();
    response_ = net;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    // agreement with the executed actions on validation episodes (noised as in training)
    std::string figures;
    if (!val_tracks.empty()) {
      // validation episodes as they were recorded (never mirrored), noised and labelled as a video is
      std::vector<double> agree(kActionDim, 0);
      int64_t m = 0;
      for (size_t e = 0; e < val_tracks.size(); ++e) {
        const Labels labels = ActionsOf(Noised(val_tracks[e], val_cameras[e], noisy, rng));
        for (size_t t = 0; t < val_actions[e].size() && t < labels.actions.size(); ++t, ++m) {
          for (int64_t d = 0; d < kActionDim; ++d) {
            agree[d] += ActionClass(labels.actions[t][d]) == ActionClass(std::clamp(val_actions[e][t][d], -1.0, 1.0));
          }
        }
      }
      for (double& a : agree) a /= static_cast<double>(std::max<int64_t>(m, 1));
      header_.measured["response_validation_agreement"] = agree;
      figures = "; validation agreement with the executed actions x " + std::to_string(agree[0]).substr(0, 5) + " y " +
                std::to_string(agree[1]).substr(0, 5) + " z " + std::to_string(agree[2]).substr(0, 5) + " grip " +
                std::to_string(agree[3]).substr(0, 5);
    }
    host_.logger().Info(plugin_ + ": trajectory -> action model on " + std::to_string(n) + " transitions of " +
                        std::to_string(tracks.size()) + " episodes (" + (noisy ? "noised as the detector errs" : "true trajectories") +
                        (config_.mirror_xy ? ", mirrored in x and y" : "") + ") in " +
                        std::to_string(static_cast<int>(seconds)) + " s" + figures);
    return OkStatus();
  }

  // the response model's outputs for `n` rows of raw (unstandardised) features, on the CPU and
  // clamped to what they can be (actions to [-1, 1]; with the mocap target the position outputs
  // to the lead it was trained with). A model trained mirrored is made exactly symmetric: the
  // outputs are the mean over the features as they are and mirrored in x, y and both, each
  // mirrored back, so that a hand that does not move gets no direction whatever the few-shot
  // tasks pushed in.
  torch::Tensor Forward(const std::vector<float>& features, int64_t n) const {
    torch::NoGradGuard no_grad;
    const int64_t width = ResponseFeatureCount(header_.shape());
    torch::Tensor mean = torch::from_blob(const_cast<float*>(header_.feature_mean.data()), {width}, torch::kFloat);
    torch::Tensor std = torch::from_blob(const_cast<float*>(header_.feature_std.data()), {width}, torch::kFloat);
    torch::Tensor raw = torch::from_blob(const_cast<float*>(features.data()), {n, width}, torch::kFloat);
    ResponseNet net = response_;  // the holder shares the module; forward is not const
    const float lead = header_.target == "mocap" ? static_cast<float>(header_.mocap_offset_cm) : 1.0f;
    const torch::Tensor limit = torch::tensor({lead, lead, lead, 1.0f});
    auto clamped = [&](const torch::Tensor& x) {
      return torch::max(torch::min(net->forward(((x - mean) / std).to(device_)).to(torch::kCPU), limit), -limit);
    };
    if (!header_.symmetric) return clamped(raw).contiguous();
    torch::Tensor sum = torch::zeros({n, kActionDim});
    for (const auto& [sx, sy] : {std::pair{1.0f, 1.0f}, {-1.0f, 1.0f}, {1.0f, -1.0f}, {-1.0f, -1.0f}}) {
      std::vector<float> sign = ResponseMirror(header_.shape(), sx, sy);
      torch::Tensor flip = torch::from_blob(sign.data(), {width}, torch::kFloat).clone();
      torch::Tensor back = torch::tensor({sx, sy, 1.0f, 1.0f});
      sum += clamped(raw * flip) * back;
    }
    return (sum / 4).contiguous();
  }

  // the detector a checkpoint folder holds, of the shape its header names (throws what torch throws)
  HandDetector ReadDetector(const std::string& path, const Header& h) const {
    HandDetector detector(h.image_size, h.channels);
    torch::serialize::InputArchive archive;
    archive.load_from(path + "/" + kDetectorFile, device_);
    detector->load(archive);
    detector->eval();
    return detector;
  }

  // the actions of every transition and the state of every frame of a track
  Labels ActionsOf(const HandTrack& raw) const {
    torch::NoGradGuard no_grad;
    const HandTrack track = Smooth(raw, header_.smooth);
    const int64_t width = ResponseFeatureCount(header_.shape());
    const int64_t n = static_cast<int64_t>(track.size()) - 1;
    std::vector<float> features(static_cast<size_t>(n * width));
    for (int64_t t = 0; t < n; ++t) ResponseFeatures(track, header_.shape(), static_cast<size_t>(t), features.data() + t * width);
    torch::Tensor pred = Forward(features, n);
    const float* p = pred.data_ptr<float>();
    Labels labels;
    labels.actions.reserve(static_cast<size_t>(n));
    for (int64_t t = 0; t < n; ++t) labels.actions.emplace_back(p + t * kActionDim, p + (t + 1) * kActionDim);
    if (header_.target == "mocap") {
      // the outputs are the mocap's lead on the hand: the actions are those that keep it there
      std::vector<Vec3> offsets;
      offsets.reserve(static_cast<size_t>(n));
      for (const Action& a : labels.actions) offsets.push_back({a[0], a[1], a[2]});
      const std::vector<Vec3> moves = ActionsTrackingMocap(track, offsets);
      for (size_t t = 0; t < moves.size(); ++t) {
        for (int d = 0; d < 3; ++d) labels.actions[t][d] = moves[t][d];
      }
    }
    for (size_t f = 0; f < track.size(); ++f) {
      labels.states.push_back({track.positions[f][0], track.positions[f][1], track.positions[f][2], track.openness[f]});
    }
    return labels;
  }

  HostContext& host_;
  PoseConfig config_;
  std::string plugin_;
  torch::Device device_;
  Header header_;
  ResponseNet response_{nullptr};
  HandDetector detector_{nullptr};
};

/// labeler-pose: the hand found in the frames.
class PoseLabeler final : public PoseLabelerBase {
 public:
  static Expected<std::unique_ptr<PoseLabeler>> Create(HostContext& host, PoseConfig config) {
    DEMOGEN_RETURN_IF_ERROR(CheckConfig(config));
    return std::unique_ptr<PoseLabeler>(new PoseLabeler(host, std::move(config)));
  }

  Status Train(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) override {
    try {
      return TrainImpl(episodes, validation, monitor);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("labeler-pose: training failed: " + what.substr(0, what.find('\n')));
    }
  }

  Expected<Labels> Label(const Video& video, const std::string&) override {
    DEMOGEN_RETURN_IF_ERROR(CheckFrames(video));
    if (detector_.is_empty()) return FailedPreconditionError("labeler-pose: Label before Train or Load");
    if (!video.camera) {
      return FailedPreconditionError(
          "labeler-pose: the video does not say which camera rendered it, so the hand cannot be placed in the world; "
          "generate the frames again with this version of `demogen generate` (frames.hdf5 records its camera)");
    }
    const Image& f0 = video.frames.front();
    if (!SameCamera(*video.camera, header_.camera) || f0.width != header_.camera.width || f0.height != header_.camera.height) {
      return InvalidArgumentError("labeler-pose: the video's camera " + CameraText(*video.camera) + " (frames " +
                                  std::to_string(f0.width) + "x" + std::to_string(f0.height) +
                                  ") is not the camera the detector was trained on " + CameraText(header_.camera) +
                                  "; render the videos with that camera and size (--width/--height and the generate."
                                  "camera settings), or train the labeler on frames of this camera");
    }
    try {
      DEMOGEN_ASSIGN_OR_RETURN(std::vector<HandDetection> detections, Detect(video));
      const size_t hidden = FillHidden(detections, config_.min_confidence);
      if (hidden == detections.size()) {
        host_.logger().Warn("labeler-pose: no frame of the video's " + std::to_string(detections.size()) +
                            " reaches min_confidence " + std::to_string(config_.min_confidence) +
                            "; labelling from every detection as it is");
      } else if (hidden > 0) {
        host_.logger().Debug("labeler-pose: the hand was hidden in " + std::to_string(hidden) + " of " +
                             std::to_string(detections.size()) + " frames; interpolated");
      }
      return ActionsOf(Lift(detections, CameraModel(*video.camera)));
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("labeler-pose: labelling failed: " + what.substr(0, what.find('\n')));
    }
  }

 private:
  PoseLabeler(HostContext& host, PoseConfig config) : PoseLabelerBase(host, std::move(config), "labeler-pose") {}

  static torch::Tensor Normalise(const torch::Tensor& images) { return (images.to(torch::kFloat).div(255.0) - 0.5) / 0.25; }

  // the detector's input frames and labels of some episodes, every `stride`-th frame
  Expected<FrameSet> ReadFrames(const EpisodeSource& source, int64_t stride, const Camera* camera) const {
    const int64_t s = config_.image_size, plane = 3 * s * s;
    std::vector<uint8_t> pixels;
    std::vector<float> labels;
    for (size_t i = 0; i < source.size(); ++i) {
      DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
      if (!info.has_video) {
        return InvalidArgumentError("labeler-pose: " + Describe(info, i) +
                                    " has no frames of the training camera (train.camera); the detector learns from video");
      }
      DEMOGEN_ASSIGN_OR_RETURN(Episode e, source.Read(i, /*with_video=*/true));
      const Camera& c = *e.video.camera;  // ReadTracks checked every episode has one
      if (camera != nullptr && !SameCamera(c, *camera)) {
        return InvalidArgumentError("labeler-pose: " + Describe(info, i) + " was rendered by camera " + CameraText(c) +
                                    ", the first training episode by " + CameraText(*camera) +
                                    "; train on frames of one camera");
      }
      const CameraModel model(c);
      const int64_t frames = static_cast<int64_t>(std::min(e.video.frames.size(), e.states.size()));
      for (int64_t t = 0; t < frames; t += stride) {
        const Image& frame = e.video.frames[static_cast<size_t>(t)];
        if (frame.width != c.width || frame.height != c.height) {
          return InvalidArgumentError("labeler-pose: " + Describe(info, i) + " frame " + std::to_string(t) + " is " +
                                      std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                      " but its camera says " + std::to_string(c.width) + "x" + std::to_string(c.height));
        }
        const auto& state = e.states[static_cast<size_t>(t)];
        const Projection p = model.Project({state[0], state[1], state[2]});
        if (!p.in_front) continue;
        const size_t at = pixels.size();
        pixels.resize(at + static_cast<size_t>(plane));
        DEMOGEN_RETURN_IF_ERROR(policy_common::ResizeToPlanes(frame, static_cast<int>(s), pixels.data() + at,
                                                              "labeler-pose: " + Describe(info, i) + " frame " + std::to_string(t)));
        labels.insert(labels.end(), {static_cast<float>(p.u * s / c.width), static_cast<float>(p.v * s / c.height),
                                     static_cast<float>(p.depth), static_cast<float>(state[3])});
      }
    }
    FrameSet set;
    set.size = static_cast<int64_t>(labels.size() / 4);
    set.images = torch::from_blob(pixels.data(), {set.size, 3, s, s}, torch::kUInt8).clone();
    set.labels = torch::from_blob(labels.data(), {set.size, 4}, torch::kFloat).clone();
    return set;
  }

  // the detector's loss of a batch: heatmap cross-entropy against a Gaussian at the label,
  // the expected position's L1 (pixels), standardised depth and openness L1
  torch::Tensor Loss(HandDetector& net, torch::Tensor x, torch::Tensor y, bool augment, std::mt19937_64& rng) const {
    if (augment) {
      if (config_.shift > 0) {
        std::uniform_int_distribution<int64_t> shift(-config_.shift, config_.shift);
        const int64_t dx = shift(rng), dy = shift(rng);
        x = torch::roll(x, {dy, dx}, {2, 3});
        y = y.clone();
        y.select(1, 0).add_(static_cast<double>(dx));
        y.select(1, 1).add_(static_cast<double>(dy));
      }
      // brightness and colour jitter
      const int64_t b = x.size(0);
      x = x * (1 + 0.1 * torch::randn({b, 1, 1, 1})) + 0.1 * torch::randn({b, 3, 1, 1});
    }
    x = x.to(device_);
    y = y.to(device_);
    DetectorOutput out = net->forward(x);
    torch::Tensor d2 = (net->cell_x().unsqueeze(0) - y.select(1, 0).unsqueeze(1)).pow(2) +
                       (net->cell_y().unsqueeze(0) - y.select(1, 1).unsqueeze(1)).pow(2);
    torch::Tensor target = torch::softmax(-d2 / (2 * config_.heatmap_sigma * config_.heatmap_sigma), -1);
    torch::Tensor heat = -(target * torch::log_softmax(out.logits, -1)).sum(-1).mean();
    torch::Tensor position = ((out.u - y.select(1, 0)).abs() + (out.v - y.select(1, 1)).abs()).mean();
    torch::Tensor depth = (out.depth - (y.select(1, 2) - header_.depth_mean) / header_.depth_std).abs().mean();
    torch::Tensor openness = (out.openness - y.select(1, 3)).abs().mean();
    return heat + 0.1 * position + depth + openness;
  }

  // per frame of the set: image error (input pixels), depth error (cm) and 3-D error (cm)
  nlohmann::json Measure(HandDetector& net, const FrameSet& set) const {
    torch::NoGradGuard no_grad;
    net->eval();
    const CameraModel model(header_.camera);
    const double sx = static_cast<double>(header_.camera.width) / config_.image_size;
    const double sy = static_cast<double>(header_.camera.height) / config_.image_size;
    double pixels = 0, depth = 0, world = 0, open = 0;
    for (int64_t from = 0; from < set.size; from += kLabelBatch) {
      const int64_t n = std::min(kLabelBatch, set.size - from);
      DetectorOutput out = net->forward(Normalise(set.images.narrow(0, from, n)).to(device_));
      torch::Tensor y = set.labels.narrow(0, from, n);
      for (int64_t i = 0; i < n; ++i) {
        const double u = out.u[i].item<double>(), v = out.v[i].item<double>();
        const double z = out.depth[i].item<double>() * header_.depth_std + header_.depth_mean;
        const double tu = y[i][0].item<double>(), tv = y[i][1].item<double>(), tz = y[i][2].item<double>();
        pixels += std::hypot(u - tu, v - tv);
        depth += std::abs(z - tz) * 100;
        const Vec3 a = model.Unproject(u * sx, v * sy, z), b = model.Unproject(tu * sx, tv * sy, tz);
        world += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])) * 100;
        open += std::abs(out.openness[i].item<double>() - y[i][3].item<double>());
      }
    }
    net->train();
    const double count = static_cast<double>(std::max<int64_t>(set.size, 1));
    return {{"frames", set.size},
            {"pixel_error", pixels / count},
            {"depth_error_cm", depth / count},
            {"hand_error_cm", world / count},
            {"openness_error", open / count}};
  }

  Status TrainImpl(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) {
    if (episodes.size() == 0) return InvalidArgumentError("labeler-pose: no training episodes");
    header_ = Header{};
    header_.plugin = plugin_;
    DEMOGEN_RETURN_IF_ERROR(TrainResponse(episodes, validation, /*noisy=*/true, monitor));
    if (!config_.detector_from.empty()) return ReuseDetector(config_.detector_from);

    // how many frames fit the cache: the stride grows until they do
    int64_t frames = 0;
    for (size_t i = 0; i < episodes.size(); ++i) {
      DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, episodes.Info(i));
      frames += static_cast<int64_t>(info.length);
    }
    const int64_t s = config_.image_size, frame_bytes = 3 * s * s;
    const int64_t fit = std::max<int64_t>(1, config_.cache_mib * 1024 * 1024 / frame_bytes);
    int64_t stride = config_.frame_stride;
    while ((frames + stride - 1) / stride > fit) ++stride;
    if (stride != config_.frame_stride) {
      host_.logger().Warn("labeler-pose: " + std::to_string(frames) + " training frames at " + std::to_string(s) + " px exceed cache_mib " +
                          std::to_string(config_.cache_mib) + " at frame_stride " + std::to_string(config_.frame_stride) +
                          "; training on every " + std::to_string(stride) + "th frame");
    }
    DEMOGEN_ASSIGN_OR_RETURN(Episode first, episodes.Read(0, /*with_video=*/false));
    if (!first.video.camera) return FailedPreconditionError("labeler-pose: the first training episode records no camera");
    header_.camera = *first.video.camera;
    DEMOGEN_ASSIGN_OR_RETURN(FrameSet train, ReadFrames(episodes, stride, &header_.camera));
    if (train.size == 0) return InvalidArgumentError("labeler-pose: the training episodes hold no frame with the hand in view");
    std::optional<FrameSet> val;
    if (validation != nullptr && validation->size() > 0) {
      DEMOGEN_ASSIGN_OR_RETURN(FrameSet v, ReadFrames(*validation, stride, &header_.camera));
      if (v.size > 0) val = std::move(v);
    }
    header_.has_detector = true;
    header_.image_size = config_.image_size;
    header_.channels = config_.channels;
    torch::Tensor depth = train.labels.select(1, 2);
    header_.depth_mean = depth.mean().item<double>();
    header_.depth_std = std::max(1e-3, depth.std().item<double>());

    torch::manual_seed(config_.seed);
    HandDetector net(config_.image_size, config_.channels);
    net->to(device_);
    net->train();
    auto optimizer = policy_common::MakeAdam(net->parameters(), config_.learning_rate, 0);
    const int64_t batch = std::min<int64_t>(config_.batch_size, train.size);
    int64_t total = (train.size + batch - 1) / batch * config_.epochs;
    if (config_.max_steps > 0) total = std::min<int64_t>(total, config_.max_steps);
    host_.logger().Info("labeler-pose: detector on " + std::to_string(train.size) + " frames (every " + std::to_string(stride) +
                        "th of " + std::to_string(episodes.size()) + " episodes), " +
                        std::to_string(val ? val->size : 0) + " validation frames, " + std::to_string(s) + " px; " +
                        std::to_string(total) + " steps at most");
    std::mt19937_64 rng(static_cast<uint64_t>(config_.seed) + 1);
    policy_common::TrainingLoop loop({"labeler-pose", config_.epochs, batch, total, config_.report_every, config_.patience, config_.seed},
                                     *optimizer, monitor, host_.logger());
    auto epoch = [&]() -> Status {
      loop.TrainShuffled(train.size, [&](const torch::Tensor& idx) {
        return Loss(net, Normalise(train.images.index_select(0, idx)), train.labels.index_select(0, idx), true, rng);
      });
      return OkStatus();
    };
    policy_common::Validation validate;
    if (val) {
      validate = [&]() -> Expected<double> {
        torch::NoGradGuard no_grad;
        net->eval();
        double sum = 0;
        for (int64_t from = 0; from < val->size; from += kLabelBatch) {
          const int64_t n = std::min(kLabelBatch, val->size - from);
          sum += Loss(net, Normalise(val->images.narrow(0, from, n)), val->labels.narrow(0, from, n), false, rng).item<double>() *
                 static_cast<double>(n);
        }
        net->train();
        return sum / static_cast<double>(val->size);
      };
    }
    DEMOGEN_RETURN_IF_ERROR(loop.Run(epoch, validate, net->parameters()));
    if (loop.steps() == 0) return OkStatus();  // stopped before the first step: nothing learned
    net->eval();
    header_.measured["detector_steps"] = loop.steps();
    if (val) {
      header_.measured["detector_validation"] = Measure(net, *val);
      host_.logger().Info("labeler-pose: detector on the validation frames: " + header_.measured["detector_validation"].dump());
    }
    detector_ = net;
    return OkStatus();
  }

  // the detector of another labeler-pose checkpoint, as it is (detector_from)
  Status ReuseDetector(const std::string& path) {
    DEMOGEN_ASSIGN_OR_RETURN(nlohmann::json j, policy_common::ReadCheckpointHeader(plugin_, path, kHeaderFile, kDetectorFile));
    DEMOGEN_ASSIGN_OR_RETURN(Header other, Header::FromJson(j, path + "/" + kHeaderFile));
    if (other.plugin != plugin_ || !other.has_detector) {
      return InvalidArgumentError("labeler-pose: detector_from = " + path + " holds no labeler-pose detector (it is a " +
                                  other.plugin + " checkpoint)");
    }
    try {
      detector_ = ReadDetector(path, other);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return DataLossError("labeler-pose: cannot read the detector of " + path + ": " + what.substr(0, what.find('\n')));
    }
    header_.has_detector = true;
    header_.image_size = other.image_size;
    header_.channels = other.channels;
    header_.camera = other.camera;
    header_.depth_mean = other.depth_mean;
    header_.depth_std = other.depth_std;
    header_.measured["detector_from"] = path;
    for (const char* key : {"detector_steps", "detector_validation"}) {
      if (other.measured.contains(key)) header_.measured[key] = other.measured[key];
    }
    host_.logger().Info("labeler-pose: the detector of " + path + " reused as it is");
    return OkStatus();
  }

  // every frame's hand, in the pixels of the video's camera
  Expected<std::vector<HandDetection>> Detect(const Video& video) const {
    torch::NoGradGuard no_grad;
    const int64_t s = header_.image_size, plane = 3 * s * s;
    const int64_t frames = static_cast<int64_t>(video.frames.size());
    const double sx = static_cast<double>(video.frames[0].width) / s, sy = static_cast<double>(video.frames[0].height) / s;
    std::vector<HandDetection> out;
    out.reserve(static_cast<size_t>(frames));
    std::vector<uint8_t> pixels(static_cast<size_t>(std::min(kLabelBatch, frames) * plane));
    for (int64_t from = 0; from < frames; from += kLabelBatch) {
      const int64_t n = std::min(kLabelBatch, frames - from);
      for (int64_t i = 0; i < n; ++i) {
        DEMOGEN_RETURN_IF_ERROR(policy_common::ResizeToPlanes(video.frames[static_cast<size_t>(from + i)], static_cast<int>(s),
                                                              pixels.data() + i * plane, "labeler-pose: frame " + std::to_string(from + i)));
      }
      HandDetector net = detector_;  // the holder shares the module; forward is not const
      DetectorOutput d = net->forward(Normalise(torch::from_blob(pixels.data(), {n, 3, s, s}, torch::kUInt8)).to(device_));
      // the heatmap's mass within 2 sigma of the found position: low when the hand is hidden
      const double radius = 2 * config_.heatmap_sigma;
      torch::Tensor d2 = (net->cell_x().unsqueeze(0) - d.u.unsqueeze(1)).pow(2) + (net->cell_y().unsqueeze(0) - d.v.unsqueeze(1)).pow(2);
      torch::Tensor confidence = (torch::softmax(d.logits, -1) * d2.le(radius * radius).to(torch::kFloat)).sum(-1);
      torch::Tensor rows = torch::stack({d.u, d.v, d.depth, d.openness, confidence}, 1).to(torch::kCPU).contiguous();
      const float* r = rows.data_ptr<float>();
      for (int64_t i = 0; i < n; ++i) {
        out.push_back({r[5 * i] * sx, r[5 * i + 1] * sy, r[5 * i + 2] * header_.depth_std + header_.depth_mean, r[5 * i + 3],
                       r[5 * i + 4]});
      }
    }
    return out;
  }
};

/// labeler-pose-oracle: the true hand trajectory the generator recorded (ORACLE).
class PoseOracleLabeler final : public PoseLabelerBase {
 public:
  static Expected<std::unique_ptr<PoseOracleLabeler>> Create(HostContext& host, PoseConfig config) {
    DEMOGEN_RETURN_IF_ERROR(CheckConfig(config));
    return std::unique_ptr<PoseOracleLabeler>(new PoseOracleLabeler(host, std::move(config)));
  }

  Status Train(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) override {
    if (episodes.size() == 0) return InvalidArgumentError("labeler-pose-oracle: no training episodes");
    header_ = Header{};
    header_.plugin = plugin_;
    try {
      return TrainResponse(episodes, validation, /*noisy=*/false, monitor);
    } catch (const std::exception& e) {
      std::string what = e.what();
      return InternalError("labeler-pose-oracle: training failed: " + what.substr(0, what.find('\n')));
    }
  }

  Expected<Labels> Label(const Video& video, const std::string& metadata_json) override {
    DEMOGEN_RETURN_IF_ERROR(CheckFrames(video));
    if (response_.is_empty()) return FailedPreconditionError("labeler-pose-oracle: Label before Train or Load");
    constexpr const char* kFix =
        "; the pose oracle reads the true hand trajectory the generator recorded: generate with generator-render's "
        "record_oracle_actions = true (an oracle ablation)";
    nlohmann::json meta = nlohmann::json::parse(metadata_json.empty() ? "{}" : metadata_json, nullptr, false);
    if (meta.is_discarded() || !meta.is_object()) return InvalidArgumentError("labeler-pose-oracle: the generator metadata is not a JSON object");
    auto states = meta.find("oracle_hand");
    if (states == meta.end() || !states->is_array()) {
      return FailedPreconditionError(std::string("labeler-pose-oracle: no \"oracle_states\" in the video's metadata") + kFix);
    }
    if (states->size() != video.frames.size()) {
      return FailedPreconditionError("labeler-pose-oracle: the metadata records " + std::to_string(states->size()) +
                                     " oracle_hand rows for " + std::to_string(video.frames.size()) + " frames" + kFix +
                                     " and full_rate = true");
    }
    HandTrack track;
    for (size_t i = 0; i < states->size(); ++i) {
      const auto& row = (*states)[i];
      if (!row.is_array() || row.size() < 4 || !row[0].is_number() || !row[1].is_number() || !row[2].is_number() ||
          !row[3].is_number()) {
        return InvalidArgumentError("labeler-pose-oracle: oracle_hand[" + std::to_string(i) +
                                    "] is not [x, y, z, openness]");
      }
      track.positions.push_back({row[0].get<double>(), row[1].get<double>(), row[2].get<double>()});
      track.openness.push_back(row[3].get<double>());
    }
    return ActionsOf(track);
  }

 private:
  PoseOracleLabeler(HostContext& host, PoseConfig config) : PoseLabelerBase(host, std::move(config), "labeler-pose-oracle") {}
};

}  // namespace
}  // namespace demogen::labeler_pose

DEMOGEN_PLUGIN(demogen::labeler_pose::PoseLabeler, demogen::DynamicsLabeler, demogen::labeler_pose::PoseConfig, "labeler-pose",
               "0.1.0",
               "Finds the hand in every frame (a fully convolutional heatmap detector with depth and gripper openness), "
               "lifts it to 3-D with the video's camera and turns the trajectory into actions with a learned response "
               "model (libtorch)",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN(demogen::labeler_pose::PoseOracleLabeler, demogen::DynamicsLabeler, demogen::labeler_pose::PoseConfig,
               "labeler-pose-oracle", "0.1.0",
               "The pose ceiling: labeler-pose's trajectory -> action model applied to the true hand trajectory the "
               "generator recorded (ORACLE: ablations only)",
               DEMOGEN_PLUGIN_FLAG_ORACLE | DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
