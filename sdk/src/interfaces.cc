// Key functions of the SDK's interfaces: their type information lives in this library.
#include "demogen/dynamics_labeler.h"
#include "demogen/host_context.h"
#include "demogen/learning.h"
#include "demogen/logger.h"
#include "demogen/policy_learner.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/video_generator.h"

namespace demogen {
inline namespace v1 {

Simulator::~Simulator() = default;
PromptExpander::~PromptExpander() = default;
Status PromptExpander::Learn(const PlanningKnowledge& /*knowledge*/) { return OkStatus(); }
VideoGenerator::~VideoGenerator() = default;
DynamicsLabeler::~DynamicsLabeler() = default;
PolicyLearner::~PolicyLearner() = default;
HostContext::~HostContext() = default;
EpisodeSource::~EpisodeSource() = default;
TrainingMonitor::~TrainingMonitor() = default;
Logger::~Logger() = default;

namespace {
class DropLogger final : public Logger {
 public:
  void Log(LogLevel, std::string_view) override {}
};
}  // namespace

Logger& NullLogger() {
  static auto* logger = new DropLogger;
  return *logger;
}

}  // namespace v1
}  // namespace demogen
