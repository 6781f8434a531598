// The simulator-mujoco plugin, created through the host's plugin registry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "demogen/config.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/host_context.h"
#include "demogen/simulator.h"
#include "test_scenes.h"

namespace demogen {
namespace {

using ::testing::HasSubstr;

// keeps every log line so tests can look at them
class RecordingLogger final : public Logger {
 public:
  void Log(LogLevel level, std::string_view message) override {
    std::lock_guard<std::mutex> lock(mutex_);
    lines_.emplace_back(message);
    if (level >= LogLevel::kInfo)
      std::fprintf(stderr, "[simulator-mujoco] %.*s\n", int(message.size()), message.data());
  }
  int Count(const std::string& needle) const {
    std::lock_guard<std::mutex> lock(mutex_);
    int n = 0;
    for (const auto& l : lines_) n += l.find(needle) != std::string::npos;
    return n;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

class TestHost final : public HostContext {
 public:
  Logger& logger() override { return logger_; }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }
  RecordingLogger logger_;
};

// the plugin library is loaded once per process, as the host does (libraries never unload)
core::PluginRegistry& Registry() {
  static auto* registry = new core::PluginRegistry;
  return *registry;
}

const core::PluginInfo& MujocoPlugin() {
  static const core::PluginInfo* info = [] {
    auto loaded = Registry().LoadLibrary(DEMOGEN_PLUGIN_DIR "/libsimulator-mujoco.so");
    EXPECT_TRUE(loaded.ok()) << loaded.status().ToString();
    if (!loaded.ok() || loaded->empty()) return static_cast<const core::PluginInfo*>(nullptr);
    return loaded->front();
  }();
  if (info == nullptr) throw std::runtime_error("libsimulator-mujoco.so did not load");
  return *info;
}

struct Made {
  std::unique_ptr<TestHost> host;
  std::shared_ptr<void> owner;
  Simulator* sim = nullptr;
};

Expected<Made> MakeSimulator(const Config& config = Config()) {
  Made made;
  made.host = std::make_unique<TestHost>();
  auto raw = Registry().CreateRaw(MujocoPlugin(), config, *made.host);
  if (!raw.ok()) return raw.status();
  made.owner = std::move(*raw);
  made.sim = static_cast<Simulator*>(made.owner.get());
  return made;
}

class MujocoSimulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = MakeSimulator();
    ASSERT_TRUE(made.ok()) << made.status().ToString();
    made_ = std::move(*made);
    sim_ = made_.sim;
    ASSERT_TRUE(sim_->Build(testing::WorkScene()).ok());
  }
  void TearDown() override { made_.owner.reset(); }

  Readout ReadOk() {
    auto r = sim_->Read();
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : Readout{};
  }

  // one control period of a MetaWorld action: mocap += 0.01 * a, clipped to the hand box
  Status Act(Vec3* mocap, Vec3 a, double grip) {
    for (int i = 0; i < 3; ++i) (*mocap)[i] += 0.01 * a[i];
    Control c;
    c.mocap = *mocap;
    c.grip = grip;
    return sim_->Step(c);
  }

