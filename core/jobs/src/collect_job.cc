// The collect job: expert demonstrations as robomimic HDF5 datasets plus mp4 videos, as in the
// paper's data collection (20 trials per task, epsilon-greedy p = 0.1, 500 steps).
#include "collect_job.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "demogen/core/data/dataset_writer.h"
#include "demogen/core/data/video_writer.h"
#include "demogen/core/logging.h"
#include "demogen/core/progress.h"
#include "demogen/core/text.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/play_scene.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/simulator.h"
#include "camera_settings.h"
#include "demogen/core/data/camera_metadata.h"
#include "experts_job.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSchema = R"schema(
[episodes]
type = "int"
doc = "demonstrations (trials) per task"
default = 20
min = 1
max = 100000

[epsilon]
type = "float"
doc = "probability that a step's action is replaced by a uniform random one"
default = 0.1
min = 0.0
max = 1.0

[noise_hold]
type = "int"
doc = "steps a random action is kept once drawn (1: the paper's one-step noise); longer holds move the hand visibly, e.g. data for a dynamics labeler"
default = 1
min = 1
max = 500

[policy]
type = "string"
doc = "who acts: \"expert\" (the task's scripted expert, epsilon-greedy) or \"play\" (task-agnostic robot play for a dynamics labeler: reaches toward random targets in [play_low, play_high] with random gripper commands, after up to play_prefix steps of the expert; provenance \"play\", never held out as expert validation)"
default = "expert"
choices = ["expert", "play"]

[play_low]
type = "float[]"
doc = "play: the lower corner (x, y, z, metres) of the box reach targets are drawn in (clipped to the task's gripper range)"
default = [-0.35, 0.40, 0.05]

[play_high]
type = "float[]"
doc = "play: the upper corner (x, y, z, metres) of the box reach targets are drawn in"
default = [0.35, 0.90, 0.35]

[play_prefix]
type = "int"
doc = "play: each episode first runs the task's epsilon-greedy expert for a number of steps drawn in [0, play_prefix] (0: play from the first step)"
default = 150
min = 0

[scenes]
type = "string"
doc = "where play happens: \"tasks\" (the scenes of collect.tasks) or \"random\" (robot play only: each episode a scene assembled at random from the asset library, configs/tasks/common: a fixture moved, turned and opened, an object placed; no task file is read; collect.episodes episodes in all, written as task \"play-scene\"). Absent: \"tasks\" (no default is written, so that the stage hashes of configs without it stay those of before)"
choices = ["tasks", "random"]

[play_segment]
type = "int"
doc = "play: the most steps of one reach (each draws 10 .. play_segment; the hand moves at most 1 cm per step)"
default = 120
min = 10

[max_steps]
type = "int"
doc = "steps per demonstration (the task horizon is 500)"
default = 500
min = 1
max = 500

[steps_after_success]
type = "int"
doc = "end a demonstration this many steps after its first success; -1 runs to max_steps"
default = -1
min = -1

[first_seed]
type = "int"
doc = "seed of the first demonstration; demo i uses first_seed + i (plus engine.seed)"
default = 0
min = 0

[images]
type = "bool"
doc = "render a frame per step into obs/<camera>_image"
default = true

[videos]
type = "bool"
doc = "also write an mp4 per demonstration for people to watch"
default = true

[camera]
type = "string"
doc = "camera name: the dataset key is obs/<camera>_image"
default = "agentview"

[compression_level]
type = "int"
doc = "deflate level of image datasets (0 none ... 9 smallest; 1 is much faster than 4 at 512x512)"
default = 4
min = 0
max = 9
)schema";

struct CollectSettings {
  int episodes = 20;
  double epsilon = 0.1;
  int noise_hold = 1;
  std::string policy = "expert";  // "expert" or "play": also the demos' provenance
  bool play() const { return policy == "play"; }
  bool random_scenes = false;  // collect.scenes = "random"
  tasks::PlayController::Settings play_settings;
  int max_steps = 500;
  int steps_after_success = -1;
  uint64_t first_seed = 0;
  bool images = true;
  bool videos = true;
  std::string camera_name;
  Camera camera;
  int compression_level = 4;
};

