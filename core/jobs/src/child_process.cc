// Child processes and small helpers of the experiment and sweep runners.
#include "child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "demogen/core/paths.h"
#include "demogen/core/text.h"

namespace demogen::core {

namespace fs = std::filesystem;

Expected<pid_t> SpawnChild(const std::vector<std::string>& args, const fs::path& stdout_path, bool stderr_too) {
  if (args.empty()) return InvalidArgumentError("no command to run");
  std::vector<std::string> storage = args;
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out = stdout_path.string();
  const pid_t parent = ::getpid();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return UnavailableError("cannot start '" + args[0] + "': fork failed");
  if (pid == 0) {
    // only async-signal-safe calls between fork and exec
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      if (stderr_too) ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

namespace {
int Decode(int status) { return WIFSIGNALED(status) ? -WTERMSIG(status) : WEXITSTATUS(status); }
}  // namespace

Expected<int> WaitChild(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return UnavailableError("waiting for process " + std::to_string(pid) + " failed");
  }
  return Decode(status);
}

Expected<std::pair<pid_t, int>> WaitAnyChild() {
  int status = 0;
  pid_t pid;
  while ((pid = ::waitpid(-1, &status, 0)) < 0) {
    if (errno != EINTR) return UnavailableError("waiting for a child process failed");
  }
  return std::make_pair(pid, Decode(status));
}

std::string ExitText(int code) {
  return code < 0 ? "was killed by signal " + std::to_string(-code) : "exited with status " + std::to_string(code);
}

std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string Tail(const fs::path& path, size_t n) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
    if (lines.size() > n) lines.erase(lines.begin());
  }
  return Join(lines, "\n");
}

Expected<std::string> DemogenExecutable() {
  const char* override_exe = std::getenv("DEMOGEN_EXECUTABLE");
  const std::string demogen = override_exe && *override_exe ? override_exe : (fs::path(ExecutableDir()) / "demogen").string();
  if (!fs::exists(demogen)) {
    return FailedPreconditionError("experiments and sweeps run their stages and points with '" + demogen +
                                   "', which does not exist; build the target demogen (or set DEMOGEN_EXECUTABLE)");
  }
  return demogen;
}

}  // namespace demogen::core
