// `demogen sweep`: a grid of experiments, run by a local process pool or a Slurm job array,
// and one comparison table (see demogen/core/jobs/sweep.h).
#include "demogen/core/jobs/sweep.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "child_process.h"
#include "demogen/core/config_file.h"
#include "demogen/core/job.h"
#include "demogen/core/logging.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/run_dir.h"
#include "demogen/core/text.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct Point {
  size_t index = 0;
  std::string file;                 // its experiment config
  std::vector<std::string> values;  // one per axis
  int seed = 0;
  std::vector<std::string> sets;    // every override it runs with
  fs::path dir, log;
};

std::string Describe(const SweepOptions& options, const Point& p) {
  std::vector<std::string> parts;
  if (options.config_files.size() > 1) parts.push_back("config=" + fs::path(p.file).filename().string());
  for (size_t a = 0; a < options.axes.size(); ++a) parts.push_back(options.axes[a].key + "=" + p.values[a]);
  parts.push_back("seed " + std::to_string(p.seed));
  return "point " + std::to_string(p.index) + " (" + Join(parts) + ")";
}

std::vector<std::string> ExperimentArgs(const std::string& demogen, const Point& p) {
  std::vector<std::string> args = {demogen, "experiment", fs::absolute(p.file).string()};
  for (const auto& s : p.sets) args.insert(args.end(), {"--set", s});
  for (const auto& d : PluginRegistry::CommandLineDirs()) args.insert(args.end(), {"--plugin-path", d});
  args.insert(args.end(), {"--out", p.dir.string()});
  return args;
}

// `name` in $PATH, or ""
std::string FindInPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

Status RunLocal(const SweepOptions& options, const std::string& demogen, const std::vector<Point>& points,
                std::vector<int>* codes) {
  std::map<pid_t, size_t> running;
  size_t next = 0;
  while (next < points.size() || !running.empty()) {
    while (next < points.size() && static_cast<int>(running.size()) < options.jobs) {
      const Point& p = points[next];
      DEMOGEN_ASSIGN_OR_RETURN(pid_t pid, SpawnChild(ExperimentArgs(demogen, p), p.log, /*stderr_too=*/true));
      HostLog().Info("sweep: started " + Describe(options, p) + "; output in " + p.log.string());
      running[pid] = next++;
    }
    DEMOGEN_ASSIGN_OR_RETURN(auto done, WaitAnyChild());
    auto it = running.find(done.first);
    if (it == running.end()) continue;
    (*codes)[it->second] = done.second;
    HostLog().Info("sweep: " + Describe(options, points[it->second]) +
                   (done.second == 0 ? " finished" : " failed: " + ExitText(done.second)));
    running.erase(it);
  }
  return OkStatus();
}

Status RunSlurm(const SweepOptions& options, const std::string& demogen, const std::vector<Point>& points,
                const RunDirectory& sweep, std::vector<int>* codes) {
  const std::string sbatch = FindInPath("sbatch");
  if (sbatch.empty()) {
    return FailedPreconditionError(
        "the slurm launcher submits with sbatch, which is not in PATH. Fix: run on a Slurm login node, or use "
        "--launcher local");
  }
  std::ostringstream script;
  script << "#!/bin/bash\n"
         << "# written by `demogen sweep --launcher slurm`: one array task per point of the grid\n"
         << "#SBATCH --job-name=demogen-sweep\n"
         << "#SBATCH --array=0-" << points.size() - 1 << "%" << options.jobs << "\n"
         << "#SBATCH --output=" << sweep.File("slurm-%a.out") << "\n"
         << "#SBATCH --chdir=" << fs::current_path().string() << "\n"
         << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (const Point& p : points) {
    std::vector<std::string> quoted;
    for (const auto& a : ExperimentArgs(demogen, p)) quoted.push_back(ShellQuote(a));
    script << "  " << p.index << ") exec " << Join(quoted, " ") << " ;;\n";
  }
  script << "esac\necho \"no point $SLURM_ARRAY_TASK_ID in this sweep\" >&2\nexit 2\n";
  DEMOGEN_RETURN_IF_ERROR(sweep.WriteFile("sweep.sbatch", script.str()));
  std::vector<std::string> args = {sbatch, "--wait"};
  args.insert(args.end(), options.sbatch_args.begin(), options.sbatch_args.end());
  args.push_back(sweep.File("sweep.sbatch"));
  HostLog().Info("sweep: submitting " + std::to_string(points.size()) + " array tasks with " + sbatch +
                 " and waiting for them (" + sweep.File("sbatch.out") + ")");
  DEMOGEN_ASSIGN_OR_RETURN(pid_t pid, SpawnChild(args, sweep.File("sbatch.out"), /*stderr_too=*/true));
  DEMOGEN_ASSIGN_OR_RETURN(int code, WaitChild(pid));
  if (code != 0) {
    HostLog().Warn("sweep: sbatch --wait " + ExitText(code) + " (a task failed, or the submission did; see " +
                   sweep.File("sbatch.out") + ")");
  }
  bool any_output = false;
  for (const Point& p : points) {
    // an array task's exit status is not reported to sbatch --wait per task: a finished point
    // is one whose experiment wrote its results
    (*codes)[p.index] = fs::exists(p.dir / "results.json") ? 0 : 1;
    std::error_code ec;
    fs::path out = sweep.File("slurm-" + std::to_string(p.index) + ".out");
    if (fs::exists(out)) {
      any_output = true;
      fs::copy_file(out, p.log, fs::copy_options::overwrite_existing, ec);
    }
  }
  if (code != 0 && !any_output) {
    return UnavailableError("sbatch " + ExitText(code) + " and no array task ran; its output is in " +
                            sweep.File("sbatch.out") + ":\n" + Tail(sweep.File("sbatch.out"), 8));
  }
  return OkStatus();
}

