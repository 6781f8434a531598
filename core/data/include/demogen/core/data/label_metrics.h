// demogen/core/data/label_metrics.h: how well a dynamics labeler's actions match the true ones
// (the paper's Table 5: per-dimension bin accuracy; exact-bin, +-k-bin accuracy and MAE).
//
// Bins are uniform over [-1, 1]: bin i of n covers [-1 + 2i/n, -1 + 2(i+1)/n), the last one
// includes 1, and values outside [-1, 1] fall in the end bins (an expert's executed actions are
// clipped to [-1, 1]). A bin decodes to its centre. Label transition t (frame t -> t+1) is
// compared with action t of a collected demo, whose frame t is observed before action t.
// (labeler-idm keeps an internal copy of ActionBin/BinCenter for its training targets.)
//
//   LabelTally pooled(3, 0);
//   DEMOGEN_RETURN_IF_ERROR(pooled.Add(labels.actions, truth));
//   DEMOGEN_ASSIGN_OR_RETURN(LabelMetrics m, pooled.Metrics());
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::data {

/// The bin of `value` among `bins` uniform bins over [-1, 1] (bins >= 1; NaN -> bin 0).
int ActionBin(double value, int bins);

/// The centre of bin `bin` among `bins` uniform bins over [-1, 1].
double BinCenter(int bin, int bins);

/// Agreement of predicted and true actions, per dimension and over all of them. Accuracies
/// count (transition, dimension) pairs; MAE is on the continuous values. Copyable.
struct LabelMetrics {
  int bins = 0;                          // the bin count the accuracies were measured with
  int tolerance = 0;                     // bins either side counted by within_tolerance
  size_t transitions = 0;                // actions compared
  std::vector<double> bin_accuracy;      // per dimension: predicted bin == true bin
  std::vector<double> within_tolerance;  // per dimension: |predicted bin - true bin| <= tolerance
  std::vector<double> mae;               // per dimension: mean |predicted - true|
  double exact_accuracy = 0;             // mean over dimensions of bin_accuracy
  double tolerance_accuracy = 0;         // mean over dimensions of within_tolerance
  double mean_mae = 0;                   // mean over dimensions of mae
};

/// Counts agreement over any number of episodes (per task, pooled). Copyable.
class LabelTally {
 public:
  /// `bins` >= 1, `tolerance` >= 0 (checked by Add and Metrics).
  explicit LabelTally(int bins, int tolerance = 0) : bins_(bins), tolerance_(tolerance) {}

  /// Adds one episode: `predicted` and `truth` equally long, every action of the first
  /// action's width. InvalidArgument (nothing added) otherwise, for a bad bin count or
  /// tolerance, or a non-finite value.
  Status Add(const std::vector<Action>& predicted, const std::vector<Action>& truth);
  /// Adds another tally of the same bins, tolerance and width.
  Status Merge(const LabelTally& other);

  size_t transitions() const { return transitions_; }
  /// The figures so far; FailedPrecondition when nothing was added.
  Expected<LabelMetrics> Metrics() const;

 private:
  int bins_;
  int tolerance_;
  size_t transitions_ = 0;
  std::vector<double> exact_, within_, abs_error_;  // sums per dimension
};

/// One episode's figures: LabelTally(bins, tolerance).Add(predicted, truth) then Metrics().
Expected<LabelMetrics> CompareActions(const std::vector<Action>& predicted, const std::vector<Action>& truth,
                                      int bins, int tolerance = 0);

}  // namespace demogen::core::data