Expected<CollectSettings> ReadSettings(const Config& s, int64_t engine_seed) {
  CollectSettings c;
  c.episodes = static_cast<int>(*s.GetInt("episodes"));
  c.epsilon = *s.GetDouble("epsilon");
  c.noise_hold = static_cast<int>(*s.GetInt("noise_hold"));
  c.policy = *s.GetString("policy");  // one of the schema's choices
  const std::vector<double> low = *s.GetDoubleArray("play_low"), high = *s.GetDoubleArray("play_high");
  if (low.size() != 3 || high.size() != 3) {
    return InvalidArgumentError("collect.play_low and collect.play_high are 3 numbers each (x, y, z in metres), e.g. "
                                "play_low = [-0.35, 0.40, 0.05]");
  }
  for (size_t i = 0; i < 3; ++i) {
    if (!(low[i] < high[i])) {
      return InvalidArgumentError("collect.play_low must be below collect.play_high on every axis (axis " +
                                  std::to_string(i) + ": " + std::to_string(low[i]) + " >= " + std::to_string(high[i]) + ")");
    }
    c.play_settings.low[i] = low[i];
    c.play_settings.high[i] = high[i];
  }
  c.random_scenes = s.Has("scenes") && *s.GetString("scenes") == "random";
  if (c.random_scenes && !c.play()) {
    return InvalidArgumentError("collect.scenes = \"random\" needs collect.policy = \"play\": a scene assembled from "
                                "the asset library has no task, so no expert; set collect.policy = \"play\" or "
                                "collect.scenes = \"tasks\"");
  }
  // a random scene has no expert to run first
  c.play_settings.prefix = c.random_scenes ? 0 : static_cast<int>(*s.GetInt("play_prefix"));
  c.play_settings.max_segment = static_cast<int>(*s.GetInt("play_segment"));
  c.play_settings.epsilon = c.epsilon;
  c.max_steps = static_cast<int>(*s.GetInt("max_steps"));
  c.steps_after_success = static_cast<int>(*s.GetInt("steps_after_success"));
  c.first_seed = static_cast<uint64_t>(*s.GetInt("first_seed") + engine_seed);
  c.images = *s.GetBool("images");
  c.videos = *s.GetBool("videos");
  c.camera_name = *s.GetString("camera");
  DEMOGEN_ASSIGN_OR_RETURN(c.camera, ReadCamera(s, "collect"));
  c.compression_level = static_cast<int>(*s.GetInt("compression_level"));
  if (c.videos && !c.images) return InvalidArgumentError("collect.videos needs collect.images = true");
  return c;
}

// control steps per second of a scene (80 for MetaWorld: 0.0025 s x 5 substeps)
double ControlRate(const Scene& scene) { return 1.0 / (scene.physics.timestep * scene.physics.substeps); }

Status MakeDirectory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return UnavailableError("cannot create '" + dir.string() + "': " + ec.message());
  return OkStatus();
}

struct DemoOutcome {
  std::string name;  // demo_N
  bool success = false;
  int steps = 0;
  int first_success = -1;
};