// one policy's zero-shot evaluation in a point's results: {groups, of, successes, episodes}
const nlohmann::json* ZeroShot(const nlohmann::json& split, const char* policy) {
  const auto& policies = split["policies"];
  if (!policies.contains(policy) || !policies[policy].contains("zero_shot")) return nullptr;
  return &policies[policy]["zero_shot"];
}

std::string Cell(const nlohmann::json* e) {
  if (e == nullptr) return "–";
  return std::to_string((*e)["groups_accomplished"].get<int>()) + "/" + std::to_string((*e)["groups"].get<int>()) + " (" +
         std::to_string((*e)["successes"].get<int>()) + "/" + std::to_string((*e)["episodes"].get<int>()) + ")";
}

struct Stat {
  std::vector<double> groups, rate;
  int of = 0;
};

std::string MeanSd(const std::vector<double>& v, int digits) {
  if (v.empty()) return "–";
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  const double sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0;
  return Fixed(mean, digits) + (v.size() > 1 ? " ± " + Fixed(sd, digits) : "");
}

}  // namespace

Expected<SweepAxis> ParseSweepAxis(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return InvalidArgumentError("--axis '" + text + "': expected KEY=v1,v2,... (e.g. --axis policy_learner.plugin=policy-lcbc,policy-rt1)");
  }
  SweepAxis axis;
  axis.key = text.substr(0, eq);
  std::string current;
  int depth = 0;
  char quote = 0;
  for (char c : text.substr(eq + 1)) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      axis.values.push_back(current);
      current.clear();
      continue;
    }
    current += c;
  }
  axis.values.push_back(current);
  for (const auto& v : axis.values) {
    if (v.empty()) return InvalidArgumentError("--axis '" + text + "': an empty value; give KEY=v1,v2,...");
  }
  return axis;
}

