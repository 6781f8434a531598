// `demogen generate`, `demogen expand` and `demogen plan` through the command line: every
// output of a generate run read back (mp4s, frames.hdf5 with C++ and h5py, records, summary),
// a run that fails part-way, and the verbs' messages and exit codes.
//
// The end-to-end runs use the shipped expander-fewshot; the fixture expander
// (fixtures/reach_planner.cc) makes runs the real one cannot: a plan that breaks mid-run, a
// sentence matched to no task, and a check of what the host lets it learn when.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/core/data/frames_file.h"
#include "demogen/core/data/video_writer.h"
#include "demogen/core/tasks/task_suite.h"

namespace {

namespace fs = std::filesystem;
using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using json = nlohmann::json;

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr together
  std::string out;     // stdout alone
};

// runs the CLI; stderr goes to a file so stdout can be parsed on its own
Result Cli(const std::string& args, const fs::path& scratch) {
  const fs::path err = scratch / "stderr.txt";
  std::string command = std::string(DEMOGEN_CLI) + " " + args + " 2>" + err.string();
  Result r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err);
  r.output = r.out + std::string(std::istreambuf_iterator<char>(e), {});
  return r;
}

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// the fixture expander, found through --set engine.plugin_paths
std::string FixtureExpander(const std::string& config = "") {
  return "--expander fixture.reach-planner --set 'engine.plugin_paths=[\"" + std::string(DEMOGEN_FIXTURE_DIR) +
         "\"]'" + config;
}

class GenerateCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = fs::temp_directory_path() /
               ("demogen-generate-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch_, ec);
  }
  Result Run(const std::string& args) { return Cli(args, scratch_); }
  fs::path scratch_;
};

