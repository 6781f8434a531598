// demogen/core/training_monitor.h: the host's TrainingMonitor, what a learner reports to.
//
// Each Report advances a progress bar (a redrawn bar on a terminal, plain lines in CI logs)
// and is appended to the run's metrics.jsonl as one line:
//   {"event":"train.report","done":120,"total":1000,"elapsed_s":3.2,"loss":0.12,...}
// (a non-finite scalar is written as null). StopRequested() turns true at the first Ctrl-C
// (SIGINT) while the monitor is alive, so training ends gracefully and the learner keeps its
// best state; a second Ctrl-C ends the process at once. An optional time limit does the same.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "demogen/core/progress.h"
#include "demogen/core/run_dir.h"
#include "demogen/learning.h"

namespace demogen::core {

/// How a HostTrainingMonitor behaves.
struct TrainingMonitorOptions {
  std::string label = "train";          // the progress bar's label
  std::string event = "train.report";   // the metrics lines' "event"
  double time_limit_s = 0;              // stop after this long (0: no limit)
  bool handle_interrupt = true;         // first SIGINT requests a stop (restored at destruction)
};

/// The host's monitor. Not copyable; one at a time handles SIGINT.
class HostTrainingMonitor final : public TrainingMonitor {
 public:
  /// `run_dir` receives the metrics lines (may be null: progress only).
  HostTrainingMonitor(RunDirectory* run_dir, TrainingMonitorOptions options = {});
  HostTrainingMonitor(const HostTrainingMonitor&) = delete;
  HostTrainingMonitor& operator=(const HostTrainingMonitor&) = delete;
  ~HostTrainingMonitor() override;

  void Report(int64_t done, int64_t total, const Metrics& metrics) override;
  bool StopRequested() const override;

  /// Asks the learner to stop (what SIGINT and the time limit do), with the reason recorded.
  void RequestStop(const std::string& reason);
  /// Why StopRequested() answered true ("interrupt", "time limit", a RequestStop reason);
  /// empty while it has not.
  std::string stop_reason() const;

  /// Reports received, the last one's progress and scalars.
  int64_t reports() const { return reports_; }
  int64_t last_done() const { return last_done_; }
  int64_t last_total() const { return last_total_; }
  const Metrics& last_metrics() const { return last_metrics_; }
  /// The first error writing metrics.jsonl (OK when every line was written).
  const Status& write_status() const { return write_status_; }
  /// Seconds since the monitor was made.
  double elapsed_s() const;

  /// One metrics line as JSON text (exposed for tests).
  static std::string MetricsLine(const std::string& event, int64_t done, int64_t total, double elapsed_s,
                                 const Metrics& metrics);

 private:
  RunDirectory* run_dir_;
  TrainingMonitorOptions options_;
  std::chrono::steady_clock::time_point start_;
  std::unique_ptr<Progress> progress_;
  int64_t progress_total_ = -1;
  int64_t reports_ = 0;
  int64_t last_done_ = 0;
  int64_t last_total_ = 0;
  Metrics last_metrics_;
  Status write_status_;
  mutable std::string stop_reason_;
  bool handles_interrupt_ = false;
  std::chrono::steady_clock::time_point last_line_;
};

}  // namespace demogen::core
