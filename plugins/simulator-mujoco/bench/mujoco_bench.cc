// bench-simulator-mujoco: what the plugin boundary costs, and what a frame costs.
//
//   env-steps/s   the plugin's Step (5 substeps, loaded through the host's registry) versus
//                 raw mj_step x5 on the very same generated MJCF
//   frames/s      the plugin's Render at 128x128 and 512x512 (fast settings)
//
// It prints the figures, then the plugin/raw ratio and the reference numbers of
// performance-and-ecosystem.md §A1/§A3 they stand against.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "demogen/config.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/host_context.h"
#include "demogen/mujoco/mjcf_builder.h"
#include "demogen/simulator.h"

namespace {

using namespace demogen;

class StderrLogger final : public Logger {
 public:
  void Log(LogLevel level, std::string_view message) override {
    if (level >= LogLevel::kInfo)
      std::fprintf(stderr, "[simulator-mujoco] %.*s\n", int(message.size()), message.data());
  }
};

class BenchHost final : public HostContext {
 public:
  Logger& logger() override { return logger_; }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }

 private:
  StderrLogger logger_;
};

Geom Box(const std::string& name, Vec3 half, Vec3 pos, Rgba rgba) {
  Geom g;
  g.name = name;
  g.type = GeomType::kBox;
  g.size = half;
  g.pose.pos = pos;
  g.rgba = rgba;
  return g;
}

// a MetaWorld-like scene: floor, table, four retaining walls, a puck, a hinged door, a drawer
Scene BenchScene() {
  Scene s;
  s.name = "bench";
  Body floor{.name = "floor"};
  floor.geoms.push_back(Box("floor", {3, 3, 0.01}, {0, 0, -0.923}, {0.4f, 0.4f, 0.45f, 1}));
  Body table{.name = "tablelink", .pose = {{0, 0.6, 0}, {1, 0, 0, 0}}};
  table.geoms.push_back(Box("table_top", {0.7, 0.4, 0.46}, {0, 0, -0.46}, {0.6f, 0.45f, 0.3f, 1}));
  Body walls{.name = "RetainingWall", .pose = {{0, 0.6, 0.06}, {1, 0, 0, 0}}};
  walls.geoms.push_back(Box("wall_front", {0.7, 0.01, 0.06}, {0, -0.39, 0}, {0.7f, 0.7f, 0.7f, 1}));
  walls.geoms.push_back(Box("wall_back", {0.7, 0.01, 0.06}, {0, 0.39, 0}, {0.7f, 0.7f, 0.7f, 1}));
  walls.geoms.push_back(Box("wall_left", {0.01, 0.38, 0.06}, {-0.69, 0, 0}, {0.7f, 0.7f, 0.7f, 1}));
  walls.geoms.push_back(Box("wall_right", {0.01, 0.38, 0.06}, {0.69, 0, 0}, {0.7f, 0.7f, 0.7f, 1}));
  Body puck{.name = "obj", .pose = {{0.1, 0.65, 0.02}, {1, 0, 0, 0}}};
  puck.joints.push_back(Joint{.name = "obj_free", .type = JointType::kFree});
  Geom cyl;
  cyl.name = "objGeom";
  cyl.type = GeomType::kCylinder;
  cyl.size = {0.02, 0.02, 0};
  cyl.rgba = {1, 0, 0, 1};
  puck.geoms.push_back(cyl);
  Body door{.name = "door", .pose = {{-0.3, 0.85, 0.15}, {1, 0, 0, 0}}};
  door.joints.push_back(Joint{.name = "doorjoint",
                              .type = JointType::kHinge,
                              .axis = {0, 0, 1},
                              .anchor = {-0.18, 0, 0},
                              .limited = true,
                              .lower = -2,
                              .upper = 0,
                              .damping = 1});
  door.geoms.push_back(Box("door_leaf", {0.18, 0.01, 0.12}, {0, 0, 0}, {0.3f, 0.32f, 0.35f, 1}));
  Body drawer{.name = "drawer", .pose = {{0.3, 0.85, 0.05}, {1, 0, 0, 0}}};
  drawer.joints.push_back(Joint{.name = "drawer_slide",
                                .type = JointType::kSlide,
                                .axis = {0, 1, 0},
                                .limited = true,
                                .lower = -0.2,
                                .upper = 0,
                                .damping = 5});
  drawer.geoms.push_back(Box("drawer_box", {0.1, 0.1, 0.04}, {0, 0, 0}, {0.4f, 0.65f, 0.4f, 1}));
  s.bodies = {floor, table, walls, puck, door, drawer};
  s.sites.push_back(
      Site{.name = "goal", .pos = {0.0, 0.8, 0.1}, .radius = 0.02, .rgba = {0, 1, 0, 1}});
  return s;
}

