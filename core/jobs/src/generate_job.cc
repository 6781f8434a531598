// The generate job: a task sentence -> expanded prompt -> a motion plan per seeded scene ->
// demonstration videos (the paper's Algorithm 2, lines 1-4), across the few-shot boundary of
// demogen/core/jobs/generate.h. Also the expand and plan previews behind `demogen expand` and
// `demogen plan`.
//
// What it writes into the run directory:
//   videos/demo_<i>.mp4      the demo's video (H.264) at the generator's frame rate
//   frames.hdf5              frames only (FramesWriter): frames, pose_frames, sampled_frames
//   records/demo_<i>.json    prompt, task, plan, seed, provenance, generator metadata, and
//                            whether the demo accomplished the task (reporting only)
//   summary.json             counts, the rate with its Wilson interval (over every scene tried:
//                            a scene the planner refuses counts as not accomplished), the
//                            scenes refused with the planner's reason, the examples used
// A scene the planner refuses (InvalidArgument: no plan exists for it) gets no demo; the
// demos are numbered in the order they are written. The job fails when no scene is planned.
#include "generate_job.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "camera_settings.h"
#include "demogen/core/data/camera_metadata.h"
#include "demogen/core/data/frames_file.h"
#include "demogen/core/data/video_writer.h"
#include "demogen/core/host.h"
#include "demogen/core/jobs/generate.h"
#include "demogen/core/logging.h"
#include "demogen/core/progress.h"
#include "demogen/core/run_dir.h"
#include "demogen/core/tasks/knowledge.h"
#include "demogen/core/tasks/recording_simulator.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/core/text.h"
#include "demogen/kinematics.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/video_generator.h"
#include "experts_job.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSchema = R"schema(
[sentence]
type = "string"
doc = "the task sentence (what `demogen generate \"...\"` is given)"
default = ""

[demos]
type = "int"
doc = "demonstrations to generate, one per seeded scene"
default = 20
min = 1
max = 100000

[first_seed]
type = "int"
doc = "seed of the first demonstration; demo i uses first_seed + i (plus engine.seed)"
default = 0
min = 0

[examples]
type = "string[]"
doc = "few-shot examples the planner learns from: [\"other-fold\"] (the fold without the matched task: zero-shot), [\"own-fold\"] (few-shot), or task and set names"
default = ["other-fold"]

[example_seed]
type = "int"
doc = "seed of the layout the few-shot examples' scenes are shown at"
default = 0
min = 0

[plans]
type = "string"
doc = "the few-shot examples' plans: \"derived\" (cut from each few-shot task's own scripted expert, run at the example layout on the configured simulator) or \"written\" (the task files' [plan] sections; an ablation: they were written with the other fold's tasks in view)"
default = "derived"
choices = ["derived", "written"]

[tasks_dir]
type = "string"
doc = "folder of task files (relative to the working directory); empty: the shipped configs/tasks"
default = ""

[max_frames]
type = "int"
doc = "frames of the sampled clip a video model would see (the paper: 36)"
default = 36
min = 1
max = 10000

[frame_skip]
type = "int"
doc = "control steps between sampled frames (the paper: 3)"
default = 3
min = 1
max = 1000

[compression_level]
type = "int"
doc = "deflate level of frames.hdf5 (0 none ... 9 smallest)"
default = 4
min = 0
max = 9
)schema";

constexpr const char* kOtherFold = "other-fold";
constexpr const char* kOwnFold = "own-fold";
constexpr const char* kAccomplishedNote =
    "judged by the host with the task's success predicate on the simulator readouts, for reporting only; "
    "no demo is selected or dropped by it";

// the plugin of a kind section, created with a host context (run directory may be "")
template <typename Iface>
Expected<std::shared_ptr<Iface>> CreateConfigured(const RunConfig& config, PluginRegistry& registry,
                                                  const std::string& run_dir) {
  auto it = config.plugins.find(std::string(Iface::kKind));
  if (it == config.plugins.end()) {
    return InvalidArgumentError("the run config has no [" + std::string(Iface::kKind) + "] section; add one with plugin = \"...\"");
  }
  const ResolvedPlugin& p = it->second;
  auto host = std::make_shared<PluginHost>("plugin." + p.info->name, run_dir, "");
  return CreatePlugin<Iface>(registry, *p.info, p.config, host);
}

