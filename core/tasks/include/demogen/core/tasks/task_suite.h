// demogen/core/tasks/task_suite.h: every task file of a directory, and the named task sets.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "demogen/core/tasks/task_definition.h"
#include "demogen/status.h"

namespace demogen::core::tasks {

/// The task files of one directory (each *.toml except sets.toml; shared assets live in
/// subdirectories such as common/) and the sets of sets.toml. Copyable.
class TaskSuite {
 public:
  /// The directory the suite is read from when none is given: $DEMOGEN_TASK_DIR, else the
  /// source tree's configs/tasks, else <prefix>/share/demogen/configs/tasks.
  static std::string DefaultDirectory();

  /// Loads every task file and sets.toml of `directory`. Errors of all files are reported
  /// together (each names file:line and the key); NotFound when the directory is missing.
  static Expected<TaskSuite> Load(const std::string& directory = DefaultDirectory());

  /// The task named `name`. NotFound lists the known tasks and the closest names.
  Expected<const TaskDefinition*> Find(const std::string& name) const;

  /// The task names of set `name` ("all", "fold1", "door", ...), in file order. A task name is
  /// also accepted and gives just that task. NotFound lists the sets and close names.
  Expected<std::vector<std::string>> ResolveSet(const std::string& name) const;

  /// Every task name, sorted.
  std::vector<std::string> TaskNames() const;
  /// Every set name, sorted.
  std::vector<std::string> SetNames() const;

  const std::string& directory() const { return directory_; }

 private:
  std::string directory_;
  std::map<std::string, TaskDefinition> tasks_;
  std::map<std::string, std::vector<std::string>> sets_;
};

}  // namespace demogen::core::tasks
