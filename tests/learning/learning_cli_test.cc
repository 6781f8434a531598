// `demogen train` and `demogen eval` through the command line with the fixture policy
// (fixtures/goal_policy.cc): expert datasets from `demogen collect`, what the learner was
// given (training and validation episodes and tasks), the refusal of zero-shot leakage and of
// broken datasets, and every output of an evaluation read back and checked for consistency.
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/core/data/video_writer.h"
#include "demogen/core/progress.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

struct Result {
  int code = -1;
  std::string output;
};

Result Cli(const std::string& args) {
  std::string command = std::string(DEMOGEN_CLI) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in, nullptr, /*allow_exceptions=*/false);
}

std::string Fixture() {
  return "--policy fixture.goal-policy --set 'engine.plugin_paths=[\"" + std::string(DEMOGEN_FIXTURE_DIR) + "\"]'";
}

// expert datasets of reach and door-open, 3 demos each, collected once for the suite
class LearningCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("demogen-learning-cli-" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    Result r = Cli("collect --tasks reach,door-open --episodes 3 --set collect.images=false --set collect.videos=false "
                   "--out " + (*root_ / "collect").string());
    collected_ = r.code == 0;
    if (!collected_) std::fprintf(stderr, "collect failed:\n%s\n", r.output.c_str());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*root_, ec);
    delete root_;
  }
  void SetUp() override { ASSERT_TRUE(collected_) << "demogen collect failed"; }
  static fs::path Datasets() { return *root_ / "collect" / "datasets"; }
  static fs::path Dir(const std::string& name) { return *root_ / name; }

  static fs::path* root_;
  static bool collected_;
};
fs::path* LearningCliTest::root_ = nullptr;
bool LearningCliTest::collected_ = false;

