// The built-in jobs.
#include "demogen/core/jobs/builtin.h"

#include <mutex>

#include "demogen/core/job.h"
#include "collect_job.h"
#include "eval_job.h"
#include "experiment_job.h"
#include "experts_job.h"
#include "generate_job.h"
#include "label_job.h"
#include "train_job.h"
#include "validate_job.h"

namespace demogen::core {

void RegisterBuiltinJobs() {
  static std::once_flag once;
  std::call_once(once, [] {
    RegisterJob(ExpertsJob(), ExpertsSchema());
    RegisterJob(CollectJob(), CollectSchema());
    RegisterJob(GenerateJob(), GenerateSchema());
    RegisterJob(TrainJob(), TrainSchema());
    RegisterJob(EvalJob(), EvalSchema());
    RegisterJob(LabelJob(), LabelSchema());
    RegisterJob(ValidateJob(), ValidateSchema());
    RegisterJob(ExperimentJob(), ExperimentSchema());
  });
}

}  // namespace demogen::core
