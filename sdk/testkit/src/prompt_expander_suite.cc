// The PromptExpander conformance suite: what can be checked offline of any expander.
//
// An expander is created and destroyed, refuses an empty instruction with a Status, survives
// a 100 KB instruction and an empty plan request, and (when it declares itself deterministic)
// expands the same instruction to the same prompt twice. Expanders that talk to a remote model
// may have no server in a conformance run: for the calls that would reach one, UNAVAILABLE is
// accepted as the answer of a network plugin without a network (the determinism check is then
// skipped). Whatever the answer, it must be a Status, never a crash or an escaped exception
// (the host turns an exception into INTERNAL "... threw an exception ...", which fails here).
#include <string>

#include <gmock/gmock.h>

#include "demogen/prompt_expander.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/testkit/conformance.h"

namespace demogen::testkit {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;

class PromptExpanderConformance : public ::testing::TestWithParam<PluginTarget> {
 protected:
  std::shared_ptr<PromptExpander> Make() {
    auto made = Create<PromptExpander>(GetParam());
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? *made : nullptr;
  }
  bool Deterministic() const { return (GetParam().info->flags & DEMOGEN_PLUGIN_FLAG_DETERMINISTIC) != 0; }
};

// a status that came from the plugin, not from an exception the host caught
void ExpectNotThrown(const Status& s, const char* call) {
  if (s.ok()) return;
  EXPECT_THAT(s.message(), Not(AnyOf(HasSubstr(" threw an exception"), HasSubstr(" threw a non-standard exception"))))
      << call << " let an exception escape: " << s.ToString();
}

TEST_P(PromptExpanderConformance, CreatesAndDestroys) {
  for (int i = 0; i < 3; ++i) {
    auto expander = Make();
    ASSERT_TRUE(expander) << "create #" << i;
  }
}

TEST_P(PromptExpanderConformance, EmptyInstructionIsAnErrorStatus) {
  auto expander = Make();
  ASSERT_TRUE(expander);
  for (const char* instruction : {"", "   "}) {
    auto result = expander->Expand(instruction);
    if (std::string(instruction).empty()) {
      EXPECT_FALSE(result.ok()) << "Expand(\"\") succeeded";
    }
    ExpectNotThrown(result.status(), "Expand");
  }
}

TEST_P(PromptExpanderConformance, VeryLongInstructionGivesAStatusOrAResult) {
  auto expander = Make();
  ASSERT_TRUE(expander);
  std::string instruction;
  while (instruction.size() < 100 * 1024) instruction += "open the door and then close the drawer, ";
  auto result = expander->Expand(instruction);
  ExpectNotThrown(result.status(), "Expand");
  if (result.ok()) {
    EXPECT_EQ(result->instruction, instruction);
  }
}

TEST_P(PromptExpanderConformance, PlanWithoutPromptOrSceneGivesAStatusOrAPlan) {
  auto expander = Make();
  ASSERT_TRUE(expander);
  auto plan = expander->Plan(ExpandedPrompt{}, Scene{});
  ExpectNotThrown(plan.status(), "Plan");
}

// a vocabulary of two tasks, no examples: what a host shares before Expand
PlanningKnowledge SmallVocabulary() {
  PlanningKnowledge k;
  k.tasks = {{"door-open", "door", "open the door"}, {"drawer-close", "drawer", "close the drawer"}};
  return k;
}

TEST_P(PromptExpanderConformance, LearnedTasksAreTheOnlyTasksAnExpansionNames) {
  auto expander = Make();
  ASSERT_TRUE(expander);
  Status learned = expander->Learn(SmallVocabulary());
  ExpectNotThrown(learned, "Learn");
  ASSERT_TRUE(learned.ok()) << "Learn refused a plain vocabulary: " << learned.ToString();
  ASSERT_TRUE(expander->Learn(SmallVocabulary()).ok())
      << "contract (demogen/prompt_expander.h, States): Learn is called again for another fold and must accept it";
  auto result = expander->Expand("open the door");
  if (!result.ok() && result.status().code() == StatusCode::kUnavailable) {
    GTEST_SKIP() << "no server for a network plugin: " << result.status().ToString();
  }
  ExpectNotThrown(result.status(), "Expand");
  if (result.ok()) {
    EXPECT_EQ(result->instruction, "open the door");
    EXPECT_TRUE(result->task.empty() || result->task == "door-open" || result->task == "drawer-close")
        << "contract (demogen/prompt_expander.h): ExpandedPrompt::task names a task of knowledge.tasks; Expand named '"
        << result->task << "', which the host never taught it";
  }
}

TEST_P(PromptExpanderConformance, DeterministicExpandersRepeatThemselves) {
  if (!Deterministic()) GTEST_SKIP() << "the plugin does not declare DEMOGEN_PLUGIN_FLAG_DETERMINISTIC";
  auto a = Make();
  auto b = Make();
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(a->Learn(SmallVocabulary()).ok() && b->Learn(SmallVocabulary()).ok());
  const std::string instruction = "open the door";
  auto first = a->Expand(instruction);
  if (!first.ok() && first.status().code() == StatusCode::kUnavailable) {
    GTEST_SKIP() << "no server for a network plugin: " << first.status().ToString();
  }
  ExpectNotThrown(first.status(), "Expand");
  auto again = a->Expand(instruction);
  auto other = b->Expand(instruction);
  ASSERT_EQ(first.ok(), again.ok())
      << "contract (demogen/prompt_expander.h, States): Expand never depends on an earlier Expand";
  ASSERT_EQ(first.ok(), other.ok()) << "a DETERMINISTIC expander gave two instances different answers";
  if (!first.ok()) {
    EXPECT_EQ(first.status().code(), again.status().code());
    return;
  }
  for (const auto* r : {&*again, &*other}) {
    EXPECT_EQ(first->instruction, r->instruction);
    EXPECT_EQ(first->text, r->text);
    EXPECT_EQ(first->objects, r->objects);
    EXPECT_EQ(first->actions, r->actions);
    EXPECT_EQ(first->context, r->context);
    EXPECT_EQ(first->task, r->task) << "a DETERMINISTIC expander matched the same sentence to two tasks";
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, PromptExpanderConformance, ::testing::ValuesIn(TargetsOfKind("prompt_expander")),
                         TargetName());
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(PromptExpanderConformance);

}  // namespace
}  // namespace demogen::testkit
