// acme.knn-policy: a k-nearest-neighbour policy. Training keeps every `stride`-th (state,
// action, instruction) of the demos; Act averages the actions of the k kept samples nearest
// to the observation's state, among those of the episode's instruction when there are any.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "demogen/plugin.h"
#include "demogen/policy_learner.h"

namespace acme {

struct KnnConfig {
  int k = 5;
  int stride = 2;
  int max_samples = 200000;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(k), "neighbours whose actions are averaged", demogen::Range{1, 1000});
    a->Visit(DEMOGEN_NVP(stride), "keep every stride-th step of each demo", demogen::Range{1, 1000});
    a->Visit(DEMOGEN_NVP(max_samples), "samples kept at most (later ones are dropped)", demogen::Range{1, 100000000});
  }
};

constexpr const char* kArchitecture = "acme.knn-policy/1";
constexpr size_t kStateSize = 39;

struct Sample {
  std::vector<double> state;
  demogen::Action action;
  int instruction = 0;  // index into instructions_
};

class KnnPolicy final : public demogen::PolicyLearner {
 public:
  KnnPolicy(demogen::HostContext& host, KnnConfig config) : host_(host), config_(config) {}

  demogen::Status Train(const demogen::EpisodeSource& demos, const demogen::EpisodeSource* validation,
                        demogen::TrainingMonitor& monitor) override {
    if (demos.size() == 0) return demogen::InvalidArgumentError("no episodes to train on");
    samples_.clear();
    instructions_.clear();
    for (size_t i = 0; i < demos.size() && !monitor.StopRequested(); ++i) {
      auto e = demos.Read(i, /*with_video=*/false);
      if (!e.ok()) return e.status();
      if (e->states.empty() || e->states.front().size() < kStateSize) {
        return demogen::FailedPreconditionError(
            "episode " + std::to_string(i) + " (" + e->task.name + ") has no 39-D states; acme.knn-policy learns from "
            "states (label generated demos with a labeler that labels states)");
      }
      const int instruction = InstructionIndex(e->task.instruction);
      for (size_t t = 0; t < e->actions.size() && samples_.size() < static_cast<size_t>(config_.max_samples);
           t += static_cast<size_t>(config_.stride)) {
        if (t >= e->states.size() || e->states[t].size() < kStateSize || e->actions[t].size() != 4) {
          return demogen::InvalidArgumentError("episode " + std::to_string(i) + " (" + e->task.name + ") step " +
                                               std::to_string(t) + ": a state of fewer than 39 values or an action "
                                               "not 4-D");
        }
        // the 39-D MetaWorld state only, as Act compares and Save writes it
        std::vector<double> state(e->states[t].begin(), e->states[t].begin() + kStateSize);
        samples_.push_back({std::move(state), e->actions[t], instruction});
      }
      monitor.Report(static_cast<int64_t>(i + 1), static_cast<int64_t>(demos.size()),
                     {{"samples", static_cast<double>(samples_.size())}});
    }
    if (samples_.empty()) return demogen::OkStatus();  // stopped before the first episode
    if (validation != nullptr && !monitor.StopRequested()) {
      double loss = 0;
      int64_t n = 0;
      for (size_t i = 0; i < validation->size(); ++i) {
        auto e = validation->Read(i, false);
        if (!e.ok()) return e.status();
        DEMOGEN_RETURN_IF_ERROR(BeginEpisode(e->task.instruction));
        for (size_t t = 0; t < e->actions.size(); t += 10) {
          demogen::Action a = Nearest(e->states[t]);
          for (size_t d = 0; d < a.size() && d < e->actions[t].size(); ++d) {
            loss += (a[d] - e->actions[t][d]) * (a[d] - e->actions[t][d]);
            ++n;
          }
        }
      }
      monitor.Report(static_cast<int64_t>(demos.size()), static_cast<int64_t>(demos.size()),
                     {{"val_loss", n ? loss / static_cast<double>(n) : 0.0}});
    }
    host_.logger().Info("acme.knn-policy: " + std::to_string(samples_.size()) + " samples of " +
                        std::to_string(instructions_.size()) + " instructions");
    return demogen::OkStatus();
  }

  demogen::Status BeginEpisode(const std::string& instruction) override {
    current_ = -1;  // an instruction never trained on: every sample is a candidate
    for (size_t i = 0; i < instructions_.size(); ++i) {
      if (instructions_[i] == instruction) current_ = static_cast<int>(i);
    }
    return demogen::OkStatus();
  }

