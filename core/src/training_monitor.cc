// The host's TrainingMonitor: progress, metrics.jsonl lines, SIGINT and the time limit.
#include "demogen/core/training_monitor.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "demogen/core/logging.h"

namespace demogen::core {
namespace {

// interrupts seen while a monitor handles SIGINT (a signal handler may only touch this)
std::atomic<int> g_interrupts{0};
std::atomic<bool> g_handler_installed{false};
struct sigaction g_previous_action;

void OnInterrupt(int) {
  if (g_interrupts.fetch_add(1) == 0) {
    const char msg[] = "\ninterrupt: stopping training after the current step (Ctrl-C again to abort)\n";
    ssize_t ignored = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    (void)ignored;
    return;
  }
  // the second Ctrl-C: the default action, now
  std::signal(SIGINT, SIG_DFL);
  std::raise(SIGINT);
}

std::string Scalars(const Metrics& metrics) {
  std::string out;
  for (size_t i = 0; i < metrics.size() && i < 4; ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s %.4g", i ? ", " : "", metrics[i].first.c_str(), metrics[i].second);
    out += buf;
  }
  return out;
}

}  // namespace

HostTrainingMonitor::HostTrainingMonitor(RunDirectory* run_dir, TrainingMonitorOptions options)
    : run_dir_(run_dir), options_(std::move(options)), start_(std::chrono::steady_clock::now()), last_line_(start_) {
  bool expected = false;
  if (options_.handle_interrupt && g_handler_installed.compare_exchange_strong(expected, true)) {
    g_interrupts = 0;
    struct sigaction action {};
    action.sa_handler = OnInterrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, &g_previous_action);
    handles_interrupt_ = true;
  }
}

HostTrainingMonitor::~HostTrainingMonitor() {
  if (progress_) progress_->Finish();
  if (handles_interrupt_) {
    sigaction(SIGINT, &g_previous_action, nullptr);
    g_handler_installed = false;
  }
}

double HostTrainingMonitor::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string HostTrainingMonitor::MetricsLine(const std::string& event, int64_t done, int64_t total, double elapsed_s,
                                             const Metrics& metrics) {
  nlohmann::ordered_json line = {{"event", event}, {"done", done}, {"total", total}, {"elapsed_s", elapsed_s}};
  for (const auto& [name, value] : metrics) {
    if (name == "event" || name == "done" || name == "total" || name == "elapsed_s") {
      line["metric." + name] = std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
    } else {
      line[name] = std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
    }
  }
  return line.dump();
}

void HostTrainingMonitor::Report(int64_t done, int64_t total, const Metrics& metrics) {
  ++reports_;
  const double elapsed = elapsed_s();
  // metrics.jsonl: every report
  if (run_dir_ != nullptr) {
    Status s = run_dir_->AppendMetric(MetricsLine(options_.event, done, total, elapsed, metrics));
    if (!s.ok() && write_status_.ok()) {
      write_status_ = s;
      HostLog().Error("training metrics: " + s.message());
    }
  }
  // progress: a bar over a known total (restarted when the learner changes it), else lines
  if (total > 0) {
    if (!progress_ || total != progress_total_ || done < last_done_) {
      if (progress_) progress_->Finish();
      progress_ = std::make_unique<Progress>(options_.label, total, "steps");
      progress_total_ = total;
      progress_->Tick(done, Scalars(metrics));
    } else {
      progress_->Tick(done - last_done_, Scalars(metrics));
    }
  } else {
    auto now = std::chrono::steady_clock::now();
    if (reports_ == 1 || std::chrono::duration<double>(now - last_line_).count() > 5.0) {
      last_line_ = now;
      HostLog().Info(options_.label + ": " + std::to_string(done) + " done, " + Scalars(metrics));
    }
  }
  last_done_ = done;
  last_total_ = total;
  last_metrics_ = metrics;
}

bool HostTrainingMonitor::StopRequested() const {
  if (!stop_reason_.empty()) return true;
  if (handles_interrupt_ && g_interrupts.load() > 0) {
    stop_reason_ = "interrupt";
    return true;
  }
  if (options_.time_limit_s > 0 && elapsed_s() >= options_.time_limit_s) {
    stop_reason_ = "time limit";
    return true;
  }
  return false;
}

void HostTrainingMonitor::RequestStop(const std::string& reason) {
  if (stop_reason_.empty()) stop_reason_ = reason.empty() ? "requested" : reason;
}

std::string HostTrainingMonitor::stop_reason() const { return stop_reason_; }

}  // namespace demogen::core
