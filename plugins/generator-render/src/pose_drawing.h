// generator-render: the pose video frame, the gripper alone on black, drawn in plain C++.
#pragma once

#include <array>
#include <cstdint>

#include "demogen/camera_model.h"
#include "demogen/types.h"

namespace demogen::generator_render {

using Rgb = std::array<uint8_t, 3>;

/// Sizes and colours of the drawn gripper. Copyable.
struct PoseStyle {
  double hand_radius = 0.018;   // metres, the disc at the hand origin
  double finger_radius = 0.008;  // metres, the finger strokes and tip discs
  Rgb hand = {255, 255, 255};
  Rgb right_finger = {255, 64, 64};
  Rgb left_finger = {64, 255, 64};
};

/// A black RGB image of the camera's size.
Image BlackImage(const CameraModel& camera);

/// Fills the pixels whose centres lie within `radius` pixels of (u, v).
void FillDisc(Image* image, double u, double v, double radius, const Rgb& colour);

/// Fills the pixels whose centres lie within `radius` pixels of the segment (u0, v0)-(u1, v1).
void FillStroke(Image* image, double u0, double v0, double u1, double v1, double radius, const Rgb& colour);

/// The gripper at one instant: a stroke from the hand to each fingertip and discs at the
/// hand and the tips, radii scaled by depth (at least one pixel), on a black frame of the
/// camera's size. Points behind the camera are left out.
Image DrawGripperPose(const CameraModel& camera, const Vec3& hand, const Vec3& right_tip, const Vec3& left_tip,
                      const PoseStyle& style);

}  // namespace demogen::generator_render