  Made made_;
  Simulator* sim_ = nullptr;
};

TEST(MujocoPluginTest, DescriptorIsASimulatorNamedMujoco) {
  const core::PluginInfo& info = MujocoPlugin();
  EXPECT_EQ(info.kind, "simulator");
  EXPECT_EQ(info.name, "simulator-mujoco");
  EXPECT_THAT(info.schema_text, HasSubstr("[render_backend]"));
  EXPECT_THAT(info.schema_text, HasSubstr("choices = [\"auto\", \"osmesa\", \"egl\"]"));
}

TEST(MujocoPluginTest, RejectsAnUnknownRenderBackend) {
  auto config = Config::Parse("render_backend = \"vulkan\"\n");
  ASSERT_TRUE(config.ok());
  auto made = MakeSimulator(*config);
  ASSERT_FALSE(made.ok());
  EXPECT_THAT(made.status().message(), HasSubstr("render_backend"));
  EXPECT_THAT(made.status().message(), HasSubstr("vulkan"));
}

TEST(MujocoPluginTest, CallsOutOfOrderAreFailedPrecondition) {
  auto made = MakeSimulator();
  ASSERT_TRUE(made.ok());
  Simulator* sim = made->sim;
  EXPECT_EQ(sim->Reset(Layout{}).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(sim->Build(testing::WorkScene()).ok());
  Status step = sim->Step(Control{});
  EXPECT_EQ(step.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(step.message(), HasSubstr("before Reset"));
  EXPECT_EQ(sim->Read().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(sim->SaveState().status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(sim->Render(Camera{}).status().code(), StatusCode::kFailedPrecondition);
}

TEST(MujocoPluginTest, BuildNamesTheOffendingGeom) {
  auto made = MakeSimulator();
  ASSERT_TRUE(made.ok());
  Scene scene = testing::WorkScene();
  scene.bodies.back().geoms[0].size = {0.08, 0, 0.03};
  Status s = made->sim->Build(scene);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("geom 'slider_geom' of body 'slider'"));
}

TEST(MujocoPluginTest, BuildReportsMujocoErrorsWithTheBody) {
  auto made = MakeSimulator();
  ASSERT_TRUE(made.ok());
  // a moving body whose geoms weigh nothing: only MuJoCo's compiler notices
  Scene scene = testing::WorkScene();
  for (Body& b : scene.bodies) {
    if (b.name == "door") b.geoms[0].density = 0;
  }
  Status s = made->sim->Build(scene);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("MuJoCo rejected the scene"));
  EXPECT_THAT(s.message(), HasSubstr("mass and inertia"));
  EXPECT_THAT(s.message(), HasSubstr("door"));
}

TEST_F(MujocoSimulatorTest, ResetSettlesTheHandAtTheMocapTarget) {
  Layout layout;
  layout.mocap = {0, 0.6, 0.2};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = ReadOk();
  std::printf("settled hand (%.5f, %.5f, %.5f), tips z %.5f %.5f, t = %.4f\n", r.hand[0], r.hand[1],
              r.hand[2], r.right_tip[2], r.left_tip[2], r.time);
  // a floating hand hangs a little below its target on the soft weld (no arm to push it)
  EXPECT_NEAR(r.hand[0], 0.0, 0.002);
  EXPECT_NEAR(r.hand[1], 0.6, 0.002);
  EXPECT_NEAR(r.hand[2], 0.2, 0.006);
  EXPECT_LT(r.hand[2], 0.2);
  // 50 control periods of 5 substeps at 2.5 ms
  EXPECT_NEAR(r.time, 0.625, 1e-9);
  // fingertips 4.5 cm below the hand, 10 cm apart when open (observation 1.0)
  EXPECT_NEAR(r.right_tip[2], r.hand[2] - 0.045, 1e-3);
  EXPECT_NEAR(r.left_tip[2], r.hand[2] - 0.045, 1e-3);
  EXPECT_NEAR(r.left_tip[1] - r.right_tip[1], 0.1, 1e-3);
}

TEST_F(MujocoSimulatorTest, HandFollowsTheMocapWithALag) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  const double x0 = ReadOk().hand[0];
  Vec3 mocap{0, 0.6, 0.2};
  std::vector<double> moved;
  for (int t = 0; t < 5; ++t) {
    ASSERT_TRUE(Act(&mocap, {1, 0, 0}, -1).ok());
    moved.push_back(ReadOk().hand[0] - x0);
  }
  for (int t = 0; t < 15; ++t) ASSERT_TRUE(Act(&mocap, {0, 0, 0}, -1).ok());
  const double settled = ReadOk().hand[0] - x0;
  std::printf(
      "hand x moved (mm): %.1f %.1f %.1f %.1f %.1f, after 15 more steps %.1f (MetaWorld: 0.6 2.8 "
      "6.6 11.9 18.4 -> 42-44)\n",
      1e3 * moved[0], 1e3 * moved[1], 1e3 * moved[2], 1e3 * moved[3], 1e3 * moved[4],
      1e3 * settled);
  for (size_t i = 1; i < moved.size(); ++i) EXPECT_GT(moved[i], moved[i - 1]);
  EXPECT_LT(moved[4], 0.05);  // it lags the 5 cm the mocap moved
  EXPECT_NEAR(settled, 0.05, 0.005);
}

TEST_F(MujocoSimulatorTest, GripperClosesWithPositiveGrip) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  Vec3 mocap{0, 0.6, 0.2};
  auto openness = [&] {
    Readout r = ReadOk();
    double dy = r.left_tip[1] - r.right_tip[1], dz = r.left_tip[2] - r.right_tip[2];
    return std::min(1.0, std::sqrt(dy * dy + dz * dz) / 0.1);
  };
  EXPECT_NEAR(openness(), 1.0, 0.01);
  for (int t = 0; t < 60; ++t) ASSERT_TRUE(Act(&mocap, {0, 0, 0}, 1).ok());
  std::printf("gripper openness after 60 closing steps: %.3f (MetaWorld fully closed: 0.297)\n",
              openness());
  EXPECT_NEAR(openness(), 0.3, 0.02);
}

TEST_F(MujocoSimulatorTest, PushingMovesASlideJoint) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  // joints in Scene order: box_free (7), door_hinge, slider_y
  ASSERT_EQ(ReadOk().joints.size(), 9u);
  EXPECT_DOUBLE_EQ(ReadOk().joints[8], 0.0);
  Vec3 mocap{0, 0.6, 0.2};
  for (int t = 0; t < 15; ++t) ASSERT_TRUE(Act(&mocap, {0, 0, -1}, -1).ok());  // down to z = 0.05
  for (int t = 0; t < 15; ++t) ASSERT_TRUE(Act(&mocap, {0, 1, 0}, -1).ok());  // then 15 cm along +y
  for (int t = 0; t < 10; ++t) ASSERT_TRUE(Act(&mocap, {0, 0, 0}, -1).ok());
  Readout r = ReadOk();
  std::printf("slider pushed to %.4f m, hand at (%.3f, %.3f, %.3f)\n", r.joints[8], r.hand[0],
              r.hand[1], r.hand[2]);
  EXPECT_GT(r.joints[8], 0.02);
  // the slider body moved with its joint
  EXPECT_NEAR(r.bodies.back().pos[1], 0.72 + r.joints[8], 1e-9);
  EXPECT_NEAR(r.bodies.back().pos[2], 0.031, 1e-9);
}

