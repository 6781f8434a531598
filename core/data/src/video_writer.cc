// VideoWriter and ReadVideo: mp4 through OpenCV's FFmpeg backend.
#include "demogen/core/data/video_writer.h"

#include <system_error>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace demogen::core::data {

namespace {

// "<stem>.partial<ext>" beside `path`, keeping the extension FFmpeg picks the container from
std::filesystem::path PartialPath(const std::filesystem::path& path) {
  std::filesystem::path name = path.stem();
  name += ".partial";
  name += path.extension();
  return path.parent_path() / name;
}

void RemoveQuietly(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

}  // namespace

struct VideoWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path partial;
  int width = 0;
  int height = 0;
  // encoded size: even, as yuv420p needs
  int encoded_width = 0;
  int encoded_height = 0;
  std::string codec;
  cv::VideoWriter writer;
  cv::Mat bgr;
  cv::Mat padded;
  int frames = 0;
  bool closed = false;

  void Abort() {
    if (closed) return;
    if (writer.isOpened()) writer.release();
    RemoveQuietly(partial);
    closed = true;
  }
};

VideoWriter::VideoWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept {
  if (this != &other) {
    if (impl_) impl_->Abort();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
VideoWriter::~VideoWriter() {
  if (impl_) impl_->Abort();
}

Expected<VideoWriter> VideoWriter::Create(const std::filesystem::path& path, int width, int height,
                                          VideoOptions options) {
  // arguments first
  if (path.extension().empty()) {
    return InvalidArgumentError(path.string() + ": a video path needs an extension (.mp4) to pick the container");
  }
  std::error_code ec;
  std::filesystem::path parent = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  if (!std::filesystem::is_directory(parent, ec)) {
    return NotFoundError(path.string() + ": folder " + parent.string() + " does not exist");
  }
  if (width <= 0 || height <= 0) {
    return InvalidArgumentError(path.string() + ": frame size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is not positive");
  }
  if (!(options.fps > 0)) return InvalidArgumentError(path.string() + ": fps must be positive");
  if (options.codecs.empty()) return InvalidArgumentError(path.string() + ": no codec to try");

  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->partial = PartialPath(path);
  impl->width = width;
  impl->height = height;
  impl->encoded_width = width + (width & 1);
  impl->encoded_height = height + (height & 1);
  // the first codec the FFmpeg build can open wins
  std::string tried;
  for (const auto& fourcc : options.codecs) {
    if (fourcc.size() != 4) return InvalidArgumentError(path.string() + ": codec '" + fourcc + "' is not a FourCC");
    int code = cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
    bool opened = false;
    try {
      opened = impl->writer.open(impl->partial.string(), cv::CAP_FFMPEG, code, options.fps,
                                 cv::Size(impl->encoded_width, impl->encoded_height), true);
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (opened) {
      impl->codec = fourcc;
      break;
    }
    impl->writer.release();
    RemoveQuietly(impl->partial);
    tried += (tried.empty() ? "" : ", ") + fourcc;
  }
  if (impl->codec.empty()) {
    return UnavailableError(path.string() + ": OpenCV's FFmpeg backend could open none of the codecs " + tried +
                            " for " + std::to_string(width) + "x" + std::to_string(height) +
                            " (is libopencv-videoio built with FFmpeg?)");
  }
  return VideoWriter(std::move(impl));
}

Status VideoWriter::Write(const Image& frame) {
  if (!impl_ || impl_->closed) return FailedPreconditionError("VideoWriter::Write() after Close()");
  Impl& m = *impl_;
  const std::string where = m.path.string() + ": frame " + std::to_string(m.frames);
  if (frame.width != m.width || frame.height != m.height) {
    return InvalidArgumentError(where + " is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                " but the video is " + std::to_string(m.width) + "x" + std::to_string(m.height));
  }
  if (frame.pixels.size() != size_t(frame.width) * frame.height * frame.channels) {
    return InvalidArgumentError(where + " holds " + std::to_string(frame.pixels.size()) + " bytes for " +
                                std::to_string(frame.width) + "x" + std::to_string(frame.height) + "x" +
                                std::to_string(frame.channels));
  }
  // RGB (or gray, RGBA) to OpenCV's BGR
  int type = frame.channels == 1 ? CV_8UC1 : frame.channels == 3 ? CV_8UC3 : frame.channels == 4 ? CV_8UC4 : -1;
  if (type < 0) return InvalidArgumentError(where + " has " + std::to_string(frame.channels) + " channels (1, 3 or 4)");
  cv::Mat src(frame.height, frame.width, type, const_cast<uint8_t*>(frame.pixels.data()));
  int code = frame.channels == 1 ? cv::COLOR_GRAY2BGR : frame.channels == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGR;
  cv::cvtColor(src, m.bgr, code);
  // odd sizes: repeat the last column or row rather than let the encoder crop it
  if (m.encoded_width != m.width || m.encoded_height != m.height) {
    cv::copyMakeBorder(m.bgr, m.padded, 0, m.encoded_height - m.height, 0, m.encoded_width - m.width,
                       cv::BORDER_REPLICATE);
    m.writer.write(m.padded);
  } else {
    m.writer.write(m.bgr);
  }
  ++m.frames;
  return OkStatus();
}

Status VideoWriter::Close() {
  if (!impl_ || impl_->closed) return FailedPreconditionError("VideoWriter::Close() called twice");
  Impl& m = *impl_;
  if (m.frames == 0) {
    m.Abort();
    return FailedPreconditionError(m.path.string() + ": no frame was written; no video made");
  }
  // releasing finishes the container; the rename then publishes it
  m.writer.release();
  m.closed = true;
  std::error_code ec;
  if (!std::filesystem::exists(m.partial, ec) || std::filesystem::file_size(m.partial, ec) == 0) {
    RemoveQuietly(m.partial);
    return InternalError(m.path.string() + ": the encoder produced no file (codec " + m.codec + ")");
  }
  std::filesystem::rename(m.partial, m.path, ec);
  if (ec) {
    RemoveQuietly(m.partial);
    return InternalError("cannot rename " + m.partial.string() + " to " + m.path.string() + ": " + ec.message());
  }
  return OkStatus();
}

const std::string& VideoWriter::codec() const {
  static const std::string none;
  return impl_ ? impl_->codec : none;
}
int VideoWriter::frames_written() const { return impl_ ? impl_->frames : 0; }
const std::filesystem::path& VideoWriter::path() const {
  static const std::filesystem::path none;
  return impl_ ? impl_->path : none;
}

Expected<std::string> WriteVideo(const std::filesystem::path& path, const Video& video, VideoOptions options) {
  if (video.frames.empty()) return InvalidArgumentError(path.string() + ": the video has no frames");
  if (video.fps > 0) options.fps = video.fps;
  const Image& first = video.frames.front();
  DEMOGEN_ASSIGN_OR_RETURN(VideoWriter writer, VideoWriter::Create(path, first.width, first.height, options));
  for (const auto& frame : video.frames) DEMOGEN_RETURN_IF_ERROR(writer.Write(frame));
  DEMOGEN_RETURN_IF_ERROR(writer.Close());
  return writer.codec();
}

Expected<Video> ReadVideo(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError(path.string() + ": no such file");
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) return UnavailableError(path.string() + ": OpenCV's FFmpeg backend cannot open it");
  Video video;
  video.fps = capture.get(cv::CAP_PROP_FPS);
  // decode every frame, BGR to RGB
  cv::Mat bgr, rgb;
  while (capture.read(bgr)) {
    if (bgr.empty()) break;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    Image image;
    image.width = rgb.cols;
    image.height = rgb.rows;
    image.channels = 3;
    image.pixels.resize(static_cast<size_t>(rgb.cols) * rgb.rows * 3);
    for (int y = 0; y < rgb.rows; ++y) {
      const uint8_t* row = rgb.ptr<uint8_t>(y);
      std::copy(row, row + static_cast<size_t>(rgb.cols) * 3, image.pixels.begin() + static_cast<size_t>(y) * rgb.cols * 3);
    }
    video.frames.push_back(std::move(image));
  }
  if (video.frames.empty()) return DataLossError(path.string() + ": no frame could be decoded");
  return video;
}

}  // namespace demogen::core::data
