// Action bins and labelling metrics (the paper's Table 5 figures).
#include "demogen/core/data/label_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace demogen::core::data {

int ActionBin(double value, int bins) {
  const double scaled = std::floor((value + 1.0) * 0.5 * bins);
  if (!(scaled >= 0)) return 0;  // also NaN
  return static_cast<int>(std::min<double>(scaled, bins - 1));
}

double BinCenter(int bin, int bins) { return -1.0 + (bin + 0.5) * 2.0 / bins; }

Status LabelTally::Add(const std::vector<Action>& predicted, const std::vector<Action>& truth) {
  if (bins_ < 1) return InvalidArgumentError("bins must be at least 1, got " + std::to_string(bins_));
  if (tolerance_ < 0) return InvalidArgumentError("tolerance must be >= 0, got " + std::to_string(tolerance_));
  if (truth.empty()) return InvalidArgumentError("no actions to compare");
  if (predicted.size() != truth.size()) {
    return InvalidArgumentError(std::to_string(predicted.size()) + " predicted actions for " +
                                std::to_string(truth.size()) + " true ones");
  }
  const size_t dims = exact_.empty() ? truth.front().size() : exact_.size();
  if (dims == 0) return InvalidArgumentError("actions have no dimensions");
  // check everything before counting anything
  for (size_t t = 0; t < truth.size(); ++t) {
    if (truth[t].size() != dims || predicted[t].size() != dims) {
      return InvalidArgumentError("action " + std::to_string(t) + " has " + std::to_string(predicted[t].size()) +
                                  " predicted and " + std::to_string(truth[t].size()) + " true dimensions, expected " +
                                  std::to_string(dims));
    }
    for (size_t d = 0; d < dims; ++d) {
      if (!std::isfinite(predicted[t][d]) || !std::isfinite(truth[t][d])) {
        return InvalidArgumentError("action " + std::to_string(t) + " dimension " + std::to_string(d) +
                                    " is not finite");
      }
    }
  }
  exact_.resize(dims, 0.0);
  within_.resize(dims, 0.0);
  abs_error_.resize(dims, 0.0);
  for (size_t t = 0; t < truth.size(); ++t) {
    for (size_t d = 0; d < dims; ++d) {
      const int gap = std::abs(ActionBin(predicted[t][d], bins_) - ActionBin(truth[t][d], bins_));
      exact_[d] += gap == 0;
      within_[d] += gap <= tolerance_;
      abs_error_[d] += std::abs(predicted[t][d] - truth[t][d]);
    }
  }
  transitions_ += truth.size();
  return OkStatus();
}

Status LabelTally::Merge(const LabelTally& other) {
  if (other.bins_ != bins_ || other.tolerance_ != tolerance_) {
    return InvalidArgumentError("cannot merge a tally of " + std::to_string(other.bins_) + " bins (+-" +
                                std::to_string(other.tolerance_) + ") into one of " + std::to_string(bins_) + " (+-" +
                                std::to_string(tolerance_) + ")");
  }
  if (other.transitions_ == 0) return OkStatus();
  if (transitions_ != 0 && other.exact_.size() != exact_.size()) {
    return InvalidArgumentError("cannot merge actions of " + std::to_string(other.exact_.size()) +
                                " dimensions into " + std::to_string(exact_.size()));
  }
  exact_.resize(other.exact_.size(), 0.0);
  within_.resize(other.exact_.size(), 0.0);
  abs_error_.resize(other.exact_.size(), 0.0);
  for (size_t d = 0; d < exact_.size(); ++d) {
    exact_[d] += other.exact_[d];
    within_[d] += other.within_[d];
    abs_error_[d] += other.abs_error_[d];
  }
  transitions_ += other.transitions_;
  return OkStatus();
}

Expected<LabelMetrics> LabelTally::Metrics() const {
  if (transitions_ == 0) return FailedPreconditionError("no actions were compared");
  LabelMetrics m;
  m.bins = bins_;
  m.tolerance = tolerance_;
  m.transitions = transitions_;
  const double n = static_cast<double>(transitions_);
  const double dims = static_cast<double>(exact_.size());
  for (size_t d = 0; d < exact_.size(); ++d) {
    m.bin_accuracy.push_back(exact_[d] / n);
    m.within_tolerance.push_back(within_[d] / n);
    m.mae.push_back(abs_error_[d] / n);
    m.exact_accuracy += m.bin_accuracy.back() / dims;
    m.tolerance_accuracy += m.within_tolerance.back() / dims;
    m.mean_mae += m.mae.back() / dims;
  }
  return m;
}

Expected<LabelMetrics> CompareActions(const std::vector<Action>& predicted, const std::vector<Action>& truth,
                                      int bins, int tolerance) {
  LabelTally tally(bins, tolerance);
  DEMOGEN_RETURN_IF_ERROR(tally.Add(predicted, truth));
  return tally.Metrics();
}

}  // namespace demogen::core::data