// one demonstration: expert (epsilon-greedy) or play actions, streamed into the writer and the video
Expected<DemoOutcome> CollectDemo(tasks::TaskEnv& env, const CollectSettings& c, uint64_t seed,
                                  data::DatasetWriter& writer, const std::string& video_path) {
  DemoOutcome out;
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> obs, env.Reset(seed));
  tasks::EpsilonGreedyExpert expert(env.task(), c.epsilon, tasks::ExpertNoiseSeed(seed), c.noise_hold);
  tasks::PlayController play(&env.task(), c.play_settings, tasks::ExpertNoiseSeed(seed) ^ 0x5bd1e995ULL);
  DEMOGEN_RETURN_IF_ERROR(writer.BeginDemo({env.task().info, seed, c.policy}));
  std::unique_ptr<data::VideoWriter> video;
  if (c.videos) {
    data::VideoOptions options;
    options.fps = ControlRate(env.scene());  // one frame per control step: real time
    DEMOGEN_ASSIGN_OR_RETURN(data::VideoWriter v,
                             data::VideoWriter::Create(video_path, c.camera.width, c.camera.height, options));
    video = std::make_unique<data::VideoWriter>(std::move(v));
  }
  for (int t = 0; t < c.max_steps; ++t) {
    std::map<std::string, Image> frames;
    if (c.images) {
      DEMOGEN_ASSIGN_OR_RETURN(Image frame, env.simulator().Render(c.camera));
      if (video) DEMOGEN_RETURN_IF_ERROR(video->Write(frame));
      frames.emplace(c.camera_name, std::move(frame));
    }
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> action, c.play() ? play.Act(obs) : expert.Act(obs));
    DEMOGEN_ASSIGN_OR_RETURN(tasks::StepResult step, env.Step(action));
    DEMOGEN_RETURN_IF_ERROR(writer.AppendStep(obs, action, step.reward, step.success, frames));
    obs = std::move(step.observation);
    out.steps = t + 1;
    if (step.success && out.first_success < 0) {
      out.first_success = t + 1;
      out.success = true;
    }
    if (out.first_success > 0 && c.steps_after_success >= 0 && t + 1 >= out.first_success + c.steps_after_success) {
      break;
    }
  }
  DEMOGEN_ASSIGN_OR_RETURN(out.name, writer.EndDemo(obs));
  if (video) DEMOGEN_RETURN_IF_ERROR(video->Close());
  return out;
}

// robomimic filter keys (the last tenth, at least one of two or more, for validation), then the
// dataset is committed: only a committed file is taken as complete
Status CommitWithFilterKeys(data::DatasetWriter& writer, const std::vector<std::string>& demo_names) {
  size_t n_valid = demo_names.size() >= 2 ? std::max<size_t>(1, (demo_names.size() + 5) / 10) : 0;
  std::vector<std::string> train(demo_names.begin(), demo_names.end() - static_cast<long>(n_valid));
  std::vector<std::string> valid(demo_names.end() - static_cast<long>(n_valid), demo_names.end());
  DEMOGEN_RETURN_IF_ERROR(writer.SetFilterKey("train", train));
  if (!valid.empty()) DEMOGEN_RETURN_IF_ERROR(writer.SetFilterKey("valid", valid));
  return writer.Commit();
}

// the dataset of one task (or of the play scenes): env_args with the camera, provenance, rate
Expected<data::DatasetInfo> MakeDatasetInfo(JobContext& context, const CollectSettings& c, const std::string& backend,
                                            const std::string& task, int horizon, const nlohmann::json& where,
                                            double fps) {
  nlohmann::json kwargs = {{"simulator", backend},
                           {"horizon", horizon},
                           {"max_steps", c.max_steps},
                           {"epsilon", c.epsilon},
                           {"noise_hold", c.noise_hold},
                           {"policy", c.policy},
                           {"camera", nlohmann::json::parse(data::CameraJson(c.camera, c.camera_name))}};
  kwargs.update(where);
  DEMOGEN_ASSIGN_OR_RETURN(std::string env_args, data::MakeEnvArgs(task, 2, kwargs.dump()));
  data::DatasetInfo info;
  info.env_args = env_args;
  info.provenance = c.policy;
  info.fps = fps;
  info.compression_level = c.compression_level;
  info.attributes = {{"config_hash", context.config().Hash()}, {"simulator", backend}};
  return info;
}