TEST_F(MujocoSimulatorTest, LayoutPlacesBodiesJointsAndSites) {
  Layout layout;
  layout.body_positions = {{"box", {-0.2, 0.7, 0.02}}, {"door", {-0.3, 0.9, 0.13}}};
  layout.joint_positions = {{"door_hinge", -0.5}};
  layout.site_positions = {{"goal", {0.1, 0.8, 0.2}}};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = ReadOk();
  ASSERT_EQ(r.sites.size(), 2u);
  EXPECT_NEAR(r.sites[0][0], 0.1, 1e-12);
  EXPECT_NEAR(r.sites[0][2], 0.2, 1e-12);
  EXPECT_NEAR(r.bodies[3].pos[0], -0.2, 1e-3);  // the free box sits where it was put
  EXPECT_NEAR(r.bodies[3].pos[2], 0.02, 2e-3);
  EXPECT_NEAR(r.joints[7], -0.5, 0.01);  // the door kept its angle (damped)
  // the door's origin turns about its hinge, which sits 15 cm to its -x side at y = 0.9
  EXPECT_NEAR(r.bodies[4].pos[1], 0.9 - 0.15 * std::sin(-r.joints[7]), 1e-9);

  // the next Reset starts again from the built scene
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  EXPECT_NEAR(ReadOk().bodies[4].pos[1], 0.85, 1e-12);
  EXPECT_NEAR(ReadOk().sites[0][0], 0.0, 1e-12);

  Layout bad;
  bad.body_positions = {{"no_such_body", {0, 0, 0}}};
  Status s = sim_->Reset(bad);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("no_such_body"));
}

