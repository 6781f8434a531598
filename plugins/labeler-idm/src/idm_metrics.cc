// labeler-idm: action bins and labelling metrics.
#include "idm_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace demogen::labeler_idm {

int ActionBin(double value, int bins) {
  const double scaled = std::floor((value + 1.0) * 0.5 * bins);
  if (!(scaled >= 0)) return 0;  // also NaN
  return static_cast<int>(std::min<double>(scaled, bins - 1));
}

double BinCenter(int bin, int bins) { return -1.0 + (bin + 0.5) * 2.0 / bins; }

std::string LabelMetrics::ToString() const {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "%zu transitions, %d bins: exact %.4f, within +-%d bins %.4f, MAE %.4f\n",
                transitions, bins, exact_accuracy, tolerance, tolerance_accuracy, mean_mae);
  out += line;
  for (size_t d = 0; d < bin_accuracy.size(); ++d) {
    std::snprintf(line, sizeof line, "  dim %zu: bin accuracy %.4f, within +-%d %.4f, MAE %.4f\n", d,
                  bin_accuracy[d], tolerance, within_tolerance[d], mae[d]);
    out += line;
  }
  return out;
}

Expected<LabelMetrics> CompareActions(const std::vector<Action>& predicted, const std::vector<Action>& truth,
                                      int bins, int tolerance) {
  if (bins < 1) return InvalidArgumentError("bins must be at least 1, got " + std::to_string(bins));
  if (tolerance < 0) return InvalidArgumentError("tolerance must be >= 0, got " + std::to_string(tolerance));
  if (truth.empty()) return InvalidArgumentError("no actions to compare");
  if (predicted.size() != truth.size()) {
    return InvalidArgumentError(std::to_string(predicted.size()) + " predicted actions for " +
                                std::to_string(truth.size()) + " true ones");
  }
  const size_t dims = truth.front().size();
  if (dims == 0) return InvalidArgumentError("actions have no dimensions");
  LabelMetrics m;
  m.bins = bins;
  m.tolerance = tolerance;
  m.transitions = truth.size();
  m.bin_accuracy.assign(dims, 0);
  m.within_tolerance.assign(dims, 0);
  m.mae.assign(dims, 0);
  for (size_t t = 0; t < truth.size(); ++t) {
    if (truth[t].size() != dims || predicted[t].size() != dims) {
      return InvalidArgumentError("action " + std::to_string(t) + " has " + std::to_string(predicted[t].size()) +
                                  " predicted and " + std::to_string(truth[t].size()) + " true dimensions, " +
                                  "action 0 has " + std::to_string(dims));
    }
    for (size_t d = 0; d < dims; ++d) {
      const int gap = std::abs(ActionBin(predicted[t][d], bins) - ActionBin(truth[t][d], bins));
      m.bin_accuracy[d] += gap == 0;
      m.within_tolerance[d] += gap <= tolerance;
      m.mae[d] += std::abs(predicted[t][d] - truth[t][d]);
    }
  }
  const double n = static_cast<double>(truth.size());
  for (size_t d = 0; d < dims; ++d) {
    m.bin_accuracy[d] /= n;
    m.within_tolerance[d] /= n;
    m.mae[d] /= n;
    m.exact_accuracy += m.bin_accuracy[d] / dims;
    m.tolerance_accuracy += m.within_tolerance[d] / dims;
    m.mean_mae += m.mae[d] / dims;
  }
  return m;
}

}  // namespace demogen::labeler_idm