// a bounded pseudo-random walk of the mocap target, the same for plugin and raw runs
Control NextControl(int t) {
  Control c;
  c.mocap = {0.25 * std::sin(0.013 * t), 0.6 + 0.15 * std::sin(0.007 * t),
             0.15 + 0.05 * std::sin(0.011 * t)};
  c.grip = std::sin(0.05 * t) > 0 ? 1 : -1;
  return c;
}

struct PluginFixture {
  core::PluginRegistry registry;
  BenchHost host;
  std::shared_ptr<void> owner;
  Simulator* sim = nullptr;
  std::string error;

  PluginFixture() {
    auto loaded = registry.LoadLibrary(DEMOGEN_PLUGIN_DIR "/libsimulator-mujoco.so");
    if (!loaded.ok() || loaded->empty()) {
      error = loaded.ok() ? "library has no plugin" : loaded.status().ToString();
      return;
    }
    auto made = registry.CreateRaw(*loaded->front(), Config(), host);
    if (!made.ok()) {
      error = made.status().ToString();
      return;
    }
    owner = std::move(*made);
    sim = static_cast<Simulator*>(owner.get());
    Status built = sim->Build(BenchScene());
    if (built.ok()) built = sim->Reset(Layout{});
    if (!built.ok()) error = built.ToString();
  }
};

PluginFixture& Plugin() {
  static auto* fixture = new PluginFixture;
  return *fixture;
}

void BM_PluginStep(benchmark::State& state) {
  PluginFixture& f = Plugin();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  (void)f.sim->Reset(Layout{});
  int t = 0;
  for (auto _ : state) {
    Status s = f.sim->Step(NextControl(t++));
    if (!s.ok()) {
      state.SkipWithError(s.ToString().c_str());
      return;
    }
    if (t % 500 == 0) (void)f.sim->Reset(Layout{});
  }
  state.SetItemsProcessed(state.iterations());
}
// stepping is single-threaded: per-thread CPU time keeps other load on the machine out
BENCHMARK(BM_PluginStep)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->Repetitions(3);

void BM_PluginStepAndRead(benchmark::State& state) {
  PluginFixture& f = Plugin();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  (void)f.sim->Reset(Layout{});
  int t = 0;
  for (auto _ : state) {
    (void)f.sim->Step(NextControl(t++));
    auto r = f.sim->Read();
    benchmark::DoNotOptimize(r);
    if (t % 500 == 0) (void)f.sim->Reset(Layout{});
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PluginStepAndRead)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->Repetitions(3);

void BM_RawMjStep(benchmark::State& state) {
  auto model = mujoco::CompileScene(BenchScene(), mujoco::MjcfOptions{});
  if (!model.ok()) {
    state.SkipWithError(model.status().ToString().c_str());
    return;
  }
  mjModel* m = model->get();
  mjData* d = mj_makeData(m);
  const int mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "mocap")];
  const int hand_q = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "hand_free")];
  auto reset = [&] {
    mj_resetData(m, d);
    const double start[3] = {0, 0.6, 0.2};
    for (int i = 0; i < 3; ++i) d->qpos[hand_q + i] = d->mocap_pos[3 * mocap + i] = start[i];
    d->ctrl[0] = -1;
    d->ctrl[1] = 1;
    for (int i = 0; i < 250; ++i) mj_step(m, d);
  };
  reset();
  int t = 0;
  for (auto _ : state) {
    Control c = NextControl(t++);
    for (int i = 0; i < 3; ++i) d->mocap_pos[3 * mocap + i] = c.mocap[i];
    d->ctrl[0] = c.grip;
    d->ctrl[1] = -c.grip;
    for (int i = 0; i < 5; ++i) mj_step(m, d);
    if (t % 500 == 0) reset();
  }
  state.SetItemsProcessed(state.iterations());
  mj_deleteData(d);
}
BENCHMARK(BM_RawMjStep)->Unit(benchmark::kMicrosecond)->MinTime(1.0)->Repetitions(3);

