// The host's EpisodeSource over robomimic HDF5 datasets, and the train/validation split.
#include "demogen/core/data/episode_source.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "demogen/core/data/camera_metadata.h"
#include "demogen/core/data/dataset_layout.h"

namespace demogen::core::data {
namespace {

namespace fs = std::filesystem;

// a broken episode is the user's data, not the engine: InvalidArgument, with the fix
Status AsBadEpisode(const Status& s) {
  if (s.ok() || s.code() == StatusCode::kInvalidArgument) return s;
  return InvalidArgumentError(s.message() + " (fix: re-create the dataset, or leave the file out)");
}

// the files a path names: itself, or a folder's *.hdf5 files sorted by name
Expected<std::vector<fs::path>> ExpandPath(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<fs::path> files;
    std::vector<std::string> others;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".hdf5") {
        files.push_back(entry.path());
      } else {
        others.push_back(entry.path().filename().string());
      }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      // what it holds instead, so a wrong folder or an unfinished write is plain
      std::sort(others.begin(), others.end());
      std::string held = others.empty() ? "nothing" : "";
      for (size_t i = 0; i < others.size() && i < 8; ++i) held += (i ? ", " : "") + others[i];
      if (others.size() > 8) held += ", ... (" + std::to_string(others.size()) + " entries)";
      const bool partial = std::any_of(others.begin(), others.end(), [](const std::string& n) {
        return n.size() > 8 && n.compare(n.size() - 8, 8, ".partial") == 0;
      });
      return InvalidArgumentError(path.string() + ": the folder holds no *.hdf5 dataset (it holds " + held + ")" +
                                  (partial ? "; a *.partial file is a dataset whose writer never finished: collect it again"
                                           : "; `demogen collect` writes them into <run>/datasets/"));
    }
    return files;
  }
  if (!fs::exists(path, ec)) {
    return InvalidArgumentError(path.string() + ": no such dataset file (give a robomimic HDF5 file written by "
                                "`demogen collect`, or the folder holding them)");
  }
  return std::vector<fs::path>{path};
}

}  // namespace

Expected<DatasetEpisodeSource> DatasetEpisodeSource::Open(const std::vector<fs::path>& paths,
                                                          const EpisodeSourceOptions& options) {
  if (paths.empty()) {
    return InvalidArgumentError("no dataset files given (name a robomimic HDF5 file written by `demogen collect` or "
                                "`demogen label`, or the folder holding them)");
  }
  DatasetEpisodeSource source;
  source.camera_ = options.camera;
  const std::set<std::string> keep(options.tasks.begin(), options.tasks.end());
  size_t seen = 0;
  std::set<std::string> seen_tasks;
  std::vector<std::string> opened;  // the files read, for an error that finds nothing
  int64_t action_dim = 0;           // the action width of the first demo, and where it is
  std::string action_where;
  for (const fs::path& given : paths) {
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<fs::path> files, ExpandPath(given));
    for (const fs::path& file : files) {
      opened.push_back(file.string());
      auto reader = DatasetReader::Open(file);
      if (!reader.ok()) return AsBadEpisode(reader.status());
      auto shared = std::make_shared<const DatasetReader>(std::move(*reader));
      const size_t file_index = source.files_.size();
      source.files_.push_back(shared);
      auto camera = CameraOfEnvArgs(shared->env_args(), options.camera);
      if (!camera.ok()) return AsBadEpisode(camera.status().WithPrefix(file.string()));
      source.cameras_.push_back(*camera);
      const auto labelled = shared->attributes().find(std::string(kAttrLabelledStates));
      const bool placeholder_states = labelled != shared->attributes().end() && labelled->second == "none";
      // index the demos from their attributes, each validated whole (keys, shapes, types,
      // finite values, lengths); frames are read later, one demo at a time
      std::string file_state_demo;  // the first demo of this file, whose state width the others share
      int64_t file_state_dim = 0;
      for (const std::string& demo : shared->demos()) {
        auto summary = shared->Summary(demo);
        if (!summary.ok()) return AsBadEpisode(summary.status());
        ++seen;
        seen_tasks.insert(summary->task.name);
        if (!keep.empty() && keep.count(summary->task.name) == 0) continue;
        DEMOGEN_RETURN_IF_ERROR(AsBadEpisode(shared->ValidateDemo(demo)));
        // one action space across every file; one state layout within a file (labelled and
        // expert datasets may differ: a labeler gives the states it can see)
        if (action_dim == 0) {
          action_dim = summary->action_dim;
          action_where = file.string() + ": " + demo;
        } else if (summary->action_dim != action_dim) {
          return InvalidArgumentError(file.string() + ": " + demo + ": 'actions' has " +
                                      std::to_string(summary->action_dim) + " columns but " + action_where + " has " +
                                      std::to_string(action_dim) +
                                      " (datasets of different robots or action spaces cannot be mixed)");
        }
        if (!placeholder_states) {
          if (file_state_demo.empty()) {
            file_state_demo = demo;
            file_state_dim = summary->state_dim;
          } else if (summary->state_dim != file_state_dim) {
            return InvalidArgumentError(file.string() + ": " + demo + ": 'obs/state' has " +
                                        std::to_string(summary->state_dim) + " columns but " + file_state_demo +
                                        " has " + std::to_string(file_state_dim) + " (fix: re-create the dataset)");
          }
        }
        Entry entry;
        entry.file = file_index;
        entry.demo = demo;
        entry.info.task = summary->task;
        entry.info.seed = summary->seed;
        entry.info.provenance = summary->provenance;
        entry.info.length = static_cast<size_t>(std::max<int64_t>(0, summary->num_samples));
        entry.info.has_actions = true;
        entry.info.has_states = !placeholder_states;
        if (std::find(summary->cameras.begin(), summary->cameras.end(), options.camera) != summary->cameras.end()) {
          auto shape = shared->Frames(demo, options.camera);
          if (!shape.ok()) return AsBadEpisode(shape.status());
          entry.info.has_video = true;
          entry.info.width = shape->width;
          entry.info.height = shape->height;
        }
        source.entries_.push_back(std::move(entry));
      }
    }
  }
  if (source.entries_.empty()) {
    std::string tasks;
    for (const auto& t : seen_tasks) tasks += (tasks.empty() ? "" : ", ") + t;
    std::string files;
    for (size_t i = 0; i < opened.size() && i < 8; ++i) files += (i ? ", " : "") + opened[i];
    if (opened.size() > 8) files += ", ... (" + std::to_string(opened.size()) + " files)";
    return InvalidArgumentError("no episodes to read: " + files + " hold " + std::to_string(seen) + " demos" +
                                (keep.empty() ? std::string() : " and none of the selected tasks (they hold: " +
                                                                    (tasks.empty() ? std::string("none") : tasks) + ")"));
  }
  return source;
}

