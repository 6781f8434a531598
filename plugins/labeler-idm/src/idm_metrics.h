// labeler-idm: action discretisation and the metrics of a labelling against the truth.
//
// Bins are uniform over [-1, 1]: bin i of n covers [-1 + 2i/n, -1 + 2(i+1)/n), the last one
// includes 1, and values outside [-1, 1] fall in the end bins. A bin decodes to its centre.
#pragma once

#include <string>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::labeler_idm {

/// The bin of `value` among `bins` uniform bins over [-1, 1] (bins >= 1).
int ActionBin(double value, int bins);

/// The centre of bin `bin` among `bins` uniform bins over [-1, 1].
double BinCenter(int bin, int bins);

/// How well predicted actions match the true ones, per dimension and over all of them.
/// Accuracies count (transition, dimension) pairs; MAE is on the continuous values.
struct LabelMetrics {
  int bins = 0;                   // the bin count the accuracies were measured with
  int tolerance = 0;              // bins either side counted by within_tolerance
  size_t transitions = 0;         // actions compared
  std::vector<double> bin_accuracy;        // per dimension: predicted bin == true bin
  std::vector<double> within_tolerance;    // per dimension: |predicted bin - true bin| <= tolerance
  std::vector<double> mae;                 // per dimension: mean |predicted - true|
  double exact_accuracy = 0;      // over all dimensions
  double tolerance_accuracy = 0;  // over all dimensions
  double mean_mae = 0;            // over all dimensions

  /// One line per figure, for a log or a test's output.
  std::string ToString() const;
};

/// Compares `predicted` with `truth` (same length, same dimension; InvalidArgument
/// otherwise or when empty) binned into `bins` (>= 1) bins, counting bins within `tolerance`.
/// The figures: bins = 3 (per-dimension bin accuracy) and bins = 256, tolerance = 8
/// (exact-bin, +-8-bin accuracy and MAE).
Expected<LabelMetrics> CompareActions(const std::vector<Action>& predicted, const std::vector<Action>& truth,
                                      int bins, int tolerance = 0);

}  // namespace demogen::labeler_idm