  demogen::Expected<demogen::Action> Act(const demogen::Observation& observation) override {
    if (samples_.empty()) return demogen::FailedPreconditionError("Act before Train or Load");
    if (observation.state.size() < kStateSize) {
      return demogen::InvalidArgumentError("a state of " + std::to_string(observation.state.size()) + " values, not 39");
    }
    return Nearest(observation.state);
  }

  demogen::Status Save(const std::string& path) const override {
    if (samples_.empty()) return demogen::FailedPreconditionError("Save before Train or Load");
    std::ofstream out(path);
    out.precision(17);
    out << kArchitecture << "\n" << instructions_.size() << " " << samples_.size() << "\n";
    for (const auto& i : instructions_) out << i << "\n";
    for (const auto& s : samples_) {
      out << s.instruction;
      for (double v : s.state) out << " " << v;
      for (double v : s.action) out << " " << v;
      out << "\n";
    }
    if (!out) return demogen::UnavailableError(path + ": cannot write the checkpoint");
    return demogen::OkStatus();
  }

  demogen::Status Load(const std::string& path) override {
    samples_.clear();
    instructions_.clear();
    std::ifstream in(path);
    if (!in) return demogen::NotFoundError(path + ": no such checkpoint");
    std::string architecture;
    std::getline(in, architecture);
    if (architecture != kArchitecture) {
      return demogen::InvalidArgumentError(path + ": not a checkpoint of " + std::string(kArchitecture));
    }
    size_t n_instructions = 0, n_samples = 0;
    in >> n_instructions >> n_samples;
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    std::vector<std::string> instructions(n_instructions);
    for (auto& i : instructions) std::getline(in, i);
    std::vector<Sample> samples(n_samples);
    for (auto& s : samples) {
      s.state.resize(kStateSize);
      s.action.resize(4);
      in >> s.instruction;
      for (double& v : s.state) in >> v;
      for (double& v : s.action) in >> v;
      if (!in || s.instruction < 0 || static_cast<size_t>(s.instruction) >= instructions.size()) {
        return demogen::DataLossError(path + ": truncated or corrupt checkpoint");
      }
    }
    instructions_ = std::move(instructions);
    samples_ = std::move(samples);
    return demogen::OkStatus();
  }

 private:
  int InstructionIndex(const std::string& instruction) {
    auto it = std::find(instructions_.begin(), instructions_.end(), instruction);
    if (it != instructions_.end()) return static_cast<int>(it - instructions_.begin());
    instructions_.push_back(instruction);
    return static_cast<int>(instructions_.size() - 1);
  }

  // the mean action of the k nearest samples (of the current instruction when it was trained on)
  demogen::Action Nearest(const std::vector<double>& state) const {
    std::vector<std::pair<double, size_t>> nearest;
    for (size_t i = 0; i < samples_.size(); ++i) {
      if (current_ >= 0 && samples_[i].instruction != current_) continue;
      double d = 0;
      for (size_t j = 0; j < kStateSize; ++j) d += (samples_[i].state[j] - state[j]) * (samples_[i].state[j] - state[j]);
      nearest.emplace_back(d, i);
    }
    const size_t k = std::min(nearest.size(), static_cast<size_t>(config_.k));
    std::partial_sort(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(k), nearest.end());
    demogen::Action mean(4, 0.0);
    for (size_t n = 0; n < k; ++n) {
      for (size_t d = 0; d < 4; ++d) mean[d] += samples_[nearest[n].second].action[d] / static_cast<double>(k);
    }
    for (double& v : mean) v = std::clamp(v, -1.0, 1.0);
    return mean;
  }

  demogen::HostContext& host_;
  KnnConfig config_;
  std::vector<Sample> samples_;
  std::vector<std::string> instructions_;
  int current_ = -1;
};

}  // namespace acme

DEMOGEN_PLUGIN(acme::KnnPolicy, demogen::PolicyLearner, acme::KnnConfig, "acme.knn-policy", "1.0.0",
               "k-nearest-neighbour policy over the 39-D state (a template)",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC | DEMOGEN_PLUGIN_FLAG_STATE_POLICY);
DEMOGEN_PLUGIN_LIBRARY();
