// The task-file expression language: parsing, evaluation, types and error messages.
#include "demogen/core/tasks/expression.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace demogen::core::tasks {
namespace {

using ::testing::HasSubstr;

Environment Env() {
  Environment env;
  env.SetVec("hand", {0.1, 0.6, 0.2});
  env.SetVec("obj", {0.0, 0.7, 0.05});
  env.SetScalar("grip", 0.5);
  return env;
}

Value Eval(const std::string& text, const Environment& env = Env()) {
  auto e = Expression::Parse(text);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  auto v = e->Evaluate(env);
  EXPECT_TRUE(v.ok()) << v.status().ToString();
  return v.ok() ? *v : Value{};
}

TEST(ExpressionTest, VectorArithmeticAndComponents) {
  Value v = Eval("obj + vec(0, -0.055, 0.03)");
  ASSERT_TRUE(v.is_vec);
  EXPECT_NEAR(v.vec[0], 0.0, 1e-12);
  EXPECT_NEAR(v.vec[1], 0.645, 1e-12);
  EXPECT_NEAR(v.vec[2], 0.08, 1e-12);
  EXPECT_NEAR(Eval("hand.x - 0.1 * 2").scalar, -0.1, 1e-12);
  EXPECT_NEAR(Eval("(hand - obj).y").scalar, -0.1, 1e-12);
  EXPECT_NEAR(Eval("2 * hand").vec[2], 0.4, 1e-12);
  EXPECT_NEAR(Eval("hand / 2").vec[1], 0.3, 1e-12);
  EXPECT_NEAR(Eval("-hand").vec[0], -0.1, 1e-12);
  EXPECT_NEAR(Eval("vec(hand.x, 0.9, obj.z)").vec[1], 0.9, 1e-12);
}

TEST(ExpressionTest, Functions) {
  EXPECT_NEAR(Eval("xy_dist(hand, obj)").scalar, std::sqrt(0.01 + 0.01), 1e-12);
  EXPECT_NEAR(Eval("dist(hand, obj)").scalar, std::sqrt(0.01 + 0.01 + 0.0225), 1e-12);
  EXPECT_NEAR(Eval("norm(vec(3, 4, 0))").scalar, 5, 1e-12);
  EXPECT_NEAR(Eval("abs(-2.5)").scalar, 2.5, 1e-12);
  EXPECT_NEAR(Eval("abs(vec(-1, 2, -3)).z").scalar, 3, 1e-12);
  EXPECT_NEAR(Eval("min(1, 2) + max(1, 2)").scalar, 3, 1e-12);
  EXPECT_NEAR(Eval("clip(5, -1, 1)").scalar, 1, 1e-12);
  EXPECT_NEAR(Eval("sqrt(16)").scalar, 4, 1e-12);
}

TEST(ExpressionTest, ComparisonsAndLogic) {
  EXPECT_EQ(Eval("xy_dist(hand, obj) > 0.04").scalar, 1);
  EXPECT_EQ(Eval("hand.z < 0.1").scalar, 0);
  EXPECT_EQ(Eval("hand.x >= 0.1 && hand.x <= 0.1").scalar, 1);
  EXPECT_EQ(Eval("hand.x > 1 || grip == 0.5").scalar, 1);
  EXPECT_EQ(Eval("!(grip != 0.5)").scalar, 1);
  // precedence: && binds tighter than ||, comparisons tighter than &&
  EXPECT_EQ(Eval("1 || 0 && 0").scalar, 1);
  EXPECT_EQ(Eval("0.6 * (grip > 0.4 && hand.z > 0.1)").scalar, 0.6);
  // short-circuit: the right side is not evaluated (it names nothing known)
  EXPECT_EQ(Eval("0 && unknown_name > 1").scalar, 0);
}

TEST(ExpressionTest, ScientificNumbersAndVariables) {
  EXPECT_NEAR(Eval("1e-3 + 2.5E2").scalar, 250.001, 1e-9);
  auto e = Expression::Parse("xy_dist(hand, P) > 0.04 && obj.z < goal.z");
  ASSERT_TRUE(e.ok());
  EXPECT_THAT(e->Variables(), ::testing::ElementsAre("P", "goal", "hand", "obj"));
}

TEST(ExpressionTest, ParseErrorsNameTheColumn) {
  auto e = Expression::Parse("obj + vec(0, 0");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(e.status().message(), HasSubstr("column"));
  EXPECT_THAT(e.status().message(), HasSubstr("expected ',' or ')'"));

  auto f = Expression::Parse("xy_dst(hand, obj)");
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr("unknown function 'xy_dst'"));
  EXPECT_THAT(f.status().message(), HasSubstr("did you mean 'xy_dist'"));

  EXPECT_FALSE(Expression::Parse("hand.w").ok());
  EXPECT_FALSE(Expression::Parse("hand +").ok());
  EXPECT_FALSE(Expression::Parse("1 2").ok());
  EXPECT_FALSE(Expression::Parse("").ok());
}

TEST(ExpressionTest, EvaluationErrors) {
  auto unknown = Expression::Parse("hnd + obj")->Evaluate(Env());
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(), HasSubstr("unknown name 'hnd'"));
  EXPECT_THAT(unknown.status().message(), HasSubstr("did you mean 'hand'"));

  auto mixed = Expression::Parse("hand + 1")->Evaluate(Env());
  ASSERT_FALSE(mixed.ok());
  EXPECT_THAT(mixed.status().message(), HasSubstr("vector and a scalar"));

  EXPECT_FALSE(Expression::Parse("grip.x")->Evaluate(Env()).ok());
  EXPECT_FALSE(Expression::Parse("hand * obj")->Evaluate(Env()).ok());
  EXPECT_FALSE(Expression::Parse("hand / 0")->Evaluate(Env()).ok());
  EXPECT_FALSE(Expression::Parse("vec(1, 2)")->Evaluate(Env()).ok());
  EXPECT_FALSE(Expression::Parse("hand")->EvaluateScalar(Env()).ok());
  EXPECT_FALSE(Expression::Parse("grip")->EvaluateVec(Env()).ok());
  EXPECT_FALSE(Expression::Parse("sqrt(-1)")->Evaluate(Env()).ok());
}

}  // namespace
}  // namespace demogen::core::tasks
