// The validate job (not installed).
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job ValidateJob();
std::string ValidateSchema();

}  // namespace demogen::core
