// labeler-idm's action bins and labelling metrics, on hand-computed cases.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "idm_metrics.h"

namespace demogen::labeler_idm {
namespace {

using ::testing::HasSubstr;

TEST(ActionBinTest, UniformOverMinusOneToOne) {
  EXPECT_EQ(ActionBin(-1.0, 3), 0);
  EXPECT_EQ(ActionBin(-0.34, 3), 0);
  EXPECT_EQ(ActionBin(-0.33, 3), 1);
  EXPECT_EQ(ActionBin(0.0, 3), 1);
  EXPECT_EQ(ActionBin(0.34, 3), 2);
  EXPECT_EQ(ActionBin(1.0, 3), 2);  // the last bin includes 1
  EXPECT_EQ(ActionBin(-7.0, 3), 0);
  EXPECT_EQ(ActionBin(7.0, 3), 2);
  EXPECT_EQ(ActionBin(0.0, 256), 128);
  EXPECT_EQ(ActionBin(-1.0, 256), 0);
  EXPECT_EQ(ActionBin(1.0, 256), 255);
  EXPECT_EQ(ActionBin(-1.0 + 2.0 / 256 * 10.5, 256), 10);
}

TEST(ActionBinTest, CentresDecodeToTheirBin) {
  EXPECT_DOUBLE_EQ(BinCenter(0, 3), -2.0 / 3);
  EXPECT_DOUBLE_EQ(BinCenter(1, 3), 0.0);
  EXPECT_DOUBLE_EQ(BinCenter(2, 3), 2.0 / 3);
  for (int bins : {2, 3, 7, 256}) {
    for (int b = 0; b < bins; ++b) EXPECT_EQ(ActionBin(BinCenter(b, bins), bins), b) << bins << " bins, bin " << b;
  }
}

TEST(CompareActionsTest, ThreeBinsPerDimension) {
  const std::vector<Action> truth = {{-0.9, 0.0, 0.9, 1}, {-0.9, 0.0, 0.9, -1}, {0.5, 0.1, 0.0, 1}, {0, 0, 0, 1}};
  const std::vector<Action> pred = {{-0.5, 0.2, 0.5, 1}, {0.0, 0.0, 0.9, -1}, {0.9, 0.9, 0.0, 1}, {0, 0, 0, -1}};
  auto m = CompareActions(pred, truth, 3);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->transitions, 4u);
  EXPECT_DOUBLE_EQ(m->bin_accuracy[0], 0.75);  // -0.9/-0.5 same, -0.9/0 differ, 0.5/0.9, 0/0
  EXPECT_DOUBLE_EQ(m->bin_accuracy[1], 0.75);  // 0.1 vs 0.9 differ
  EXPECT_DOUBLE_EQ(m->bin_accuracy[2], 1.0);
  EXPECT_DOUBLE_EQ(m->bin_accuracy[3], 0.75);
  EXPECT_DOUBLE_EQ(m->exact_accuracy, (0.75 * 3 + 1.0) / 4);
  EXPECT_NEAR(m->mae[0], (0.4 + 0.9 + 0.4 + 0) / 4, 1e-12);
  EXPECT_NEAR(m->mae[3], 2.0 / 4, 1e-12);
  EXPECT_THAT(m->ToString(), HasSubstr("dim 3: bin accuracy 0.7500"));
}

TEST(CompareActionsTest, TwoHundredFiftySixBinsExactAndWithinEight) {
  const double width = 2.0 / 256;
  // truth in bin 100 of each dimension; predictions 0, 5, 8 and 9 bins away
  const double centre = BinCenter(100, 256);
  const std::vector<Action> truth(4, Action{centre});
  const std::vector<Action> pred = {{centre}, {centre + 5 * width}, {centre - 8 * width}, {centre + 9 * width}};
  auto m = CompareActions(pred, truth, 256, 8);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_DOUBLE_EQ(m->exact_accuracy, 0.25);
  EXPECT_DOUBLE_EQ(m->tolerance_accuracy, 0.75);
  EXPECT_NEAR(m->mean_mae, (0 + 5 + 8 + 9) * width / 4, 1e-12);
}

TEST(CompareActionsTest, RefusesMismatchedOrEmptyInput) {
  EXPECT_EQ(CompareActions({}, {}, 3).status().code(), StatusCode::kInvalidArgument);
  auto lengths = CompareActions({{0.0}}, {{0.0}, {0.0}}, 3);
  EXPECT_EQ(lengths.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(lengths.status().message(), HasSubstr("1 predicted actions for 2 true ones"));
  EXPECT_EQ(CompareActions({{0.0, 1.0}}, {{0.0}}, 3).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(CompareActions({{0.0}}, {{0.0}}, 0).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace demogen::labeler_idm