TEST_F(GenerateCliTest, TwoDemosWithTheFewShotExpanderWriteEveryOutput) {
  const fs::path run = scratch_ / "run";
  Result r = Run("generate \"close the drawer\" --n 2 --width 64 --height 64 --out " + run.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"config.resolved.toml", "run.log", "metrics.jsonl", "summary.json", "frames.hdf5"}) {
    EXPECT_TRUE(fs::exists(run / f)) << f;
  }
  EXPECT_FALSE(fs::exists(run / "frames.hdf5.partial"));

  // records: every field, planned zero-shot from the other fold by default
  int accomplished = 0;
  std::vector<json> records;
  for (int i = 0; i < 2; ++i) {
    json rec = ReadJson(run / "records" / ("demo_" + std::to_string(i) + ".json"));
    ASSERT_TRUE(rec.is_object()) << "records/demo_" << i << ".json";
    EXPECT_EQ(rec["demo"], "demo_" + std::to_string(i));
    EXPECT_EQ(rec["seed"], i);
    EXPECT_EQ(rec["task"], "drawer-close");
    EXPECT_EQ(rec["sentence"], "close the drawer");
    const json& prompt = rec["prompt"];
    for (const char* k : {"instruction", "text", "objects", "actions", "context", "task"}) {
      EXPECT_TRUE(prompt.contains(k)) << k;
    }
    EXPECT_EQ(prompt["instruction"], "close the drawer");
    EXPECT_EQ(prompt["task"], "drawer-close");
    EXPECT_THAT(prompt["objects"].get<std::vector<std::string>>(), Contains("drawer"));
    const json& plan = rec["plan"];
    EXPECT_TRUE(plan["rationale"].is_string());
    ASSERT_TRUE(plan["steps"].is_array());
    ASSERT_FALSE(plan["steps"].empty());
    for (const json& step : plan["steps"]) {
      for (const char* k : {"primitive", "entity", "offset", "gripper", "gain", "tolerance", "max_steps", "purpose"}) {
        EXPECT_TRUE(step.contains(k)) << k;
      }
      EXPECT_EQ(step["offset"].size(), 3u);
    }
    const json& prov = rec["provenance"];
    EXPECT_EQ(prov["frames"], "generated+generator-render");
    EXPECT_EQ(prov["expander"]["plugin"], "expander-fewshot");
    EXPECT_EQ(prov["generator"]["plugin"], "generator-render");
    EXPECT_EQ(prov["simulator"]["plugin"], "simulator-mujoco");
    for (const char* kind : {"expander", "generator", "simulator"}) {
      EXPECT_FALSE(prov[kind]["version"].get<std::string>().empty()) << kind;
    }
    EXPECT_THAT(prov["examples"]["sets"].get<std::vector<std::string>>(), ElementsAre("fold1"));
    auto examples = prov["examples"]["example_tasks"].get<std::vector<std::string>>();
    EXPECT_THAT(examples, Contains("drawer-open"));
    EXPECT_THAT(examples, Not(Contains("drawer-close")));
    EXPECT_EQ(prov["examples"]["planning"], "zero-shot");
    EXPECT_EQ(rec["generator_metadata"]["plugin"], "generator-render");
    EXPECT_FALSE(rec["generator_metadata"].contains("oracle_actions"));
    ASSERT_TRUE(rec["accomplished"].is_boolean());
    // accomplished <=> a first success step, within the recorded frames
    if (rec["accomplished"].get<bool>()) {
      ++accomplished;
      ASSERT_TRUE(rec["first_success_step"].is_number_integer());
      EXPECT_GE(rec["first_success_step"].get<int>(), 0);
      EXPECT_LT(rec["first_success_step"].get<int>(), rec["frames"]["count"].get<int>());
    } else {
      EXPECT_TRUE(rec["first_success_step"].is_null());
    }
    records.push_back(rec);
  }

  // summary: counts agree with the records
  json summary = ReadJson(run / "summary.json");
  ASSERT_TRUE(summary.is_object());
  EXPECT_EQ(summary["n"], 2);
  EXPECT_EQ(summary["task"], "drawer-close");
  EXPECT_EQ(summary["accomplished"], accomplished);
  EXPECT_DOUBLE_EQ(summary["rate"].get<double>(), accomplished / 2.0);
  EXPECT_LE(summary["wilson95"][0].get<double>(), summary["rate"].get<double>());
  EXPECT_GE(summary["wilson95"][1].get<double>(), summary["rate"].get<double>());
  EXPECT_EQ(summary["example_tasks"], records[0]["provenance"]["examples"]["example_tasks"]);

  // videos decode to the recorded frame count and size
  for (int i = 0; i < 2; ++i) {
    auto video = demogen::core::data::ReadVideo(run / "videos" / ("demo_" + std::to_string(i) + ".mp4"));
    ASSERT_TRUE(video.ok()) << video.status().message();
    EXPECT_EQ(static_cast<int>(video->frames.size()), records[i]["frames"]["count"].get<int>());
    EXPECT_EQ(video->frames.front().width, 64);
    EXPECT_EQ(video->frames.front().height, 64);
  }

  // frames.hdf5 through the reader: full-rate frames, the pose video, the sampled clip
  auto reader = demogen::core::data::FramesReader::Open(run / "frames.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_THAT(reader->demos(), ElementsAre("demo_0", "demo_1"));
  EXPECT_EQ(reader->attributes().at("provenance"), "generated+generator-render");
  for (int i = 0; i < 2; ++i) {
    auto s = reader->Summary("demo_" + std::to_string(i));
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_EQ(s->num_frames, records[i]["frames"]["count"].get<int64_t>());
    EXPECT_EQ(s->num_frames, records[i]["generator_metadata"]["executed_steps"].get<int64_t>() + 1);
    EXPECT_EQ(s->width, 64);
    EXPECT_TRUE(s->has_pose_frames);
    EXPECT_EQ(s->sampled_frames, records[i]["generator_metadata"]["sampled_frames"].get<std::vector<int64_t>>());
    EXPECT_EQ(s->task.name, "drawer-close");
    EXPECT_EQ(s->task.instruction, "close the drawer");
    EXPECT_EQ(s->seed, static_cast<uint64_t>(i));
    EXPECT_DOUBLE_EQ(s->fps, 80.0);
  }

  // and through h5py: frames only, no actions anywhere
  std::string check = std::string(DEMOGEN_PYTHON3) + " " + DEMOGEN_SOURCE_DIR +
                      "/tests/generate/check_frames_layout.py " + (run / "frames.hdf5").string() +
                      " 64 64 2 drawer-close > " + (scratch_ / "h5py.txt").string() + " 2>&1";
  int rc = std::system(check.c_str());
  std::ifstream h5py(scratch_ / "h5py.txt");
  std::string h5py_out((std::istreambuf_iterator<char>(h5py)), {});
  EXPECT_EQ(rc, 0) << h5py_out;
  EXPECT_THAT(h5py_out, HasSubstr("frames layout OK"));

  // one metric line per demo
  std::ifstream metrics(run / "metrics.jsonl");
  int demo_lines = 0;
  for (std::string line; std::getline(metrics, line);) {
    if (json::parse(line, nullptr, false).value("event", "") == "generate.demo") ++demo_lines;
  }
  EXPECT_EQ(demo_lines, 2);
}