TEST_F(MujocoSimulatorTest, SiteDeclaredAtTheOriginFollowsItsLayout) {
  // a world site compiled at (0, 0, 0) shares the world's frame in MuJoCo; once a layout
  // moves it, it must read back where it was put
  Scene scene = testing::TableScene("origin-site");
  Site marker;
  marker.name = "marker";
  scene.sites.push_back(marker);
  ASSERT_TRUE(sim_->Build(scene).ok());
  Layout layout;
  layout.site_positions = {{"marker", {0.1, 0.7, 0.05}}};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = ReadOk();
  ASSERT_FALSE(r.sites.empty());
  EXPECT_NEAR(r.sites.back()[0], 0.1, 1e-12);
  EXPECT_NEAR(r.sites.back()[1], 0.7, 1e-12);
  EXPECT_NEAR(r.sites.back()[2], 0.05, 1e-12);
}

TEST_F(MujocoSimulatorTest, RejectsNonFiniteControls) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  Control c;
  c.mocap = {0, std::nan(""), 0.2};
  Status s = sim_->Step(c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("non-finite"));
  c.mocap = {0, 0.6, 0.2};
  c.grip = INFINITY;
  EXPECT_EQ(sim_->Step(c).code(), StatusCode::kInvalidArgument);
  EXPECT_NEAR(ReadOk().time, 0.625, 1e-9);  // nothing was stepped
}

// a fixed, varied control sequence
Control Scripted(int t) {
  Control c;
  c.mocap = {0.1 * std::sin(0.1 * t), 0.6 + 0.1 * std::sin(0.05 * t),
             0.12 + 0.06 * std::cos(0.07 * t)};
  c.grip = t % 40 < 20 ? 1 : -1;
  return c;
}

void ExpectSameReadout(const Readout& a, const Readout& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.hand, b.hand);
  EXPECT_EQ(a.right_tip, b.right_tip);
  EXPECT_EQ(a.left_tip, b.left_tip);
  EXPECT_EQ(a.sites, b.sites);
  EXPECT_EQ(a.joints, b.joints);
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (size_t i = 0; i < a.bodies.size(); ++i) {
    EXPECT_EQ(a.bodies[i].pos, b.bodies[i].pos);
    EXPECT_EQ(a.bodies[i].quat, b.bodies[i].quat);
  }
}

TEST_F(MujocoSimulatorTest, SameLayoutAndControlsGiveIdenticalReadouts) {
  Layout layout;
  layout.body_positions = {{"box", {0.05, 0.65, 0.02}}};
  std::vector<Readout> first;
  ASSERT_TRUE(sim_->Reset(layout).ok());
  for (int t = 0; t < 120; ++t) {
    ASSERT_TRUE(sim_->Step(Scripted(t)).ok());
    first.push_back(ReadOk());
  }
  ASSERT_TRUE(sim_->Reset(layout).ok());
  for (int t = 0; t < 120; ++t) {
    ASSERT_TRUE(sim_->Step(Scripted(t)).ok());
    ExpectSameReadout(ReadOk(), first[t]);
  }
  // the controls did something
  EXPECT_NE(first.front().hand, first.back().hand);
}

TEST_F(MujocoSimulatorTest, RestoredStateReplaysBitForBit) {
  Layout layout;
  layout.site_positions = {{"goal", {0.2, 0.7, 0.15}}};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  for (int t = 0; t < 40; ++t) ASSERT_TRUE(sim_->Step(Scripted(t)).ok());
  auto saved = sim_->SaveState();
  ASSERT_TRUE(saved.ok());
  EXPECT_EQ(saved->backend, "mujoco");
  const Readout at_save = ReadOk();
  std::vector<Readout> original;
  for (int t = 40; t < 100; ++t) {
    ASSERT_TRUE(sim_->Step(Scripted(t)).ok());
    original.push_back(ReadOk());
  }
  // another episode in between changes the model's layout edits too
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  ASSERT_TRUE(sim_->Step(Scripted(0)).ok());

  ASSERT_TRUE(sim_->RestoreState(*saved).ok());
  ExpectSameReadout(ReadOk(), at_save);
  for (int t = 40; t < 100; ++t) {
    ASSERT_TRUE(sim_->Step(Scripted(t)).ok());
    ExpectSameReadout(ReadOk(), original[t - 40]);
  }
}

