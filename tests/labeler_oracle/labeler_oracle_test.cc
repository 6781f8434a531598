// labeler-oracle through the real host: labels are the actions generator-render recorded in
// its metadata ("oracle_actions", written only with record_oracle_actions = true, in the
// format of plugins/generator-render/README.md), refusals name the fix.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/plugin_abi.h"

namespace demogen::labeler_oracle {
namespace {

using ::testing::HasSubstr;

core::PluginRegistry& Registry() {
  static auto* registry = new core::PluginRegistry;
  return *registry;
}

const core::PluginInfo& Info() {
  static const core::PluginInfo* info = [] {
    auto infos = Registry().LoadLibrary(DEMOGEN_PLUGIN_DIR "/liblabeler-oracle.so");
    if (!infos.ok() || infos->size() != 1) {
      std::fprintf(stderr, "cannot load labeler-oracle: %s\n", infos.status().ToString().c_str());
      std::abort();
    }
    return infos->front();
  }();
  return *info;
}

std::shared_ptr<DynamicsLabeler> MakeLabeler() {
  auto made = core::CreatePlugin<DynamicsLabeler>(Registry(), Info(), Config(),
                                                  std::make_shared<core::PluginHost>("t", "", ""));
  EXPECT_TRUE(made.ok()) << made.status().ToString();
  return made.ok() ? *made : nullptr;
}

Video Frames(int n) {
  Video v;
  v.fps = 80;
  for (int i = 0; i < n; ++i) {
    Image img;
    img.width = img.height = 8;
    img.pixels.assign(8 * 8 * 3, static_cast<uint8_t>(i));
    v.frames.push_back(img);
  }
  return v;
}

// generator-render's metadata for a full-rate demo of `actions.size()` control steps
std::string Metadata(const std::vector<std::vector<double>>& actions, bool record = true) {
  nlohmann::ordered_json meta = {{"plugin", "generator-render"},
                                 {"version", "0.1.0"},
                                 {"task", "reach"},
                                 {"scene", "reach"},
                                 {"seed", 1},
                                 {"executed_steps", actions.size()},
                                 {"step_budget", 500},
                                 {"budget_exhausted", false},
                                 {"plan_steps", nlohmann::json::array()},
                                 {"control_rate_hz", 80.0},
                                 {"full_rate", true},
                                 {"frame_skip", 3},
                                 {"max_frames", 36},
                                 {"sampled_frames", {0, 3}},
                                 {"sampled_control_steps", {0, 3}},
                                 {"sampled_fps", 26.67}};
  if (record) meta["oracle_actions"] = actions;
  return meta.dump();
}

const std::vector<std::vector<double>> kActions = {
    {0.1, -0.2, 0.3, -1}, {1, 1, -1, 1}, {0, 0, 0, 1}, {-0.5, 0.25, 0.125, -1}};

TEST(LabelerOracleTest, IsFlaggedOracle) { EXPECT_TRUE(Info().flags & DEMOGEN_PLUGIN_FLAG_ORACLE); }

TEST(LabelerOracleTest, LabelsAreTheRecordedActions) {
  auto labeler = MakeLabeler();
  auto labels = labeler->Label(Frames(5), Metadata(kActions));
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  EXPECT_EQ(labels->actions, kActions);
  EXPECT_TRUE(labels->states.empty());  // actions alone do not give states
}

TEST(LabelerOracleTest, StatesWhenTheMetadataHasThem) {
  auto labeler = MakeLabeler();
  nlohmann::json meta = nlohmann::json::parse(Metadata({{0, 0, 0, 1}}));
  meta["oracle_states"] = {{1.0, 2.0}, {3.0, 4.0}};
  auto labels = labeler->Label(Frames(2), meta.dump());
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  EXPECT_EQ(labels->states, (std::vector<std::vector<double>>{{1, 2}, {3, 4}}));
  meta["oracle_states"] = {{1.0, 2.0}};
  EXPECT_EQ(labeler->Label(Frames(2), meta.dump()).status().code(), StatusCode::kFailedPrecondition);
}

TEST(LabelerOracleTest, RefusesWithoutRecordedActions) {
  auto labeler = MakeLabeler();
  for (const std::string& meta : {Metadata(kActions, /*record=*/false), std::string()}) {
    auto labels = labeler->Label(Frames(5), meta);
    EXPECT_EQ(labels.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_THAT(labels.status().message(),
                HasSubstr("this video's generator recorded no actions; set generator-render's "
                          "record_oracle_actions = true for an oracle ablation"));
  }
}

TEST(LabelerOracleTest, RefusesACountThatDoesNotMatchTheTransitions) {
  auto labeler = MakeLabeler();
  auto labels = labeler->Label(Frames(4), Metadata(kActions));  // 3 transitions, 4 actions
  EXPECT_EQ(labels.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(labels.status().message(), HasSubstr("4 oracle_actions but the video has 4 frames (3 transitions)"));
  EXPECT_THAT(labels.status().message(), HasSubstr("full_rate = true"));
}

TEST(LabelerOracleTest, RefusesBadInput) {
  auto labeler = MakeLabeler();
  EXPECT_EQ(labeler->Label(Video{}, Metadata(kActions)).status().code(), StatusCode::kInvalidArgument);
  Video mixed = Frames(5);
  mixed.frames[3].width = 4;
  EXPECT_EQ(labeler->Label(mixed, Metadata(kActions)).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(labeler->Label(Frames(5), "{not json").status().code(), StatusCode::kInvalidArgument);
  auto ragged = labeler->Label(Frames(3), Metadata({{0, 0, 0, 1}, {0, 0}}));
  EXPECT_EQ(ragged.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(ragged.status().message(), HasSubstr("oracle_actions\"[1]"));
}

TEST(LabelerOracleTest, TrainIsANoOpAndCheckpointsAreMarkers) {
  auto labeler = MakeLabeler();
  struct Silent final : TrainingMonitor {
    void Report(int64_t, int64_t, const Metrics&) override {}
    bool StopRequested() const override { return false; }
  } monitor;
  EXPECT_TRUE(labeler->Train(EpisodeList(), nullptr, monitor).ok());
  const auto dir = std::filesystem::temp_directory_path() / ("labeler_oracle_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "oracle.ckpt").string();
  ASSERT_TRUE(labeler->Save(path).ok());
  EXPECT_TRUE(MakeLabeler()->Load(path).ok());
  const std::string garbage = (dir / "garbage.ckpt").string();
  std::ofstream(garbage) << "labeler-idm weights\n";
  Status s = MakeLabeler()->Load(garbage);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(garbage));
  EXPECT_EQ(MakeLabeler()->Load((dir / "missing").string()).code(), StatusCode::kNotFound);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace demogen::labeler_oracle
