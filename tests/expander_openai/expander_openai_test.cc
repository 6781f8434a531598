// expander-openai through the real host: a scripted chat server on 127.0.0.1 answers, the
// plugin is loaded from its library, and requests, replies, retries and errors are checked.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/core/config_file.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/prompt_expander.h"
#include "test_chat_server.h"

namespace demogen::expander_openai {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::CannedResponse;
using testing::RecordedRequest;
using testing::RefusingPort;
using testing::TestChatServer;
using nlohmann::json;

constexpr const char* kKeyEnv = "DEMOGEN_TEST_OPENAI_KEY";
constexpr const char* kKey = "sk-test-7f3a9c-SECRET-KEY";

const char* kGoodExpansion =
    R"j({"expanded": "Open the door, (Open)", "objects": ["door"], "actions": ["open"], "context": []})j";

// a logger that keeps every line, at every level
class RecordingLogger final : public Logger {
 public:
  void Log(LogLevel, std::string_view message) override {
    std::lock_guard<std::mutex> lock(mutex_);
    lines_.emplace_back(message);
  }
  std::vector<std::string> lines() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

class RecordingHost final : public HostContext {
 public:
  Logger& logger() override { return logger_; }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return ::testing::TempDir(); }
  std::vector<std::string> lines() const { return logger_.lines(); }

 private:
  RecordingLogger logger_;
};

// the plugin, loaded once through the host's registry (libraries are never unloaded)
struct Loaded {
  core::PluginRegistry registry;
  const core::PluginInfo* info = nullptr;
};
const Loaded& Plugin() {
  static const Loaded* loaded = [] {
    auto* l = new Loaded;
    auto infos = l->registry.LoadLibrary(DEMOGEN_PLUGIN_DIR "/libexpander-openai.so");
    if (!infos.ok() || infos->size() != 1) {
      std::fprintf(stderr, "cannot load expander-openai: %s\n", infos.status().ToString().c_str());
      std::abort();
    }
    l->info = infos->front();
    return l;
  }();
  return *loaded;
}
const core::PluginInfo& Info() { return *Plugin().info; }

// a scene: a door rotated a quarter turn about z, its hinged leaf and a handle site on it
Scene DoorScene() {
  Scene scene;
  scene.name = "test-door";
  Body door;
  door.name = "door";
  door.pose.pos = {0, 0.85, 0.15};
  door.pose.quat = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
  Body leaf;
  leaf.name = "door_link";
  leaf.parent = "door";
  leaf.pose.pos = {0.1, 0, 0};
  Joint hinge;
  hinge.name = "doorjoint";
  hinge.type = JointType::kHinge;
  hinge.axis = {1, 0, 0};
  hinge.limited = true;
  hinge.lower = -1.57;
  hinge.upper = 0;
  leaf.joints.push_back(hinge);
  Geom panel;
  panel.name = "panel";
  panel.size = {0.2, 0.01, 0.1};
  leaf.geoms.push_back(panel);
  scene.bodies = {door, leaf};
  Site handle;
  handle.name = "handle";
  handle.body = "door_link";
  handle.pos = {0.2, 0, 0};
  scene.sites.push_back(handle);
  return scene;
}

class ExpanderOpenAiTest : public ::testing::Test {
 protected:
  void SetUp() override { ::setenv(kKeyEnv, kKey, 1); }
  void TearDown() override { ::unsetenv(kKeyEnv); }

  // fast settings against `endpoint`; `extra` TOML lines replace the keys they name
  static std::string Settings(const std::string& endpoint, const std::string& extra = "") {
    const std::vector<std::pair<std::string, std::string>> base = {
        {"endpoint", "\"" + endpoint + "\""}, {"model", "\"test-model\""},
        {"api_key_env", std::string("\"") + kKeyEnv + "\""}, {"timeout_s", "2.0"},
        {"connect_timeout_s", "1.0"}, {"max_retries", "2"}, {"backoff_initial_s", "0.01"},
        {"backoff_max_s", "0.05"}};
    std::string out;
    for (const auto& [key, value] : base) {
      if (("\n" + extra).find("\n" + key + " =") == std::string::npos) out += key + " = " + value + "\n";
    }
    return out + extra;
  }