const PluginInfo& PluginOf(const RunConfig& config, std::string_view kind) {
  return *config.plugins.at(std::string(kind)).info;
}

std::string ListOrDash(const std::vector<std::string>& v) { return v.empty() ? "-" : Join(v); }

// true when `s` holds nothing but white space
bool Blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

// ---- the few-shot boundary ----------------------------------------------------------------

// steps 1-2: the vocabulary only, then the sentence; the matched task must be a suite task
Expected<ExpandedPrompt> ExpandWithVocabulary(PromptExpander& expander, const std::string& expander_name,
                                              const tasks::TaskSuite& suite, const std::string& sentence) {
  if (Blank(sentence)) {
    return InvalidArgumentError("the task sentence is empty; give it in words, e.g. demogen generate \"open the door\"");
  }
  DEMOGEN_ASSIGN_OR_RETURN(PlanningKnowledge vocabulary, tasks::BuildPlanningKnowledge(suite, {}));
  DEMOGEN_RETURN_IF_ERROR(expander.Learn(vocabulary));
  DEMOGEN_ASSIGN_OR_RETURN(ExpandedPrompt prompt, expander.Expand(sentence));
  if (prompt.task.empty()) {
    std::string example = vocabulary.tasks.empty() ? "" : ", as in \"" + vocabulary.tasks.front().instruction + "\"";
    return InvalidArgumentError(expander_name + " read '" + sentence + "' (objects: " + ListOrDash(prompt.objects) +
                                "; actions: " + ListOrDash(prompt.actions) +
                                ") but matched no known task; name a task's object and action" + example);
  }
  if (auto known = suite.Find(prompt.task); !known.ok()) {
    return InvalidArgumentError(expander_name + " matched '" + sentence + "' to '" + prompt.task +
                                "', which is not a task of " + suite.directory() + "; " + known.status().message());
  }
  return prompt;
}

// step 3: the examples of `examples` for planning `task`, learned by the expander
Expected<FewShotChoice> LearnFewShot(PromptExpander& expander, const tasks::TaskSuite& suite,
                                     const std::vector<std::string>& examples, const std::string& task,
                                     uint64_t example_seed, Simulator* derive_on) {
  FewShotChoice choice;
  choice.example_seed = example_seed;
  choice.derived = derive_on != nullptr;
  const bool special = std::any_of(examples.begin(), examples.end(),
                                   [](const std::string& e) { return e == kOtherFold || e == kOwnFold; });
  if (special && examples.size() != 1) {
    return InvalidArgumentError("generate.examples: '" + std::string(kOtherFold) + "' and '" + kOwnFold +
                                "' stand alone; give one of them, or task and set names only (got " + Join(examples) + ")");
  }
  // a set, task or fold that does not exist is a problem of the config, not of the run
  auto config_error = [](const Status& s) {
    return s.code() == StatusCode::kNotFound ? InvalidArgumentError("generate.examples: " + s.message())
                                             : s.WithPrefix("generate.examples");
  };
  if (special) {
    auto fold = examples.front() == kOtherFold ? tasks::OtherFold(suite, task) : tasks::OwnFold(suite, task);
    if (!fold.ok()) return config_error(fold.status());
    choice.sets = {*fold};
  } else {
    choice.sets = examples;
  }
  auto knowledge = tasks::BuildPlanningKnowledge(suite, choice.sets, example_seed, derive_on);
  if (!knowledge.ok()) return config_error(knowledge.status());
  for (const PlanExample& e : knowledge->examples) {
    choice.example_tasks.push_back(e.task.name);
    if (e.task.name == task) choice.target_among_examples = true;
  }
  DEMOGEN_RETURN_IF_ERROR(expander.Learn(*knowledge));
  return choice;
}

// a plan for the scene of one seeded episode: the task's scene with the episode's layout
Expected<MotionPlan> PlanEpisode(PromptExpander& expander, const ExpandedPrompt& prompt,
                                 const tasks::TaskDefinition& task, const tasks::EpisodeSetup& setup) {
  const Scene scene = ApplyLayout(task.BuildScene(), setup.layout);
  return expander.Plan(prompt, scene);
}

