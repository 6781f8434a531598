// The eval job (not installed).
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job EvalJob();
std::string EvalSchema();

}  // namespace demogen::core
