// policy-common: frames to channels-first RGB planes of the network's size (OpenCV).
#include "demogen/policy_common/frames.h"

#include <opencv2/imgproc.hpp>

namespace demogen::policy_common {

Status ResizeToPlanes(const Image& frame, int side, uint8_t* out, const std::string& what) {
  const int c = frame.channels;
  if (c != 1 && c != 3 && c != 4) {
    return InvalidArgumentError(what + " has " + std::to_string(c) + " channels; expected 3 (RGB), 4 (RGBA) or 1 (grey)");
  }
  if (frame.width <= 0 || frame.height <= 0 ||
      frame.pixels.size() != static_cast<size_t>(frame.width) * static_cast<size_t>(frame.height) * static_cast<size_t>(c)) {
    return InvalidArgumentError(what + " is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) + "x" +
                                std::to_string(c) + " but holds " + std::to_string(frame.pixels.size()) + " bytes");
  }
  // to interleaved RGB at the network's size
  cv::Mat in(frame.height, frame.width, CV_8UC(c), const_cast<uint8_t*>(frame.pixels.data()));
  cv::Mat rgb;
  if (c == 1) {
    cv::cvtColor(in, rgb, cv::COLOR_GRAY2RGB);
  } else if (c == 4) {
    cv::cvtColor(in, rgb, cv::COLOR_RGBA2RGB);
  } else {
    rgb = in;
  }
  cv::Mat sized;
  if (rgb.cols == side && rgb.rows == side) {
    sized = rgb;
  } else {
    const bool shrink = rgb.cols >= side && rgb.rows >= side;
    cv::resize(rgb, sized, cv::Size(side, side), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  // interleaved -> planes
  const size_t plane = static_cast<size_t>(side) * static_cast<size_t>(side);
  for (int y = 0; y < side; ++y) {
    const uint8_t* row = sized.ptr<uint8_t>(y);
    for (int x = 0; x < side; ++x) {
      const size_t at = static_cast<size_t>(y) * side + x;
      out[at] = row[3 * x];
      out[plane + at] = row[3 * x + 1];
      out[2 * plane + at] = row[3 * x + 2];
    }
  }
  return OkStatus();
}

}  // namespace demogen::policy_common