  Expected<std::shared_ptr<PromptExpander>> Make(const std::string& toml) {
    auto config = Config::Parse(toml, "<test>");
    if (!config.ok()) return config.status();
    return core::CreatePlugin<PromptExpander>(Plugin().registry, Info(), *config, host_);
  }
  std::shared_ptr<PromptExpander> MakeOk(const std::string& toml) {
    auto made = Make(toml);
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? *made : nullptr;
  }

  // the key appears in no log line and not in `s`
  void ExpectNoKeyAnywhere(const Status& s) const {
    EXPECT_THAT(s.message(), Not(HasSubstr(kKey)));
    for (const std::string& line : host_->lines()) EXPECT_THAT(line, Not(HasSubstr(kKey)));
  }

  std::shared_ptr<RecordingHost> host_ = std::make_shared<RecordingHost>();
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// --- configuration and creation -----------------------------------------------------------

TEST_F(ExpanderOpenAiTest, SchemaDeclaresTheKeysAndItsDefaultsValidate) {
  const core::PluginInfo& info = Info();
  EXPECT_EQ(info.kind, "prompt_expander");
  EXPECT_EQ(info.version, "0.1.0");
  for (const char* key : {"endpoint", "model", "api_key_env", "timeout_s", "connect_timeout_s", "max_retries",
                          "backoff_initial_s", "backoff_max_s", "retry_after_max_s", "temperature", "max_tokens",
                          "seed", "json_mode", "max_instruction_chars", "examples", "examples_file"}) {
    EXPECT_THAT(info.schema.keys(), ::testing::Contains(std::string(key)));
  }
  auto check = [&](const std::string& text) {
    auto doc = core::LoadConfigText(text, "<test>");
    EXPECT_TRUE(doc.ok()) << doc.status().ToString();
    std::vector<std::string> errors;
    info.schema.Validate(&doc->table, "expander", doc->sources, &errors);
    return errors;
  };
  EXPECT_TRUE(check("").empty());
  EXPECT_TRUE(check(Settings("http://127.0.0.1:1/v1")).empty());
  auto errors = check("max_retries = -1\n");
  ASSERT_FALSE(errors.empty());
  EXPECT_THAT(errors.front(), HasSubstr("max_retries"));
}

TEST_F(ExpanderOpenAiTest, CreatingContactsNoServer) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion(kGoodExpansion); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  expander.reset();
  EXPECT_EQ(server.request_count(), 0);
  // and nothing needs to listen for create to succeed
  RefusingPort refusing;
  EXPECT_TRUE(Make(Settings("http://127.0.0.1:" + std::to_string(refusing.port()) + "/v1")).ok());
}

TEST_F(ExpanderOpenAiTest, CreateRejectsAnEndpointThatIsNotHttp) {
  auto made = Make("endpoint = \"ftp://example.org/v1\"\n");
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(made.status().message(), HasSubstr("http://"));
}

TEST_F(ExpanderOpenAiTest, CreateRejectsABadExampleNamingTheField) {
  auto made = Make(R"j(examples = ['{"instruction": "push the puck", "objects": ["puck"], "actions": ["push"]}'])j");
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(made.status().message(), HasSubstr("examples[0]: field 'expanded' is missing"));

  auto bad_plan = Make(
      R"j(examples = ['{"instruction": "push", "expanded": "push, (Push)", "objects": ["puck"], "actions": ["push"], )j"
      R"j("scene": {"name": "s", "bodies": [{"name": "puck"}]}, "plan": {"steps": [{"primitive": "push", "entity": "wall"}]}}'])j");
  ASSERT_FALSE(bad_plan.ok());
  EXPECT_THAT(bad_plan.status().message(), HasSubstr("entity \"wall\" is not a body or site"));

  auto missing = Make("examples_file = \"/nonexistent/examples.json\"\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("/nonexistent/examples.json"));
}

// --- Expand --------------------------------------------------------------------------------

TEST_F(ExpanderOpenAiTest, ExpandRoundTripSendsModelFewShotAndKey) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion(kGoodExpansion); });
  auto expander = MakeOk(Settings(server.endpoint(), "temperature = 0.5\nmax_tokens = 256\n"));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_TRUE(prompt.ok()) << prompt.status().ToString();
  EXPECT_EQ(prompt->instruction, "open the door");
  EXPECT_EQ(prompt->text, "Open the door, (Open)");
  EXPECT_EQ(prompt->objects, std::vector<std::string>{"door"});
  EXPECT_EQ(prompt->actions, std::vector<std::string>{"open"});
  EXPECT_TRUE(prompt->context.empty());

  // one POST to <endpoint>/chat/completions with the key as a bearer token
  ASSERT_EQ(server.request_count(), 1);
  RecordedRequest r = server.requests()[0];
  EXPECT_EQ(r.method, "POST");
  EXPECT_EQ(r.path, "/v1/chat/completions");
  EXPECT_EQ(r.Header("authorization"), std::string("Bearer ") + kKey);
  EXPECT_THAT(r.Header("content-type"), HasSubstr("application/json"));

  // the body: model, sampling, JSON mode, system + three few-shot pairs + the instruction
  json body = r.Json();
  ASSERT_TRUE(body.is_object()) << r.body;
  EXPECT_EQ(body["model"], "test-model");
  EXPECT_DOUBLE_EQ(body["temperature"].get<double>(), 0.5);
  EXPECT_EQ(body["max_tokens"], 256);
  EXPECT_EQ(body["response_format"]["type"], "json_object");
  EXPECT_FALSE(body.contains("seed"));
  const json& messages = body["messages"];
  ASSERT_EQ(messages.size(), 8u);
  EXPECT_EQ(messages[0]["role"], "system");
  EXPECT_THAT(messages[0]["content"].get<std::string>(), HasSubstr("(Close), (Lock)"));
  EXPECT_EQ(messages[1]["role"], "user");
  EXPECT_EQ(messages[1]["content"], "Vertical button, reddish-brown wall");
  EXPECT_EQ(messages[3]["content"], "Black metal safety door, door close, door lock");
  EXPECT_EQ(messages[5]["content"], "Black plate in the goal net, slide back, from the side");
  for (int i : {2, 4, 6}) {
    EXPECT_EQ(messages[i]["role"], "assistant");
    json example = json::parse(messages[i]["content"].get<std::string>());
    EXPECT_TRUE(example.contains("expanded") && example.contains("objects") && example.contains("actions") &&
                example.contains("context"))
        << example.dump();
  }
  EXPECT_EQ(json::parse(messages[4]["content"].get<std::string>())["expanded"],
            "Black metal safety door, door close, door lock, (Close), (Lock)");
  EXPECT_EQ(messages[7]["role"], "user");
  EXPECT_EQ(messages[7]["content"], "open the door");

  // the key is in no log line, though the plugin did log the request
  EXPECT_FALSE(host_->lines().empty());
  ExpectNoKeyAnywhere(prompt.status());
}