TEST_F(GenerateCliTest, APlanThatBreaksMidRunLeavesNoCompleteFramesFile) {
  const fs::path run = scratch_ / "run";
  Result r = Run("generate \"reach the goal\" --n 3 --width 32 --height 32 --out " + run.string() + " " +
                 FixtureExpander(" --set prompt_expander.config.good_plans=1"));
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_TRUE(r.code == 1 || r.code == 2) << r.code;
  EXPECT_THAT(r.output, HasSubstr("scene 1 (seed 1): generating"));
  EXPECT_THAT(r.output, HasSubstr("no-such-entity"));
  EXPECT_TRUE(fs::exists(run / "FAILED"));
  EXPECT_TRUE(fs::exists(run / "records" / "demo_0.json"));  // the demo before the failure is whole
  EXPECT_FALSE(fs::exists(run / "frames.hdf5"));
  EXPECT_FALSE(fs::exists(run / "frames.hdf5.partial"));
  EXPECT_FALSE(fs::exists(run / "summary.json"));
  EXPECT_FALSE(demogen::core::data::FramesReader::Open(run / "frames.hdf5").ok());
}

TEST_F(GenerateCliTest, TheSentenceIsKeptVerbatimAndTheExpanderLearnsOnlyTheOtherFold) {
  const fs::path run = scratch_ / "run";
  const std::string sentence = "reach the \\\"goal\\\", then stop";  // quotes and a comma, through the shell
  Result r = Run("generate \"" + sentence + "\" --n 2 --width 32 --height 32 --out " + run.string() + " " +
                 FixtureExpander());
  ASSERT_EQ(r.code, 0) << r.output;
  json summary = ReadJson(run / "summary.json");
  EXPECT_EQ(summary["sentence"], "reach the \"goal\", then stop");
  // a straight move to the goal accomplishes reach, judged by the host
  EXPECT_EQ(summary["accomplished"], 2);
  json rec = ReadJson(run / "records" / "demo_1.json");
  EXPECT_EQ(rec["prompt"]["instruction"], "reach the \"goal\", then stop");
  EXPECT_GT(rec["first_success_step"].get<int>(), 0);
  // reach is in fold1: the fixture planned with fold2's tasks only (it names them in its rationale)
  EXPECT_THAT(rec["provenance"]["examples"]["sets"].get<std::vector<std::string>>(), ElementsAre("fold2"));
  const std::string rationale = rec["plan"]["rationale"];
  EXPECT_THAT(rationale, HasSubstr("reach-wall"));
  EXPECT_THAT(rationale, Not(HasSubstr(" reach ")));
  EXPECT_THAT(rationale + " ", Not(HasSubstr(" reach ")));
}