TEST_F(MujocoSimulatorTest, RestoreRejectsForeignOrMismatchedStates) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  auto saved = sim_->SaveState();
  ASSERT_TRUE(saved.ok());
  SimState foreign = *saved;
  foreign.backend = "bullet";
  Status s = sim_->RestoreState(foreign);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("bullet"));
  SimState short_state = *saved;
  short_state.values.pop_back();
  s = sim_->RestoreState(short_state);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("values"));
  // a state of another scene
  ASSERT_TRUE(sim_->Build(testing::TableScene()).ok());
  EXPECT_EQ(sim_->RestoreState(*saved).code(), StatusCode::kInvalidArgument);
}

// the pixel of a world point seen from a free camera (MuJoCo's convention), top row first
std::pair<int, int> Project(const Camera& c, const Vec3& p) {
  const double a = c.azimuth * M_PI / 180, e = c.elevation * M_PI / 180;
  const Vec3 f{std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
  const Vec3 up{-std::sin(e) * std::cos(a), -std::sin(e) * std::sin(a), std::cos(e)};
  const Vec3 right{f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2],
                   f[0] * up[1] - f[1] * up[0]};
  const Vec3 eye{c.lookat[0] - c.distance * f[0], c.lookat[1] - c.distance * f[1],
                 c.lookat[2] - c.distance * f[2]};
  const Vec3 v{p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]};
  auto dot = [](const Vec3& x, const Vec3& y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const double t = std::tan(c.fovy * M_PI / 360);
  const double x = dot(v, right) / dot(v, f) / t, y = dot(v, up) / dot(v, f) / t;
  return {static_cast<int>((x * c.height / 2) + c.width / 2.0),
          static_cast<int>(c.height / 2.0 - y * c.height / 2)};
}

TEST_F(MujocoSimulatorTest, RendersTheSceneTopRowFirst) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  Camera camera;
  camera.width = 96;
  camera.height = 64;
  auto image = sim_->Render(camera);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->width, 96);
  EXPECT_EQ(image->height, 64);
  EXPECT_EQ(image->channels, 3);
  ASSERT_EQ(image->pixels.size(), 96u * 64u * 3u);
  int distinct = 0;
  for (size_t i = 3; i < image->pixels.size(); i += 3) {
    distinct += std::memcmp(&image->pixels[i], &image->pixels[0], 3) != 0;
  }
  EXPECT_GT(distinct, 96 * 64 / 4);
  // the camera looks down at the table: the bottom row shows the lit table, the top row the
  // unlit background far behind it
  auto brightness = [&](int row) {
    long sum = 0;
    for (int x = 0; x < image->width; ++x)
      sum += image->at(x, row, 0) + image->at(x, row, 1) + image->at(x, row, 2);
    return sum;
  };
  EXPECT_GT(brightness(image->height - 1), brightness(0));
  // the renderer was named once
  ASSERT_TRUE(sim_->Render(camera).ok());
  EXPECT_EQ(made_.host->logger_.Count("MuJoCo renders with"), 1);
}

TEST_F(MujocoSimulatorTest, GoalMarkerSiteIsDrawn) {
  Camera camera;
  camera.width = camera.height = 128;
  const Vec3 goal{0.1, 0.55, 0.25};
  Layout shown;
  shown.site_positions = {{"goal", goal}};
  Layout parked;
  parked.site_positions = {{"goal", {10, 10, 10}}};
  ASSERT_TRUE(sim_->Reset(shown).ok());
  auto with = sim_->Render(camera);
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  ASSERT_TRUE(sim_->Reset(parked).ok());
  auto without = sim_->Render(camera);
  ASSERT_TRUE(without.ok());
  auto [px, py] = Project(camera, goal);
  ASSERT_GE(px, 0);
  ASSERT_LT(px, 128);
  ASSERT_GE(py, 0);
  ASSERT_LT(py, 128);
  // the marker's pixel is green with it, something else without it
  const int g = with->at(px, py, 1), r = with->at(px, py, 0), b = with->at(px, py, 2);
  EXPECT_GT(g, r + 40) << "pixel (" << px << ", " << py << ")";
  EXPECT_GT(g, b + 40);
  EXPECT_NE(
      std::memcmp(&with->pixels[(py * 128 + px) * 3], &without->pixels[(py * 128 + px) * 3], 3), 0);
  int changed = 0;
  for (size_t i = 0; i < with->pixels.size(); i += 3)
    changed += std::memcmp(&with->pixels[i], &without->pixels[i], 3) != 0;
  EXPECT_GT(changed, 5);
  EXPECT_LT(changed, 400);  // a 2 cm sphere, not the whole frame

  // an invisible site at the same spot is not drawn (the door is at (-0.3, 0.85, 0.13))
  Layout hidden_there = parked;
  hidden_there.site_positions.push_back(
      {"hidden_marker", {goal[0] + 0.3, goal[1] - 0.85, goal[2] - 0.13}});
  ASSERT_TRUE(sim_->Reset(hidden_there).ok());
  EXPECT_NEAR(ReadOk().sites[1][1], goal[1], 1e-9);
  auto hidden = sim_->Render(camera);
  ASSERT_TRUE(hidden.ok());
  EXPECT_EQ(hidden->pixels, without->pixels);
}

