// The built-in jobs.
#include "demogen/core/jobs/builtin.h"

#include "demogen/core/job.h"

namespace demogen::core {

void RegisterBuiltinJobs() {}

}  // namespace demogen::core