TEST_F(ExpanderOpenAiTest, LearnedTasksAreNamedInExpandAndTheirPlansJoinTheExamples) {
  int call = 0;
  TestChatServer server([&](const RecordedRequest&, int) {
    ++call;
    if (call == 1) {
      return CannedResponse::Completion(
          R"j({"expanded": "Open the door, (Open)", "objects": ["door"], "actions": ["open"], "context": [], "task": "door-open"})j");
    }
    if (call == 2) {
      return CannedResponse::Completion(
          R"j({"expanded": "Open the door, (Open)", "objects": ["door"], "actions": ["open"], "task": "door-opening"})j");
    }
    return CannedResponse::Completion(R"j({"steps": [{"primitive": "move", "entity": "handle", "offset": [0, 0, 0.1]}]})j");
  });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  PlanningKnowledge k;
  k.tasks = {{"door-open", "door", "open the door"}, {"door-close", "door", "close the door"}};
  PlanExample example;
  example.task = k.tasks[1];
  example.scene = DoorScene();
  example.plan.steps = {PlanStep{"push", "handle", {0.1, 0, 0}, 1, 10, 0.01, 100, "push it shut"}};
  k.examples = {example};
  ASSERT_TRUE(expander->Learn(k).ok());

  // the known tasks are listed and the reply's task is kept
  auto prompt = expander->Expand("open the door");
  ASSERT_TRUE(prompt.ok()) << prompt.status().ToString();
  EXPECT_EQ(prompt->task, "door-open");
  std::string system = server.requests()[0].Json()["messages"][0]["content"].get<std::string>();
  EXPECT_THAT(system, HasSubstr("door-open: open the door;"));
  EXPECT_THAT(system, HasSubstr("door-close: close the door;"));

  // a task the host does not know is an invalid reply
  auto unknown = expander->Expand("open the door");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(), HasSubstr("field 'task' names 'door-opening', not a known task"));

  // the learned example's plan follows the handwritten ones
  ASSERT_TRUE(expander->Plan(*prompt, DoorScene()).ok());
  json messages = server.requests()[2].Json()["messages"];
  ASSERT_EQ(messages.size(), 10u);
  EXPECT_EQ(json::parse(messages[7]["content"].get<std::string>())["instruction"], "close the door");
  EXPECT_EQ(json::parse(messages[8]["content"].get<std::string>())["steps"][0]["purpose"], "push it shut");
}

