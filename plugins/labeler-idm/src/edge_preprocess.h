// labeler-idm: the input preprocessing of the authors' code, on OpenCV.
//
// Every frame becomes a square edge map: grayscale, Canny edges at the frame's own resolution,
// then resized (area averaging) to image_size x image_size. Training adds salt-and-pepper
// noise to the resized map (InjectNoise) at batch time, so a cached clean map gets fresh noise
// in every epoch; labelling uses the clean map. Edges bridge the look of generated and
// rendered frames, noise the sharpness of their edges.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::labeler_idm {

/// How frames become edge maps.
struct EdgeSettings {
  int image_size = 64;
  double canny_low = 50;
  double canny_high = 150;
  bool canny = true;  // false: the grayscale image itself, area-averaged ("gray" preprocessing)
};

/// OK when the video has frames, all of one size with 1, 3 (RGB) or 4 (RGBA) channels and
/// pixel buffers of that size; InvalidArgument naming the first bad frame otherwise.
Status CheckVideo(const Video& video);

/// The edge map of `frame` (a frame CheckVideo accepted), image_size^2 bytes, rows top-first
/// (with canny = false its grayscale image instead).
void EdgeMap(const Image& frame, const EdgeSettings& settings, uint8_t* out);

/// The edge maps of all frames of `video`, concatenated (frames * image_size^2 bytes).
std::vector<uint8_t> EdgeMaps(const Video& video, const EdgeSettings& settings);

/// Sets round(amount * pixels) random pixels of `map` to 0 or 255 (salt and pepper).
void InjectNoise(uint8_t* map, size_t pixels, double amount, std::mt19937_64& rng);

}  // namespace demogen::labeler_idm
