// demogen/core/data/dataset_writer.h: writes a robomimic-layout HDF5 dataset as demos are
// produced.
//
// Frames go to the file one at a time (one chunk per frame), so memory does not grow with the
// number of demos or with the length of a demo; only the low-dimensional arrays of the demo
// being written are held (a 500-step demo is ~200 KB). The file is written under a temporary
// name, `<path>.partial`, and only Commit() gives it its final name: a run that dies, or a
// writer destroyed without Commit(), never leaves a file at `path` that looks whole.
//
//   DEMOGEN_ASSIGN_OR_RETURN(auto writer, DatasetWriter::Create("out.hdf5", info));
//   DEMOGEN_RETURN_IF_ERROR(writer.BeginDemo({.task = task, .seed = 7}));
//   for (...) DEMOGEN_RETURN_IF_ERROR(writer.AppendStep(observation, action, reward, success));
//   DEMOGEN_ASSIGN_OR_RETURN(std::string demo, writer.EndDemo());
//   DEMOGEN_RETURN_IF_ERROR(writer.Commit());
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::data {

/// What a dataset as a whole records.
struct DatasetInfo {
  /// robomimic's env_args, a JSON object {"env_name": str, "type": int, "env_kwargs": {...}};
  /// stored as the `data` attribute `env_args`. Empty: MakeEnvArgs("", kEnvTypeGym).
  std::string env_args;
  /// Where the demos come from ("expert", "generated+labeler-idm", ...): the root attribute
  /// `provenance`, and the default of every demo's own `provenance` attribute.
  std::string provenance;
  /// Free string attributes of the root group (config hash, run id, ...).
  std::map<std::string, std::string> attributes;
  /// Frame rate of the image observations (the `data` attribute `fps`); 0 = not recorded.
  double fps = 0;
  /// Deflate level of image datasets, 0 (none) to 9; the shuffle filter goes with it.
  int compression_level = 4;
  /// Store actions and states as float32 instead of float64.
  bool float32 = false;
  /// Accept actions outside [-1, 1] (robomimic's tools refuse them).
  bool allow_unnormalised_actions = false;
  /// Write `states` (the state vector again) next to `obs/state`, as robomimic expects a
  /// `states` dataset to exist.
  bool write_states = true;
  /// Keep `<path>.partial` when the writer is destroyed without Commit() (for debugging).
  bool keep_partial_on_abort = false;
};

/// What a demo records besides its steps.
struct DemoInfo {
  TaskInfo task;            // name -> attr `task`, group -> `task_group`, instruction -> `instruction`
  uint64_t seed = 0;        // attr `seed`
  std::string provenance;   // attr `provenance`; empty: the dataset's
};

/// robomimic env_args JSON text: {"env_name": ..., "type": ..., "env_kwargs": <kwargs>}.
/// `env_kwargs_json` must be a JSON object.
Expected<std::string> MakeEnvArgs(std::string_view env_name, int type = 2,
                                  std::string_view env_kwargs_json = "{}");

/// Writes one dataset file. Move-only; not thread-safe (one writer per thread).
class DatasetWriter {
 public:
  /// Creates `<path>.partial` (replacing a stale one) and writes the `data` group with its
  /// `env_args`. The parent folder must exist. A file already at `path` is left untouched
  /// until Commit() replaces it.
  static Expected<DatasetWriter> Create(const std::filesystem::path& path, DatasetInfo info);

  DatasetWriter(DatasetWriter&&) noexcept;
  DatasetWriter& operator=(DatasetWriter&&) noexcept;
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;
  /// Without Commit(): closes and removes the partial file (unless keep_partial_on_abort).
  ~DatasetWriter();

  /// Starts the next demo, `demo_<num_demos()>`. Fails when a demo is already open.
  Status BeginDemo(const DemoInfo& demo);

  /// Records one step of the open demo: the state observed before `action`, the action, the
  /// reward it earned and the task's success predicate after it, and one frame per camera
  /// (camera name -> frame, stored as `obs/<camera>_image`). The first step of the first demo
  /// fixes the state and action widths, the cameras and their frame sizes; later steps must
  /// match. Frames are written to the file before this returns.
  Status AppendStep(std::span<const double> state, std::span<const double> action, double reward,
                    bool success, const std::map<std::string, Image>& frames = {});
  /// Same, from an observation (its state and images).
  Status AppendStep(const Observation& observation, const Action& action, double reward, bool success);

  /// Closes the open demo: writes actions, obs/state, next_obs/state, rewards, dones (1 at the
  /// last step), successes, states and the demo's attributes, and returns its name.
  /// `final_state`, the state observed after the last action, becomes the last row of
  /// next_obs/state; when empty the last state is repeated. A demo needs at least one step.
  Expected<std::string> EndDemo(std::span<const double> final_state = {});

  /// Drops the open demo (its group is unlinked; HDF5 reuses the space for later demos while
  /// the file stays open). The next demo takes its name.
  Status DiscardDemo();

  /// Writes a whole episode as one demo: states[t] pairs with actions[t] (a states vector one
  /// longer than actions gives the final state); video frames, when present, are aligned with
  /// states and stored as `obs/<camera>_image`.
  Expected<std::string> Append(const Episode& episode, std::string_view camera = "agentview");

  /// Records a filter key: `mask/<name>` lists these demo names (robomimic's train/valid
  /// split). Written at Commit(); every name must be a demo of the file by then.
  Status SetFilterKey(std::string_view name, std::vector<std::string> demos);

  /// Writes `data.attrs['total']`, the masks and `complete` = 1, flushes and closes the file and
  /// renames it to its final name. Fails when a demo is still open. After Commit() the writer
  /// accepts nothing more.
  Status Commit();

  /// Demos ended so far.
  int num_demos() const;
  /// Samples (steps) in ended demos so far.
  int64_t total_samples() const;
  /// The final path and the temporary one being written.
  const std::filesystem::path& path() const;
  std::filesystem::path partial_path() const;

 private:
  struct Impl;
  explicit DatasetWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace demogen::core::data
