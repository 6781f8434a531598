// `demogen train --labeler` and `demogen label` through the command line: a labeler trained on
// the video of real `demogen collect` demos (the fixture mean labeler, and labeler-idm), the
// label job on a real `demogen generate` run (the oracle ablation's actions are exactly the
// recorded ones; refused without --oracle; an incomplete frames file refused; a learned
// labeler end to end) and idm-table on the trained labeler.
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/core/data/camera_metadata.h"
#include "demogen/core/data/dataset_reader.h"
#include "demogen/core/data/dataset_writer.h"
#include "demogen/core/data/episode_source.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

struct Result {
  int code = -1;
  std::string output;
};

Result Shell(const std::string& command_line) {
  std::string command = command_line + " 2>&1";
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

Result Cli(const std::string& args) { return Shell(std::string(DEMOGEN_CLI) + " " + args); }

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in, nullptr, /*allow_exceptions=*/false);
}

std::string FixturePath() {
  return "--set 'engine.plugin_paths=[\"" + std::string(DEMOGEN_FIXTURE_DIR) + "\"]'";
}

// reach: 3 expert demos with 32x32 frames, and 2 generated demos with recorded actions
class LabelCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("demogen-label-cli-" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    Result c = Cli("collect --tasks reach --episodes 3 --width 32 --height 32 --set collect.videos=false --out " +
                   (*root_ / "collect").string());
    if (c.code != 0) std::fprintf(stderr, "collect failed:\n%s\n", c.output.c_str());
    Result g = Cli("generate \"reach the goal\" --n 2 --width 32 --height 32 "
                   "--set video_generator.config.record_oracle_actions=true --out " + (*root_ / "generate").string());
    if (g.code != 0) std::fprintf(stderr, "generate failed:\n%s\n", g.output.c_str());
    Result o = Cli("train --labeler labeler-oracle --datasets " + (*root_ / "collect" / "datasets").string() +
                   " --out " + (*root_ / "oracle").string());
    if (o.code != 0) std::fprintf(stderr, "train labeler-oracle failed:\n%s\n", o.output.c_str());
    ready_ = c.code == 0 && g.code == 0 && o.code == 0;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*root_, ec);
    delete root_;
  }
  void SetUp() override { ASSERT_TRUE(ready_) << "collect, generate or the oracle's train failed"; }
  static fs::path Datasets() { return *root_ / "collect" / "datasets"; }
  static fs::path Frames() { return *root_ / "generate" / "frames.hdf5"; }
  static fs::path OracleCheckpoint() { return *root_ / "oracle" / "checkpoint"; }
  static fs::path Dir(const std::string& name) { return *root_ / name; }

  static fs::path* root_;
  static bool ready_;
};
fs::path* LabelCliTest::root_ = nullptr;
bool LabelCliTest::ready_ = false;

