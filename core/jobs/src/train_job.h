// The train job (not installed).
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job TrainJob();
std::string TrainSchema();

}  // namespace demogen::core
