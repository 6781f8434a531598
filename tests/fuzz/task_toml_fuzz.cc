// Fuzz target: a task file (TOML) as `demogen` reads it from configs/tasks/ or a user's folder,
// then what every job does with one: build its scene and sample its first episodes.
#include <string>

#include "demogen/core/tasks/task_definition.h"
#include "fuzz_target.h"

DEMOGEN_FUZZ_TARGET(data, size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // named as a file of the task folder, so its includes resolve to the shipped common files
  auto task = demogen::core::tasks::LoadTaskText(text, DEMOGEN_SOURCE_DIR "/configs/tasks/fuzzed.toml");
  if (!task.ok()) return 0;
  (void)task->BuildScene();
  for (uint64_t seed = 0; seed < 3; ++seed) (void)task->SampleEpisode(seed);
  return 0;
}
