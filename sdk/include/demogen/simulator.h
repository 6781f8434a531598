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
///
/// Contract (what the host relies on; the conformance kit checks what it can):
/// - States: created -> Build (built) -> Reset (running) -> Step/Read/Render/SaveState ...
///   Build again replaces the world (back to built); Reset again starts a new episode.
///   Step before the first Reset is FAILED_PRECONDITION (the kit checks it), and Reset before
///   Build; Read, Render and SaveState before it return an error, never crash.
/// - Errors are returned, never thrown (the host catches an escaping exception and reports it
///   as INTERNAL naming the plugin and the method, but that is a bug). INVALID_ARGUMENT for
///   input wrong in itself (the CLI exits 2: bad usage), FAILED_PRECONDITION for a call the
///   object's state does not allow (also exit 2), anything else exits 1 (a failure while
///   running). Every message names what was wrong and, where there is one, the fix.
/// - Every task of the suite is a Scene in the vocabulary of demogen/scene.h; a simulator
///   builds any scene in it, not only the 22 shipped ones (a user's task file is a new
///   scene). A scene that uses what the backend cannot simulate is INVALID_ARGUMENT naming the
///   body, joint or geom.
/// - Determinism: the same Build, Reset(layout) and Step sequence gives bit-identical Readouts
///   in one process and across processes (the host seeds everything through the layout; a
///   backend has no random state of its own). Declare DEMOGEN_PLUGIN_FLAG_DETERMINISTIC.
/// - Readout: world positions in metres, the frame of demogen/scene.h (z up); the gripper's
///   openness in [0, 1]; joints in the scene's units (metres or radians) keyed by joint name;
///   sites keyed by site name. The host computes the 39-D observation and success from it.
/// - Threading: one instance per thread; a plugin that can run several instances in one
///   process at once declares DEMOGEN_PLUGIN_FLAG_THREAD_SAFE.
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

  /// Renders the scene from a free camera (camera.width x camera.height RGB, row 0 at the
  /// top); goal-marker sites are drawn. A size the backend cannot render, or no renderer, is
  /// an error naming the reason, not a crash.
  virtual Expected<Image> Render(const Camera& camera) = 0;

  /// Snapshots and restores the complete state (positions, velocities, controls, mocap):
  /// Step after RestoreState(SaveState()) continues exactly as it would have. RestoreState
  /// refuses a state saved by another backend (SimState::backend).
  virtual Expected<SimState> SaveState() const = 0;
  virtual Status RestoreState(const SimState& state) = 0;

 protected:
  Simulator() = default;
};

}  // namespace v1
}  // namespace demogen
