// demogen/core/data/frames_file.h: writes and reads a frames-only HDF5 file of generated
// demonstrations (the video a generator produced, and nothing a learner could take actions
// from).
//
// A generated demonstration reaches learners only as video; its actions are the dynamics
// labeler's job. This file format therefore has no `actions`, `obs/state`, `rewards` or
// success data at all, only frames, the pose video and the indices of the sampled clip:
//
//   frames.hdf5   attrs: provenance ("generated+generator-render"), content = "frames", complete
//   └── data/demo_N/{frames (N, H, W, 3) uint8, pose_frames (N, H, W, 3) uint8, sampled_frames (K,) int64}
//
// Like DatasetWriter, it writes `<path>.partial` and only Commit() renames it to `path`: a run
// that dies, or a writer destroyed without Commit(), never leaves a file at `path` that looks
// whole. The full layout is in docs/datasets.md.
//
//   DEMOGEN_ASSIGN_OR_RETURN(auto writer, FramesWriter::Create("frames.hdf5", {.provenance = "generated+gen"}));
//   DEMOGEN_ASSIGN_OR_RETURN(std::string demo, writer.WriteDemo(info, demo.video, demo.pose_video));
//   DEMOGEN_RETURN_IF_ERROR(writer.Commit());
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::data {

/// What a frames file as a whole records.
struct FramesInfo {
  /// Where the frames come from ("generated+generator-render"): the root attribute
  /// `provenance`, and the default of every demo's own.
  std::string provenance;
  /// Free string attributes of the root group (sentence, task, config hash, ...).
  std::map<std::string, std::string> attributes;
  /// Deflate level of the frame datasets, 0 (none) to 9; the shuffle filter goes with it.
  int compression_level = 4;
  /// Keep `<path>.partial` when the writer is destroyed without Commit() (for debugging).
  bool keep_partial_on_abort = false;
};

/// What one demo records besides its frames.
struct FramesDemoInfo {
  TaskInfo task;           // name -> attr `task`, group -> `task_group`, instruction -> `instruction`
  uint64_t seed = 0;       // attr `seed`
  std::string provenance;  // attr `provenance`; empty: the file's
  /// Indices into the frames of the clip a video model would see (`sampled_frames`); empty:
  /// every frame is the clip.
  std::vector<int64_t> sampled_frames;
};

/// Writes one frames file. Move-only; not thread-safe (one writer per thread).
class FramesWriter {
 public:
  /// Creates `<path>.partial` (replacing a stale one) with the root attributes and the `data`
  /// group. The parent folder must exist. A file already at `path` is left untouched until
  /// Commit() replaces it.
  static Expected<FramesWriter> Create(const std::filesystem::path& path, FramesInfo info);

  FramesWriter(FramesWriter&&) noexcept;
  FramesWriter& operator=(FramesWriter&&) noexcept;
  FramesWriter(const FramesWriter&) = delete;
  FramesWriter& operator=(const FramesWriter&) = delete;
  /// Without Commit(): closes and removes the partial file (unless keep_partial_on_abort).
  ~FramesWriter();

  /// Writes `demo_<num_demos()>`: `video` as `frames` (one deflated chunk per frame), the
  /// `fps` attribute from video.fps, `pose_video` as `pose_frames` when it is not empty (it
  /// must have as many frames, of the same size), and the sampled indices (each in range,
  /// increasing). The first demo fixes the frame size; later demos must match. Returns the
  /// demo's name. Nothing of a refused demo stays in the file.
  Expected<std::string> WriteDemo(const FramesDemoInfo& demo, const Video& video, const Video& pose_video = {});

  /// Writes `data.attrs['total']` (frames over all demos) and `complete` = 1, flushes, closes,
  /// syncs and renames the file to its final name. After Commit() the writer accepts nothing.
  Status Commit();

  int num_demos() const;
  /// Frames in the demos written so far.
  int64_t total_frames() const;
  /// The final path and the temporary one being written.
  const std::filesystem::path& path() const;
  std::filesystem::path partial_path() const;

 private:
  struct Impl;
  explicit FramesWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// One demo of a frames file, without its frames.
struct FramesDemoSummary {
  std::string name;  // "demo_3"
  int64_t num_frames = 0;
  int height = 0;
  int width = 0;
  int channels = 0;
  double fps = 0;
  bool has_pose_frames = false;
  std::vector<int64_t> sampled_frames;
  TaskInfo task;
  uint64_t seed = 0;
  std::string provenance;
};

/// Reads a frames file written by FramesWriter. Move-only; one reader per thread.
class FramesReader {
 public:
  /// Opens `path` read-only. Refuses a file without `complete` = 1 (a write that never
  /// committed), one whose root `content` is not "frames" (a robomimic dataset: open it with
  /// DatasetReader), and one without the `data` group.
  static Expected<FramesReader> Open(const std::filesystem::path& path);

  FramesReader(FramesReader&&) noexcept;
  FramesReader& operator=(FramesReader&&) noexcept;
  FramesReader(const FramesReader&) = delete;
  FramesReader& operator=(const FramesReader&) = delete;
  ~FramesReader();

  const std::filesystem::path& path() const;
  /// Demo names sorted by index: demo_0, demo_1, ..., demo_10.
  const std::vector<std::string>& demos() const;
  /// `data.attrs['total']`.
  int64_t total() const;
  /// Root string attributes (provenance, content, demogen_version, created and the free ones).
  const std::map<std::string, std::string>& attributes() const;

  /// A demo's attributes and shapes. DataLoss when the demo holds anything a learner could
  /// read actions or success from (`actions`, `obs`, `rewards`, `successes`, ...) or its
  /// datasets disagree in length.
  Expected<FramesDemoSummary> Summary(const std::string& demo) const;

  /// Frame `t` of a demo's `frames` (pose = false) or `pose_frames` (pose = true).
  Expected<Image> ReadFrame(const std::string& demo, int64_t t, bool pose = false) const;

 private:
  struct Impl;
  explicit FramesReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace demogen::core::data