// ---- JSON -------------------------------------------------------------------------------

ordered_json PromptToJson(const ExpandedPrompt& p) {
  return {{"instruction", p.instruction}, {"text", p.text},       {"objects", p.objects},
          {"actions", p.actions},         {"context", p.context}, {"task", p.task}};
}

ordered_json PlanToJson(const MotionPlan& plan) {
  ordered_json steps = ordered_json::array();
  for (const PlanStep& s : plan.steps) {
    steps.push_back({{"primitive", s.primitive},
                     {"entity", s.entity},
                     {"offset", s.offset},
                     {"gripper", s.gripper},
                     {"gain", s.gain},
                     {"tolerance", s.tolerance},
                     {"max_steps", s.max_steps},
                     {"purpose", s.purpose}});
  }
  return {{"task", plan.task}, {"rationale", plan.rationale}, {"steps", steps}};
}

ordered_json FewShotToJson(const FewShotChoice& f) {
  return {{"sets", f.sets},
          {"example_tasks", f.example_tasks},
          {"example_seed", f.example_seed},
          {"plans", f.derived ? "derived from the few-shot experts" : "written in the task files (ablation)"},
          {"planning", f.target_among_examples ? "few-shot" : "zero-shot"}};
}

ordered_json PluginToJson(const PluginInfo& p) { return {{"plugin", p.name}, {"version", p.version}}; }

std::string Dump(const ordered_json& j, int indent = 2) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

// ---- the host-side judge of `accomplished` ------------------------------------------------

// ---- the job ------------------------------------------------------------------------------

struct GenerateSettings {
  std::string sentence;
  int demos = 20;
  uint64_t first_seed = 0;
  std::vector<std::string> examples;
  uint64_t example_seed = 0;
  bool derived_plans = true;
  int max_frames = 36;
  int frame_skip = 3;
  int compression_level = 4;
  Camera camera;
};

Expected<GenerateSettings> ReadSettings(const Config& s, int64_t engine_seed) {
  GenerateSettings g;
  g.sentence = *s.GetString("sentence");
  g.demos = static_cast<int>(*s.GetInt("demos"));
  g.first_seed = static_cast<uint64_t>(*s.GetInt("first_seed") + engine_seed);
  g.examples = *s.GetStringArray("examples");
  g.example_seed = static_cast<uint64_t>(*s.GetInt("example_seed"));
  g.derived_plans = *s.GetString("plans") == "derived";
  g.max_frames = static_cast<int>(*s.GetInt("max_frames"));
  g.frame_skip = static_cast<int>(*s.GetInt("frame_skip"));
  g.compression_level = static_cast<int>(*s.GetInt("compression_level"));
  DEMOGEN_ASSIGN_OR_RETURN(g.camera, ReadCamera(s, "generate"));
  if (Blank(g.sentence)) {
    return InvalidArgumentError(
        "generate.sentence is empty; give the task sentence: demogen generate \"open the door\" (or set "
        "generate.sentence in the config)");
  }
  return g;
}

Status MakeDirectory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return UnavailableError("cannot create '" + dir.string() + "': " + ec.message());
  return OkStatus();
}

// the sampled clip of a generator's metadata ("sampled_frames"), or empty when it names none
Expected<std::vector<int64_t>> SampledFrames(const nlohmann::json& meta, const std::string& generator) {
  std::vector<int64_t> out;
  if (!meta.contains("sampled_frames")) return out;
  const nlohmann::json& s = meta["sampled_frames"];
  if (!s.is_array()) return InternalError(generator + " metadata: 'sampled_frames' is not a list of frame indices");
  for (const auto& v : s) {
    if (!v.is_number_integer()) return InternalError(generator + " metadata: 'sampled_frames' holds a non-integer");
    out.push_back(v.get<int64_t>());
  }
  return out;
}

}  // namespace

// ---- the previews -------------------------------------------------------------------------

