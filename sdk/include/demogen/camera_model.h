// demogen/camera_model.h: the free camera of demogen::Camera as a pinhole model, for plugins that
// draw into frames (a pose video) or lift image points back to the world (a labeler).
//
// MuJoCo's convention: forward = (cos e cos a, cos e sin a, sin e) for azimuth a and
// elevation e, up = (-sin e cos a, -sin e sin a, cos e), right = forward x up; the eye is
// lookat - distance * forward; fovy is the vertical field of view and the horizontal one
// follows from the aspect ratio; image rows run top-first, as demogen::Image's do.
#pragma once

#include "demogen/export.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

/// Where a world point lands in the image.
struct Projection {
  double u = 0;        // column in pixels from the left edge (pixel i spans [i, i + 1))
  double v = 0;        // row in pixels from the top edge
  double depth = 0;    // distance along the view direction in metres
  bool in_front = false;  // depth > 0: the point is ahead of the camera
};

/// A free camera's view and image size. Copyable and movable.
class DEMOGEN_API CameraModel {
 public:
  explicit CameraModel(const Camera& camera);

  /// Projects a world point. A point behind the camera has in_front == false.
  Projection Project(const Vec3& world) const;

  /// The world point at image position (u, v) (Projection's pixel convention) and `depth` metres
  /// along the view direction: the inverse of Project for points in front of the camera.
  Vec3 Unproject(double u, double v, double depth) const;

  /// Image pixels per metre of a length seen face-on at `depth` (> 0).
  double PixelsPerMetre(double depth) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const Vec3& eye() const { return eye_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& right() const { return right_; }
  const Vec3& up() const { return up_; }

 private:
  int width_;
  int height_;
  double focal_;  // pixels per unit of (lateral / depth)
  Vec3 eye_, forward_, right_, up_;
};

}  // namespace v1
}  // namespace demogen
