// The job registry.
#include "demogen/core/job.h"

#include <map>
#include <mutex>

#include "demogen/core/logging.h"
#include "demogen/core/text.h"

namespace demogen::core {
namespace {

struct Jobs {
  std::mutex mutex;
  std::map<std::string, Job> jobs;
};
Jobs& Registry() {
  static auto* jobs = new Jobs;
  return *jobs;
}

}  // namespace

void RegisterJob(Job job, const std::string& schema_text) {
  RegisterSection({job.name, schema_text, job.doc});
  auto& r = Registry();
  std::lock_guard lock(r.mutex);
  r.jobs[job.name] = std::move(job);
}

Expected<const Job*> FindJob(const std::string& name) {
  auto& r = Registry();
  std::lock_guard lock(r.mutex);
  auto it = r.jobs.find(name);
  if (it != r.jobs.end()) return &it->second;
  std::vector<std::string> names;
  for (const auto& [n, j] : r.jobs) names.push_back(n);
  return NotFoundError("no job '" + name + "'" + DidYouMean(name, names) + "; known jobs: " +
                       (names.empty() ? "(none)" : Join(names)));
}

std::vector<std::string> JobNames() {
  auto& r = Registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, j] : r.jobs) names.push_back(n);
  return names;
}

Expected<RunConfig> ResolveRunConfigForJob(ConfigDocument doc, PluginRegistry* registry, bool for_run) {
  // a config that names no job is checked against the default job when it exists
  std::string job_name = "experts";
  bool named = false;
  if (const toml::table* run = doc.table.get_as<toml::table>("run")) {
    if (auto j = (*run)["job"].value<std::string>()) {
      job_name = *j;
      named = true;
    }
  }
  if (!named && !for_run) return ResolveRunConfig(std::move(doc), registry);
  auto job = FindJob(job_name);
  if (!job.ok()) {
    std::string loc = doc.sources.Get("run.job");
    return InvalidArgumentError((loc.empty() ? "" : loc + ": ") + "run.job: " + job.status().message());
  }
  if (!doc.table.contains(job_name)) doc.table.insert_or_assign(job_name, toml::table{});
  return ResolveRunConfig(std::move(doc), registry, (*job)->required_kinds);
}

Status RunJob(const RunConfig& config, PluginRegistry& registry, const std::string& out_dir) {
  std::string job_name = config.doc.table["run"]["job"].value_or(std::string("experts"));
  DEMOGEN_ASSIGN_OR_RETURN(const Job* job, FindJob(job_name));
  DEMOGEN_ASSIGN_OR_RETURN(auto run_dir, RunDirectory::Create(config.runs_dir, config.name, out_dir));
  DEMOGEN_RETURN_IF_ERROR(run_dir->WriteFile("config.resolved.toml", config.ResolvedToml()));
  HostLog().Info("run directory " + run_dir->path() + " (job " + job_name + ", config hash " +
                 config.Hash().substr(0, 12) + ")");
  JobContext context(config, *run_dir, registry);
  Status s;
  try {
    s = job->run(context);
  } catch (const std::exception& e) {
    s = InternalError("job " + job_name + " threw an exception: " + e.what());
  }
  if (!s.ok()) {
    HostLog().Error("job " + job_name + " failed: " + s.message());
    (void)run_dir->WriteFile("FAILED", s.ToString() + "\n");
  } else {
    HostLog().Info("job " + job_name + " finished; results in " + run_dir->path());
  }
  FlushLogs();
  return s;
}

}  // namespace demogen::core
