// demogen/core/jobs/sweep.h: a grid of experiments for ablations (`demogen sweep`).
//
// Every point of the grid (one config file, one value per axis, times the seeds) is an
// independent `demogen experiment FILE --set KEY=VALUE ... --set engine.seed=S --out
// SWEEP/point-<i>`, so
// a point is exactly what that command does by hand; points share the stage cache, so what
// an axis does not change is computed once. A launcher runs them: "local" (a pool of `jobs`
// processes on this machine) or "slurm" (one sbatch job array, `jobs` tasks at a time, waited
// for with `sbatch --wait`). The comparison table is written when every point has finished.
//
// What it writes into the sweep folder:
//   sweep.json        the grid: axes, seeds, each point's overrides, folder and log
//   point-<i>/        each point's experiment run directory; point-<i>.log its output
//   sweep.sbatch      (slurm) the job array script submitted; slurm-<i>.out its tasks' output
//   comparison.md     per point, then per axis values over the seeds: zero-shot groups
//   comparison.json   accomplished and success rates with and without the generated demos
#pragma once

#include <string>
#include <vector>

#include "demogen/status.h"

namespace demogen::core {

/// One axis of the grid: a dotted config key and the values it takes (TOML values, as --set
/// reads them).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

/// "KEY=v1,v2,...": commas inside [...], {...} or quotes do not split. InvalidArgument
/// when there is no '=' or no value.
Expected<SweepAxis> ParseSweepAxis(const std::string& text);

struct SweepOptions {
  /// experiment configs; several form an axis of their own ("config": e.g. the paper's and
  /// an ablation's)
  std::vector<std::string> config_files;
  std::vector<std::string> sets;    // overrides every point gets
  std::vector<SweepAxis> axes;
  int seeds = 1;                    // engine.seed = 0 .. seeds-1
  std::string launcher = "local";   // "local" or "slurm"
  int jobs = 1;                     // points running at once
  std::vector<std::string> sbatch_args;  // extra sbatch arguments (slurm)
  std::string out;                  // the sweep folder; empty: <runs_dir>/sweep-<name>-<time>
};

/// Checks every point's config first (nothing runs when one is invalid; the error names the
/// point), runs the grid with the launcher, then writes the comparison. A point that failed
/// is named with its log; the others' results are still compared.
Status RunSweep(const SweepOptions& options);

}  // namespace demogen::core
