// demogen/core/jobs/builtin.h: the jobs the engine ships.
#pragma once

namespace demogen::core {

/// Registers every built-in job (experts, collect, ...) with the job registry. Idempotent.
void RegisterBuiltinJobs();

}  // namespace demogen::core
