// The experiment job: the paper's whole experiment, stage by stage, with a stage cache.
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job ExperimentJob();
std::string ExperimentSchema();

}  // namespace demogen::core