TEST_F(GenerateCliTest, ASceneThePlannerRefusesIsRecordedAndTheOthersGoOn) {
  const fs::path run = scratch_ / "run";
  // "close the door" zero-shot from fold 2's examples: seed 100's scene is planned, seed 101's
  // puts an approach target outside the hand's reach
  Result r = Run("generate \"close the door\" --n 2 --first-seed 100 --width 32 --height 32 --out " + run.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.out, HasSubstr("1 of 2 scenes not planned"));
  json summary = ReadJson(run / "summary.json");
  EXPECT_EQ(summary["n"], 2);
  EXPECT_EQ(summary["planned"], 1);
  ASSERT_EQ(summary["refused"].size(), 1u);
  EXPECT_EQ(summary["refused"][0]["seed"], 101);
  EXPECT_THAT(summary["refused"][0]["reason"].get<std::string>(), HasSubstr("outside the hand's reach"));
  json rec = ReadJson(run / "records" / "demo_0.json");
  EXPECT_EQ(rec["seed"], 100);
  EXPECT_FALSE(fs::exists(run / "records" / "demo_1.json"));
  auto reader = demogen::core::data::FramesReader::Open(run / "frames.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ(reader->demos().size(), 1u);

  // no scene planned: the job fails and says why
  const fs::path none = scratch_ / "none";
  Result n = Run("generate \"close the door\" --n 1 --first-seed 101 --width 32 --height 32 --out " + none.string());
  EXPECT_NE(n.code, 0);
  EXPECT_THAT(n.output, HasSubstr("no scene of 'door-close' could be planned"));
}

TEST_F(GenerateCliTest, DemosThatFailTheTaskAreKeptAndCountedNotDropped) {
  const fs::path run = scratch_ / "run";
  // one control step cannot reach the goal
  Result r = Run("generate \"reach the goal\" --n 2 --width 32 --height 32 --out " + run.string() + " " +
                 FixtureExpander(" --set video_generator.config.step_budget=1"));
  ASSERT_EQ(r.code, 0) << r.output;
  json summary = ReadJson(run / "summary.json");
  EXPECT_EQ(summary["n"], 2);
  EXPECT_EQ(summary["accomplished"], 0);
  EXPECT_DOUBLE_EQ(summary["wilson95"][0].get<double>(), 0.0);
  json rec = ReadJson(run / "records" / "demo_0.json");
  EXPECT_FALSE(rec["accomplished"].get<bool>());
  EXPECT_TRUE(rec["first_success_step"].is_null());
  auto reader = demogen::core::data::FramesReader::Open(run / "frames.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ(reader->demos().size(), 2u);
}

TEST_F(GenerateCliTest, ATaskOutsideTheSuiteThatNoExampleCoversIsComposedAndAccomplished) {
  // the shipped tasks plus two of tests/data/novel_tasks, whose puck must be carried over a
  // part's wall (into the open drawer) or lifted onto it (onto the closed drawer's cabinet): no
  // example of either fold puts anything anywhere, so the planner composes push's grasp and
  // carry with a lift over what stands in the way
  const fs::path tasks = scratch_ / "tasks";
  fs::copy(fs::path(DEMOGEN_SOURCE_DIR) / "configs" / "tasks", tasks, fs::copy_options::recursive);
  for (const char* name : {"puck-into-drawer", "puck-onto-drawer"}) {
    fs::copy_file(fs::path(DEMOGEN_SOURCE_DIR) / "tests" / "data" / "novel_tasks" / (std::string(name) + ".toml"),
                  tasks / (std::string(name) + ".toml"));
  }
  std::ofstream(tasks / "sets.toml", std::ios::app) << "\nnovel = [\"puck-into-drawer\", \"puck-onto-drawer\"]\n";
  for (const std::string sentence : {"drop the puck in the open drawer", "put the puck on top of the drawer"}) {
    const fs::path run = scratch_ / ("run-" + std::to_string(sentence.size()));
    Result r = Run("generate \"" + sentence + "\" --n 2 --first-seed 9000 --examples fold1,fold2 --width 32 --height 32 --set generate.tasks_dir=" +
                   tasks.string() + " --out " + run.string());
    ASSERT_EQ(r.code, 0) << r.output;
    json summary = ReadJson(run / "summary.json");
    EXPECT_EQ(summary["planned"], 2) << sentence;
    EXPECT_EQ(summary["accomplished"], 2) << sentence;
    json rec = ReadJson(run / "records" / "demo_0.json");
    EXPECT_THAT(rec.dump(), HasSubstr("composed from few-shot example 'push'")) << sentence;
  }
}

TEST_F(GenerateCliTest, AnEmptySentenceIsAUsageError) {
  Result r = Run("generate \"\" --n 1 --out " + (scratch_ / "run").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("generate.sentence is empty"));
  Result bad_examples = Run("generate \"close the drawer\" --n 1 --examples fold9 --out " + (scratch_ / "run2").string());
  EXPECT_EQ(bad_examples.code, 2) << bad_examples.output;
  EXPECT_THAT(bad_examples.output, HasSubstr("generate.examples"));
  EXPECT_FALSE(fs::exists(scratch_ / "run2" / "frames.hdf5"));
}

TEST_F(GenerateCliTest, ExpandPrintsTheKeywordsAndTheMatchedTask) {
  Result text = Run("expand \"close the drawer\"");
  ASSERT_EQ(text.code, 0) << text.output;
  EXPECT_THAT(text.out, HasSubstr("task     : drawer-close"));
  EXPECT_THAT(text.out, HasSubstr("objects  : drawer"));
  EXPECT_THAT(text.out, HasSubstr("actions  : close"));
  EXPECT_THAT(text.out, HasSubstr("expander : expander-fewshot"));
  Result j = Run("expand \"close the drawer\" --json");
  ASSERT_EQ(j.code, 0) << j.output;
  json e = json::parse(j.out, nullptr, false);
  ASSERT_TRUE(e.is_object()) << j.out;
  EXPECT_EQ(e["task"], "drawer-close");
  EXPECT_EQ(e["instruction"], "close the drawer");
  EXPECT_THAT(e["objects"].get<std::vector<std::string>>(), Contains("drawer"));
  EXPECT_THAT(e["actions"].get<std::vector<std::string>>(), Contains("close"));
  EXPECT_TRUE(e["context"].is_array());
  EXPECT_TRUE(e["text"].is_string());
  EXPECT_EQ(e["expander"]["plugin"], "expander-fewshot");
}

TEST_F(GenerateCliTest, ExpandRefusesWhatItCannotReadWithExitCode2) {
  Result unknown = Run("expand \"make me a sandwich\"");
  EXPECT_EQ(unknown.code, 2) << unknown.output;
  EXPECT_THAT(unknown.output, HasSubstr("expander-fewshot"));
  // the message names close tasks of the suite
  auto suite = demogen::core::tasks::TaskSuite::Load(std::string(DEMOGEN_SOURCE_DIR) + "/configs/tasks");
  ASSERT_TRUE(suite.ok()) << suite.status().message();
  int named = 0;
  for (const std::string& task : suite->TaskNames()) named += unknown.output.find(task) != std::string::npos;
  EXPECT_GE(named, 1) << unknown.output;

  Result empty = Run("expand \"\"");
  EXPECT_EQ(empty.code, 2) << empty.output;
  EXPECT_THAT(empty.output, HasSubstr("the task sentence is empty"));
  Result plugin = Run("expand \"close the drawer\" --expander expander-nope");
  EXPECT_EQ(plugin.code, 2) << plugin.output;
  EXPECT_THAT(plugin.output, HasSubstr("no plugin named 'expander-nope'"));
  Result no_task = Run("expand \"reach the goal\" " + FixtureExpander(" --set 'prompt_expander.config.matched_task=\"\"'"));
  EXPECT_EQ(no_task.code, 2) << no_task.output;
  EXPECT_THAT(no_task.output, HasSubstr("matched no known task"));
  Result not_suite = Run("expand \"reach the goal\" " + FixtureExpander(" --set 'prompt_expander.config.matched_task=\"reech\"'"));
  EXPECT_EQ(not_suite.code, 2) << not_suite.output;
  EXPECT_THAT(not_suite.output, HasSubstr("'reech', which is not a task of"));
  EXPECT_THAT(not_suite.output, HasSubstr("did you mean reach"));
  Result missing = Run("expand");
  EXPECT_EQ(missing.code, 2) << missing.output;
}

TEST_F(GenerateCliTest, PlanUsesTheOtherFoldByDefaultAndOwnFoldOnRequest) {
  Result j = Run("plan \"close the drawer\" --seed 3 --json");
  ASSERT_EQ(j.code, 0) << j.output;
  json p = json::parse(j.out, nullptr, false);
  ASSERT_TRUE(p.is_object()) << j.out;
  EXPECT_EQ(p["task"], "drawer-close");
  EXPECT_EQ(p["seed"], 3);
  EXPECT_THAT(p["examples"]["sets"].get<std::vector<std::string>>(), ElementsAre("fold1"));
  EXPECT_EQ(p["examples"]["planning"], "zero-shot");
  EXPECT_THAT(p["examples"]["example_tasks"].get<std::vector<std::string>>(), Not(Contains("drawer-close")));
  ASSERT_FALSE(p["plan"]["steps"].empty());
  for (const json& step : p["plan"]["steps"]) EXPECT_TRUE(step.contains("primitive") && step.contains("entity"));

  Result text = Run("plan \"close the drawer\" --seed 3");
  ASSERT_EQ(text.code, 0) << text.output;
  EXPECT_THAT(text.out, HasSubstr("zero-shot: drawer-close is not among them"));
  EXPECT_THAT(text.out, HasSubstr("episode seed 3"));
  EXPECT_THAT(text.out, HasSubstr("steps    :"));

  Result own = Run("plan \"close the drawer\" --examples own-fold --json");
  ASSERT_EQ(own.code, 0) << own.output;
  json o = json::parse(own.out, nullptr, false);
  EXPECT_EQ(o["examples"]["planning"], "few-shot");
  EXPECT_THAT(o["examples"]["example_tasks"].get<std::vector<std::string>>(), Contains("drawer-close"));

  Result mixed = Run("plan \"close the drawer\" --examples own-fold,fold1");
  EXPECT_EQ(mixed.code, 2) << mixed.output;
  EXPECT_THAT(mixed.output, HasSubstr("stand alone"));
  Result unknown_set = Run("plan \"close the drawer\" --examples fold9");
  EXPECT_EQ(unknown_set.code, 2) << unknown_set.output;
  EXPECT_THAT(unknown_set.output, HasSubstr("fold9"));
}

}  // namespace
