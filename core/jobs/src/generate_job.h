// The generate job (not installed); its previews are in demogen/core/jobs/generate.h.
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job GenerateJob();
std::string GenerateSchema();

}  // namespace demogen::core
