// demogen/simulator.h: the Simulator kind, a physics backend for task scenes.
#pragma once

#include <cstdint>
#include <string_view>

#include "demogen/export.h"
#include "demogen/scene.h"
#include "demogen/status.h"

namespace demogen {
inline namespace v1 {

/// Simulates and renders a Scene. The host drives it: Build once per task, Reset per
/// episode, Step per control period. A single instance is used from one thread at a time.
class DEMOGEN_API Simulator {
 public:
  static constexpr std::string_view kKind = "simulator";
  static constexpr uint32_t kApiVersion = 1;  // bumped on any change to this class

  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;
  virtual ~Simulator();

  /// Builds the world of `scene`, replacing any previous one. InvalidArgument when the scene
  /// cannot be built (the message names the body or geom).
  virtual Status Build(const Scene& scene) = 0;

  /// Restores the built scene's initial state, applies `layout`, and places the mocap target
  /// and the hand at layout.mocap with the gripper open. FailedPrecondition before Build.
  virtual Status Reset(const Layout& layout) = 0;

  /// Sets the mocap target and gripper control, then runs scene.physics.substeps steps.
  /// FailedPrecondition before Reset; InvalidArgument for non-finite values.
  virtual Status Step(const Control& control) = 0;

  /// The current positions the host computes observations and success from.
  virtual Expected<Readout> Read() const = 0;

  /// Renders the scene from a free camera; goal-marker sites are drawn.
  virtual Expected<Image> Render(const Camera& camera) = 0;

  /// Snapshots and restores the complete state (positions, velocities, controls, mocap).
  virtual Expected<SimState> SaveState() const = 0;
  virtual Status RestoreState(const SimState& state) = 0;

 protected:
  Simulator() = default;
};

}  // namespace v1
}  // namespace demogen
