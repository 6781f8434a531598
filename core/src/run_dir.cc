// Run directories and atomic file writes.
#include "demogen/core/run_dir.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>

#include "demogen/core/logging.h"

namespace demogen::core {
namespace fs = std::filesystem;

Status WriteFileAtomic(const std::string& path, const std::string& content) {
  fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  std::string temp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return UnavailableError("cannot write '" + temp + "'");
    out << content;
    out.flush();
    if (!out) return DataLossError("writing '" + temp + "' failed");
  }
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    return DataLossError("cannot rename '" + temp + "' to '" + path + "'");
  }
  return OkStatus();
}

Expected<std::unique_ptr<RunDirectory>> RunDirectory::Create(const std::string& runs_dir, const std::string& name,
                                                             const std::string& explicit_dir) {
  std::error_code ec;
  fs::path dir;
  if (!explicit_dir.empty()) {
    dir = fs::absolute(explicit_dir).lexically_normal();
    fs::create_directories(dir, ec);
    if (ec) return UnavailableError("cannot create run directory '" + dir.string() + "': " + ec.message());
  } else {
    std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    localtime_r(&now, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    fs::path base = fs::absolute(runs_dir) / (name + "-" + stamp);
    fs::create_directories(base.parent_path(), ec);
    if (ec) return UnavailableError("cannot create '" + base.parent_path().string() + "': " + ec.message());
    // create_directory says whether it made the folder, so two runs never share one
    dir = base;
    for (int i = 2; !fs::create_directory(dir, ec); ++i) {
      if (ec) return UnavailableError("cannot create run directory '" + dir.string() + "': " + ec.message());
      dir = base.string() + "-" + std::to_string(i);
    }
  }
  std::unique_ptr<RunDirectory> run(new RunDirectory(dir.string()));
  run->metrics_.open(run->File("metrics.jsonl"), std::ios::app);
  if (!run->metrics_) return UnavailableError("cannot write '" + run->File("metrics.jsonl") + "'");
  DEMOGEN_RETURN_IF_ERROR(AddLogFile(run->File("run.log")));
  return run;
}

Status RunDirectory::WriteFile(const std::string& relative, const std::string& content) const {
  return WriteFileAtomic(File(relative), content);
}

Status RunDirectory::AppendMetric(const std::string& json_object) {
  std::lock_guard lock(mutex_);
  metrics_ << json_object << "\n";
  metrics_.flush();
  if (!metrics_) return DataLossError("cannot append to '" + File("metrics.jsonl") + "'");
  return OkStatus();
}

}  // namespace demogen::core