std::string DatasetEpisodeSource::Describe(size_t index) const {
  if (index >= entries_.size()) return "episode " + std::to_string(index);
  return files_[entries_[index].file]->path().string() + ": " + entries_[index].demo;
}

std::vector<fs::path> DatasetEpisodeSource::files() const {
  std::vector<fs::path> out;
  for (const auto& f : files_) out.push_back(f->path());
  return out;
}

Expected<EpisodeInfo> DatasetEpisodeSource::Info(size_t index) const {
  if (index >= entries_.size()) {
    return OutOfRangeError("episode " + std::to_string(index) + " of " + std::to_string(entries_.size()));
  }
  return entries_[index].info;
}

Expected<Episode> DatasetEpisodeSource::Read(size_t index, bool with_video) const {
  if (index >= entries_.size()) {
    return OutOfRangeError("episode " + std::to_string(index) + " of " + std::to_string(entries_.size()));
  }
  const Entry& entry = entries_[index];
  const DatasetReader& reader = *files_[entry.file];
  // the reader validates keys, lengths and actions before it reads
  auto read = reader.ReadEpisode(entry.demo);
  if (!read.ok()) return AsBadEpisode(read.status());
  Episode episode = std::move(*read);
  const std::string where = Describe(index);
  // a dataset labelled without states holds a zero placeholder column: a learner sees no states
  if (!entry.info.has_states) episode.states.clear();
  if (entry.info.has_states && episode.states.size() != episode.actions.size()) {
    return InvalidArgumentError(where + ": 'obs/state' has " + std::to_string(episode.states.size()) +
                                " rows but 'actions' has " + std::to_string(episode.actions.size()));
  }
  for (size_t t = 0; t < episode.states.size(); ++t) {
    for (size_t i = 0; i < episode.states[t].size(); ++i) {
      if (!std::isfinite(episode.states[t][i])) {
        return InvalidArgumentError(where + ": 'obs/state' row " + std::to_string(t) + " column " + std::to_string(i) +
                                    " is " + (std::isnan(episode.states[t][i]) ? "NaN" : "infinite") +
                                    " (fix: re-create the dataset, or leave the file out)");
      }
    }
  }
  // the camera of the frames is metadata: a learner gets it with or without them
  if (entry.info.has_video) episode.video.camera = cameras_[entry.file];
  if (with_video && entry.info.has_video) {
    auto shape = reader.Frames(entry.demo, camera_);
    if (!shape.ok()) return AsBadEpisode(shape.status());
    if (shape->frames != static_cast<int64_t>(episode.actions.size())) {
      return InvalidArgumentError(where + ": 'obs/" + ImageKey(camera_) + "' has " + std::to_string(shape->frames) +
                                  " frames but 'actions' has " + std::to_string(episode.actions.size()) + " rows");
    }
    episode.video.frames.reserve(static_cast<size_t>(shape->frames));
    for (int64_t t = 0; t < shape->frames; ++t) {
      auto frame = reader.ReadFrame(entry.demo, camera_, t);
      if (!frame.ok()) return AsBadEpisode(frame.status());
      episode.video.frames.push_back(std::move(*frame));
    }
  }
  return episode;
}

