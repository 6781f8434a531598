// generator-render tests: the plugins loaded through the real host, and the task suite.
#pragma once

#include <memory>
#include <string>

#include "demogen/config.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"
#include "demogen/video_generator.h"

namespace demogen::generator_render::testing {

/// The shipped task suite, loaded once.
const core::tasks::TaskSuite& Suite();

/// A generator-render instance made through the host with `config_toml`; aborts the test
/// binary when the library cannot be loaded.
std::shared_ptr<VideoGenerator> MakeGenerator(const std::string& config_toml = "");

/// A simulator-mujoco instance made through the host.
std::shared_ptr<Simulator> MakeSimulator();

/// The index of joint `name` in Readout::joints for `scene` (-1 when absent).
int JointIndex(const Scene& scene, const std::string& name);

/// A request for `task` at `seed` with a built simulator and a small camera.
GenerateRequest RequestFor(const std::string& task, uint64_t seed, Simulator* sim, const MotionPlan& plan);

}  // namespace demogen::generator_render::testing