Expected<Expansion> ExpandSentence(const RunConfig& config, PluginRegistry& registry, const std::string& sentence) {
  DEMOGEN_ASSIGN_OR_RETURN(Config section, config.Section("generate"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(auto expander, CreateConfigured<PromptExpander>(config, registry, ""));
  const PluginInfo& info = PluginOf(config, PromptExpander::kKind);
  Expansion e;
  DEMOGEN_ASSIGN_OR_RETURN(e.prompt, ExpandWithVocabulary(*expander, info.name, suite, sentence));
  e.expander = info.name;
  e.expander_version = info.version;
  return e;
}

Expected<PlanPreview> PlanSentence(const RunConfig& config, PluginRegistry& registry, const std::string& sentence,
                                   uint64_t seed) {
  DEMOGEN_ASSIGN_OR_RETURN(Config section, config.Section("generate"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(auto expander, CreateConfigured<PromptExpander>(config, registry, ""));
  const PluginInfo& info = PluginOf(config, PromptExpander::kKind);
  PlanPreview p;
  p.seed = seed;
  p.expansion.expander = info.name;
  p.expansion.expander_version = info.version;
  DEMOGEN_ASSIGN_OR_RETURN(p.expansion.prompt, ExpandWithVocabulary(*expander, info.name, suite, sentence));
  DEMOGEN_ASSIGN_OR_RETURN(const tasks::TaskDefinition* task, suite.Find(p.expansion.prompt.task));
  DEMOGEN_ASSIGN_OR_RETURN(auto examples, section.GetStringArray("examples"));
  const auto example_seed = static_cast<uint64_t>(*section.GetInt("example_seed"));
  std::shared_ptr<Simulator> simulator;
  if (*section.GetString("plans") == "derived") {
    DEMOGEN_ASSIGN_OR_RETURN(simulator, CreateConfigured<Simulator>(config, registry, ""));
  }
  DEMOGEN_ASSIGN_OR_RETURN(p.fewshot, LearnFewShot(*expander, suite, examples, task->info.name, example_seed, simulator.get()));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::EpisodeSetup setup, task->SampleEpisode(seed));
  DEMOGEN_ASSIGN_OR_RETURN(p.plan, PlanEpisode(*expander, p.expansion.prompt, *task, setup));
  return p;
}

std::string ExpandedPromptJson(const ExpandedPrompt& prompt) { return Dump(PromptToJson(prompt), -1); }
std::string MotionPlanJson(const MotionPlan& plan) { return Dump(PlanToJson(plan), -1); }

std::string ExpansionText(const Expansion& e) {
  const ExpandedPrompt& p = e.prompt;
  return "sentence : " + p.instruction + "\n" + "text     : " + p.text + "\n" + "objects  : " + ListOrDash(p.objects) +
         "\n" + "actions  : " + ListOrDash(p.actions) + "\n" + "context  : " + ListOrDash(p.context) + "\n" +
         "task     : " + p.task + "\n" + "expander : " + e.expander + " " + e.expander_version + "\n";
}

std::string ExpansionJson(const Expansion& e) {
  ordered_json j = PromptToJson(e.prompt);
  j["expander"] = {{"plugin", e.expander}, {"version", e.expander_version}};
  return Dump(j);
}

std::string PlanPreviewText(const PlanPreview& p) {
  std::string out = ExpansionText(p.expansion);
  const FewShotChoice& f = p.fewshot;
  out += "examples : " + ListOrDash(f.sets) + " -> " + ListOrDash(f.example_tasks) + " (" +
         (f.target_among_examples ? "few-shot: " + p.expansion.prompt.task + " is among them"
                                  : "zero-shot: " + p.expansion.prompt.task + " is not among them") +
         ")\n";
  out += "scene    : " + p.expansion.prompt.task + ", episode seed " + std::to_string(p.seed) + "\n";
  out += "rationale: " + (p.plan.rationale.empty() ? std::string("-") : p.plan.rationale) + "\n";
  out += "steps    :\n";
  for (size_t i = 0; i < p.plan.steps.size(); ++i) {
    const PlanStep& s = p.plan.steps[i];
    char line[512];
    std::snprintf(line, sizeof line,
                  "  %2zu %-8s %-16s offset [%+.3f, %+.3f, %+.3f] gripper %+.1f gain %g tol %g max %d", i,
                  s.primitive.c_str(), s.entity.empty() ? "(world)" : s.entity.c_str(), s.offset[0], s.offset[1],
                  s.offset[2], s.gripper, s.gain, s.tolerance, s.max_steps);
    out += line;
    out += s.purpose.empty() ? "\n" : "  # " + s.purpose + "\n";
  }
  return out;
}

std::string PlanPreviewJson(const PlanPreview& p) {
  ordered_json j = {{"prompt", PromptToJson(p.expansion.prompt)},
                    {"task", p.expansion.prompt.task},
                    {"seed", p.seed},
                    {"examples", FewShotToJson(p.fewshot)},
                    {"plan", PlanToJson(p.plan)},
                    {"expander", {{"plugin", p.expansion.expander}, {"version", p.expansion.expander_version}}}};
  return Dump(j);
}

// ---- the job ------------------------------------------------------------------------------

Status RunGenerateJob(JobContext& context) {
  const RunConfig& config = context.config();
  DEMOGEN_ASSIGN_OR_RETURN(Config section, config.Section("generate"));
  DEMOGEN_ASSIGN_OR_RETURN(GenerateSettings g, ReadSettings(section, config.seed));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(auto expander, context.Create<PromptExpander>());
  DEMOGEN_ASSIGN_OR_RETURN(auto generator, context.Create<VideoGenerator>());
  DEMOGEN_ASSIGN_OR_RETURN(auto simulator, context.Create<Simulator>());
  const PluginInfo& expander_info = PluginOf(config, PromptExpander::kKind);
  const PluginInfo& generator_info = PluginOf(config, VideoGenerator::kKind);
  const PluginInfo& simulator_info = PluginOf(config, Simulator::kKind);

  // the few-shot boundary: vocabulary, sentence, matched task, then the examples
  DEMOGEN_ASSIGN_OR_RETURN(ExpandedPrompt prompt, ExpandWithVocabulary(*expander, expander_info.name, suite, g.sentence));
  DEMOGEN_ASSIGN_OR_RETURN(const tasks::TaskDefinition* task, suite.Find(prompt.task));
  DEMOGEN_ASSIGN_OR_RETURN(FewShotChoice fewshot, LearnFewShot(*expander, suite, g.examples, task->info.name, g.example_seed,
                                                               g.derived_plans ? simulator.get() : nullptr));
  HostLog().Info("generate: '" + g.sentence + "' -> " + task->info.name + " (" + prompt.text + "); examples " +
                 ListOrDash(fewshot.sets) + " = " + ListOrDash(fewshot.example_tasks) +
                 (fewshot.target_among_examples ? " (few-shot)" : " (zero-shot)") + "; " + std::to_string(g.demos) +
                 " demos with " + generator_info.name + " on " + simulator_info.name);

  // the simulator the generator drives, built once, watched by the host
  tasks::RecordingSimulator recorder(*simulator);
  Status built = recorder.Build(task->BuildScene());
  if (!built.ok()) return built.WithPrefix("building task '" + task->info.name + "' (" + task->source_file + ")");

  const fs::path run = context.run_dir().path();
  DEMOGEN_RETURN_IF_ERROR(MakeDirectory(run / "videos"));
  DEMOGEN_RETURN_IF_ERROR(MakeDirectory(run / "records"));
  const std::string provenance = "generated+" + generator_info.name;
  data::FramesInfo frames_info;
  frames_info.provenance = provenance;
  frames_info.compression_level = g.compression_level;
  frames_info.attributes = {{"sentence", g.sentence},
                            {"task", task->info.name},
                            {"expander", expander_info.name + " " + expander_info.version},
                            {"generator", generator_info.name + " " + generator_info.version},
                            {"simulator", simulator_info.name + " " + simulator_info.version},
                            {"camera", data::CameraJson(g.camera, "")},
                            {"config_hash", config.Hash()}};
  DEMOGEN_ASSIGN_OR_RETURN(data::FramesWriter frames, data::FramesWriter::Create(run / "frames.hdf5", frames_info));

  const ordered_json provenance_json = {{"frames", provenance},
                                        {"expander", PluginToJson(expander_info)},
                                        {"generator", PluginToJson(generator_info)},
                                        {"simulator", PluginToJson(simulator_info)},
                                        {"examples", FewShotToJson(fewshot)},
                                        {"config_hash", config.Hash()}};
  int accomplished = 0, planned = 0;
  ordered_json first_success_steps = ordered_json::array();
  ordered_json refused = ordered_json::array();
  std::string first_refusal;
  Progress progress("generate", g.demos, "demos");
  for (int i = 0; i < g.demos; ++i) {
    const uint64_t seed = g.first_seed + static_cast<uint64_t>(i);
    // demos are numbered in the order they are written: a scene the planner refuses has none
    const std::string name = "demo_" + std::to_string(planned);
    const std::string where = "scene " + std::to_string(i) + " (seed " + std::to_string(seed) + ")";
    DEMOGEN_ASSIGN_OR_RETURN(tasks::EpisodeSetup setup, task->SampleEpisode(seed));
    // a plan per demo: the scene differs with the seed
    auto plan = PlanEpisode(*expander, prompt, *task, setup);
    if (!plan.ok() && plan.status().code() == StatusCode::kInvalidArgument) {
      // the planner says no plan exists for this scene (a target out of reach, no example that
      // applies): recorded, no demo written, the other scenes go on
      HostLog().Warn(where + ": not planned: " + plan.status().message());
      if (first_refusal.empty()) first_refusal = where + ": " + plan.status().message();
      refused.push_back({{"index", i}, {"seed", seed}, {"reason", plan.status().message()}});
      DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(
          ordered_json{{"event", "generate.refused"}, {"index", i}, {"seed", seed}, {"reason", plan.status().message()}}.dump()));
      progress.Tick(1, task->info.name + " refused");
      continue;
    }
    if (!plan.ok()) return plan.status().WithPrefix(where + ": planning");
    ++planned;
    GenerateRequest request{prompt, *plan, task->BuildScene(), setup.layout, seed, g.camera, g.max_frames, g.frame_skip,
                            &recorder};
    auto demo = generator->Generate(request);
    if (!demo.ok()) return demo.status().WithPrefix(where + ": generating");
    if (demo->video.frames.empty()) return InternalError(where + ": " + generator_info.name + " returned no frames");
    nlohmann::json meta = nlohmann::json::parse(demo->metadata_json.empty() ? "{}" : demo->metadata_json, nullptr, false);
    if (meta.is_discarded() || !meta.is_object()) {
      return InternalError(where + ": " + generator_info.name + " metadata is not a JSON object: " + demo->metadata_json);
    }
    if (meta.contains("oracle_actions")) {
      HostLog().Warn(where + ": " + generator_info.name +
                     " recorded oracle actions in its metadata (records/" + name +
                     ".json only; frames.hdf5 holds none); this run is an oracle ablation");
    }
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<int64_t> sampled, SampledFrames(meta, generator_info.name));
    DEMOGEN_ASSIGN_OR_RETURN(tasks::Judgement judged, tasks::Judge(*task, setup, recorder.readouts()));

    // the video for people, the frames for the labeler
    data::VideoOptions video_options;
    video_options.fps = demo->video.fps > 0 ? demo->video.fps : 1.0 / (task->scene.physics.timestep * task->scene.physics.substeps);
    const fs::path video_path = run / "videos" / (name + ".mp4");
    auto codec = data::WriteVideo(video_path, demo->video, video_options);
    if (!codec.ok()) return codec.status().WithPrefix(where + ": writing the video");
    data::FramesDemoInfo frames_demo{{task->info.name, task->info.group, prompt.instruction}, seed, provenance, sampled};
    auto written = frames.WriteDemo(frames_demo, demo->video, demo->pose_video);
    if (!written.ok()) return written.status().WithPrefix(where + ": writing frames.hdf5");

    const Image& first = demo->video.frames.front();
    ordered_json record = {
        {"demo", name},
        {"index", i},  // the scene: seed = first_seed + index
        {"seed", seed},
        {"sentence", g.sentence},
        {"prompt", PromptToJson(prompt)},
        {"task", task->info.name},
        {"plan", PlanToJson(*plan)},
        {"provenance", provenance_json},
        {"generator_metadata", meta},
        {"frames", {{"count", demo->video.frames.size()},
                    {"fps", demo->video.fps},
                    {"width", first.width},
                    {"height", first.height},
                    {"pose_count", demo->pose_video.frames.size()},
                    {"sampled_count", sampled.empty() ? demo->video.frames.size() : sampled.size()},
                    {"hdf5", "frames.hdf5:data/" + *written},
                    {"video", "videos/" + name + ".mp4"},
                    {"codec", *codec}}},
        {"accomplished", judged.accomplished},
        {"first_success_step", judged.first_success_step ? ordered_json(*judged.first_success_step) : ordered_json()},
        {"accomplished_note", kAccomplishedNote}};
    DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("records/" + name + ".json", Dump(record) + "\n"));
    accomplished += judged.accomplished ? 1 : 0;
    first_success_steps.push_back(record["first_success_step"]);
    ordered_json metric = {{"event", "generate.demo"}, {"demo", name},       {"seed", seed},
                           {"frames", demo->video.frames.size()},           {"accomplished", judged.accomplished},
                           {"first_success_step", record["first_success_step"]}};
    if (meta.contains("executed_steps")) metric["executed_steps"] = meta["executed_steps"];
    DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(metric.dump()));
    progress.Tick(1, task->info.name + (judged.accomplished ? " ok" : " -"));
  }
  progress.Finish();
  if (planned == 0) {
    return InvalidArgumentError("no scene of '" + task->info.name + "' could be planned (" + std::to_string(g.demos) +
                                " tried); the first: " + first_refusal);
  }
  DEMOGEN_RETURN_IF_ERROR(frames.Commit());

  const Interval ci = WilsonInterval(accomplished, g.demos);
  const double rate = static_cast<double>(accomplished) / g.demos;
  ordered_json summary = {{"sentence", g.sentence},
                          {"prompt", PromptToJson(prompt)},
                          {"task", task->info.name},
                          {"n", g.demos},
                          {"first_seed", g.first_seed},
                          {"planned", planned},
                          {"refused", refused},
                          {"accomplished", accomplished},
                          {"rate", rate},
                          {"wilson95", {ci.low, ci.high}},
                          {"first_success_steps", first_success_steps},
                          {"accomplished_note", kAccomplishedNote},
                          {"example_tasks", fewshot.example_tasks},
                          {"provenance", provenance_json},
                          {"frames", "frames.hdf5"},
                          {"records", "records/"},
                          {"videos", "videos/"}};
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("summary.json", Dump(summary) + "\n"));
  if (!refused.empty()) {
    std::printf("%zu of %d scenes not planned (summary.json: refused); the first: %s\n", refused.size(), g.demos,
                first_refusal.c_str());
  }
  std::printf("generated %d demo%s of '%s' (task %s, %s from %s): %d/%d accomplished (%.2f, 95%% [%.2f, %.2f])\n%s\n",
              planned, planned == 1 ? "" : "s", g.sentence.c_str(), task->info.name.c_str(), fewshot.target_among_examples ? "few-shot" : "zero-shot",
              ListOrDash(fewshot.example_tasks).c_str(), accomplished, g.demos, rate, ci.low, ci.high,
              context.run_dir().File("summary.json").c_str());
  return OkStatus();
}

