// acme.diff-labeler: a dynamics labeler of two ridge regressions on gray thumbnails of the
// frames: the action between two frames from their difference, a frame's state from the frame.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "demogen/dynamics_labeler.h"
#include "demogen/plugin.h"

namespace acme {

struct DiffConfig {
  int grid = 8;
  double ridge = 1e-3;
  int stride = 1;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(grid), "thumbnail cells per side (features: grid * grid)", demogen::Range{2, 32});
    a->Visit(DEMOGEN_NVP(ridge), "ridge penalty of both regressions", demogen::Range{0.0, 1e6});
    a->Visit(DEMOGEN_NVP(stride), "use every stride-th transition of each demo", demogen::Range{1, 1000});
  }
};

constexpr const char* kArchitecture = "acme.diff-labeler/1";

// a ridge regression y = W [x, 1], fitted from accumulated normal equations
class Ridge {
 public:
  void Reset(size_t inputs, size_t outputs) {
    n_ = inputs + 1;
    m_ = outputs;
    xtx_.assign(n_ * n_, 0.0);
    xty_.assign(n_ * m_, 0.0);
    w_.clear();
  }
  void Add(const std::vector<double>& x, const std::vector<double>& y) {
    for (size_t i = 0; i < n_; ++i) {
      const double xi = i + 1 < n_ ? x[i] : 1.0;
      for (size_t j = 0; j < n_; ++j) xtx_[i * n_ + j] += xi * (j + 1 < n_ ? x[j] : 1.0);
      for (size_t k = 0; k < m_; ++k) xty_[i * m_ + k] += xi * y[k];
    }
  }
  // Gaussian elimination with partial pivoting on (X'X + ridge I) W = X'Y
  void Solve(double ridge) {
    std::vector<double> a = xtx_, b = xty_;
    for (size_t i = 0; i + 1 < n_; ++i) a[i * n_ + i] += ridge;
    for (size_t c = 0; c < n_; ++c) {
      size_t p = c;
      for (size_t r = c + 1; r < n_; ++r) {
        if (std::abs(a[r * n_ + c]) > std::abs(a[p * n_ + c])) p = r;
      }
      for (size_t j = 0; j < n_; ++j) std::swap(a[c * n_ + j], a[p * n_ + j]);
      for (size_t k = 0; k < m_; ++k) std::swap(b[c * m_ + k], b[p * m_ + k]);
      const double pivot = std::abs(a[c * n_ + c]) < 1e-12 ? 1e-12 : a[c * n_ + c];
      for (size_t r = 0; r < n_; ++r) {
        if (r == c) continue;
        const double f = a[r * n_ + c] / pivot;
        if (f == 0) continue;
        for (size_t j = c; j < n_; ++j) a[r * n_ + j] -= f * a[c * n_ + j];
        for (size_t k = 0; k < m_; ++k) b[r * m_ + k] -= f * b[c * m_ + k];
      }
    }
    w_.assign(n_ * m_, 0.0);
    for (size_t i = 0; i < n_; ++i) {
      const double pivot = std::abs(a[i * n_ + i]) < 1e-12 ? 1e-12 : a[i * n_ + i];
      for (size_t k = 0; k < m_; ++k) w_[i * m_ + k] = b[i * m_ + k] / pivot;
    }
  }
  std::vector<double> Apply(const std::vector<double>& x) const {
    std::vector<double> y(m_, 0.0);
    for (size_t i = 0; i < n_; ++i) {
      const double xi = i + 1 < n_ ? x[i] : 1.0;
      for (size_t k = 0; k < m_; ++k) y[k] += xi * w_[i * m_ + k];
    }
    return y;
  }
  bool fitted() const { return !w_.empty(); }
  size_t outputs() const { return m_; }
  const std::vector<double>& weights() const { return w_; }
  void SetWeights(size_t inputs, size_t outputs, std::vector<double> w) {
    n_ = inputs + 1;
    m_ = outputs;
    w_ = std::move(w);
  }

 private:
  size_t n_ = 0, m_ = 0;
  std::vector<double> xtx_, xty_, w_;
};

class DiffLabeler final : public demogen::DynamicsLabeler {
 public:
  DiffLabeler(demogen::HostContext& host, DiffConfig config) : host_(host), config_(config) {}

  demogen::Status Train(const demogen::EpisodeSource& episodes, const demogen::EpisodeSource*,
                        demogen::TrainingMonitor& monitor) override {
    if (episodes.size() == 0) return demogen::InvalidArgumentError("no episodes to train on");
    const size_t features = Features();
    bool started = false;
    for (size_t i = 0; i < episodes.size() && !monitor.StopRequested(); ++i) {
      auto e = episodes.Read(i, /*with_video=*/true);
      if (!e.ok()) return e.status();
      if (e->video.frames.size() < 2 || e->states.empty()) {
        return demogen::FailedPreconditionError("episode " + std::to_string(i) + " (" + e->task.name +
                                                ") has no video or no states to learn from");
      }
      if (!started) {
        action_.Reset(features, 4);
        state_.Reset(features, e->states.front().size());
        started = true;
      }
      std::vector<std::vector<double>> thumbs;
      for (const auto& f : e->video.frames) thumbs.push_back(Thumbnail(f));
      const size_t n = std::min({thumbs.size(), e->states.size(), e->actions.size() + 1});
      for (size_t t = 0; t < n; t += static_cast<size_t>(config_.stride)) {
        if (e->states[t].size() == state_.outputs()) state_.Add(thumbs[t], e->states[t]);
        if (t + 1 < n) action_.Add(Difference(thumbs[t], thumbs[t + 1]), e->actions[t]);
      }
      monitor.Report(static_cast<int64_t>(i + 1), static_cast<int64_t>(episodes.size()), {});
    }
    if (!started) return demogen::OkStatus();  // stopped before the first episode: nothing learned
    action_.Solve(config_.ridge);
    state_.Solve(config_.ridge);
    host_.logger().Info("acme.diff-labeler: fitted on " + std::to_string(episodes.size()) + " episodes");
    return demogen::OkStatus();
  }