TEST_F(LabelCliTest, TrainsALabelerOnTheCollectedVideo) {
  const fs::path out = Dir("train-mean");
  Result r = Cli("train --labeler fixture.mean-labeler " + FixturePath() + " --datasets " + Datasets().string() +
                 " --validation-episodes 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("trained fixture.mean-labeler on 2 episodes"));
  json summary = ReadJson(out / "train.json");
  ASSERT_TRUE(summary.is_object());
  EXPECT_EQ(summary["labeler"]["plugin"], "fixture.mean-labeler");
  EXPECT_FALSE(summary.contains("policy"));
  EXPECT_EQ(summary["kind"], "dynamics_labeler");
  EXPECT_EQ(summary["camera"], "agentview");
  EXPECT_EQ(summary["episodes"]["train"], 2);
  EXPECT_EQ(summary["episodes"]["validation"], 1);
  EXPECT_EQ(summary["validation_tasks"], json({"reach"}));
  json checkpoint = ReadJson(out / "checkpoint");
  ASSERT_TRUE(checkpoint.is_object()) << "no checkpoint at " << (out / "checkpoint");
  EXPECT_EQ(checkpoint["architecture"], "fixture.mean-labeler/1");
  EXPECT_EQ(checkpoint["action"].size(), 4u);
}

TEST_F(LabelCliTest, TrainRefusesTwoLearnersNoLearnerLeakageAndMissingVideo) {
  const std::string data = " --datasets " + Datasets().string();
  Result both = Cli("train --labeler fixture.mean-labeler --policy fixture.goal-policy " + FixturePath() + data +
                    " --out " + Dir("both").string());
  EXPECT_EQ(both.code, 2) << both.output;
  EXPECT_THAT(both.output, HasSubstr("both [policy_learner] (fixture.goal-policy) and [dynamics_labeler]"));
  EXPECT_THAT(both.output, HasSubstr("give --policy or --labeler, not both"));
  Result none = Cli("train" + data + " --out " + Dir("none").string());
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_THAT(none.output, HasSubstr("nothing to train; give --policy NAME"));
  Result leak = Cli("train --labeler fixture.mean-labeler " + FixturePath() + data +
                    " --zero-shot-tasks reach --out " + Dir("leak").string());
  EXPECT_NE(leak.code, 0);
  EXPECT_THAT(leak.output, HasSubstr("reach.hdf5: demo_0 is an expert demonstration of 'reach'"));
  EXPECT_FALSE(fs::exists(Dir("leak") / "checkpoint"));
  Result camera = Cli("train --labeler fixture.mean-labeler " + FixturePath() + data + " --camera wrist --out " +
                      Dir("no-video").string());
  EXPECT_NE(camera.code, 0);
  EXPECT_THAT(camera.output, HasSubstr("reach.hdf5: demo_0 has no 'obs/wrist_image' frames"));
  EXPECT_THAT(camera.output, HasSubstr("set train.camera"));
  EXPECT_FALSE(fs::exists(Dir("no-video") / "checkpoint"));
}

TEST_F(LabelCliTest, OracleAblationWritesTheRecordedActions) {
  const fs::path out = Dir("label-oracle");
  Result r = Cli("label --labeler labeler-oracle --oracle --missing-states placeholder --checkpoint " +
                 OracleCheckpoint().string() + " --frames " + Frames().string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labelled 2 demos"));
  EXPECT_THAT(r.output, HasSubstr("ORACLE ablation"));
  auto reader = demogen::core::data::DatasetReader::Open(out / "dataset.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->attributes().at("provenance"), "generated+labeler-oracle (oracle ablation)");
  EXPECT_EQ(reader->attributes().at("labelled_states"), "none");
  EXPECT_EQ(reader->attributes().at("task"), "reach");
  ASSERT_EQ(reader->demos().size(), 2u);
  ASSERT_TRUE(reader->Validate().ok()) << reader->Validate().ToString();
  for (int i = 0; i < 2; ++i) {
    const std::string demo = "demo_" + std::to_string(i);
    json record = ReadJson(Dir("generate") / "records" / (demo + ".json"));
    const json& recorded = record["generator_metadata"]["oracle_actions"];
    ASSERT_TRUE(recorded.is_array()) << demo;
    auto episode = reader->ReadEpisode(demo);
    ASSERT_TRUE(episode.ok()) << episode.status().ToString();
    ASSERT_EQ(episode->actions.size(), recorded.size()) << demo;
    for (size_t t = 0; t < recorded.size(); ++t) {
      ASSERT_EQ(episode->actions[t], recorded[t].get<std::vector<double>>()) << demo << " action " << t;
    }
    auto summary = reader->Summary(demo);
    ASSERT_TRUE(summary.ok());
    EXPECT_EQ(summary->task.name, "reach");
    EXPECT_EQ(summary->task.instruction, "reach the goal");
    EXPECT_EQ(summary->seed, static_cast<uint64_t>(i));
    EXPECT_EQ(summary->provenance, "generated+labeler-oracle (oracle ablation)");
    // a frame before each action, the record's frame count in all
    auto frames = reader->Frames(demo, "agentview");
    ASSERT_TRUE(frames.ok()) << frames.status().ToString();
    EXPECT_EQ(frames->frames + 1, record["frames"]["count"].get<int64_t>());
    EXPECT_EQ(frames->width, 32);
    EXPECT_EQ(episode->states.front(), std::vector<double>{0.0});  // the documented placeholder
  }
  json label = ReadJson(out / "label.json");
  EXPECT_EQ(label["provenance"], "generated+labeler-oracle (oracle ablation)");
  EXPECT_TRUE(label["labeler"]["oracle"].get<bool>());
  EXPECT_FALSE(label["labelled_states"].get<bool>());
  // measured against what the generator executed: the executed actions agree everywhere
  ASSERT_TRUE(label["accuracy"].is_object()) << label.dump(2);
  EXPECT_EQ(label["accuracy"]["transitions"], label["transitions"]);
  ASSERT_EQ(label["accuracy"]["agreement"].size(), 4u);
  for (double a : label["accuracy"]["agreement"]) EXPECT_EQ(a, 1.0);
  EXPECT_FALSE(label["accuracy"].contains("hand_error_cm"));  // no labelled states to measure

  // a learner sees no states in it: a state policy refuses it, naming the episode and the fix
  auto source = demogen::core::data::DatasetEpisodeSource::Open({out / "dataset.hdf5"});
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  ASSERT_EQ(source->size(), 2u);
  EXPECT_FALSE(source->Info(0)->has_states);
  auto read = source->Read(0, /*with_video=*/true);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_TRUE(read->states.empty());
  EXPECT_EQ(read->video.frames.size(), read->actions.size());
#ifdef DEMOGEN_HAVE_POLICY_BC
  Result bc = Cli("train --policy policy-bc --datasets " + (out / "dataset.hdf5").string() + " --out " +
                  Dir("bc-on-oracle").string());
  EXPECT_NE(bc.code, 0) << bc.output;
  EXPECT_THAT(bc.output, HasSubstr("(reach) has no states"));
  EXPECT_THAT(bc.output, HasSubstr("labelled_states = \"none\""));
  EXPECT_THAT(bc.output, HasSubstr("policy-bc learns from states"));
  EXPECT_FALSE(fs::exists(Dir("bc-on-oracle") / "checkpoint"));
#endif
}

// a learned labeler labels frames whose records hold the generator's ground truth without
// seeing it (the fixture refuses metadata with oracle_* keys), and is measured against it
TEST_F(LabelCliTest, ALearnedLabelerNeverSeesTheGroundTruthAndIsMeasuredAgainstIt) {
  const fs::path train = Dir("train-mean");
  Result t = Cli("train --labeler fixture.mean-labeler " + FixturePath() + " --datasets " + Datasets().string() +
                 " --out " + train.string());
  ASSERT_EQ(t.code, 0) << t.output;
  const fs::path out = Dir("label-mean");
  Result l = Cli("label --labeler fixture.mean-labeler " + FixturePath() + " --checkpoint " +
                 (train / "checkpoint").string() + " --frames " + Frames().string() + " --out " + out.string());
  ASSERT_EQ(l.code, 0) << l.output;
  json label = ReadJson(out / "label.json");
  ASSERT_TRUE(label["accuracy"].is_object()) << label.dump(2);
  ASSERT_EQ(label["accuracy"]["agreement"].size(), 4u);
  // one mean action for every transition: it agrees exactly where the executed action has the
  // mean's class, which the recorded actions give by hand
  auto reader = demogen::core::data::DatasetReader::Open(out / "dataset.hdf5");
  ASSERT_TRUE(reader.ok());
  auto cls = [](double a) { return a < -0.1 ? 0 : (a > 0.1 ? 2 : 1); };
  std::vector<double> agree(4, 0.0);
  double n = 0;
  for (int i = 0; i < 2; ++i) {
    const std::string demo = "demo_" + std::to_string(i);
    json record = ReadJson(Dir("generate") / "records" / (demo + ".json"));
    auto episode = reader->ReadEpisode(demo);
    ASSERT_TRUE(episode.ok());
    const json& executed = record["generator_metadata"]["oracle_actions"];
    for (size_t s = 0; s < executed.size() && s < episode->actions.size(); ++s, ++n) {
      for (size_t d = 0; d < 4; ++d) agree[d] += cls(executed[s][d].get<double>()) == cls(episode->actions[s][d]);
    }
  }
  for (size_t d = 0; d < 4; ++d) EXPECT_NEAR(label["accuracy"]["agreement"][d].get<double>(), agree[d] / n, 1e-12) << d;
  // its states are the mean expert state: the hand error is measured, in cm
  EXPECT_GT(label["accuracy"]["hand_error_cm"].get<double>(), 0.0);
}

// `demogen validate`: the executed actions, replayed from each demo's initial state, redo what
// the generator did, and the judge accepts them; the same demos with their motion reversed
// are rejected as inconsistent; the predicate, an ORACLE judge, says so in the dataset.
TEST_F(LabelCliTest, ValidateReplaysTheLabelsAndKeepsWhatTheJudgeAccepts) {
  const fs::path labelled = Dir("label-for-validate");
  Result l = Cli("label --labeler labeler-oracle --oracle --missing-states placeholder --checkpoint " +
                 OracleCheckpoint().string() + " --frames " + Frames().string() + " --out " + labelled.string());
  ASSERT_EQ(l.code, 0) << l.output;
  const fs::path out = Dir("validate");
  Result v = Cli("validate --dataset " + (labelled / "dataset.hdf5").string() + " --out " + out.string());
  ASSERT_EQ(v.code, 0) << v.output;
  json summary = ReadJson(out / "validation.json");
  ASSERT_TRUE(summary.is_object()) << v.output;
  EXPECT_EQ(summary["judge"], "scene");
  ASSERT_EQ(summary["demos"].size(), 2u);
  int accomplished_by_generator = 0;
  for (const auto& d : summary["demos"]) {
    json record = ReadJson(Dir("generate") / "records" / (d["demo"].get<std::string>() + ".json"));
    // the replay of the executed actions is the generator's rollout: the predicate agrees
    EXPECT_EQ(d["predicate_on_replay"], record["accomplished"]) << d.dump(2);
    EXPECT_TRUE(d["physical"].get<bool>()) << d.dump(2);
    EXPECT_THAT(d["subject"].get<std::string>(), HasSubstr("the hand is to reach it"));
    EXPECT_EQ(d["accepted"], d["accomplished"]) << d.dump(2);
    if (record["accomplished"].get<bool>()) {
      ++accomplished_by_generator;
      EXPECT_TRUE(d["accepted"].get<bool>()) << d.dump(2);
    }
  }
  ASSERT_GT(accomplished_by_generator, 0) << "the generator accomplished no reach demo";
  EXPECT_EQ(summary["total"]["recall"], 1.0);
  auto accepted = demogen::core::data::DatasetReader::Open(out / "dataset.hdf5");
  ASSERT_TRUE(accepted.ok()) << accepted.status().ToString();
  EXPECT_EQ(static_cast<int64_t>(accepted->demos().size()), summary["total"]["accepted"].get<int64_t>());
  ASSERT_FALSE(accepted->demos().empty());
  ASSERT_TRUE(accepted->Validate().ok()) << accepted->Validate().ToString();
  EXPECT_EQ(accepted->attributes().at("provenance"), "generated+labeler-oracle (oracle ablation)");
  EXPECT_EQ(accepted->attributes().at("validation_judge"), "scene");
  auto frames = accepted->Frames(accepted->demos().front(), "agentview");
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  EXPECT_EQ(frames->width, 32);

  // the same demos with the hand's motion reversed: the hand moves away from the goal
  const fs::path reversed = Dir("reversed.hdf5");
  {
    auto source = demogen::core::data::DatasetReader::Open(labelled / "dataset.hdf5");
    ASSERT_TRUE(source.ok());
    demogen::core::data::DatasetInfo info;
    info.env_args = source->env_args();
    info.provenance = "generated+reversed";
    info.attributes = {{"frames_file", source->attributes().at("frames_file")}};
    auto writer = demogen::core::data::DatasetWriter::Create(reversed, info);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    for (const auto& demo : source->demos()) {
      auto episode = source->ReadEpisode(demo);
      ASSERT_TRUE(episode.ok());
      for (auto& a : episode->actions) {
        for (int k = 0; k < 3; ++k) a[k] = -a[k];
      }
      ASSERT_TRUE(writer->Append(*episode).ok());
    }
    ASSERT_TRUE(writer->Commit().ok());
  }
  Result r = Cli("validate --dataset " + reversed.string() + " --set validate.images=false --out " +
                 Dir("validate-reversed").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("accepted 0"));
  json rev = ReadJson(Dir("validate-reversed") / "validation.json");
  for (const auto& d : rev["demos"]) {
    EXPECT_FALSE(d["consistent"].get<bool>()) << d.dump(2);
    EXPECT_FALSE(d["predicate_on_replay"].get<bool>()) << d.dump(2);
  }
  auto none = demogen::core::data::DatasetReader::Open(Dir("validate-reversed") / "dataset.hdf5");
  ASSERT_TRUE(none.ok()) << none.status().ToString();
  EXPECT_TRUE(none->demos().empty());

  // the predicate as judge is an ORACLE ablation, and the dataset says so
  Result p = Cli("validate --dataset " + (labelled / "dataset.hdf5").string() + " --judge predicate --out " +
                 Dir("validate-predicate").string());
  ASSERT_EQ(p.code, 0) << p.output;
  EXPECT_THAT(p.output, HasSubstr("ORACLE ablation"));
  auto oracle = demogen::core::data::DatasetReader::Open(Dir("validate-predicate") / "dataset.hdf5");
  ASSERT_TRUE(oracle.ok());
  EXPECT_EQ(oracle->attributes().at("oracle_ablation"), "true");
  EXPECT_EQ(static_cast<int>(oracle->demos().size()), accomplished_by_generator);

  // bad input: an unknown judge, records that are not there
  Result bad = Cli("validate --dataset " + (labelled / "dataset.hdf5").string() + " --judge vibes --out " +
                   Dir("validate-bad").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.output, HasSubstr("validate.judge = \"vibes\""));
  Result missing = Cli("validate --dataset " + (labelled / "dataset.hdf5").string() + " --records " +
                       Dir("nowhere").string() + " --out " + Dir("validate-missing").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_THAT(missing.output, HasSubstr("is not a folder; give the records/ folder"));
}

TEST_F(LabelCliTest, LabelRefusesAnOracleWithoutTheFlagAndMissingStates) {
  const std::string args = "label --labeler labeler-oracle --checkpoint " + OracleCheckpoint().string() +
                           " --frames " + Frames().string();
  Result r = Cli(args + " --out " + Dir("no-flag").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labeler-oracle"));
  EXPECT_THAT(r.output, HasSubstr("is flagged ORACLE"));
  EXPECT_THAT(r.output, HasSubstr("pass --oracle (label.allow_oracle = true)"));
  EXPECT_FALSE(fs::exists(Dir("no-flag") / "dataset.hdf5"));
  // the config key works as the flag does; no states is refused unless a placeholder is asked for
  Result states = Cli(args + " --set label.allow_oracle=true --out " + Dir("no-states").string());
  EXPECT_NE(states.code, 0) << states.output;
  EXPECT_THAT(states.output, HasSubstr("frames.hdf5: demo_0: labeler-oracle returned no states"));
  EXPECT_THAT(states.output, HasSubstr("label.missing_states = \"placeholder\""));
  EXPECT_FALSE(fs::exists(Dir("no-states") / "dataset.hdf5"));
  EXPECT_FALSE(fs::exists(Dir("no-states") / "dataset.hdf5.partial"));
}

TEST_F(LabelCliTest, LabelRefusesAnIncompleteFramesFile) {
  fs::create_directories(Dir("incomplete"));
  const fs::path copy = Dir("incomplete") / "frames.hdf5";
  fs::copy_file(Frames(), copy, fs::copy_options::overwrite_existing);
  {
    hid_t file = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    hid_t attr = H5Aopen(file, "complete", H5P_DEFAULT);
    ASSERT_GE(attr, 0);
    const int64_t zero = 0;
    ASSERT_GE(H5Awrite(attr, H5T_NATIVE_INT64, &zero), 0);
    H5Aclose(attr);
    H5Fclose(file);
  }
  Result r = Cli("label --labeler labeler-oracle --oracle --missing-states placeholder --checkpoint " +
                 OracleCheckpoint().string() + " --frames " + copy.string() + " --out " + Dir("label-incomplete").string());
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("label.frames"));
  EXPECT_THAT(r.output, HasSubstr("incomplete frames file"));
  EXPECT_FALSE(fs::exists(Dir("label-incomplete") / "dataset.hdf5"));
}

#ifdef DEMOGEN_HAVE_LABELER_IDM
// labeler-idm, tiny, trained on the collected video with a non-default architecture: the
// label job builds it from the train run's config, idm-table measures it
TEST_F(LabelCliTest, LearnedLabelerTrainsLabelsAndIsMeasured) {
  const fs::path train = Dir("train-idm");
  const std::string idm =
      " --set dynamics_labeler.config.action_bins=3 --set dynamics_labeler.config.window=4"
      " --set dynamics_labeler.config.image_size=32 --set dynamics_labeler.config.model_dim=16"
      " --set dynamics_labeler.config.heads=2 --set dynamics_labeler.config.feedforward_dim=32"
      " --set 'dynamics_labeler.config.conv_channels=[4, 8]' --set dynamics_labeler.config.layers=1"
      " --set dynamics_labeler.config.epochs=1 --set dynamics_labeler.config.train_stride=16";
  Result t = Cli("train --labeler labeler-idm --datasets " + Datasets().string() + " --validation-episodes 1" + idm +
                 " --out " + train.string());
  ASSERT_EQ(t.code, 0) << t.output;
  EXPECT_EQ(ReadJson(train / "train.json")["labeler"]["plugin"], "labeler-idm");

  // the label run names no architecture: it is read from the train run
  const fs::path out = Dir("label-idm");
  Result l = Cli("label --checkpoint " + (train / "checkpoint").string() + " --frames " + Frames().string() +
                 " --out " + out.string());
  ASSERT_EQ(l.code, 0) << l.output;
  auto reader = demogen::core::data::DatasetReader::Open(out / "dataset.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->attributes().at("provenance"), "generated+labeler-idm");
  EXPECT_EQ(reader->attributes().count("labelled_states"), 0u);
  ASSERT_TRUE(reader->Validate().ok()) << reader->Validate().ToString();
  auto episode = reader->ReadEpisode("demo_0");
  ASSERT_TRUE(episode.ok());
  EXPECT_EQ(episode->states.front().size(), 39u);  // the labelled states, every dimension
  for (const auto& a : episode->actions) {
    for (double v : a) {
      EXPECT_TRUE(std::abs(v + 2.0 / 3) < 1e-9 || std::abs(v) < 1e-9 || std::abs(v - 2.0 / 3) < 1e-9)
          << v << ": not a 3-bin centre";
    }
  }
  // without the train run's config the default architecture cannot load it
  Result mismatch = Cli("label --checkpoint " + (train / "checkpoint").string() + " --frames " + Frames().string() +
                        " --set label.config_from_checkpoint=false --out " + Dir("label-mismatch").string());
  EXPECT_NE(mismatch.code, 0);
  EXPECT_THAT(mismatch.output, HasSubstr("must be built with the config it was trained with"));

  // idm-table: the held-out episode of reach, 3-bin accuracies in [0, 1]
  const fs::path table = Dir("idm-table.json");
  Result m = Shell(std::string(DEMOGEN_IDM_TABLE) + " --checkpoint " + (train / "checkpoint").string() +
                   " --datasets " + Datasets().string() + " --json " + table.string());
  ASSERT_EQ(m.code, 0) << m.output;
  EXPECT_THAT(m.output, HasSubstr("pooled"));
  json j = ReadJson(table);
  ASSERT_EQ(j["rows"].size(), 1u) << j.dump();
  EXPECT_EQ(j["rows"][0]["task"], "reach");
  EXPECT_EQ(j["rows"][0]["mode"], "few-shot");
  EXPECT_EQ(j["rows"][0]["episodes"], 1);
  EXPECT_EQ(j["rows"][0]["transitions"], 499);
  for (double a : j["rows"][0]["bin3_accuracy"]) {
    EXPECT_GE(a, 0.0);
    EXPECT_LE(a, 1.0);
  }
  // the labelled states (every dimension, as the label job wrote them) against the recorded
  // ones, frame by frame: a hand position off by some cm (the tiny model, one epoch), not by the
  // metres of unstandardised values
  EXPECT_EQ(j["rows"][0]["state_frames"], 500);
  EXPECT_GT(j["rows"][0]["hand_error_cm"].get<double>(), 0.0);
  EXPECT_LT(j["rows"][0]["hand_error_cm"].get<double>(), 30.0);
  EXPECT_GE(j["rows"][0]["finger_mae"].get<double>(), 0.0);
  EXPECT_LT(j["rows"][0]["finger_mae"].get<double>(), 1.0);
  EXPECT_THAT(m.output, HasSubstr("hand cm finger"));
}
#endif

// the trajectory bound reads the same datasets, in idm-table's layout, and names what it cannot read
#ifdef DEMOGEN_HAVE_LABELER_POSE
TEST_F(LabelCliTest, ALabelerTrainedWithItsDefaultConfigLabels) {
  // no --set dynamics_labeler.config.*: the train run resolves the plugin's defaults into an
  // inline table, which the label run must read back (the pose oracle trains in seconds)
  const fs::path train = Dir("train-pose-oracle");
  Result t = Cli("train --labeler labeler-pose-oracle --datasets " + Datasets().string() + " --out " + train.string());
  ASSERT_EQ(t.code, 0) << t.output;
  const fs::path out = Dir("label-pose-oracle");
  Result l = Cli("label --labeler labeler-pose-oracle --oracle --checkpoint " + (train / "checkpoint").string() +
                 " --frames " + Frames().string() + " --out " + out.string());
  ASSERT_EQ(l.code, 0) << l.output;
  EXPECT_THAT(l.output, HasSubstr("labelled 2 demos"));
  auto reader = demogen::core::data::DatasetReader::Open(out / "dataset.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->attributes().at("provenance"), "generated+labeler-pose-oracle (oracle ablation)");
  auto episode = reader->ReadEpisode("demo_0");
  ASSERT_TRUE(episode.ok());
  EXPECT_EQ(episode->states.front().size(), 4u);  // the hand and the gripper openness
  // the labelled dataset records the frames' camera, so it can train a labeler in turn
  auto camera = demogen::core::data::CameraOfEnvArgs(reader->env_args(), "agentview");
  ASSERT_TRUE(camera.ok()) << camera.status().ToString();
  ASSERT_TRUE(camera->has_value());
  EXPECT_EQ((*camera)->width, 32);
  EXPECT_DOUBLE_EQ((*camera)->distance, 1.25);
}
#endif

TEST_F(LabelCliTest, IdmBoundMeasuresTheTrueTrajectoryOfTheDatasets) {
  const std::string tool = std::string(DEMOGEN_PYTHON3) + " " + DEMOGEN_IDM_BOUND;
  Result r = Shell(tool + " --train " + Datasets().string() + " --zero-shot " + Datasets().string() +
                   " --held-out 1 --epochs 5 2>&1");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("trained on 2 episodes of 1 tasks (998 transitions)"));
  EXPECT_THAT(r.output, HasSubstr("x      y      z   grip   mean"));
  // the zero-shot rows here are the training task's three episodes, two of them seen: well above
  // the 1/3 of a guess over three bins
  const size_t at = r.output.find("pooled                     zero-shot     3    1497 | ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double mean = std::stod(r.output.substr(r.output.find('\n', at) - 6, 6));
  EXPECT_GT(mean, 0.5) << r.output;
  EXPECT_LE(mean, 1.0);

  Result empty = Shell(tool + " --train " + Dir("nothing-here").string() + " --zero-shot " + Datasets().string() + " 2>&1");
  EXPECT_NE(empty.code, 0);
  EXPECT_THAT(empty.output, HasSubstr("nothing-here holds no *.hdf5 dataset"));
}

}  // namespace