// collect.scenes = "random": robot play, each episode in a scene assembled from the asset
// library (a scene that does not settle is skipped), into one dataset of task "play-scene"
Status CollectPlayScenes(JobContext& context, const CollectSettings& c, Simulator& simulator,
                         const std::string& task_directory, const std::string& backend, const fs::path& datasets,
                         const fs::path& videos, nlohmann::json* summary) {
  DEMOGEN_ASSIGN_OR_RETURN(tasks::AssetLibrary library, tasks::AssetLibrary::Load(task_directory));
  const std::string name = tasks::kPlaySceneTask;
  HostLog().Info("collect: " + std::to_string(c.episodes) + " play episodes in scenes assembled from " +
                 std::to_string(library.fixtures.size()) + " fixtures and " + std::to_string(library.objects.size()) +
                 " objects of " + task_directory + "/common on " + backend + ", " + std::to_string(c.camera.width) +
                 "x" + std::to_string(c.camera.height) + " frames");
  const fs::path file = datasets / (name + ".hdf5");
  std::unique_ptr<data::DatasetWriter> writer;
  if (c.videos) DEMOGEN_RETURN_IF_ERROR(MakeDirectory(videos / name));
  Progress progress("collect", c.episodes, "demos");
  std::vector<std::string> demo_names;
  nlohmann::json scenes = nlohmann::json::array();
  uint64_t seed = c.first_seed;
  int skipped = 0;
  for (int e = 0; e < c.episodes; ++e) {
    auto next = tasks::NextSettledPlayScene(simulator, library, seed);
    if (!next.ok()) return next.status().WithPrefix("collect: play scene " + std::to_string(e));
    skipped += static_cast<int>(next->seed - seed);
    seed = next->seed + 1;
    DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskEnv env, tasks::TaskEnv::Create(simulator, next->scene));
    if (writer == nullptr) {
      DEMOGEN_ASSIGN_OR_RETURN(data::DatasetInfo info,
                               MakeDatasetInfo(context, c, backend, name, next->scene.horizon,
                                               {{"scenes", "random"}, {"asset_library", task_directory + "/common"}},
                                               ControlRate(env.scene())));
      DEMOGEN_ASSIGN_OR_RETURN(data::DatasetWriter w, data::DatasetWriter::Create(file, info));
      writer = std::make_unique<data::DatasetWriter>(std::move(w));
    }
    std::string video = (videos / name / ("demo_" + std::to_string(e) + ".mp4")).string();
    auto demo = CollectDemo(env, c, next->seed, *writer, video);
    if (!demo.ok()) return demo.status().WithPrefix("play scene " + std::to_string(next->seed));
    demo_names.push_back(demo->name);
    scenes.push_back({{"demo", demo->name}, {"seed", next->seed}, {"fixture", next->assets[0]}, {"object", next->assets[1]}});
    progress.Tick(1, next->assets[0] + " + " + next->assets[1]);
  }
  progress.Finish();
  if (writer != nullptr) DEMOGEN_RETURN_IF_ERROR(CommitWithFilterKeys(*writer, demo_names));
  HostLog().Info("collect: " + std::to_string(skipped) +
                 " drawn scenes skipped (they did not settle: an object or the hand where a fixture stands, a part "
                 "pushed)");
  (*summary)["tasks"][name] = {{"dataset", file.string()}, {"demos", c.episodes}, {"successes", 0},
                               {"scenes_skipped", skipped}, {"scenes", scenes}};
  nlohmann::json metric = {{"event", "collect.task"}, {"task", name}, {"demos", c.episodes}, {"successes", 0},
                           {"dataset", file.string()}};
  return context.run_dir().AppendMetric(metric.dump());
}

}  // namespace

