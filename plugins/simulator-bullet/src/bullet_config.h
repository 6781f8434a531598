// bullet_config.h: the configuration of the Bullet simulator plugin.
#pragma once

#include <vector>

#include "demogen/config_struct.h"

namespace demogen::bullet {

/// Solver, contact and gripper-drive settings of the Bullet backend. The drive defaults are
/// calibrated against MuJoCo's measured mocap-weld lag (spec §3.3) and finger timing (§3.2).
/// Plain aggregate; copyable.
struct BulletConfig {
  int solver_iterations = 30;
  double solver_residual = 1e-9;
  double collision_margin = 0.001;
  double contact_erp = 0.2;
  double hand_mass = 1.0;
  double finger_mass = 0.1;
  double hand_frequency = 30.0;
  double hand_damping_ratio = 0.9;
  double arm_mass_ratio = 8.0;
  double arm_frequency = 15.0;
  double arm_damping = 250.0;
  std::vector<double> hand_rest_offset = {0.006, 0.0, -0.0057};
  double pad_stiffness = 2e5;
  double pad_damping = 1000;
  double finger_armature = 100.0;
  double finger_damping = 1000.0;
  int settle_steps = 50;
  bool history_free_steps = true;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(solver_iterations), "sequential-impulse solver iterations per substep",
             Range{1, 1000});
    a->Visit(DEMOGEN_NVP(solver_residual),
             "the solver stops iterating early once its squared residual falls below this "
             "(0: always run every iteration)",
             Range{0.0, 1.0});
    a->Visit(DEMOGEN_NVP(collision_margin),
             "collision margin of box and cylinder shapes in metres (Bullet's default 0.04 is "
             "too thick for the 6 mm finger pads)",
             Range{0.0, 0.04});
    a->Visit(DEMOGEN_NVP(contact_erp), "error reduction of contact penetration (split impulse)",
             Range{0.0, 1.0});
    a->Visit(DEMOGEN_NVP(hand_mass), "mass of the floating hand in kg", Range{1e-3, 100.0});
    a->Visit(DEMOGEN_NVP(finger_mass), "mass of each finger in kg", Range{1e-4, 10.0});
    a->Visit(DEMOGEN_NVP(hand_frequency),
             "natural frequency (rad/s) of the hand-to-mocap spring at the task suite's weld "
             "time constant of 0.03 s; scaled by 0.03 / gripper.weld_time_constant",
             Range{1.0, 1000.0});
    a->Visit(DEMOGEN_NVP(hand_damping_ratio), "damping ratio of the hand-to-mocap spring",
             Range{0.0, 10.0});
    a->Visit(DEMOGEN_NVP(arm_mass_ratio),
             "mass of the virtual arm the hand drags, as a multiple of the gripper mass",
             Range{1e-3, 1000.0});
    a->Visit(DEMOGEN_NVP(arm_frequency),
             "natural frequency (rad/s) of the hand-to-arm coupling per unit gripper mass",
             Range{0.0, 1000.0});
    a->Visit(DEMOGEN_NVP(arm_damping), "viscous damping of the virtual arm per unit gripper mass (1/s)",
             Range{0.0, 1e5});
    a->Visit(DEMOGEN_NVP(hand_rest_offset),
             "where the hand rests relative to a still mocap target (x, y, z in metres; MuJoCo: "
             "6 mm +x and 5.7 mm below)",
             Range{-0.1, 0.1});
    a->Visit(DEMOGEN_NVP(pad_stiffness),
             "contact stiffness of the finger pads and claws in N/m (0: rigid contacts); "
             "MuJoCo's pad contacts give about a millimetre under the full squeeze",
             Range{0.0, 1e9});
    a->Visit(DEMOGEN_NVP(pad_damping), "contact damping of the finger pads and claws in N s/m",
             Range{0.0, 1e9});
    a->Visit(DEMOGEN_NVP(finger_armature), "finger joint armature (kg), as MuJoCo's r_close/l_close",
             Range{0.0, 1e4});
    a->Visit(DEMOGEN_NVP(finger_damping), "finger joint damping (N s/m)", Range{0.0, 1e5});
    a->Visit(DEMOGEN_NVP(settle_steps),
             "control steps Reset runs with the mocap at layout.mocap and the gripper open",
             Range{0, 10000});
    a->Visit(DEMOGEN_NVP(history_free_steps),
             "drop contact caches (solver warm starts) at every control step instead of only at "
             "Reset, SaveState and RestoreState. Either way a restored state continues bit for "
             "bit like the original; with true a SaveState call also leaves the trajectory "
             "untouched, and the experts do better on plate-slide (88% vs 20%), at about half "
             "the speed");
  }
};

}  // namespace demogen::bullet
