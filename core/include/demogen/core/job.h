// demogen/core/job.h: the jobs `demogen run` can perform, and what they are handed.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/run_config.h"
#include "demogen/core/run_dir.h"
#include "demogen/status.h"

namespace demogen::core {

/// Everything a job needs: the resolved config, its run directory and the plugins.
class JobContext {
 public:
  JobContext(const RunConfig& config, RunDirectory& run_dir, PluginRegistry& registry)
      : config_(config), run_dir_(run_dir), registry_(registry) {}
  JobContext(const JobContext&) = delete;
  JobContext& operator=(const JobContext&) = delete;

  const RunConfig& config() const { return config_; }
  RunDirectory& run_dir() { return run_dir_; }
  PluginRegistry& registry() { return registry_; }

  /// Creates the plugin configured for `Iface`'s kind section.
  template <typename Iface>
  Expected<std::shared_ptr<Iface>> Create() {
    auto it = config_.plugins.find(std::string(Iface::kKind));
    if (it == config_.plugins.end()) {
      return InvalidArgumentError("the run config has no [" + std::string(Iface::kKind) + "] section");
    }
    const ResolvedPlugin& p = it->second;
    auto host = std::make_shared<PluginHost>("plugin." + p.info->name, run_dir_.path(), "");
    return CreatePlugin<Iface>(registry_, *p.info, p.config, host);
  }

 private:
  const RunConfig& config_;
  RunDirectory& run_dir_;
  PluginRegistry& registry_;
};

/// A command-line flag of a job's verb and the config key it sets.
struct JobFlag {
  std::string name;   // "episodes" for --episodes
  std::string key;    // "experts.episodes"
  std::string help;
  bool list = false;  // "a,b" becomes ["a", "b"]
  /// An argument without a flag name, taken in order (`demogen generate "open the door"`);
  /// its value is always a string, set verbatim (quotes and commas included).
  bool positional = false;
  /// A switch: `--oracle` without a value sets the key to true.
  bool toggle = false;
};

/// A job: its section name (also the value of run.job), what it needs, and how it runs.
struct Job {
  std::string name;
  std::string doc;
  std::vector<std::string> required_kinds;
  std::function<Status(JobContext&)> run;
  std::string default_config;   // shipped config its verb starts from (relative to configs/)
  std::vector<JobFlag> flags;   // the verb's flags
};

/// Registers a job (and its section schema, through RegisterSection).
void RegisterJob(Job job, const std::string& schema_text);
/// The job called `name`; NotFound lists the known ones.
Expected<const Job*> FindJob(const std::string& name);
std::vector<std::string> JobNames();

/// Resolves a run config for the job its [run] table names: the job's required plugin kinds
/// must be configured, and its section gets its defaults. A config that names no job is
/// checked against the default job ("experts") only when `for_run` is true (`demogen run`);
/// `config check` then validates what the file holds.
Expected<RunConfig> ResolveRunConfigForJob(ConfigDocument doc, PluginRegistry* registry, bool for_run);

/// Creates the run directory (`out_dir`, or <runs_dir>/<name>-<time>), writes
/// config.resolved.toml into it and runs the job. The job's failure is logged and returned.
Status RunJob(const RunConfig& config, PluginRegistry& registry, const std::string& out_dir);

}  // namespace demogen::core
