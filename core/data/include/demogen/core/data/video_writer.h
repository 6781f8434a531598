// demogen/core/data/video_writer.h: mp4 videos for people to watch, through OpenCV's FFmpeg
// backend.
//
// H.264 is tried first ('avc1', 'H264', 'X264'); 'mp4v' (MPEG-4 part 2) is the fallback when
// the FFmpeg build has no H.264 encoder. The video is written under a temporary name in the same
// folder and renamed by Close(), so an interrupted run never leaves a truncated mp4 at `path`.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::data {

/// How a video is encoded.
struct VideoOptions {
  double fps = 20;
  /// FourCC codes tried in order; the first the encoder accepts is used.
  std::vector<std::string> codecs = {"avc1", "H264", "X264", "mp4v"};
};

/// Writes one mp4 file. Move-only.
class VideoWriter {
 public:
  /// Opens `<stem>.partial<ext>` beside `path` for frames of `width` x `height`. Fails when
  /// no codec of `options.codecs` can be opened. An odd width or height is padded to even
  /// (the last column or row repeated), as the encoders' yuv420p needs even sizes.
  static Expected<VideoWriter> Create(const std::filesystem::path& path, int width, int height,
                                      VideoOptions options = {});

  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  /// Without Close(): releases the encoder and removes the temporary file.
  ~VideoWriter();

  /// Appends a frame (RGB, gray or RGBA, rows top-first) of the writer's size.
  Status Write(const Image& frame);
  /// Finishes the file and renames it to `path`. Fails when no frame was written.
  Status Close();

  /// The FourCC in use ("avc1", ..., "mp4v").
  const std::string& codec() const;
  int frames_written() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  explicit VideoWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Writes a whole video (size from its first frame) and returns the codec used.
Expected<std::string> WriteVideo(const std::filesystem::path& path, const Video& video,
                                 VideoOptions options = {});
/// Decodes a video file into RGB frames (fps from the container).
Expected<Video> ReadVideo(const std::filesystem::path& path);

}  // namespace demogen::core::data