Status RunSweep(const SweepOptions& options) {
  if (options.launcher != "local" && options.launcher != "slurm") {
    return InvalidArgumentError("--launcher '" + options.launcher + "': use local (a process pool) or slurm (sbatch job arrays)");
  }
  if (options.seeds < 1 || options.jobs < 1) return InvalidArgumentError("--seeds and --jobs must be at least 1");

  // the grid: every combination of the axes' values, times the seeds
  if (options.config_files.empty()) return InvalidArgumentError("give the sweep an experiment config");
  std::vector<Point> points;
  for (const auto& file : options.config_files) {
  std::vector<size_t> at(options.axes.size(), 0);
  for (bool more = true; more;) {
    for (int seed = 0; seed < options.seeds; ++seed) {
      Point p;
      p.index = points.size();
      p.file = file;
      p.seed = seed;
      p.sets = options.sets;
      for (size_t a = 0; a < options.axes.size(); ++a) {
        p.values.push_back(options.axes[a].values[at[a]]);
        p.sets.push_back(options.axes[a].key + "=" + p.values.back());
      }
      p.sets.push_back("engine.seed=" + std::to_string(seed));
      points.push_back(std::move(p));
    }
    more = false;
    for (size_t a = options.axes.size(); a-- > 0;) {
      if (++at[a] < options.axes[a].values.size()) {
        more = true;
        break;
      }
      at[a] = 0;
    }
  }
  }

  // every point's config is valid before anything runs
  std::string name = "sweep", runs_dir = "runs";
  for (const Point& p : points) {
    auto doc = LoadConfigFile(p.file);
    if (!doc.ok()) return doc.status();
    Status s = ApplyOverride(&*doc, "run.job=\"experiment\"");
    for (size_t i = 0; s.ok() && i < p.sets.size(); ++i) s = ApplyOverride(&*doc, p.sets[i]);
    if (!s.ok()) return s.WithPrefix("sweep " + Describe(options, p));
    PluginRegistry registry;
    auto resolved = ResolveRunConfigForJob(std::move(*doc), &registry, /*for_run=*/true);
    if (!resolved.ok()) return resolved.status().WithPrefix("sweep " + Describe(options, p));
    if (p.index == 0) {
      name = resolved->name;
      runs_dir = resolved->runs_dir;
    }
  }
  DEMOGEN_ASSIGN_OR_RETURN(auto sweep, RunDirectory::Create(runs_dir, "sweep-" + name, options.out));
  for (Point& p : points) {
    p.dir = sweep->File("point-" + std::to_string(p.index));
    p.log = sweep->File("point-" + std::to_string(p.index) + ".log");
  }
  std::vector<std::string> files;
  for (const auto& f : options.config_files) files.push_back(fs::absolute(f).string());
  const bool by_file = files.size() > 1;
  ordered_json grid = {{"configs", files},
                       {"launcher", options.launcher},
                       {"jobs", options.jobs},
                       {"seeds", options.seeds},
                       {"sets", options.sets}};
  ordered_json axes = ordered_json::array();
  for (const auto& a : options.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  grid["axes"] = axes;
  ordered_json point_list = ordered_json::array();
  for (const Point& p : points) {
    point_list.push_back({{"index", p.index}, {"config", fs::absolute(p.file).string()}, {"values", p.values}, {"seed", p.seed}, {"sets", p.sets},
                          {"dir", p.dir.string()}, {"log", p.log.string()}});
  }
  grid["points"] = point_list;
  DEMOGEN_RETURN_IF_ERROR(sweep->WriteFile("sweep.json", grid.dump(2) + "\n"));
  HostLog().Info("sweep: " + std::to_string(points.size()) + " points with the " + options.launcher + " launcher, " +
                 std::to_string(options.jobs) + " at a time, in " + sweep->path());

  DEMOGEN_ASSIGN_OR_RETURN(const std::string demogen, DemogenExecutable());
  // a reused sweep folder: no point's earlier results may stand for this run's
  for (const Point& p : points) {
    std::error_code ec;
    fs::remove_all(p.dir, ec);
    fs::remove(p.log, ec);
    fs::remove(sweep->File("slurm-" + std::to_string(p.index) + ".out"), ec);
  }
  std::vector<int> codes(points.size(), -1);
  if (options.launcher == "local") {
    DEMOGEN_RETURN_IF_ERROR(RunLocal(options, demogen, points, &codes));
  } else {
    DEMOGEN_RETURN_IF_ERROR(RunSlurm(options, demogen, points, *sweep, &codes));
  }

  // the comparison
  std::vector<std::string> split_names;
  std::vector<nlohmann::json> results(points.size());
  std::vector<std::string> failed;
  for (const Point& p : points) {
    std::ifstream in(p.dir / "results.json");
    auto parsed = nlohmann::json::parse(in, nullptr, false);
    if (codes[p.index] != 0 || parsed.is_discarded()) {
      failed.push_back(Describe(options, p) + ": see " + p.log.string());
      continue;
    }
    results[p.index] = parsed;
    for (const auto& s : parsed["splits"]) {
      std::string z = s["zero_shot"].get<std::string>();
      if (std::find(split_names.begin(), split_names.end(), z) == split_names.end()) split_names.push_back(z);
    }
  }
  std::ostringstream md;
  md << "# Sweep " << name << ": " << points.size() << " points\n\n"
     << "Config " << Join(files) << (options.sets.empty() ? "" : " with " + Join(options.sets))
     << "; seeds 0.." << options.seeds - 1 << " (engine.seed); launcher " << options.launcher
     << ". Zero-shot groups accomplished (successes/episodes) of the policy trained on the experts plus the "
        "labelled generated demos, and of the experts-only baseline. Each point's report is point-<i>/results.md.\n\n";
  md << "| point |" << (by_file ? " config |" : "");
  for (const auto& a : options.axes) md << " " << a.key << " |";
  md << " seed | labeler |";
  for (const auto& z : split_names) md << " " << z << ": generated | " << z << ": experts only |";
  md << "\n|---|";
  for (size_t i = 0; i < options.axes.size() + (by_file ? 3 : 2) + 2 * split_names.size(); ++i) md << "---|";
  md << "\n";
  ordered_json rows = ordered_json::array();
  std::map<std::vector<std::string>, std::map<std::string, std::map<std::string, Stat>>> stats;
  for (const Point& p : points) {
    md << "| " << p.index << " |" << (by_file ? " " + fs::path(p.file).filename().string() + " |" : "");
    for (const auto& v : p.values) md << " " << v << " |";
    md << " " << p.seed << " |";
    ordered_json row = {{"index", p.index}, {"config", fs::absolute(p.file).string()}, {"values", p.values}, {"seed", p.seed}, {"dir", p.dir.string()}};
    if (results[p.index].is_null()) {
      md << " failed: " << p.log.filename().string() << " |";
      for (size_t i = 0; i < 2 * split_names.size(); ++i) md << " – |";
      md << "\n";
      row["failed"] = true;
      rows.push_back(row);
      continue;
    }
    const auto& r = results[p.index];
    const auto& prov = r["provenance"];
    md << " " << prov["labeler"].get<std::string>() << (prov["labeler_oracle"].get<bool>() ? " (ORACLE)" : "") << " |";
    row["provenance"] = prov["line"];
    ordered_json per_split = ordered_json::object();
    for (const auto& z : split_names) {
      const nlohmann::json* split = nullptr;
      for (const auto& s : r["splits"]) {
        if (s["zero_shot"] == z) split = &s;
      }
      for (const char* policy : {"expert_generated", "expert_only"}) {
        const nlohmann::json* e = split ? ZeroShot(*split, policy) : nullptr;
        md << " " << Cell(e) << " |";
        if (e == nullptr) continue;
        per_split[z][policy] = {{"groups_accomplished", (*e)["groups_accomplished"]}, {"groups", (*e)["groups"]},
                                {"successes", (*e)["successes"]}, {"episodes", (*e)["episodes"]}};
        std::vector<std::string> group_key = p.values;
        if (by_file) group_key.insert(group_key.begin(), fs::path(p.file).filename().string());
        Stat& st = stats[group_key][z][policy];
        st.groups.push_back((*e)["groups_accomplished"].get<double>());
        st.rate.push_back((*e)["successes"].get<double>() / std::max(1.0, (*e)["episodes"].get<double>()));
        st.of = (*e)["groups"].get<int>();
      }
    }
    md << "\n";
    row["zero_shot"] = per_split;
    rows.push_back(row);
  }
  md << "\nOver the seeds (mean ± sample standard deviation): zero-shot groups accomplished, and success rate.\n\n| ";
  if (by_file) md << "config | ";
  for (const auto& a : options.axes) md << a.key << " | ";
  md << "seeds |";
  for (const auto& z : split_names) md << " " << z << ": generated | " << z << ": experts only |";
  md << "\n|";
  for (size_t i = 0; i < options.axes.size() + (by_file ? 2 : 1) + 2 * split_names.size(); ++i) md << "---|";
  md << "\n";
  ordered_json summary = ordered_json::array();
  for (const auto& [values, by_split] : stats) {
    md << "| ";
    for (const auto& v : values) md << v << " | ";
    size_t n = 0;
    for (const auto& [z, by_policy] : by_split) {
      for (const auto& [policy, st] : by_policy) n = std::max(n, st.groups.size());
    }
    md << n << " |";
    ordered_json entry = {{"values", values}, {"seeds", n}};
    for (const auto& z : split_names) {
      for (const char* policy : {"expert_generated", "expert_only"}) {
        auto zi = by_split.find(z);
        if (zi == by_split.end() || !zi->second.count(policy)) {
          md << " – |";
          continue;
        }
        const Stat& st = zi->second.at(policy);
        md << " " << MeanSd(st.groups, 1) << "/" << st.of << ", " << MeanSd(st.rate, 2) << " |";
        entry[z][policy] = {{"groups_accomplished", st.groups}, {"rate", st.rate}, {"groups", st.of}};
      }
    }
    md << "\n";
    summary.push_back(entry);
  }
  if (!failed.empty()) md << "\nFailed points:\n\n- " << Join(failed, "\n- ") << "\n";
  ordered_json comparison = {{"name", name}, {"grid", grid}, {"points", rows}, {"summary", summary}, {"failed", failed}};
  DEMOGEN_RETURN_IF_ERROR(sweep->WriteFile("comparison.json", comparison.dump(2) + "\n"));
  DEMOGEN_RETURN_IF_ERROR(sweep->WriteFile("comparison.md", md.str()));
  std::printf("%s\ncomparison: %s\n", md.str().c_str(), sweep->File("comparison.md").c_str());
  if (!failed.empty()) {
    return InternalError(std::to_string(failed.size()) + " of " + std::to_string(points.size()) +
                         " sweep points failed:\n- " + Join(failed, "\n- "));
  }
  return OkStatus();
}

}  // namespace demogen::core
