// The free camera of demogen::Camera as a pinhole model.
#include "demogen/camera_model.h"

#include <cmath>

namespace demogen {
inline namespace v1 {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

CameraModel::CameraModel(const Camera& camera) : width_(camera.width), height_(camera.height) {
  // the view frame from azimuth and elevation, as mjv_updateCamera builds it
  const double a = camera.azimuth * kPi / 180.0;
  const double e = camera.elevation * kPi / 180.0;
  forward_ = {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
  up_ = {-std::sin(e) * std::cos(a), -std::sin(e) * std::sin(a), std::cos(e)};
  right_ = {std::sin(a), -std::cos(a), 0.0};  // forward x up
  for (int i = 0; i < 3; ++i) eye_[i] = camera.lookat[i] - camera.distance * forward_[i];

  // the vertical field of view spans the image height
  const double half = std::tan(camera.fovy * kPi / 360.0);
  focal_ = 0.5 * height_ / half;
}

Projection CameraModel::Project(const Vec3& world) const {
  const Vec3 d = {world[0] - eye_[0], world[1] - eye_[1], world[2] - eye_[2]};
  Projection p;
  p.depth = Dot(d, forward_);
  p.in_front = p.depth > 1e-9;
  if (!p.in_front) return p;
  // perspective divide, then image coordinates with rows top-first
  p.u = 0.5 * width_ + focal_ * Dot(d, right_) / p.depth;
  p.v = 0.5 * height_ - focal_ * Dot(d, up_) / p.depth;
  return p;
}

Vec3 CameraModel::Unproject(double u, double v, double depth) const {
  // the inverse perspective divide: lateral offsets along right and up at that depth
  const double x = (u - 0.5 * width_) / focal_ * depth;
  const double y = (0.5 * height_ - v) / focal_ * depth;
  Vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = eye_[i] + depth * forward_[i] + x * right_[i] + y * up_[i];
  return out;
}

double CameraModel::PixelsPerMetre(double depth) const { return focal_ / depth; }

}  // namespace v1
}  // namespace demogen
