// The scripted experts on the Bullet backend, loaded through the host's plugin loader: the
// reduced CI check for the second backend (5 seeded episodes per task, at least 4 must
// succeed; Bullet's experts reach 92-100% per task over 50 episodes).
#include <memory>

#include <gtest/gtest.h>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"

namespace demogen::core::tasks {
namespace {

TEST(ExpertBulletTest, EveryExpertSucceedsOnFourOfFiveSeeds) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(DEMOGEN_PLUGIN_DIR "/libsimulator-bullet.so");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ASSERT_FALSE(loaded->empty());
  auto sim = CreatePlugin<Simulator>(registry, *loaded->front(), Config(), std::make_shared<PluginHost>("bullet", "", ""));
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  auto suite = TaskSuite::Load(DEMOGEN_SOURCE_DIR "/configs/tasks");
  ASSERT_TRUE(suite.ok()) << suite.status().ToString();
  auto names = suite->ResolveSet("all");
  ASSERT_TRUE(names.ok());
  ASSERT_EQ(names->size(), 22u);
  for (const auto& name : *names) {
    auto env = TaskEnv::Create(**sim, **suite->Find(name));
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    auto run = RunExpert(*env, 5, /*first_seed=*/100, /*epsilon=*/0, /*stop_at_success=*/true);
    ASSERT_TRUE(run.ok()) << name << ": " << run.status().ToString();
    EXPECT_GE(run->successes, 4) << name << ": " << run->successes << "/5 expert successes on Bullet";
  }
}

}  // namespace
}  // namespace demogen::core::tasks
