// policy-common: the episodes the image policies train on, planned from their Info before any
// is read (which episodes, how many samples, which instruction row), and an episode's name in
// their errors.
//
// No libtorch here: plain data, whose EpisodeRefs ChunkedEpisodes (training_loop.h) reads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "demogen/learning.h"
#include "demogen/status.h"

namespace demogen::policy_common {

/// An episode in errors: "<what> episode <index>", then " (<task>)" unless `task` is empty;
/// `what` names its set ("training", "validation").
std::string EpisodeName(const std::string& what, size_t index, const std::string& task);

/// One episode to train on, known from its Info before it is read.
struct EpisodeRef {
  size_t index = 0;         // in its source
  int64_t samples = 0;      // its actions, one sample each (policy-rt1: a window, policy-lcbc: a pair)
  int64_t instruction = 0;  // row of TrainingPlan::instructions
};

/// The episodes of a source that have actions, in the source's order, and their samples.
struct EpisodePlan {
  std::vector<EpisodeRef> episodes;
  int64_t samples = 0;
};

/// A training run's episodes and their instructions: training's first (the vocabulary's), then
/// those only validation has, each once, in the order the episodes name them.
struct TrainingPlan {
  EpisodePlan train, validation;
  std::vector<std::string> instructions;
  size_t training_instructions = 0;  // the first rows of `instructions`, training's
};

/// Plans `demos` ("training"), then `validation` when it is given and not empty, from the
/// episodes' Info: an episode without actions, or of length 0, is skipped; one with actions but
/// no video is InvalidArgument (the plugin learns from images), and so are training episodes
/// without samples: "<plugin>: the N training episodes hold no <samples> (episodes without
/// actions are skipped)", `samples` naming them ("actions"). Every error starts "<plugin>: ".
Expected<TrainingPlan> PlanTraining(const std::string& plugin, const EpisodeSource& demos, const EpisodeSource* validation,
                                    const std::string& samples);

}  // namespace demogen::policy_common
