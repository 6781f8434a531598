// The task suite: loading a directory of task files and resolving named sets.
#include "demogen/core/tasks/task_suite.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <toml++/toml.h>

#include "demogen/core/text.h"
#include "demogen/toml_parse.h"

namespace demogen::core::tasks {
namespace fs = std::filesystem;

namespace {

std::string Where(const std::string& file, const toml::node& node) {
  const auto& b = node.source().begin;
  return file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column);
}

}  // namespace

std::string TaskSuite::DefaultDirectory() {
  if (const char* env = std::getenv("DEMOGEN_TASK_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  if (fs::is_directory(DEMOGEN_TASKS_SOURCE_DIR, ec)) return DEMOGEN_TASKS_SOURCE_DIR;
  return DEMOGEN_TASKS_INSTALL_DIR;
}

Expected<TaskSuite> TaskSuite::Load(const std::string& directory) {
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) {
    return NotFoundError("task directory '" + directory +
                         "' does not exist; pass the folder holding the task files (e.g. configs/tasks) or set "
                         "DEMOGEN_TASK_DIR");
  }
  TaskSuite suite;
  suite.directory_ = fs::absolute(directory).lexically_normal().string();

  // every *.toml of the directory itself is a task, except the sets file
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(suite.directory_)) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml" && entry.path().filename() != "sets.toml") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> errors;
  std::map<std::string, std::string> defined_in;
  for (const auto& file : files) {
    auto task = LoadTaskFile(file);
    if (!task.ok()) {
      errors.push_back(task.status().message());
      continue;
    }
    const std::string name = task->info.name;
    if (defined_in.count(name)) {
      errors.push_back(file + ": task '" + name + "' is already defined in " + defined_in[name] +
                       "; give one of them another name");
      continue;
    }
    std::string stem = fs::path(file).stem().string();
    if (stem != name) {
      errors.push_back(file + ": the task is named '" + name + "' but its file is '" + stem +
                       ".toml'; rename the file or the task so they match");
      continue;
    }
    defined_in[name] = file;
    suite.tasks_.emplace(name, std::move(*task));
  }
  if (files.empty()) errors.push_back("no task files (*.toml) in " + suite.directory_);

  // the named sets
  const std::string sets_file = (fs::path(suite.directory_) / "sets.toml").string();
  if (fs::exists(sets_file)) {
    std::ifstream in(sets_file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    toml::parse_result parsed = demogen::ParseToml(text, sets_file);
    if (!parsed) {
      const auto& e = parsed.error();
      errors.push_back(sets_file + ":" + std::to_string(e.source().begin.line) + ":" +
                       std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
    } else {
      const toml::table& t = parsed.table();
      std::vector<std::string> names = suite.TaskNames();
      for (const auto& [k, node] : t) {
        std::string set(k.str());
        const toml::array* a = node.as_array();
        if (a == nullptr) {
          errors.push_back(Where(sets_file, node) + ": " + set + ": expected a list of task names");
          continue;
        }
        std::vector<std::string> members;
        for (const auto& e : *a) {
          auto s = e.value<std::string>();
          if (!s) {
            errors.push_back(Where(sets_file, e) + ": " + set + ": expected task names (strings)");
            continue;
          }
          if (!suite.tasks_.count(*s)) {
            errors.push_back(Where(sets_file, e) + ": " + set + ": unknown task '" + *s + "'" + DidYouMean(*s, names));
            continue;
          }
          members.push_back(*s);
        }
        if (suite.tasks_.count(set)) {
          errors.push_back(Where(sets_file, node) + ": set '" + set + "' has the name of a task; rename the set");
          continue;
        }
        suite.sets_[set] = std::move(members);
      }
    }
  }
  if (!errors.empty()) {
    return InvalidArgumentError("task suite " + suite.directory_ + ": " + std::to_string(errors.size()) +
                                " error" + (errors.size() == 1 ? "" : "s") + ":\n" + Join(errors, "\n"));
  }
  return suite;
}

Expected<const TaskDefinition*> TaskSuite::Find(const std::string& name) const {
  auto it = tasks_.find(name);
  if (it != tasks_.end()) return &it->second;
  auto names = TaskNames();
  auto close = ClosestMatches(name, names);
  return NotFoundError("unknown task '" + name + "'" +
                       (close.empty() ? std::string() : "; did you mean " + Join(close, " or ") + "?") +
                       " (tasks in " + directory_ + ": " + Join(names) + ")");
}

Expected<std::vector<std::string>> TaskSuite::ResolveSet(const std::string& name) const {
  auto it = sets_.find(name);
  if (it != sets_.end()) return it->second;
  if (tasks_.count(name)) return std::vector<std::string>{name};
  std::vector<std::string> candidates = SetNames();
  for (const auto& t : TaskNames()) candidates.push_back(t);
  auto close = ClosestMatches(name, candidates);
  return NotFoundError("unknown task set '" + name + "'" +
                       (close.empty() ? std::string() : "; did you mean " + Join(close, " or ") + "?") +
                       " (sets: " + Join(SetNames()) + "; a single task name also works)");
}

std::vector<std::string> TaskSuite::TaskNames() const {
  std::vector<std::string> names;
  for (const auto& [name, task] : tasks_) names.push_back(name);
  return names;
}

std::vector<std::string> TaskSuite::SetNames() const {
  std::vector<std::string> names;
  for (const auto& [name, members] : sets_) names.push_back(name);
  return names;
}

}  // namespace demogen::core::tasks
