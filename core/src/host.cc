// Plugin host context and the per-kind guards that name the plugin in every error.
#include "demogen/core/host.h"

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <utility>

#include "demogen/core/logging.h"

namespace demogen::core {

PluginHost::PluginHost(const std::string& plugin_name, std::string run_dir, std::string cache_dir)
    : logger_(MakeLogger(plugin_name)), run_dir_(std::move(run_dir)), cache_dir_(std::move(cache_dir)) {}

std::string PluginHost::cache_dir() const {
  std::string dir = cache_dir_;
  if (dir.empty()) {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    const char* home = std::getenv("HOME");
    dir = xdg ? std::string(xdg) + "/demogen" : std::string(home ? home : "/tmp") + "/.cache/demogen";
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return dir;
}

namespace {

// Runs `call` on behalf of plugin `name`: errors get "name: Method: " in front, exceptions
// become INTERNAL.
template <typename F>
auto Guarded(const std::string& name, const char* method, F&& call) -> decltype(call()) {
  using R = decltype(call());
  try {
    R result = call();
    if (!result.ok()) {
      Status s = result.status();
      return R(s.WithPrefix(name + ": " + method));
    }
    return result;
  } catch (const std::exception& e) {
    return R(InternalError(name + ": " + method + " threw an exception: " + e.what()));
  } catch (...) {
    return R(InternalError(name + ": " + method + " threw a non-standard exception"));
  }
}

// Status has no status() member; give it one for the template above.
struct StatusResult {
  Status s;
  StatusResult(Status st) : s(std::move(st)) {}  // NOLINT
  bool ok() const { return s.ok(); }
  Status status() const { return s; }
};
template <typename F>
Status GuardedStatus(const std::string& name, const char* method, F&& call) {
  return Guarded(name, method, [&]() -> StatusResult { return call(); }).s;
}

class GuardedSimulator final : public Simulator {
 public:
  GuardedSimulator(std::shared_ptr<Simulator> inner, std::string name) : inner_(std::move(inner)), name_(std::move(name)) {}
  Status Build(const Scene& s) override { return GuardedStatus(name_, "Build", [&] { return inner_->Build(s); }); }
  Status Reset(const Layout& l) override { return GuardedStatus(name_, "Reset", [&] { return inner_->Reset(l); }); }
  Status Step(const Control& c) override { return GuardedStatus(name_, "Step", [&] { return inner_->Step(c); }); }
  Expected<Readout> Read() const override { return Guarded(name_, "Read", [&] { return inner_->Read(); }); }
  Expected<Image> Render(const Camera& c) override { return Guarded(name_, "Render", [&] { return inner_->Render(c); }); }
  Expected<SimState> SaveState() const override { return Guarded(name_, "SaveState", [&] { return inner_->SaveState(); }); }
  Status RestoreState(const SimState& s) override {
    return GuardedStatus(name_, "RestoreState", [&] { return inner_->RestoreState(s); });
  }

 private:
  std::shared_ptr<Simulator> inner_;
  std::string name_;
};

class GuardedPromptExpander final : public PromptExpander {
 public:
  GuardedPromptExpander(std::shared_ptr<PromptExpander> inner, std::string name)
      : inner_(std::move(inner)), name_(std::move(name)) {}
  Status Learn(const PlanningKnowledge& k) override {
    return GuardedStatus(name_, "Learn", [&] { return inner_->Learn(k); });
  }
  Expected<ExpandedPrompt> Expand(const std::string& i) override {
    return Guarded(name_, "Expand", [&] { return inner_->Expand(i); });
  }
  Expected<MotionPlan> Plan(const ExpandedPrompt& p, const Scene& s) override {
    return Guarded(name_, "Plan", [&] { return inner_->Plan(p, s); });
  }

 private:
  std::shared_ptr<PromptExpander> inner_;
  std::string name_;
};

class GuardedVideoGenerator final : public VideoGenerator {
 public:
  GuardedVideoGenerator(std::shared_ptr<VideoGenerator> inner, std::string name)
      : inner_(std::move(inner)), name_(std::move(name)) {}
  Expected<GeneratedDemo> Generate(const GenerateRequest& r) override {
    return Guarded(name_, "Generate", [&] { return inner_->Generate(r); });
  }

 private:
  std::shared_ptr<VideoGenerator> inner_;
  std::string name_;
};

class GuardedDynamicsLabeler final : public DynamicsLabeler {
 public:
  GuardedDynamicsLabeler(std::shared_ptr<DynamicsLabeler> inner, std::string name)
      : inner_(std::move(inner)), name_(std::move(name)) {}
  Status Train(const EpisodeSource& e, const EpisodeSource* v, TrainingMonitor& m) override {
    return GuardedStatus(name_, "Train", [&] { return inner_->Train(e, v, m); });
  }
  Expected<Labels> Label(const Video& v, const std::string& meta) override {
    return Guarded(name_, "Label", [&] { return inner_->Label(v, meta); });
  }
  Status Save(const std::string& p) const override { return GuardedStatus(name_, "Save", [&] { return inner_->Save(p); }); }
  Status Load(const std::string& p) override { return GuardedStatus(name_, "Load", [&] { return inner_->Load(p); }); }

 private:
  std::shared_ptr<DynamicsLabeler> inner_;
  std::string name_;
};

class GuardedPolicyLearner final : public PolicyLearner {
 public:
  GuardedPolicyLearner(std::shared_ptr<PolicyLearner> inner, std::string name)
      : inner_(std::move(inner)), name_(std::move(name)) {}
  Status Train(const EpisodeSource& d, const EpisodeSource* v, TrainingMonitor& m) override {
    return GuardedStatus(name_, "Train", [&] { return inner_->Train(d, v, m); });
  }
  Status BeginEpisode(const std::string& i) override {
    return GuardedStatus(name_, "BeginEpisode", [&] { return inner_->BeginEpisode(i); });
  }
  Expected<Action> Act(const Observation& o) override { return Guarded(name_, "Act", [&] { return inner_->Act(o); }); }
  Status Save(const std::string& p) const override { return GuardedStatus(name_, "Save", [&] { return inner_->Save(p); }); }
  Status Load(const std::string& p) override { return GuardedStatus(name_, "Load", [&] { return inner_->Load(p); }); }

 private:
  std::shared_ptr<PolicyLearner> inner_;
  std::string name_;
};

}  // namespace

template <>
std::shared_ptr<Simulator> Guard(std::shared_ptr<Simulator> inner, const std::string& name) {
  return std::make_shared<GuardedSimulator>(std::move(inner), name);
}
template <>
std::shared_ptr<PromptExpander> Guard(std::shared_ptr<PromptExpander> inner, const std::string& name) {
  return std::make_shared<GuardedPromptExpander>(std::move(inner), name);
}
template <>
std::shared_ptr<VideoGenerator> Guard(std::shared_ptr<VideoGenerator> inner, const std::string& name) {
  return std::make_shared<GuardedVideoGenerator>(std::move(inner), name);
}
template <>
std::shared_ptr<DynamicsLabeler> Guard(std::shared_ptr<DynamicsLabeler> inner, const std::string& name) {
  return std::make_shared<GuardedDynamicsLabeler>(std::move(inner), name);
}
template <>
std::shared_ptr<PolicyLearner> Guard(std::shared_ptr<PolicyLearner> inner, const std::string& name) {
  return std::make_shared<GuardedPolicyLearner>(std::move(inner), name);
}

}  // namespace demogen::core
