// demogen/mujoco/state.h: the complete state of a MuJoCo scene as a demogen::SimState.
//
// Values: a header (format version, nq, nv, na, nu, nmocap, nbody, nsite), then time, qpos,
// qvel, act, qacc_warmstart, ctrl, mocap_pos, mocap_quat, and the model's body_pos and site_pos
// (which a Layout edits). Restoring and stepping reproduces the saved run bit for bit.
#pragma once

#include <mujoco/mujoco.h>

#include "demogen/scene.h"
#include "demogen/status.h"

namespace demogen::mujoco {

/// The backend name a MuJoCo SimState carries.
inline constexpr const char* kStateBackend = "mujoco";

/// Snapshots `d` (and the layout-edited parts of `m`).
SimState SaveMujocoState(const mjModel* m, const mjData* d);

/// Restores a snapshot into `m`/`d` (which must be of the same compiled scene) and recomputes
/// the derived quantities. InvalidArgument for another backend's state or another scene's.
Status RestoreMujocoState(const SimState& state, mjModel* m, mjData* d);

}  // namespace demogen::mujoco
