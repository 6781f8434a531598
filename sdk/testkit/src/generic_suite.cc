// The generic conformance suite: what every plugin of every kind must satisfy.
#include <thread>

#include <gmock/gmock.h>

#include "demogen/dynamics_labeler.h"
#include "demogen/policy_learner.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/testkit/conformance.h"
#include "demogen/video_generator.h"

namespace demogen::testkit {
namespace {

using ::testing::HasSubstr;

class GenericConformance : public ::testing::TestWithParam<PluginTarget> {};

// creates and destroys the target as its kind's interface
Status CreateOnce(const PluginTarget& t) {
  const std::string& kind = t.info->kind;
  if (kind == Simulator::kKind) return Create<Simulator>(t).status();
  if (kind == PromptExpander::kKind) return Create<PromptExpander>(t).status();
  if (kind == VideoGenerator::kKind) return Create<VideoGenerator>(t).status();
  if (kind == DynamicsLabeler::kKind) return Create<DynamicsLabeler>(t).status();
  if (kind == PolicyLearner::kKind) return Create<PolicyLearner>(t).status();
  return InvalidArgumentError("unknown kind " + kind);
}

TEST_P(GenericConformance, DescriptorIsWellFormed) { EXPECT_TRUE(IsWellFormedDescriptor(*GetParam().info)); }

TEST_P(GenericConformance, CreatesAndDestroysRepeatedly) {
  for (int i = 0; i < 10; ++i) {
    Status s = CreateOnce(GetParam());
    ASSERT_TRUE(s.ok()) << "create #" << i << ": " << s.ToString();
  }
}

TEST_P(GenericConformance, HostRejectsUnknownConfigKey) {
  auto errors = HostValidationErrors(*GetParam().info, "demogen_conformance_no_such_key = 1\n");
  ASSERT_FALSE(errors.empty());
  EXPECT_THAT(errors.front(), HasSubstr("demogen_conformance_no_such_key: unknown key"));
}

TEST_P(GenericConformance, CreateRejectsUnknownConfigKeyWithStatus) {
  // bypassing the host's validation, the plugin itself must refuse the key without crashing
  Status s = CreateDirectly(GetParam(), "demogen_conformance_no_such_key = 1\n");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("demogen_conformance_no_such_key"));
}

TEST_P(GenericConformance, CreateRejectsWrongTypeWithStatus) {
  const auto& keys = GetParam().info->schema.keys();
  if (keys.empty()) GTEST_SKIP() << "the plugin has no config keys";
  const toml::table* entry = GetParam().info->schema.table().get_as<toml::table>(keys.front());
  std::string type = entry->get_as<std::string>("type")->get();
  // a value of a type the key does not take
  std::string wrong = type == "string" ? "42" : "\"not a " + type + "\"";
  Status s = CreateDirectly(GetParam(), keys.front() + " = " + wrong + "\n");
  EXPECT_FALSE(s.ok()) << keys.front() << " = " << wrong << " was accepted";
  auto errors = HostValidationErrors(*GetParam().info, keys.front() + " = " + wrong + "\n");
  EXPECT_FALSE(errors.empty());
}

TEST_P(GenericConformance, DestroysOnAnotherThread) {
  const auto& t = GetParam();
  auto host = std::make_shared<core::PluginHost>("plugin." + t.info->name, "", "");
  auto made = t.registry->CreateRaw(*t.info, t.config, *host);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  std::shared_ptr<void> object = std::move(*made);
  std::thread([o = std::move(object)]() mutable { o.reset(); }).join();
}

INSTANTIATE_TEST_SUITE_P(Plugins, GenericConformance, ::testing::ValuesIn(Targets()), TargetName());

}  // namespace
}  // namespace demogen::testkit
