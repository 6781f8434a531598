// policy-common: planning the image policies' episodes from their Info.
#include "demogen/policy_common/episode_plan.h"

#include <map>

namespace demogen::policy_common {
namespace {

// the episodes of `source` with actions, which must have video; `rows` maps instructions to
// rows of `instructions` (new ones appended in order)
Expected<EpisodePlan> PlanEpisodes(const std::string& plugin, const EpisodeSource& source, const std::string& what,
                                   std::map<std::string, int64_t>* rows, std::vector<std::string>* instructions) {
  EpisodePlan plan;
  for (size_t i = 0; i < source.size(); ++i) {
    auto info = source.Info(i);
    if (!info.ok()) return info.status().WithPrefix(plugin + ": " + what + " episode " + std::to_string(i));
    if (!info->has_actions || info->length == 0) continue;
    if (!info->has_video) {
      return InvalidArgumentError(plugin + ": " + EpisodeName(what, i, info->task.name) + " has no video frames, and " + plugin +
                                  " learns from images. Fix: collect with collect.images = true and train on the camera it "
                                  "recorded (train.camera)");
    }
    auto [row, added] = rows->emplace(info->task.instruction, static_cast<int64_t>(instructions->size()));
    if (added) instructions->push_back(info->task.instruction);
    plan.episodes.push_back({i, static_cast<int64_t>(info->length), row->second});
    plan.samples += static_cast<int64_t>(info->length);
  }
  return plan;
}

}  // namespace

std::string EpisodeName(const std::string& what, size_t index, const std::string& task) {
  return what + " episode " + std::to_string(index) + (task.empty() ? "" : " (" + task + ")");
}

Expected<TrainingPlan> PlanTraining(const std::string& plugin, const EpisodeSource& demos, const EpisodeSource* validation,
                                    const std::string& samples) {
  TrainingPlan plan;
  std::map<std::string, int64_t> rows;
  DEMOGEN_ASSIGN_OR_RETURN(plan.train, PlanEpisodes(plugin, demos, "training", &rows, &plan.instructions));
  if (plan.train.samples == 0) {
    return InvalidArgumentError(plugin + ": the " + std::to_string(demos.size()) + " training episodes hold no " + samples +
                                " (episodes without actions are skipped)");
  }
  plan.training_instructions = plan.instructions.size();
  if (validation != nullptr && validation->size() > 0) {
    DEMOGEN_ASSIGN_OR_RETURN(plan.validation, PlanEpisodes(plugin, *validation, "validation", &rows, &plan.instructions));
  }
  return plan;
}

}  // namespace demogen::policy_common