Status DatasetEpisodeSource::ValidateAll() const {
  for (const Entry& entry : entries_) {
    DEMOGEN_RETURN_IF_ERROR(AsBadEpisode(files_[entry.file]->ValidateDemo(entry.demo)));
  }
  return OkStatus();
}

DatasetEpisodeSource DatasetEpisodeSource::Subset(const std::vector<size_t>& indices) const {
  DatasetEpisodeSource out;
  out.files_ = files_;
  out.cameras_ = cameras_;
  out.camera_ = camera_;
  for (size_t i : indices) {
    if (i < entries_.size()) out.entries_.push_back(entries_[i]);
  }
  return out;
}

Expected<EpisodeSplit> SplitValidation(const DatasetEpisodeSource& source, int per_task,
                                       const std::vector<std::string>& excluded_tasks) {
  if (per_task < 0) return InvalidArgumentError("validation episodes per task must be >= 0, not " + std::to_string(per_task));
  const std::set<std::string> excluded(excluded_tasks.begin(), excluded_tasks.end());
  // the expert episodes of each task, in source order
  std::vector<std::string> order;
  std::map<std::string, std::vector<size_t>> expert;
  for (size_t i = 0; i < source.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
    if (info.provenance != "expert" || excluded.count(info.task.name)) continue;
    if (!expert.count(info.task.name)) order.push_back(info.task.name);
    expert[info.task.name].push_back(i);
  }
  std::set<size_t> held_out;
  EpisodeSplit split;
  for (const std::string& task : order) {
    const auto& episodes = expert[task];
    const size_t k = std::min(static_cast<size_t>(per_task), episodes.size() - 1);
    if (k == 0) continue;
    held_out.insert(episodes.end() - static_cast<long>(k), episodes.end());
    split.validation_tasks.push_back(task);
  }
  std::vector<size_t> train, validation;
  for (size_t i = 0; i < source.size(); ++i) (held_out.count(i) ? validation : train).push_back(i);
  split.train = source.Subset(train);
  split.validation = source.Subset(validation);
  return split;
}

Expected<EpisodeSplit> SplitHeldOutTasks(const DatasetEpisodeSource& source, const std::vector<std::string>& tasks,
                                         const std::vector<std::string>& excluded_tasks) {
  const std::set<std::string> excluded(excluded_tasks.begin(), excluded_tasks.end());
  const std::set<std::string> held(tasks.begin(), tasks.end());
  for (const std::string& task : tasks) {
    if (excluded.count(task)) {
      return InvalidArgumentError("validation task '" + task + "' is evaluated zero-shot; hold out a few-shot task instead");
    }
  }
  std::vector<size_t> train, validation;
  std::set<std::string> seen;
  for (size_t i = 0; i < source.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(EpisodeInfo info, source.Info(i));
    if (!held.count(info.task.name)) {
      train.push_back(i);
    } else if (info.provenance == "expert") {
      validation.push_back(i);
      seen.insert(info.task.name);
    }
  }
  EpisodeSplit split;
  for (const std::string& task : tasks) {
    if (!seen.count(task)) {
      return InvalidArgumentError("validation task '" + task + "' has no expert episode in the datasets; hold out a task "
                                  "they hold expert demonstrations of");
    }
    if (std::find(split.validation_tasks.begin(), split.validation_tasks.end(), task) == split.validation_tasks.end()) {
      split.validation_tasks.push_back(task);
    }
  }
  if (train.empty()) return InvalidArgumentError("holding out every task leaves no episode to train on");
  split.train = source.Subset(train);
  split.validation = source.Subset(validation);
  return split;
}

}  // namespace demogen::core::data