TEST_F(MujocoSimulatorTest, RendersLargeAndHighQualityFrames) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  Camera camera;
  camera.width = camera.height = 512;
  auto fast = sim_->Render(camera);
  ASSERT_TRUE(fast.ok()) << fast.status().ToString();
  EXPECT_EQ(fast->pixels.size(), 512u * 512u * 3u);
  camera.high_quality = true;
  auto hq = sim_->Render(camera);
  ASSERT_TRUE(hq.ok()) << hq.status().ToString();
  EXPECT_NE(fast->pixels, hq->pixels);  // skybox and shadows
  camera.width = 700;                   // beyond the configured 512x512 buffer
  camera.height = 600;
  auto big = sim_->Render(camera);
  ASSERT_TRUE(big.ok()) << big.status().ToString();
  EXPECT_EQ(big->pixels.size(), 700u * 600u * 3u);
  camera.fovy = 0;
  EXPECT_EQ(sim_->Render(camera).status().code(), StatusCode::kInvalidArgument);
}

// the shadow map's size is a setting: a coarse map (cheap on a CPU renderer) still draws shadows,
// but not the same ones as MetaWorld's 4096-texel map
TEST(MujocoPluginTest, HighQualityShadowMapSizeIsASetting) {
  Camera camera;
  camera.width = camera.height = 128;
  auto frame = [&](const std::string& config_text, bool high_quality) -> std::vector<uint8_t> {
    auto config = Config::Parse(config_text);
    EXPECT_TRUE(config.ok());
    auto made = MakeSimulator(*config);
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    if (!made.ok()) return {};
    EXPECT_TRUE(made->sim->Build(testing::WorkScene()).ok());
    EXPECT_TRUE(made->sim->Reset(Layout{}).ok());
    Camera c = camera;
    c.high_quality = high_quality;
    auto image = made->sim->Render(c);
    EXPECT_TRUE(image.ok()) << image.status().ToString();
    return image.ok() ? image->pixels : std::vector<uint8_t>{};
  };
  const auto fast = frame("", false);
  const auto fine = frame("hq_samples = 0\n", true);
  const auto coarse = frame("hq_samples = 0\nhq_shadow_size = 512\n", true);
  ASSERT_FALSE(fast.empty());
  EXPECT_NE(coarse, fast);
  EXPECT_NE(coarse, fine);
  auto bad = Config::Parse("hq_shadow_size = 10\n");
  ASSERT_TRUE(bad.ok());
  auto refused = MakeSimulator(*bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("hq_shadow_size"));
}

TEST_F(MujocoSimulatorTest, DivergedPhysicsIsAnErrorNotASilentReset) {
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  Control wild;
  wild.mocap = {1e12, 0, 0};
  Status s = OkStatus();
  for (int t = 0; t < 5 && s.ok(); ++t) s = sim_->Step(wild);
  EXPECT_EQ(s.code(), StatusCode::kInternal);
  EXPECT_THAT(s.message(), HasSubstr("became invalid"));
  EXPECT_EQ(sim_->Step(Control{}).code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(sim_->Reset(Layout{}).ok());
}

}  // namespace
}  // namespace demogen