TEST_F(ExpanderOpenAiTest, SeedIsSentAndJsonModeCanBeTurnedOff) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion(kGoodExpansion); });
  auto expander = MakeOk(Settings(server.endpoint(), "seed = 7\njson_mode = false\n"));
  ASSERT_TRUE(expander);
  ASSERT_TRUE(expander->Expand("open the door").ok());
  json body = server.requests().at(0).Json();
  EXPECT_EQ(body["seed"], 7);
  EXPECT_FALSE(body.contains("response_format"));
}

TEST_F(ExpanderOpenAiTest, NoKeyInTheEnvironmentSendsNoAuthorization) {
  ::unsetenv(kKeyEnv);
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion(kGoodExpansion); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  ASSERT_TRUE(expander->Expand("open the door").ok());
  EXPECT_EQ(server.requests().at(0).Header("authorization"), "");
}

TEST_F(ExpanderOpenAiTest, ExpandAcceptsAReplyInAJsonFence) {
  std::string fenced = std::string("Here is the expansion:\n```json\n") + kGoodExpansion + "\n```\n";
  TestChatServer server([&](const RecordedRequest&, int) { return CannedResponse::Completion(fenced); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_TRUE(prompt.ok()) << prompt.status().ToString();
  EXPECT_EQ(prompt->text, "Open the door, (Open)");
}

TEST_F(ExpanderOpenAiTest, ExpandRejectsMalformedJsonQuotingTheReply) {
  TestChatServer server(
      [](const RecordedRequest&, int) { return CannedResponse::Completion("{expanded: Open the door, (Open)"); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(prompt.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr("expander-openai: Expand"), HasSubstr("not valid JSON"),
                    HasSubstr("reply: \"{expanded: Open the door, (Open)\"")));
  EXPECT_EQ(server.request_count(), 1) << "an invalid reply is not retried";
}

TEST_F(ExpanderOpenAiTest, ExpandRejectsAReplyMissingAFieldNamingIt) {
  struct Case {
    const char* reply;
    const char* problem;
  };
  for (const Case& c : {
           Case{R"j({"expanded": "Open the door, (Open)", "actions": ["open"]})j", "field 'objects' is missing"},
           Case{R"j({"objects": ["door"], "actions": ["open"]})j", "field 'expanded' is missing"},
           Case{R"j({"expanded": "Open the door", "objects": ["door"], "actions": []})j", "field 'actions' is empty"},
           Case{R"j({"expanded": "x", "objects": "door", "actions": ["open"]})j", "'objects' must be an array"},
           Case{R"j({"expanded": "x", "objects": ["door"], "actions": ["open"], "context": [3]})j", "'context'[0]"},
           Case{R"j(["door", "open"])j", "not an object"},
       }) {
    TestChatServer server([&](const RecordedRequest&, int) { return CannedResponse::Completion(c.reply); });
    auto expander = MakeOk(Settings(server.endpoint()));
    ASSERT_TRUE(expander);
    auto prompt = expander->Expand("open the door");
    ASSERT_FALSE(prompt.ok()) << c.reply;
    EXPECT_EQ(prompt.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(prompt.status().message(), AllOf(HasSubstr(c.problem), HasSubstr("reply: ")));
  }
}

TEST_F(ExpanderOpenAiTest, ATruncatedReplyLongerThanTheQuoteIsCutAndSaysSo) {
  std::string reply = R"j({"expanded": ")j" + std::string(2000, 'x');
  TestChatServer server([&](const RecordedRequest&, int) { return CannedResponse::Completion(reply, "length"); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr("cut at max_tokens"), HasSubstr("(2014 characters)")));
  EXPECT_LT(prompt.status().message().size(), 1200u);
}

TEST_F(ExpanderOpenAiTest, ABodyThatIsNotAChatCompletionIsInvalidArgument) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse{200, R"j({"result": "ok"})j", {}, false}; });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(prompt.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(prompt.status().message(), HasSubstr("choices[0].message.content"));
}

TEST_F(ExpanderOpenAiTest, EmptyAndOverlongInstructionsAreRefusedWithoutARequest) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion(kGoodExpansion); });
  auto expander = MakeOk(Settings(server.endpoint(), "max_instruction_chars = 100\n"));
  ASSERT_TRUE(expander);
  auto empty = expander->Expand("  ");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(empty.status().message(), HasSubstr("empty"));
  auto long_one = expander->Expand(std::string(101, 'a'));
  ASSERT_FALSE(long_one.ok());
  EXPECT_THAT(long_one.status().message(), HasSubstr("max_instruction_chars = 100"));
  EXPECT_EQ(server.request_count(), 0);
}