Job GenerateJob() {
  Job job;
  job.name = "generate";
  job.doc = "Generate demonstration videos of a task sentence (expand, plan per scene, render)";
  job.required_kinds = {std::string(PromptExpander::kKind), std::string(VideoGenerator::kKind),
                        std::string(Simulator::kKind)};
  job.run = RunGenerateJob;
  job.default_config = "generate.toml";
  job.flags = {
      {"sentence", "generate.sentence", "the task sentence, e.g. \"open the door\"", false, true},
      {"n", "generate.demos", "demonstrations to generate", false},
      {"first-seed", "generate.first_seed", "seed of demo 0 (demo i uses it + i)", false},
      {"examples", "generate.examples", "few-shot examples: other-fold, own-fold, or comma-separated task/set names", true},
      {"expander", "prompt_expander.plugin", "prompt expander plugin (expander-fewshot, expander-openai, ...)", false},
      {"generator", "video_generator.plugin", "video generator plugin (generator-render, ...)", false},
      {"simulator", "simulator.plugin", "simulator plugin (simulator-mujoco, simulator-bullet, ...)", false},
      {"width", "generate.width", "frame width", false},
      {"height", "generate.height", "frame height", false},
  };
  return job;
}

std::string GenerateSchema() { return std::string(kSchema) + CameraSchema(); }

}  // namespace demogen::core
