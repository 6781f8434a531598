// labeler-idm: grayscale -> Canny -> resize, and the training noise.
#include "edge_preprocess.h"

#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace demogen::labeler_idm {

Status CheckVideo(const Video& video) {
  if (video.frames.empty()) return InvalidArgumentError("the video has no frames");
  const Image& first = video.frames.front();
  for (size_t i = 0; i < video.frames.size(); ++i) {
    const Image& f = video.frames[i];
    const std::string which = "frame " + std::to_string(i) + ": ";
    if (f.width <= 0 || f.height <= 0) return InvalidArgumentError(which + "empty image");
    if (f.channels != 1 && f.channels != 3 && f.channels != 4) {
      return InvalidArgumentError(which + std::to_string(f.channels) + " channels; 1, 3 (RGB) or 4 (RGBA) expected");
    }
    if (f.width != first.width || f.height != first.height || f.channels != first.channels) {
      return InvalidArgumentError(which + std::to_string(f.width) + "x" + std::to_string(f.height) + "x" +
                                  std::to_string(f.channels) + ", but frame 0 is " + std::to_string(first.width) + "x" +
                                  std::to_string(first.height) + "x" + std::to_string(first.channels));
    }
    if (f.pixels.size() != static_cast<size_t>(f.width) * f.height * f.channels) {
      return InvalidArgumentError(which + std::to_string(f.pixels.size()) + " bytes for a " + std::to_string(f.width) +
                                  "x" + std::to_string(f.height) + "x" + std::to_string(f.channels) + " image");
    }
  }
  return OkStatus();
}

void EdgeMap(const Image& frame, const EdgeSettings& settings, uint8_t* out) {
  // the frame as a grayscale matrix (a view when it already is one)
  cv::Mat source(frame.height, frame.width, CV_8UC(frame.channels), const_cast<uint8_t*>(frame.pixels.data()));
  cv::Mat gray;
  if (frame.channels == 3) {
    cv::cvtColor(source, gray, cv::COLOR_RGB2GRAY);
  } else if (frame.channels == 4) {
    cv::cvtColor(source, gray, cv::COLOR_RGBA2GRAY);
  } else {
    gray = source;
  }
  // edges at the frame's resolution, then area-averaged to the network's input size
  cv::Mat edges;
  if (settings.canny) {
    cv::Canny(gray, edges, settings.canny_low, settings.canny_high);
  } else {
    edges = gray;
  }
  cv::Mat resized(settings.image_size, settings.image_size, CV_8UC1, out);
  if (edges.cols == settings.image_size && edges.rows == settings.image_size) {
    edges.copyTo(resized);
  } else {
    cv::resize(edges, resized, resized.size(), 0, 0, cv::INTER_AREA);
  }
}

std::vector<uint8_t> EdgeMaps(const Video& video, const EdgeSettings& settings) {
  const size_t area = static_cast<size_t>(settings.image_size) * settings.image_size;
  std::vector<uint8_t> maps(video.frames.size() * area);
  for (size_t i = 0; i < video.frames.size(); ++i) EdgeMap(video.frames[i], settings, maps.data() + i * area);
  return maps;
}

void InjectNoise(uint8_t* map, size_t pixels, double amount, std::mt19937_64& rng) {
  const auto count = static_cast<size_t>(std::llround(amount * static_cast<double>(pixels)));
  std::uniform_int_distribution<size_t> where(0, pixels - 1);
  for (size_t i = 0; i < count; ++i) {
    const size_t p = where(rng);
    map[p] = (rng() & 1u) ? 255 : 0;
  }
}

}  // namespace demogen::labeler_idm