TEST_F(LearningCliTest, TrainHoldsOutFewShotValidationAndSavesACheckpoint) {
  const fs::path out = Dir("train");
  Result r = Cli("train " + Fixture() + " --datasets " + Datasets().string() + " --validation-episodes 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("trained fixture.goal-policy on 4 episodes"));
  json summary = ReadJson(out / "train.json");
  ASSERT_TRUE(summary.is_object());
  EXPECT_EQ(summary["episodes"]["train"], 4);
  EXPECT_EQ(summary["episodes"]["validation"], 2);
  EXPECT_EQ(summary["samples"]["train"], 4 * 500);
  EXPECT_EQ(summary["validation_tasks"], json({"door-open", "reach"}));
  EXPECT_EQ(summary["tasks"]["reach"]["train_episodes"], 2);
  EXPECT_EQ(summary["tasks"]["reach"]["validation_episodes"], 1);
  EXPECT_EQ(summary["tasks"]["reach"]["provenance"]["expert"], 2);
  EXPECT_FALSE(summary["stopped"].get<bool>());
  EXPECT_GT(summary["peak_rss_mib"].get<double>(), 1.0);
  EXPECT_GE(summary["wall_s"].get<double>(), summary["train_s"].get<double>());
  EXPECT_TRUE(summary["final"]["metrics"].contains("val_loss"));
  EXPECT_EQ(summary["policy"]["plugin"], "fixture.goal-policy");

  // what the learner itself saw, from its checkpoint
  json checkpoint = ReadJson(out / "checkpoint");
  ASSERT_TRUE(checkpoint.is_object()) << "no checkpoint at " << (out / "checkpoint");
  const json& seen = checkpoint["record"];
  EXPECT_EQ(seen["episodes"], 4);
  EXPECT_EQ(seen["samples"], 2000);
  EXPECT_EQ(seen["validation_episodes"], 2);
  std::set<std::string> train_tasks = seen["train_tasks"], validation_tasks = seen["validation_tasks"];
  for (const auto& t : validation_tasks) EXPECT_TRUE(train_tasks.count(t)) << t << " validates but never trained";
  EXPECT_GT(checkpoint["gain"].get<double>(), 0.5) << "the gain fitted to reach and door-open experts";

  // one metrics line per report, the last one with the validation loss
  std::ifstream in(out / "metrics.jsonl");
  int reports = 0;
  json last;
  for (std::string line; std::getline(in, line);) {
    json j = json::parse(line);
    if (j["event"] == "train.report") {
      ++reports;
      last = j;
    }
  }
  EXPECT_EQ(reports, summary["reports"].get<int>());
  EXPECT_EQ(reports, 5);  // one per training episode, one after validation
  EXPECT_TRUE(last.contains("val_loss"));

  // eval loads what train saved
  Result e = Cli("eval " + Fixture() + " --checkpoint " + (out / "checkpoint").string() +
                 " --tasks reach --episodes 1 --videos 0 --out " + Dir("eval-trained").string());
  ASSERT_EQ(e.code, 0) << e.output;
  json results = ReadJson(Dir("eval-trained") / "results.json");
  EXPECT_EQ(results["tasks"]["reach"]["episodes"], 1);
  // built with the train run's [policy_learner.config], and saying so
  EXPECT_EQ(results["policy"]["config"], (out / "config.resolved.toml").string());
  EXPECT_THAT(e.output, HasSubstr("configured from " + (out / "config.resolved.toml").string()));
  Result own = Cli("eval " + Fixture() + " --checkpoint " + (out / "checkpoint").string() +
                   " --tasks reach --episodes 1 --videos 0 --set eval.config_from_checkpoint=false --out " +
                   Dir("eval-own-config").string());
  ASSERT_EQ(own.code, 0) << own.output;
  EXPECT_EQ(ReadJson(Dir("eval-own-config") / "results.json")["policy"]["config"], "this run's [policy_learner.config]");
}

TEST_F(LearningCliTest, TrainValidatesOnWholeTasksItNeverTrainsOn) {
  const fs::path out = Dir("held-out");
  Result r = Cli("train " + Fixture() + " --datasets " + Datasets().string() + " --validation-tasks door-open --out " +
                 out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("held out whole (train.validation_tasks)"));
  json summary = ReadJson(out / "train.json");
  EXPECT_EQ(summary["episodes"]["train"], 3);
  EXPECT_EQ(summary["episodes"]["validation"], 3);
  EXPECT_EQ(summary["validation_tasks"], json({"door-open"}));
  EXPECT_EQ(summary["tasks"]["door-open"]["train_episodes"], 0);
  EXPECT_EQ(summary["tasks"]["door-open"]["validation_episodes"], 3);
  EXPECT_EQ(summary["tasks"]["reach"]["train_episodes"], 3);
  EXPECT_EQ(summary["tasks"]["reach"]["validation_episodes"], 0);
  EXPECT_THAT(summary["validation"].get<std::string>(), HasSubstr("held out whole"));
  const json checkpoint = ReadJson(out / "checkpoint");
  const json& seen = checkpoint["record"];
  EXPECT_EQ(seen["train_tasks"], json({"reach"}));
  EXPECT_EQ(seen["validation_tasks"], json({"door-open"}));

  // a held-out task that is evaluated zero-shot, or that the datasets hold no expert of: refused
  Result zero_shot = Cli("train " + Fixture() + " --datasets " + Datasets().string() +
                         " --tasks reach --zero-shot-tasks door-open --validation-tasks door-open --out " +
                         Dir("held-out-zs").string());
  EXPECT_NE(zero_shot.code, 0) << zero_shot.output;
  EXPECT_THAT(zero_shot.output, HasSubstr("validation task 'door-open' is evaluated zero-shot"));
  Result leak = Cli("train " + Fixture() + " --datasets " + Datasets().string() +
                    " --validation-tasks window-open --out " + Dir("held-out-absent").string());
  EXPECT_NE(leak.code, 0) << leak.output;
  EXPECT_THAT(leak.output, HasSubstr("train.validation_tasks: validation task 'window-open' has no expert episode"));
  EXPECT_FALSE(fs::exists(Dir("held-out-absent") / "checkpoint"));
}

// play in scenes assembled from the asset library belongs to no task: a policy's task filter
// leaves it out (a labeler's keeps it: the experiment test)
TEST_F(LearningCliTest, APolicysTaskFilterLeavesOutPlayInScenesAssembledFromTheAssetLibrary) {
  Result collect = Cli("collect --episodes 2 --set 'collect.policy=\"play\"' --set 'collect.scenes=\"random\"' "
                       "--set collect.max_steps=30 --set collect.images=false --set collect.videos=false --out " +
                       Dir("scenes").string());
  ASSERT_EQ(collect.code, 0) << collect.output;
  const fs::path out = Dir("scenes-train");
  Result r = Cli("train " + Fixture() + " --datasets " + Datasets().string() + "," + (Dir("scenes") / "datasets").string() +
                 " --tasks reach --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  json summary = ReadJson(out / "train.json");
  EXPECT_FALSE(summary["tasks"].contains("play-scene")) << summary.dump();
  EXPECT_GT(summary["tasks"]["reach"]["train_episodes"].get<int>(), 0) << summary.dump();
  EXPECT_FALSE(summary["tasks"].contains("door-open")) << "the filter let door-open through";
  // without a filter the play is data like any other
  Result all = Cli("train " + Fixture() + " --datasets " + (Dir("scenes") / "datasets").string() + " --out " +
                   Dir("scenes-all").string());
  ASSERT_EQ(all.code, 0) << all.output;
  EXPECT_EQ(ReadJson(Dir("scenes-all") / "train.json")["tasks"]["play-scene"]["train_episodes"], 2);
}

TEST_F(LearningCliTest, TrainRefusesExpertDemosOfZeroShotTasks) {
  Result r = Cli("train " + Fixture() + " --datasets " + Datasets().string() + " --zero-shot-tasks door-open --out " +
                 Dir("leak").string());
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("door-open.hdf5: demo_0 is an expert demonstration of 'door-open'"));
  EXPECT_THAT(r.output, HasSubstr("train.zero_shot_tasks"));
  EXPECT_FALSE(fs::exists(Dir("leak") / "checkpoint"));
  // filtered out by train.tasks, the same data is fine
  Result ok = Cli("train " + Fixture() + " --datasets " + Datasets().string() +
                  " --tasks reach --zero-shot-tasks door-open --out " + Dir("no-leak").string());
  ASSERT_EQ(ok.code, 0) << ok.output;
  json summary = ReadJson(Dir("no-leak") / "train.json");
  EXPECT_EQ(summary["validation_tasks"], json({"reach"}));
  EXPECT_EQ(summary["zero_shot_tasks"], json({"door-open"}));
  EXPECT_FALSE(summary["tasks"].contains("door-open"));
}

TEST_F(LearningCliTest, TrainNamesTheFileDemoAndKeyOfABrokenDataset) {
  fs::create_directories(Dir("broken"));
  const fs::path copy = Dir("broken") / "reach.hdf5";
  fs::copy_file(Datasets() / "reach.hdf5", copy, fs::copy_options::overwrite_existing);
  {
    hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    hid_t set = H5Dopen2(file, "data/demo_1/actions", H5P_DEFAULT);
    std::vector<double> values(500 * 4);
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    values[7 * 4 + 2] = std::numeric_limits<double>::quiet_NaN();
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Dclose(set);
    H5Fclose(file);
  }
  Result r = Cli("train " + Fixture() + " --datasets " + copy.string() + " --out " + Dir("broken-run").string());
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(copy.string() + ": demo_1: 'actions' row 7 column 2 is NaN"));
  Result none = Cli("train " + Fixture() + " --out " + Dir("no-datasets").string());
  EXPECT_NE(none.code, 0);
  EXPECT_THAT(none.output, HasSubstr("train.datasets is empty"));
  // env_args that is not JSON: refused before training, naming the file and the attribute
  const fs::path bad_args = Dir("broken") / "args.hdf5";
  fs::copy_file(Datasets() / "reach.hdf5", bad_args, fs::copy_options::overwrite_existing);
  {
    hid_t file = H5Fopen(bad_args.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    hid_t data = H5Gopen2(file, "data", H5P_DEFAULT);
    H5Adelete(data, "env_args");
    const std::string text = "{\"env_name\": ";
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, text.size());
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = H5Acreate2(data, "env_args", type, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(attr, type, text.data()), 0);
    H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(data);
    H5Fclose(file);
  }
  Result args = Cli("train " + Fixture() + " --datasets " + bad_args.string() + " --out " + Dir("args-run").string());
  EXPECT_NE(args.code, 0) << args.output;
  EXPECT_THAT(args.output, HasSubstr(bad_args.string() + ": 'data' attribute env_args is not valid JSON"));
  EXPECT_FALSE(fs::exists(Dir("args-run") / "checkpoint")) << args.output;
  // an empty folder: named, with what it holds
  fs::create_directories(Dir("empty-datasets"));
  Result empty = Cli("train " + Fixture() + " --datasets " + Dir("empty-datasets").string() + " --out " +
                     Dir("empty-run").string());
  EXPECT_NE(empty.code, 0);
  EXPECT_THAT(empty.output, HasSubstr(Dir("empty-datasets").string() + ": the folder holds no *.hdf5 dataset (it holds nothing)"));
}

