// The labelling metrics of core/data/label_metrics.h on cases computed by hand.
#include "demogen/core/data/label_metrics.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace demogen::core::data {
namespace {

using ::testing::HasSubstr;

TEST(ActionBinTest, ThreeUniformBinsOverMinusOneToOne) {
  // [-1, -1/3), [-1/3, 1/3), [1/3, 1]
  EXPECT_EQ(ActionBin(-1.0, 3), 0);
  EXPECT_EQ(ActionBin(-0.34, 3), 0);
  EXPECT_EQ(ActionBin(-0.33, 3), 1);
  EXPECT_EQ(ActionBin(0.0, 3), 1);
  EXPECT_EQ(ActionBin(0.33, 3), 1);
  EXPECT_EQ(ActionBin(0.34, 3), 2);
  EXPECT_EQ(ActionBin(1.0, 3), 2);
  // outside [-1, 1] and NaN: the end bins
  EXPECT_EQ(ActionBin(-5.0, 3), 0);
  EXPECT_EQ(ActionBin(5.0, 3), 2);
  EXPECT_EQ(ActionBin(std::numeric_limits<double>::quiet_NaN(), 3), 0);
}

TEST(ActionBinTest, TwoHundredFiftySixBinsAndCentres) {
  EXPECT_EQ(ActionBin(-1.0, 256), 0);
  EXPECT_EQ(ActionBin(1.0, 256), 255);
  EXPECT_EQ(ActionBin(0.0, 256), 128);  // 0 starts bin 128
  EXPECT_EQ(ActionBin(-1e-9, 256), 127);
  EXPECT_DOUBLE_EQ(BinCenter(0, 3), -2.0 / 3.0);
  EXPECT_DOUBLE_EQ(BinCenter(1, 3), 0.0);
  EXPECT_DOUBLE_EQ(BinCenter(2, 3), 2.0 / 3.0);
  for (int b = 0; b < 256; ++b) EXPECT_EQ(ActionBin(BinCenter(b, 256), 256), b);
}

TEST(CompareActionsTest, PerDimensionBinAccuracyAndMae) {
  // true bins: dimension 0 0,1,2,2 and dimension 1 1,1,1,0; predicted 0,1,1,2 and 1,1,1,1
  const std::vector<Action> truth = {{-0.9, 0.0}, {0.0, 0.1}, {0.5, 0.2}, {1.0, -0.5}};
  const std::vector<Action> pred = {{-0.5, 0.0}, {0.2, 0.1}, {0.2, 0.2}, {0.9, 0.0}};
  auto m = CompareActions(pred, truth, 3);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->transitions, 4u);
  ASSERT_EQ(m->bin_accuracy.size(), 2u);
  EXPECT_DOUBLE_EQ(m->bin_accuracy[0], 0.75);  // the third: 0.5 is bin 2, 0.2 bin 1
  EXPECT_DOUBLE_EQ(m->bin_accuracy[1], 0.75);  // the fourth: -0.5 is bin 0, 0.0 bin 1
  EXPECT_DOUBLE_EQ(m->exact_accuracy, 0.75);
  EXPECT_NEAR(m->mae[0], (0.4 + 0.2 + 0.3 + 0.1) / 4, 1e-12);
  EXPECT_NEAR(m->mae[1], 0.5 / 4, 1e-12);
  EXPECT_NEAR(m->mean_mae, (0.25 + 0.125) / 2, 1e-12);
  // with tolerance 0 the within-tolerance figure is the exact one
  EXPECT_DOUBLE_EQ(m->within_tolerance[0], 0.75);
}

TEST(CompareActionsTest, WithinEightOfTwoHundredFiftySixBins) {
  const double width = 2.0 / 256;
  // truth in bin 128 (0 + half a bin); predictions 0, 8, 9 and -8 bins away
  const double t = BinCenter(128, 256);
  const std::vector<Action> truth = {{t}, {t}, {t}, {t}};
  const std::vector<Action> pred = {{t}, {t + 8 * width}, {t + 9 * width}, {t - 8 * width}};
  auto m = CompareActions(pred, truth, 256, 8);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_DOUBLE_EQ(m->exact_accuracy, 0.25);
  EXPECT_DOUBLE_EQ(m->tolerance_accuracy, 0.75);
  EXPECT_NEAR(m->mean_mae, (0 + 8 + 9 + 8) * width / 4, 1e-12);
}

TEST(LabelTallyTest, PoolsEpisodesByTransitionsNotByEpisodes) {
  LabelTally pooled(3);
  // episode A: 1 transition, wrong; episode B: 3 transitions, right -> pooled 3/4, not (0 + 1) / 2
  ASSERT_TRUE(pooled.Add({{1.0}}, {{-1.0}}).ok());
  LabelTally b(3);
  ASSERT_TRUE(b.Add({{0.0}, {0.0}, {0.9}}, {{0.1}, {-0.1}, {0.5}}).ok());
  ASSERT_TRUE(pooled.Merge(b).ok());
  auto m = pooled.Metrics();
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->transitions, 4u);
  EXPECT_DOUBLE_EQ(m->exact_accuracy, 0.75);
}

TEST(LabelTallyTest, RefusesMismatchesAndAddsNothingThen) {
  LabelTally t(3);
  EXPECT_FALSE(t.Metrics().ok());
  EXPECT_THAT(t.Metrics().status().message(), HasSubstr("no actions were compared"));
  EXPECT_THAT(t.Add({{0.0}}, {{0.0}, {0.0}}).message(), HasSubstr("1 predicted actions for 2 true ones"));
  EXPECT_THAT(t.Add({}, {}).message(), HasSubstr("no actions to compare"));
  ASSERT_TRUE(t.Add({{0.0, 0.0}}, {{0.0, 0.0}}).ok());
  Status wide = t.Add({{0.0, 0.0}, {0.0}}, {{0.0, 0.0}, {0.0, 0.0}});
  EXPECT_THAT(wide.message(), HasSubstr("action 1 has 1 predicted and 2 true dimensions"));
  EXPECT_THAT(t.Add({{std::nan(""), 0.0}}, {{0.0, 0.0}}).message(), HasSubstr("not finite"));
  EXPECT_EQ(t.transitions(), 1u);  // the refused episodes added nothing
  EXPECT_THAT(LabelTally(0).Add({{0.0}}, {{0.0}}).message(), HasSubstr("bins must be at least 1"));
  EXPECT_THAT(t.Merge(LabelTally(256, 8)).message(), HasSubstr("cannot merge"));
}

}  // namespace
}  // namespace demogen::core::data
