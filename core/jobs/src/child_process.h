// Child processes and small helpers of the experiment and sweep runners (not installed).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "demogen/core/text.h"  // Fixed, Join
#include "demogen/status.h"

namespace demogen::core {

/// Starts `args` (args[0] an executable path) in a child process that is killed when this
/// process dies. Its stdout goes to `stdout_path` (truncated); its stderr too when
/// `stderr_too`, else it stays this process's stderr.
Expected<pid_t> SpawnChild(const std::vector<std::string>& args, const std::filesystem::path& stdout_path,
                           bool stderr_too);

/// Waits for `pid`: its exit status, or -signal when a signal ended it.
Expected<int> WaitChild(pid_t pid);

/// Waits for any child: {pid, exit status or -signal}.
Expected<std::pair<pid_t, int>> WaitAnyChild();

/// "exited with status 3", "was killed by signal 9".
std::string ExitText(int code);

/// `text` quoted for a POSIX shell ('...').
std::string ShellQuote(const std::string& text);

/// The last `n` lines of a text file ("" when it cannot be read).
std::string Tail(const std::filesystem::path& path, size_t n);

/// The demogen executable beside this one (or $DEMOGEN_EXECUTABLE); FailedPrecondition when
/// it is missing.
Expected<std::string> DemogenExecutable();

}  // namespace demogen::core