// a checkpoint of the fixture policy written by hand: gain 10 toward the goal (negative: away)
fs::path WriteCheckpoint(const fs::path& path, double gain = 10.0) {
  std::ofstream(path) << R"({"architecture": "fixture.goal-policy/1", "gain": )" << gain << R"(, "record": {}})";
  return path;
}

TEST_F(LearningCliTest, AnEnsembleActsWithTheMeanOfItsPoliciesActions) {
  const fs::path toward = WriteCheckpoint(Dir("toward.json")), away = WriteCheckpoint(Dir("away.json"), -10.0);
  auto reach = [&](const std::string& first, const std::string& ensemble, const std::string& name) {
    const fs::path out = Dir(name);
    Result r = Cli("eval " + Fixture() + " --checkpoint " + first + " --set 'eval.ensemble=[" + ensemble +
                   "]' --tasks reach --episodes 3 --videos 0 --out " + out.string());
    EXPECT_EQ(r.code, 0) << r.output;
    json results = ReadJson(out / "results.json");
    return results.is_object() ? results["tasks"]["reach"]["successes"].get<int>() : -1;
  };
  // toward the goal twice: as the one policy does
  EXPECT_EQ(reach(toward.string(), "\"" + toward.string() + "\"", "same"), 3);
  // toward and away: the mean action is none, the hand stays where the reset left it
  EXPECT_EQ(reach(toward.string(), "\"" + away.string() + "\"", "opposed"), 0);
  EXPECT_EQ(reach(away.string(), "", "away"), 0);
  // a member that does not exist is named
  Result missing = Cli("eval " + Fixture() + " --checkpoint " + toward.string() + " --set 'eval.ensemble=[\"" +
                       Dir("nothing.json").string() + "\"]' --tasks reach --episodes 1 --out " + Dir("missing").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_THAT(missing.output, HasSubstr("eval.ensemble[0]"));
}

TEST_F(LearningCliTest, EvalWritesConsistentResultsVerdictsAndVideos) {
  const fs::path checkpoint = WriteCheckpoint(Dir("hand-checkpoint.json"));
  const fs::path out = Dir("eval");
  Result r = Cli("eval " + Fixture() + " --checkpoint " + checkpoint.string() +
                 " --tasks reach,door-open --episodes 3 --videos 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  json results = ReadJson(out / "results.json");
  ASSERT_TRUE(results.is_object());
  EXPECT_EQ(results["episodes_per_task"], 3);
  EXPECT_EQ(results["first_seed"], 1000000);
  EXPECT_DOUBLE_EQ(results["threshold"].get<double>(), 0.5);
  ASSERT_EQ(results["tasks"].size(), 2u);
  // reach: following the goal reaches it
  const json& reach = results["tasks"]["reach"];
  EXPECT_EQ(reach["successes"], 3) << r.output;
  EXPECT_TRUE(reach["accomplished"].get<bool>());
  EXPECT_EQ(reach["group"], "reach");
  std::vector<uint64_t> seeds;
  for (const auto& e : reach["per_episode"]) seeds.push_back(e["seed"]);
  EXPECT_EQ(seeds, (std::vector<uint64_t>{1000000, 1000001, 1000002}));
  // each episode says how near it came (a success within the reach threshold, 5 cm) and where the
  // hand went: from the reset hand every 10 steps to the last
  for (const auto& e : reach["per_episode"]) {
    EXPECT_LE(e["nearest_distance"].get<double>(), 0.05);
    EXPECT_LE(e["nearest_distance"].get<double>(), e["final_distance"].get<double>());
    const json& path = e["hand_every_10_steps"];
    ASSERT_EQ(static_cast<int>(path.size()), 1 + (e["steps"].get<int>() + 9) / 10);
    EXPECT_NEAR(path[0][1].get<double>(), 0.6, 0.01) << "reach's hand starts at y 0.6";
  }

  // per task: rate, Wilson interval, verdict; the csv says the same
  std::ifstream csv_in(out / "results.csv");
  std::string header;
  std::getline(csv_in, header);
  EXPECT_EQ(header, "task,group,episodes,successes,rate,wilson_low,wilson_high,accomplished,median_first_success");
  std::map<std::string, std::vector<std::string>> rows;
  for (std::string line; std::getline(csv_in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows[cells[0]] = cells;
  }
  ASSERT_EQ(rows.size(), 2u);
  int total = 0;
  for (const auto& [name, task] : results["tasks"].items()) {
    const int n = task["episodes"], k = task["successes"];
    total += k;
    int counted = 0;
    for (const auto& e : task["per_episode"]) counted += e["success"].get<bool>() ? 1 : 0;
    EXPECT_EQ(counted, k) << name;
    const auto ci = demogen::core::WilsonInterval(k, n);
    EXPECT_NEAR(task["wilson95"][0].get<double>(), ci.low, 1e-12) << name;
    EXPECT_NEAR(task["wilson95"][1].get<double>(), ci.high, 1e-12) << name;
    EXPECT_LE(task["wilson95"][0].get<double>(), task["rate"].get<double>());
    EXPECT_GE(task["wilson95"][1].get<double>(), task["rate"].get<double>());
    EXPECT_EQ(task["accomplished"].get<bool>(), task["rate"].get<double>() >= 0.5) << name;
    ASSERT_TRUE(rows.count(name));
    EXPECT_EQ(std::stoi(rows[name][3]), k) << name;
    EXPECT_NEAR(std::stod(rows[name][5]), ci.low, 1e-4) << name;
    EXPECT_EQ(rows[name][7], task["accomplished"].get<bool>() ? "1" : "0") << name;
    // the first episode's rollout video decodes: one frame per step, plus the last state
    ASSERT_EQ(task["videos"].size(), 1u) << name;
    auto video = demogen::core::data::ReadVideo(out / task["videos"][0].get<std::string>());
    ASSERT_TRUE(video.ok()) << video.status().ToString();
    EXPECT_EQ(static_cast<int>(video->frames.size()), task["per_episode"][0]["steps"].get<int>() + 1) << name;
    EXPECT_FALSE(fs::exists(out / "videos" / name / "episode_1.mp4"));
  }
  EXPECT_EQ(results["total"]["successes"], total);

  // per group: pooled rate and verdict, and the markdown table says them with ✓/✗
  std::ifstream md_in(out / "results.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), {});
  for (const auto& [name, group] : results["groups"].items()) {
    const int n = group["episodes"], k = group["successes"];
    EXPECT_EQ(n, 3) << name;
    EXPECT_EQ(group["accomplished"].get<bool>(), static_cast<double>(k) / n >= 0.5) << name;
    const char* mark = group["accomplished"].get<bool>() ? "✓" : "✗";
    char rate[64];
    std::snprintf(rate, sizeof rate, "%.2f", static_cast<double>(k) / n);
    EXPECT_THAT(md, HasSubstr("| " + name + " | " + group["tasks"][0].get<std::string>() + " | 3 | " +
                              std::to_string(k) + " | " + rate))
        << name;
    EXPECT_THAT(md, HasSubstr(std::string(" | ") + mark + " |\n")) << name;
  }
  EXPECT_TRUE(results["groups"]["reach"]["accomplished"].get<bool>());
  EXPECT_THAT(md, HasSubstr("seeds 1000000..1000002"));

  // metrics: one line per task
  std::ifstream metrics(out / "metrics.jsonl");
  int lines = 0;
  for (std::string line; std::getline(metrics, line);) lines += json::parse(line)["event"] == "eval.task" ? 1 : 0;
  EXPECT_EQ(lines, 2);
}

TEST_F(LearningCliTest, EvalNamesAMissingOrUnreadableCheckpoint) {
  Result missing = Cli("eval " + Fixture() + " --checkpoint " + Dir("nope").string() + " --tasks reach --out " +
                       Dir("eval-missing").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_THAT(missing.output, HasSubstr("eval.checkpoint: '" + Dir("nope").string() + "' does not exist"));
  const fs::path garbage = Dir("garbage-checkpoint");
  std::ofstream(garbage) << "not json";
  Result bad = Cli("eval " + Fixture() + " --checkpoint " + garbage.string() + " --tasks reach --out " +
                   Dir("eval-garbage").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.output, HasSubstr("fixture.goal-policy: Load: " + garbage.string() + ": not a JSON checkpoint"));
}

}  // namespace