  demogen::Expected<demogen::Labels> Label(const demogen::Video& video, const std::string&) override {
    if (video.frames.empty()) return demogen::InvalidArgumentError("an empty video");
    for (const auto& f : video.frames) {
      if (f.width != video.frames[0].width || f.height != video.frames[0].height) {
        return demogen::InvalidArgumentError("the video's frames differ in size");
      }
    }
    if (!action_.fitted()) return demogen::FailedPreconditionError("Label before Train or Load");
    std::vector<std::vector<double>> thumbs;
    for (const auto& f : video.frames) thumbs.push_back(Thumbnail(f));
    demogen::Labels labels;
    for (const auto& t : thumbs) labels.states.push_back(state_.Apply(t));
    for (size_t t = 0; t + 1 < thumbs.size(); ++t) {
      demogen::Action a = action_.Apply(Difference(thumbs[t], thumbs[t + 1]));
      for (double& v : a) v = std::clamp(v, -1.0, 1.0);
      labels.actions.push_back(a);
    }
    return labels;
  }

  demogen::Status Save(const std::string& path) const override {
    if (!action_.fitted()) return demogen::FailedPreconditionError("Save before Train or Load");
    std::ofstream out(path);
    out.precision(17);
    out << kArchitecture << "\n" << config_.grid << " " << state_.outputs() << "\n";
    for (const Ridge* r : {&action_, &state_}) {
      for (double w : r->weights()) out << w << " ";
      out << "\n";
    }
    if (!out) return demogen::UnavailableError(path + ": cannot write the checkpoint");
    return demogen::OkStatus();
  }

  demogen::Status Load(const std::string& path) override {
    action_ = Ridge();
    state_ = Ridge();
    std::ifstream in(path);
    if (!in) return demogen::NotFoundError(path + ": no such checkpoint");
    std::string architecture;
    std::getline(in, architecture);
    if (architecture != kArchitecture) {
      return demogen::InvalidArgumentError(path + ": not a checkpoint of " + std::string(kArchitecture));
    }
    int grid = 0;
    size_t state_width = 0;
    in >> grid >> state_width;
    if (!in || grid != config_.grid) {
      return demogen::InvalidArgumentError(path + ": trained with grid " + std::to_string(grid) + ", this labeler has " +
                                           std::to_string(config_.grid));
    }
    const size_t features = Features();
    std::vector<double> a((features + 1) * 4), s((features + 1) * state_width);
    for (double& v : a) in >> v;
    for (double& v : s) in >> v;
    if (!in) return demogen::DataLossError(path + ": truncated or corrupt checkpoint");
    action_.SetWeights(features, 4, std::move(a));
    state_.SetWeights(features, state_width, std::move(s));
    return demogen::OkStatus();
  }

 private:
  size_t Features() const { return static_cast<size_t>(config_.grid) * static_cast<size_t>(config_.grid); }

  // mean gray level of each grid cell, in [0, 1]
  std::vector<double> Thumbnail(const demogen::Image& image) const {
    const int g = config_.grid;
    std::vector<double> sum(Features(), 0.0), count(Features(), 0.0);
    const int channels = std::max(1, image.channels);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const size_t cell = static_cast<size_t>(y * g / std::max(1, image.height) * g + x * g / std::max(1, image.width));
        const uint8_t* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * channels];
        double v = 0;
        for (int c = 0; c < channels; ++c) v += p[c];
        sum[cell] += v / (255.0 * channels);
        count[cell] += 1;
      }
    }
    for (size_t i = 0; i < sum.size(); ++i) sum[i] = count[i] > 0 ? sum[i] / count[i] : 0.0;
    return sum;
  }

  static std::vector<double> Difference(const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> d(a.size());
    for (size_t i = 0; i < a.size(); ++i) d[i] = 10.0 * (b[i] - a[i]);
    return d;
  }

  demogen::HostContext& host_;
  DiffConfig config_;
  Ridge action_, state_;
};

}  // namespace acme

DEMOGEN_PLUGIN(acme::DiffLabeler, demogen::DynamicsLabeler, acme::DiffConfig, "acme.diff-labeler", "1.0.0",
               "Ridge regressions on frame thumbnails and their differences (a template)",
               // its states regress the whole observation vector the training episodes carry
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC | DEMOGEN_PLUGIN_FLAG_LABELS_STATE);
DEMOGEN_PLUGIN_LIBRARY();