TEST_F(ExpanderOpenAiTest, ExamplesComeFromConfigOrAFile) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion(kGoodExpansion); });
  const std::string one =
      R"j({"instruction": "push the puck", "expanded": "push the puck, (Push)", "objects": ["puck"], "actions": ["push"]})j";
  auto inline_examples = MakeOk(Settings(server.endpoint(), "examples = ['" + one + "']\n"));
  ASSERT_TRUE(inline_examples);
  ASSERT_TRUE(inline_examples->Expand("open the door").ok());
  json messages = server.requests().at(0).Json()["messages"];
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[1]["content"], "push the puck");

  std::string path = ::testing::TempDir() + "/expander_openai_examples.json";
  std::ofstream(path) << "[" << one << ", "
                      << R"j({"instruction": "close the drawer", "expanded": "close the drawer, (Close)", )j"
                      << R"j("objects": ["drawer"], "actions": ["close"], "context": []}])j";
  auto from_file = MakeOk(Settings(server.endpoint(), "examples_file = \"" + path + "\"\n"));
  ASSERT_TRUE(from_file);
  ASSERT_TRUE(from_file->Expand("open the door").ok());
  messages = server.requests().at(1).Json()["messages"];
  ASSERT_EQ(messages.size(), 6u);
  EXPECT_EQ(messages[3]["content"], "close the drawer");
  std::filesystem::remove(path);
}

// --- Plan ----------------------------------------------------------------------------------

ExpandedPrompt DoorPrompt() {
  ExpandedPrompt p;
  p.instruction = "open the door";
  p.text = "Open the door, (Open)";
  p.objects = {"door"};
  p.actions = {"open"};
  return p;
}