Status RunCollectJob(JobContext& context) {
  DEMOGEN_ASSIGN_OR_RETURN(Config section, context.config().Section("collect"));
  DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskSuite suite, LoadSuite(section));
  DEMOGEN_ASSIGN_OR_RETURN(CollectSettings c, ReadSettings(section, context.config().seed));
  std::vector<const tasks::TaskDefinition*> selected;
  if (!c.random_scenes) {
    DEMOGEN_ASSIGN_OR_RETURN(auto names, section.GetStringArray("tasks"));
    DEMOGEN_ASSIGN_OR_RETURN(selected, SelectTasks(suite, names));
  }
  DEMOGEN_ASSIGN_OR_RETURN(auto simulator, context.Create<Simulator>());
  const std::string backend = context.config().plugins.at("simulator").info->name;
  const fs::path datasets = fs::path(context.run_dir().path()) / "datasets";
  const fs::path videos = fs::path(context.run_dir().path()) / "videos";
  DEMOGEN_RETURN_IF_ERROR(MakeDirectory(datasets));
  nlohmann::json summary = {{"simulator", backend}, {"episodes_per_task", c.episodes}, {"epsilon", c.epsilon},
                            {"noise_hold", c.noise_hold}, {"policy", c.policy},
                            {"scenes", c.random_scenes ? "random" : "tasks"},
                            {"config_hash", context.config().Hash()}, {"tasks", nlohmann::json::object()}};
  if (c.random_scenes) {
    if (auto names = section.GetStringArray("tasks"); names.ok() && *names != std::vector<std::string>{"all"}) {
      HostLog().Warn("collect: collect.tasks (" + Join(*names) +
                     ") is not read with collect.scenes = \"random\": each episode plays in a scene assembled from the "
                     "asset library");
    }
    DEMOGEN_RETURN_IF_ERROR(CollectPlayScenes(context, c, *simulator, suite.directory(), backend, datasets, videos, &summary));
    DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("collect.json", summary.dump(2) + "\n"));
    std::printf("collected %d play episodes in random scenes in %s\n", c.episodes, datasets.string().c_str());
    return OkStatus();
  }

  HostLog().Info("collect: " + std::to_string(selected.size()) + " tasks x " + std::to_string(c.episodes) +
                 (c.play() ? " play episodes" : " demos") + " on " + backend + ", epsilon " + std::to_string(c.epsilon) +
                 (c.noise_hold > 1 ? " held " + std::to_string(c.noise_hold) + " steps" : "") + ", " +
                 std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) + " frames");
  Progress progress("collect", static_cast<int64_t>(selected.size()) * c.episodes, "demos");
  for (const tasks::TaskDefinition* task : selected) {
    DEMOGEN_ASSIGN_OR_RETURN(tasks::TaskEnv env, tasks::TaskEnv::Create(*simulator, *task));
    DEMOGEN_ASSIGN_OR_RETURN(data::DatasetInfo info, MakeDatasetInfo(context, c, backend, task->info.name, task->horizon,
                                                                     {{"task_file", task->source_file}},
                                                                     ControlRate(env.scene())));
    const fs::path file = datasets / (task->info.name + ".hdf5");
    DEMOGEN_ASSIGN_OR_RETURN(data::DatasetWriter writer, data::DatasetWriter::Create(file, info));
    if (c.videos) DEMOGEN_RETURN_IF_ERROR(MakeDirectory(videos / task->info.name));
    int successes = 0;
    std::vector<std::string> demo_names;
    for (int e = 0; e < c.episodes; ++e) {
      const uint64_t seed = c.first_seed + static_cast<uint64_t>(e);
      std::string video = (videos / task->info.name / ("demo_" + std::to_string(e) + ".mp4")).string();
      auto demo = CollectDemo(env, c, seed, writer, video);
      if (!demo.ok()) return demo.status().WithPrefix(task->info.name + " demo " + std::to_string(e));
      successes += demo->success ? 1 : 0;
      demo_names.push_back(demo->name);
      progress.Tick(1, task->info.name);
    }
    DEMOGEN_RETURN_IF_ERROR(CommitWithFilterKeys(writer, demo_names));
    summary["tasks"][task->info.name] = {{"dataset", file.string()}, {"demos", c.episodes}, {"successes", successes}};
    nlohmann::json metric = {{"event", "collect.task"}, {"task", task->info.name}, {"demos", c.episodes},
                             {"successes", successes}, {"dataset", file.string()}};
    DEMOGEN_RETURN_IF_ERROR(context.run_dir().AppendMetric(metric.dump()));
  }
  progress.Finish();
  DEMOGEN_RETURN_IF_ERROR(context.run_dir().WriteFile("collect.json", summary.dump(2) + "\n"));
  std::printf("collected %zu task datasets in %s\n", selected.size(), datasets.string().c_str());
  return OkStatus();
}

Job CollectJob() {
  Job job;
  job.name = "collect";
  job.doc = "Collect expert demonstrations (robomimic HDF5 datasets and mp4 videos)";
  job.required_kinds = {"simulator"};
  job.run = RunCollectJob;
  job.default_config = "collect.toml";
  job.flags = TaskSetFlags("collect", "demonstrations per task");
  job.flags.push_back({"noise-hold", "collect.noise_hold", "steps a random action is kept once drawn", false});
  job.flags.push_back({"width", "collect.width", "frame width", false});
  job.flags.push_back({"height", "collect.height", "frame height", false});
  return job;
}

std::string CollectSchema() { return TaskSetSchema() + kSchema + CameraSchema(); }

}  // namespace demogen::core
