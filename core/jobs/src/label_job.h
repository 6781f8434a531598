// The label job (not installed).
#pragma once

#include <string>

#include "demogen/core/job.h"

namespace demogen::core {

Job LabelJob();
std::string LabelSchema();

}  // namespace demogen::core