TEST_F(ExpanderOpenAiTest, PlanRoundTripDescribesTheSceneAndValidatesTheSteps) {
  const char* reply = R"j({"steps": [)j"
                      R"j({"primitive": "move", "entity": "handle", "offset": [0, -0.05, 0.1], "gripper": -1, "gain": 12, "tolerance": 0.01, "max_steps": 80},)j"
                      R"j( {"primitive": "pull", "entity": "door_link", "offset": [0, -0.2, 0], "gripper": 1},)j"
                      R"j( {"primitive": "release"}], "rationale": "grab the handle and swing the leaf open"})j";
  TestChatServer server([&](const RecordedRequest&, int) { return CannedResponse::Completion(reply); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto plan = expander->Plan(DoorPrompt(), DoorScene());
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->task, "open the door");
  EXPECT_EQ(plan->rationale, "grab the handle and swing the leaf open");
  ASSERT_EQ(plan->steps.size(), 3u);
  EXPECT_EQ(plan->steps[0].primitive, "move");
  EXPECT_EQ(plan->steps[0].entity, "handle");
  EXPECT_EQ(plan->steps[0].offset, (Vec3{0, -0.05, 0.1}));
  EXPECT_EQ(plan->steps[0].gripper, -1);
  EXPECT_EQ(plan->steps[0].gain, 12);
  EXPECT_EQ(plan->steps[0].tolerance, 0.01);
  EXPECT_EQ(plan->steps[0].max_steps, 80);
  // absent fields keep PlanStep's defaults
  PlanStep defaults;
  EXPECT_EQ(plan->steps[1].gripper, 1);
  EXPECT_EQ(plan->steps[1].gain, defaults.gain);
  EXPECT_EQ(plan->steps[2].entity, "");
  EXPECT_EQ(plan->steps[2].max_steps, defaults.max_steps);

  // the request: the plan few-shot pairs, then the prompt and the scene in world coordinates
  ASSERT_EQ(server.request_count(), 1);
  json messages = server.requests()[0].Json()["messages"];
  ASSERT_EQ(messages.size(), 8u);
  EXPECT_THAT(messages[0]["content"].get<std::string>(), HasSubstr(R"j("move", "descend", "grip")j"));
  json example = json::parse(messages[3]["content"].get<std::string>());
  EXPECT_EQ(example["instruction"], "Black metal safety door, door close, door lock");
  EXPECT_TRUE(example["scene"]["bodies"].is_array());
  EXPECT_EQ(json::parse(messages[4]["content"].get<std::string>())["steps"].size(), 5u);
  json request = json::parse(messages[7]["content"].get<std::string>());
  EXPECT_EQ(request["instruction"], "open the door");
  EXPECT_EQ(request["prompt"]["expanded"], "Open the door, (Open)");
  const json& scene = request["scene"];
  EXPECT_EQ(scene["name"], "test-door");
  ASSERT_EQ(scene["bodies"].size(), 2u);
  EXPECT_EQ(scene["bodies"][0]["pos"], json::parse("[0, 0.85, 0.15]"));
  // the door turns a quarter about z: its leaf's +x offset and hinge axis point along +y
  EXPECT_EQ(scene["bodies"][1]["parent"], "door");
  EXPECT_EQ(scene["bodies"][1]["pos"], json::parse("[0, 0.95, 0.15]"));
  EXPECT_EQ(scene["bodies"][1]["joints"][0]["type"], "hinge");
  EXPECT_EQ(scene["bodies"][1]["joints"][0]["axis"], json::parse("[0, 1, 0]"));
  EXPECT_EQ(scene["bodies"][1]["joints"][0]["range"], json::parse("[-1.57, 0]"));
  EXPECT_EQ(scene["bodies"][1]["bounds"]["min"], json::parse("[-0.01, 0.75, 0.05]"));
  EXPECT_EQ(scene["bodies"][1]["bounds"]["max"], json::parse("[0.01, 1.15, 0.25]"));
  ASSERT_EQ(scene["sites"].size(), 1u);
  EXPECT_EQ(scene["sites"][0]["name"], "handle");
  EXPECT_EQ(scene["sites"][0]["pos"], json::parse("[0, 1.15, 0.15]"));
}

TEST_F(ExpanderOpenAiTest, PlanRejectsAnInvalidPlanWithTheReason) {
  struct Case {
    std::string steps;
    const char* reason;
  };
  for (const Case& c : std::vector<Case>{
           {R"j([{"primitive": "move", "entity": "knob"}])j",
            "steps[0].entity \"knob\" is not a body or site of scene 'test-door'; it has: door, door_link, handle"},
           {R"j([{"primitive": "move", "entity": "handle"}, {"primitive": "fly"}])j",
            R"j(steps[1].primitive "fly" is not a known primitive; allowed: move, descend, grip, release, push, pull, press, rotate, slide)j"},
           {R"j([{"primitive": "grip", "gripper": 2}])j", "steps[0].gripper = 2 is outside [-1, 1]"},
           {R"j([{"primitive": "push", "gain": 0}])j", "steps[0].gain must be > 0"},
           {R"j([{"primitive": "push", "tolerance": -0.1}])j", "steps[0].tolerance must be > 0"},
           {R"j([{"primitive": "push", "offset": [0, 1]}])j", "steps[0].offset must be an array of 3 numbers"},
           {R"j([{"primitive": "push", "offset": [0, 1e999, 0]}])j", "not valid JSON (number overflow parsing '1e999')"},
           {R"j([{"primitive": "push", "offset": [0, "up", 0]}])j", "steps[0].offset[1] must be a number, not string"},
           {R"j([{"primitive": "push", "gripper": true}])j", "steps[0].gripper must be a number, not boolean"},
           {R"j([{"primitive": "push", "max_steps": 2.5}])j", "steps[0].max_steps must be a whole number"},
           {R"j([{"entity": "handle"}])j", "steps[0].primitive is missing"},
           {R"j([])j", "a plan needs at least one step"},
           {R"j("move")j", "field 'steps' must be an array"},
       }) {
    std::string reply = R"j({"steps": )j" + c.steps + "}";
    TestChatServer server([&](const RecordedRequest&, int) { return CannedResponse::Completion(reply); });
    auto expander = MakeOk(Settings(server.endpoint()));
    ASSERT_TRUE(expander);
    auto plan = expander->Plan(DoorPrompt(), DoorScene());
    ASSERT_FALSE(plan.ok()) << reply;
    EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(plan.status().message(), AllOf(HasSubstr("expander-openai: Plan"), HasSubstr(c.reason)));
  }
}

TEST_F(ExpanderOpenAiTest, PlanWithoutAPromptOrASceneIsRefusedWithoutARequest) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Completion("{}"); });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  EXPECT_EQ(expander->Plan(ExpandedPrompt{}, DoorScene()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(expander->Plan(DoorPrompt(), Scene{}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(server.request_count(), 0);
}

// --- HTTP failures -------------------------------------------------------------------------

TEST_F(ExpanderOpenAiTest, A500ThenA200IsRetriedAndSucceeds) {
  TestChatServer server([](const RecordedRequest&, int index) {
    return index == 0 ? CannedResponse::Error(500, "boom") : CannedResponse::Completion(kGoodExpansion);
  });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_TRUE(prompt.ok()) << prompt.status().ToString();
  EXPECT_EQ(server.request_count(), 2);
  // the retry carried the same request
  EXPECT_EQ(server.requests()[0].body, server.requests()[1].body);
  EXPECT_EQ(server.requests()[1].Header("authorization"), std::string("Bearer ") + kKey);
  ExpectNoKeyAnywhere(prompt.status());
}

TEST_F(ExpanderOpenAiTest, A503ForeverGivesUpAfterMaxRetriesAsUnavailable) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Error(503, "model overloaded"); });
  auto expander = MakeOk(Settings(server.endpoint(), "max_retries = 3\n"));
  ASSERT_TRUE(expander);
  auto start = std::chrono::steady_clock::now();
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(prompt.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(server.request_count(), 4);
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr(server.endpoint() + "/chat/completions"), HasSubstr("HTTP 503"),
                    HasSubstr("after 4 attempts"), HasSubstr("model overloaded")));
  // backoff 0.01, 0.02, 0.04 s (capped at 0.05)
  EXPECT_GE(SecondsSince(start), 0.06);
  EXPECT_LT(SecondsSince(start), 3.0);
  ExpectNoKeyAnywhere(prompt.status());
}

