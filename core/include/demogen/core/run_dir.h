// demogen/core/run_dir.h: the directory one run writes everything into.
#pragma once

#include <fstream>
#include <memory>
#include <mutex>
#include <string>

#include "demogen/status.h"

namespace demogen::core {

/// runs/<name>-<YYYYmmdd-HHMMSS>/ (or an explicit directory) with config.resolved.toml,
/// run.log and metrics.jsonl. Not copyable.
class RunDirectory {
 public:
  /// Creates `explicit_dir` if given, else `<runs_dir>/<name>-<time>` (a suffix -2, -3, ...
  /// keeps two runs started in the same second apart). Adds run.log to the log sinks.
  static Expected<std::unique_ptr<RunDirectory>> Create(const std::string& runs_dir, const std::string& name,
                                        const std::string& explicit_dir);

  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& relative) const { return path_ + "/" + relative; }

  /// Writes a file atomically (temp file + rename).
  Status WriteFile(const std::string& relative, const std::string& content) const;

  /// Appends one JSON object (given as text) as a line to metrics.jsonl.
  Status AppendMetric(const std::string& json_object);

 private:
  explicit RunDirectory(std::string path) : path_(std::move(path)) {}
  std::string path_;
  std::mutex mutex_;
  std::ofstream metrics_;
};

/// Writes `content` to `path` atomically: a temp file in the same directory, then rename.
Status WriteFileAtomic(const std::string& path, const std::string& content);

}  // namespace demogen::core
