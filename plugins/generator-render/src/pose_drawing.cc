// generator-render: the pose video frame, the gripper alone on black, drawn in plain C++.
#include "pose_drawing.h"

#include <algorithm>
#include <cmath>

namespace demogen::generator_render {
namespace {

void Put(Image* image, int x, int y, const Rgb& colour) {
  uint8_t* px = image->pixels.data() + (static_cast<size_t>(y) * image->width + x) * image->channels;
  for (int c = 0; c < 3; ++c) px[c] = colour[c];
}

// the pixel rows and columns a shape of extent [lo, hi] may touch
void Span(double lo, double hi, int size, int* first, int* last) {
  *first = std::max(0, static_cast<int>(std::floor(lo)));
  *last = std::min(size - 1, static_cast<int>(std::ceil(hi)));
}

// the radius in pixels of a world radius at a depth, never under one pixel
double PixelRadius(const CameraModel& camera, double metres, double depth) {
  return std::max(1.0, metres * camera.PixelsPerMetre(depth));
}

}  // namespace

Image BlackImage(const CameraModel& camera) {
  Image image;
  image.width = camera.width();
  image.height = camera.height();
  image.channels = 3;
  image.pixels.assign(static_cast<size_t>(image.width) * image.height * 3, 0);
  return image;
}

void FillDisc(Image* image, double u, double v, double radius, const Rgb& colour) {
  FillStroke(image, u, v, u, v, radius, colour);
}

void FillStroke(Image* image, double u0, double v0, double u1, double v1, double radius, const Rgb& colour) {
  if (!(std::isfinite(u0) && std::isfinite(v0) && std::isfinite(u1) && std::isfinite(v1))) return;
  int x0, x1, y0, y1;
  Span(std::min(u0, u1) - radius, std::max(u0, u1) + radius, image->width, &x0, &x1);
  Span(std::min(v0, v1) - radius, std::max(v0, v1) + radius, image->height, &y0, &y1);
  const double du = u1 - u0, dv = v1 - v0;
  const double length2 = du * du + dv * dv;
  // each pixel centre against its nearest point on the segment
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      double t = length2 > 0 ? ((px - u0) * du + (py - v0) * dv) / length2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      const double ex = px - (u0 + t * du), ey = py - (v0 + t * dv);
      if (ex * ex + ey * ey <= radius * radius) Put(image, x, y, colour);
    }
  }
}

Image DrawGripperPose(const CameraModel& camera, const Vec3& hand, const Vec3& right_tip, const Vec3& left_tip,
                      const PoseStyle& style) {
  Image image = BlackImage(camera);
  const Projection h = camera.Project(hand);
  const Projection r = camera.Project(right_tip);
  const Projection l = camera.Project(left_tip);

  // the fingers first, each a stroke from the hand to its tip with a disc at the tip
  for (const auto& [tip, colour] : {std::pair{r, style.right_finger}, std::pair{l, style.left_finger}}) {
    if (!tip.in_front) continue;
    const double radius = PixelRadius(camera, style.finger_radius, tip.depth);
    if (h.in_front) FillStroke(&image, h.u, h.v, tip.u, tip.v, radius, colour);
    FillDisc(&image, tip.u, tip.v, radius, colour);
  }
  // the hand on top
  if (h.in_front) FillDisc(&image, h.u, h.v, PixelRadius(camera, style.hand_radius, h.depth), style.hand);
  return image;
}

}  // namespace demogen::generator_render