TEST_F(ExpanderOpenAiTest, A401IsNotRetriedAndNamesTheKeyVariableNotTheKey) {
  // a careless server that echoes the Authorization header back
  TestChatServer server([](const RecordedRequest& r, int) {
    return CannedResponse::Error(401, "invalid token in '" + r.Header("authorization") + "'");
  });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(prompt.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(server.request_count(), 1);
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr("HTTP 401"), HasSubstr(std::string("check the key in $") + kKeyEnv),
                    HasSubstr("[redacted]")));
  ExpectNoKeyAnywhere(prompt.status());
}

TEST_F(ExpanderOpenAiTest, A404AndA400AreNotRetriedAndSayWhatToCheck) {
  TestChatServer not_found([](const RecordedRequest&, int) { return CannedResponse::Error(404, "no such model"); });
  auto a = MakeOk(Settings(not_found.endpoint()));
  ASSERT_TRUE(a);
  auto missing = a->Expand("open the door");
  EXPECT_EQ(missing.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(missing.status().message(), AllOf(HasSubstr("HTTP 404"), HasSubstr("check endpoint"),
                                                HasSubstr("model (\"test-model\")")));
  EXPECT_EQ(not_found.request_count(), 1);

  TestChatServer bad([](const RecordedRequest&, int) { return CannedResponse::Error(400, "unknown field"); });
  auto b = MakeOk(Settings(bad.endpoint()));
  ASSERT_TRUE(b);
  auto refused = b->Expand("open the door");
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), AllOf(HasSubstr("HTTP 400"), HasSubstr("json_mode = false")));
  EXPECT_EQ(bad.request_count(), 1);
}

