// hand_drive.h: how the floating hand follows the mocap target (a MuJoCo weld emulation).
#pragma once

#include <array>

namespace demogen::bullet {

/// Parameters of the hand drive, per unit gripper mass.
struct HandDriveParams {
  double stiffness = 900;   // hand-to-target spring (1/s^2)
  double damping = 54;      // hand velocity damping (1/s)
  double arm_ratio = 8;     // virtual arm mass / gripper mass
  double arm_stiffness = 225;  // hand-to-arm spring (1/s^2)
  double arm_damping = 250;    // arm velocity damping (1/s)
};

/// MuJoCo drives the hand through a weld to a mocap body, and the weld drags the unactuated,
/// damped Sawyer arm with it: the hand starts fast and then creeps, so a single spring
/// cannot match both the first steps and the lag on a long move (spec §3.3). This model
/// couples the hand to the target with a damped spring and to a virtual, viscously damped
/// arm mass with a second spring. It only computes accelerations; the caller turns them into
/// forces on the real hand body. Copyable.
class HandDrive {
 public:
  using Vec = std::array<double, 3>;

  HandDrive() = default;
  explicit HandDrive(const HandDriveParams& params) : params_(params) {}

  /// Puts the virtual arm at rest at the hand.
  void Reset(const Vec& hand) {
    arm_ = hand;
    arm_velocity_ = {0, 0, 0};
  }

  /// The acceleration to give the hand at `hand` moving with `velocity` toward `target`.
  Vec HandAcceleration(const Vec& target, const Vec& hand, const Vec& velocity) const {
    Vec a;
    for (int i = 0; i < 3; ++i) {
      a[i] = params_.stiffness * (target[i] - hand[i]) - params_.damping * velocity[i] +
             params_.arm_stiffness * (arm_[i] - hand[i]);
    }
    return a;
  }

  /// Advances the virtual arm by `dt` (semi-implicit Euler) given the hand position.
  void AdvanceArm(const Vec& hand, double dt) {
    for (int i = 0; i < 3; ++i) {
      double accel = (params_.arm_stiffness * (hand[i] - arm_[i]) -
                      params_.arm_damping * arm_velocity_[i]) /
                     params_.arm_ratio;
      arm_velocity_[i] += accel * dt;
      arm_[i] += arm_velocity_[i] * dt;
    }
  }

  const Vec& arm() const { return arm_; }
  const Vec& arm_velocity() const { return arm_velocity_; }
  void set_arm(const Vec& position, const Vec& velocity) {
    arm_ = position;
    arm_velocity_ = velocity;
  }

 private:
  HandDriveParams params_;
  Vec arm_{0, 0, 0};
  Vec arm_velocity_{0, 0, 0};
};

}  // namespace demogen::bullet
