// demogen/core/data/episode_source.h: the host's EpisodeSource over robomimic HDF5 datasets.
//
// A DatasetEpisodeSource indexes the demos of one or more dataset files (attributes only) and
// reads one demo at a time when a learner asks, so a dataset far larger than memory can be
// trained on. Every episode is validated as it is read: a missing key, a NaN action or state,
// or arrays of different lengths is InvalidArgument naming the file, the demo and the key.
//
//   DEMOGEN_ASSIGN_OR_RETURN(auto source, DatasetEpisodeSource::Open({"runs/c/datasets"}, {}));
//   DEMOGEN_ASSIGN_OR_RETURN(EpisodeSplit split, SplitValidation(source, 2));
//   learner->Train(split.train, &split.validation, monitor);
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demogen/core/data/dataset_reader.h"
#include "demogen/learning.h"
#include "demogen/status.h"

namespace demogen::core::data {

/// What a DatasetEpisodeSource reads.
struct EpisodeSourceOptions {
  /// Keep only episodes of these task names (empty: every episode).
  std::vector<std::string> tasks;
  /// The camera whose frames (obs/<camera>_image) become Episode::video when a learner reads
  /// with_video; an episode without that camera has no video.
  std::string camera = "agentview";
};

/// Episodes of robomimic HDF5 files, read demo by demo. Copyable: copies and subsets share
/// the open files. Not thread-safe (as EpisodeSource).
class DatasetEpisodeSource final : public EpisodeSource {
 public:
  /// An empty source.
  DatasetEpisodeSource() = default;

  /// Opens every file (a folder stands for its *.hdf5 files, sorted) and indexes its demos in
  /// file order, validating every demo it keeps whole (DatasetReader::ValidateDemo: keys,
  /// attributes, shapes, types, finite values, lengths) before anything trains on it.
  /// InvalidArgument naming the file, the demo and the key for a missing, unreadable or broken
  /// file or demo; for demos whose action widths differ (naming both); for demos of one file
  /// whose state widths differ; for a folder without datasets (saying what it holds); and when
  /// nothing is left after the task filter (naming the files and the tasks they hold).
  static Expected<DatasetEpisodeSource> Open(const std::vector<std::filesystem::path>& paths,
                                             const EpisodeSourceOptions& options = {});

  size_t size() const override { return entries_.size(); }
  Expected<EpisodeInfo> Info(size_t index) const override;
  /// The demo's arrays (states from obs/state, aligned with actions: states[t] is observed
  /// before actions[t]); with_video adds the camera's frames, one per state.
  Expected<Episode> Read(size_t index, bool with_video) const override;

  /// Validates every episode without keeping it (low-dimensional arrays only), so a broken
  /// file is reported before training starts.
  Status ValidateAll() const;

  /// The episodes at `indices`, in that order.
  DatasetEpisodeSource Subset(const std::vector<size_t>& indices) const;

  /// "<file>: demo_3", for messages.
  std::string Describe(size_t index) const;
  /// The files the source reads, in order.
  std::vector<std::filesystem::path> files() const;

 private:
  struct Entry {
    size_t file = 0;       // index into files_
    std::string demo;      // "demo_3"
    EpisodeInfo info;
  };

  std::vector<std::shared_ptr<const DatasetReader>> files_;
  std::vector<std::optional<Camera>> cameras_;  // per file: what rendered its frames (env_args)
  std::vector<Entry> entries_;
  std::string camera_;
};

/// A train/validation split of a source.
struct EpisodeSplit {
  DatasetEpisodeSource train;
  DatasetEpisodeSource validation;
  std::vector<std::string> validation_tasks;  // tasks with held-out episodes, in first-seen order
};

/// Holds out the last `per_task` expert episodes of every task (in source order) for
/// validation, never a task's only episode (a task with n expert episodes gives at most n - 1)
/// and never an episode of `excluded_tasks` (the tasks evaluated zero-shot) or one that is
/// not an expert demonstration (generated episodes always train). `per_task` = 0: no
/// validation.
Expected<EpisodeSplit> SplitValidation(const DatasetEpisodeSource& source, int per_task,
                                       const std::vector<std::string>& excluded_tasks = {});

/// Holds out whole tasks: no episode of `tasks` trains (expert, play or generated), and their
/// expert episodes are the validation set, a measure of how the learner does on scenes and
/// motions it never saw. Refused when a listed task has no expert episode in `source`, is one of
/// `excluded_tasks` (evaluated zero-shot) or when nothing is left to train on.
Expected<EpisodeSplit> SplitHeldOutTasks(const DatasetEpisodeSource& source, const std::vector<std::string>& tasks,
                                         const std::vector<std::string>& excluded_tasks = {});

}  // namespace demogen::core::data