TEST_F(ExpanderOpenAiTest, ARedirectIsNotFollowed) {
  TestChatServer server([](const RecordedRequest&, int) {
    return CannedResponse{301, "", {{"Location", "http://127.0.0.1:1/elsewhere"}}, false};
  });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  EXPECT_EQ(prompt.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(prompt.status().message(), AllOf(HasSubstr("HTTP 301"), HasSubstr("set endpoint to the final URL")));
  EXPECT_EQ(server.request_count(), 1);
}

TEST_F(ExpanderOpenAiTest, A429WaitsForRetryAfter) {
  TestChatServer server([](const RecordedRequest&, int index) {
    if (index > 0) return CannedResponse::Completion(kGoodExpansion);
    CannedResponse limited = CannedResponse::Error(429, "slow down");
    limited.headers.emplace_back("Retry-After", "1");
    return limited;
  });
  auto expander = MakeOk(Settings(server.endpoint()));
  ASSERT_TRUE(expander);
  auto start = std::chrono::steady_clock::now();
  auto prompt = expander->Expand("open the door");
  ASSERT_TRUE(prompt.ok()) << prompt.status().ToString();
  EXPECT_EQ(server.request_count(), 2);
  // the server's 1 s, not the 0.01 s backoff
  EXPECT_GE(SecondsSince(start), 0.95);
  bool logged = false;
  for (const std::string& line : host_->lines()) logged = logged || line.find("Retry-After") != std::string::npos;
  EXPECT_TRUE(logged);
}

TEST_F(ExpanderOpenAiTest, RetryAfterIsCapped) {
  TestChatServer server([](const RecordedRequest&, int index) {
    if (index > 0) return CannedResponse::Completion(kGoodExpansion);
    CannedResponse limited = CannedResponse::Error(429, "slow down");
    limited.headers.emplace_back("Retry-After", "3600");
    return limited;
  });
  auto expander = MakeOk(Settings(server.endpoint(), "retry_after_max_s = 0.1\n"));
  ASSERT_TRUE(expander);
  auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(expander->Expand("open the door").ok());
  EXPECT_LT(SecondsSince(start), 2.0);
  EXPECT_EQ(server.request_count(), 2);
}

TEST_F(ExpanderOpenAiTest, AServerThatNeverAnswersTimesOutAsUnavailable) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse{0, "", {}, true}; });
  auto expander = MakeOk(Settings(server.endpoint(), "timeout_s = 0.3\nmax_retries = 1\n"));
  ASSERT_TRUE(expander);
  auto start = std::chrono::steady_clock::now();
  auto prompt = expander->Expand("open the door");
  double took = SecondsSince(start);
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(prompt.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr(server.endpoint()), HasSubstr("after 2 attempts"), HasSubstr("timeout_s = 0.3 s")));
  EXPECT_EQ(server.request_count(), 2);
  EXPECT_GE(took, 0.55);
  EXPECT_LT(took, 3.0);
}

TEST_F(ExpanderOpenAiTest, ConnectionRefusedIsUnavailableAfterRetries) {
  RefusingPort refusing;
  std::string endpoint = "http://127.0.0.1:" + std::to_string(refusing.port()) + "/v1";
  auto expander = MakeOk(Settings(endpoint));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(prompt.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr(endpoint + "/chat/completions"), HasSubstr("after 3 attempts"),
                    HasSubstr("is the server running")));
  auto plan = expander->Plan(DoorPrompt(), DoorScene());
  EXPECT_EQ(plan.status().code(), StatusCode::kUnavailable);
  ExpectNoKeyAnywhere(prompt.status());
}

TEST_F(ExpanderOpenAiTest, CredentialsInTheEndpointAreNotShown) {
  TestChatServer server([](const RecordedRequest&, int) { return CannedResponse::Error(503, "down"); });
  std::string endpoint = "http://alice:hunter2@127.0.0.1:" + std::to_string(server.port()) + "/v1/";
  auto expander = MakeOk(Settings(endpoint, "max_retries = 0\n"));
  ASSERT_TRUE(expander);
  auto prompt = expander->Expand("open the door");
  ASSERT_FALSE(prompt.ok());
  EXPECT_EQ(server.requests().at(0).path, "/v1/chat/completions");
  EXPECT_THAT(prompt.status().message(),
              AllOf(HasSubstr(server.endpoint() + "/chat/completions"), Not(HasSubstr("hunter2")),
                    Not(HasSubstr("alice"))));
  for (const std::string& line : host_->lines()) EXPECT_THAT(line, Not(HasSubstr("hunter2")));
}

}  // namespace
}  // namespace demogen::expander_openai
