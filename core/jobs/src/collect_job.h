// The collect job (not installed).
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job CollectJob();
std::string CollectSchema();

}  // namespace demogen::core
