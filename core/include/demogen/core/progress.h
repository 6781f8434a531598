// demogen/core/progress.h: progress of long work, for people and for CI logs.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace demogen::core {

/// A progress report: a redrawn bar with rate and ETA on a terminal; plain lines (at most one
/// every few seconds, plus the last) when stderr is not a terminal or CI is set.
class Progress {
 public:
  Progress(std::string label, int64_t total, std::string unit = "it");
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();

  /// Advances by `n` and sets a short status text shown after the bar.
  void Tick(int64_t n = 1, const std::string& status = "");
  /// Ends the report (also done by the destructor).
  void Finish();

 private:
  void Draw(bool final_line);

  std::string label_;
  int64_t total_;
  std::string unit_;
  int64_t done_ = 0;
  int64_t drawn_done_ = -1;
  std::string status_;
  bool terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

/// Wilson score interval of a binomial proportion (z = 1.96 gives 95%).
struct Interval {
  double low = 0;
  double high = 0;
};
Interval WilsonInterval(int64_t successes, int64_t trials, double z = 1.96);

}  // namespace demogen::core