void BM_Render(benchmark::State& state) {
  PluginFixture& f = Plugin();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  Camera camera;
  camera.width = camera.height = static_cast<int>(state.range(0));
  camera.high_quality = state.range(1) != 0;
  auto first = f.sim->Render(camera);  // context and uploads are not timed
  if (!first.ok()) {
    state.SkipWithError(first.status().ToString().c_str());
    return;
  }
  for (auto _ : state) {
    auto frame = f.sim->Render(camera);
    benchmark::DoNotOptimize(frame);
  }
  state.SetItemsProcessed(state.iterations());
}
// llvmpipe rasterises on threads of its own: wall-clock time
BENCHMARK(BM_Render)
    ->Args({128, 0})
    ->Args({512, 0})
    ->Args({512, 1})
    ->ArgNames({"size", "hq"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->Repetitions(3)
    ->UseRealTime();

// keeps the median items/s of every benchmark ("BM_Render/size:128/hq:0") for the summary
class SummaryReporter final : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Aggregate || run.aggregate_name != "median")
        continue;
      auto it = run.counters.find("items_per_second");
      if (it == run.counters.end()) continue;
      std::string key = run.run_name.function_name;
      if (!run.run_name.args.empty()) key += "/" + run.run_name.args;
      rates[key] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> rates;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  auto rate = [&](const std::string& name) {
    auto it = reporter.rates.find(name);
    return it == reporter.rates.end() ? 0.0 : it->second;
  };
  const double plugin = rate("BM_PluginStep"), raw = rate("BM_RawMjStep");
  const double read = rate("BM_PluginStepAndRead");
  const double f128 = rate("BM_Render/size:128/hq:0"), f512 = rate("BM_Render/size:512/hq:0");
  const double hq512 = rate("BM_Render/size:512/hq:1");
  std::printf("\nsummary (medians of 3; stepping in CPU time, rendering in wall time)\n");
  if (plugin > 0 && raw > 0) {
    std::printf("  env-steps/s  plugin %.0f  raw mj_step x5 %.0f  plugin/raw = %.3f\n", plugin, raw,
                plugin / raw);
    std::printf("               plugin Step+Read %.0f\n", read);
    std::printf(
        "               reference: MetaWorld (Python) ~450/s; raw MuJoCo 2.2.2 Sawyer ~12,900/s\n");
  }
  if (f128 > 0 || f512 > 0) {
    std::printf(
        "  render       128x128 %.2f ms/frame (%.0f fps)  512x512 %.2f ms/frame (%.0f fps)\n",
        f128 > 0 ? 1e3 / f128 : 0.0, f128, f512 > 0 ? 1e3 / f512 : 0.0, f512);
    std::printf("               512x512 high quality (shadows, skybox, 4x MSAA) %.2f ms/frame\n",
                hq512 > 0 ? 1e3 / hq512 : 0.0);
    std::printf(
        "               reference: OSMesa fast settings 6-9 ms (128) / 12-14 ms (512); EGL GPU < 1 "
        "ms\n");
  }
  return 0;
}
