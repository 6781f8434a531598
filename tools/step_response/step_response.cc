// step-response: how the hand follows the mocap, on each simulator backend and, given its XML,
// on MetaWorld's own Sawyer arm in raw MuJoCo, measured side by side in one run.
//
//   step-response [--metaworld PATH/sawyer_reach_v2.xml] [--steps 40] [--csv FILE] [--png FILE]
//                 [--weld-time-constant S]
//
// --weld-time-constant replaces the scene's Gripper::weld_time_constant for the backends (a what-if
// for matching MetaWorld's arm).
// Every system settles with the mocap at (0, 0.6, 0.2) (50 control steps of 5 substeps, fingers
// open, as MetaWorld's reset does), then:
//   free x, y, z  the mocap moves 1 cm per control step along the axis for 5 steps, then holds
//                 (an action of +1 for 5 steps, then 0); the hand's displacement along it
//   contact       settled at (-0.3, 0.6, 0.10), the mocap jumps to z = 0.0, 4.5 cm below where the
//                 fingertips meet the table, and holds; the hand's height
// Printed per test and step: each system's value and its deviation from MetaWorld's (when
// given), and per system the largest deviation over the steps, relative to MetaWorld's largest
// value. MetaWorld's XML comes from its own repository (tag v2.0.0,
// metaworld/envs/assets_v2/sawyer_xyz/); its PNG textures may be replaced by builtin ones.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "demogen/core/host.h"
#include "demogen/core/paths.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"

namespace {

using namespace demogen;

constexpr int kSettleSteps = 50;
constexpr int kMoveSteps = 5;
const Vec3 kFreeStart{0, 0.6, 0.2};
const Vec3 kContactStart{-0.3, 0.6, 0.10};
constexpr double kContactTarget = 0.0;

// one system's curves: test name -> value per control step (index 0 = before the first step)
using Curves = std::map<std::string, std::vector<double>>;

// a system that can be settled at a mocap target and stepped with mocap targets
class Driven {
 public:
  virtual ~Driven() = default;
  virtual Status Settle(const Vec3& mocap) = 0;
  virtual Expected<Vec3> Step(const Vec3& mocap) = 0;  // one control step; the hand after it
  virtual Vec3 Hand() const = 0;
};

// a DemoGen simulator backend on the reach task's scene
class Backend final : public Driven {
 public:
  Backend(std::shared_ptr<Simulator> sim, const core::tasks::TaskDefinition& task) : sim_(std::move(sim)), task_(task) {}
  Status Settle(const Vec3& mocap) override {
    DEMOGEN_ASSIGN_OR_RETURN(core::tasks::EpisodeSetup setup, task_.SampleEpisode(0));
    setup.layout.mocap = mocap;
    DEMOGEN_RETURN_IF_ERROR(sim_->Reset(setup.layout));
    for (int i = 0; i < kSettleSteps; ++i) DEMOGEN_RETURN_IF_ERROR(Step(mocap).status());
    return OkStatus();
  }
  Expected<Vec3> Step(const Vec3& mocap) override {
    DEMOGEN_RETURN_IF_ERROR(sim_->Step(Control{mocap, -1}));
    DEMOGEN_ASSIGN_OR_RETURN(Readout r, sim_->Read());
    hand_ = r.hand;
    return hand_;
  }
  Vec3 Hand() const override { return hand_; }

 private:
  std::shared_ptr<Simulator> sim_;
  const core::tasks::TaskDefinition& task_;
  Vec3 hand_{0, 0, 0};
};

// MetaWorld's XML in raw MuJoCo: the mocap welded to the Sawyer arm's hand, the fingers open
class MetaWorld final : public Driven {
 public:
  static Expected<std::unique_ptr<MetaWorld>> Load(const std::string& path) {
    char error[1000] = "";
    mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    if (m == nullptr) return InvalidArgumentError(path + ": " + error);
    auto out = std::unique_ptr<MetaWorld>(new MetaWorld(m));
    if (out->hand_ < 0 || out->mocap_ < 0) return InvalidArgumentError(path + ": no body 'hand' or mocap body 'mocap'");
    return out;
  }
  ~MetaWorld() override {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  Status Settle(const Vec3& mocap) override {
    mj_resetData(m_, d_);
    for (int i = 0; i < kSettleSteps; ++i) Step(mocap);
    return OkStatus();
  }
  Expected<Vec3> Step(const Vec3& mocap) override {
    const int id = m_->body_mocapid[mocap_];
    for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * id + k] = mocap[k];
    // MetaWorld's fixed hand orientation: (w, x, y, z) = (1, 0, 1, 0), normalised
    const double h = std::sqrt(0.5);
    d_->mocap_quat[4 * id] = h, d_->mocap_quat[4 * id + 1] = 0, d_->mocap_quat[4 * id + 2] = h, d_->mocap_quat[4 * id + 3] = 0;
    if (m_->nu >= 2) d_->ctrl[0] = -1, d_->ctrl[1] = 1;  // open
    for (int s = 0; s < 5; ++s) mj_step(m_, d_);
    return Hand();
  }
  Vec3 Hand() const override { return {d_->xpos[3 * hand_], d_->xpos[3 * hand_ + 1], d_->xpos[3 * hand_ + 2]}; }

 private:
  explicit MetaWorld(mjModel* m) : m_(m), d_(mj_makeData(m)) {
    hand_ = mj_name2id(m_, mjOBJ_BODY, "hand");
    mocap_ = mj_name2id(m_, mjOBJ_BODY, "mocap");
    // MetaWorld v2 resets the weld to the identity relative pose (mujoco-py's eq_data =
    // [0, 0, 0, 1, 0, 0, 0]); MuJoCo 2.2's weld data are anchor, relpos, relquat, torquescale
    for (int e = 0; e < m_->neq; ++e) {
      if (m_->eq_type[e] != mjEQ_WELD) continue;
      mjtNum* data = m_->eq_data + e * mjNEQDATA;
      for (int k = 3; k < 6; ++k) data[k] = 0;
      data[6] = 1, data[7] = 0, data[8] = 0, data[9] = 0;
    }
  }
  mjModel* m_;
  mjData* d_;
  int hand_ = -1, mocap_ = -1;
};

Expected<Curves> Measure(Driven& system, int steps) {
  Curves curves;
  const char* names[3] = {"free x (mm)", "free y (mm)", "free z (mm)"};
  for (int axis = 0; axis < 3; ++axis) {
    DEMOGEN_RETURN_IF_ERROR(system.Settle(kFreeStart));
    const Vec3 start = system.Hand();
    Vec3 mocap = kFreeStart;
    std::vector<double>& curve = curves[names[axis]];
    curve.push_back(0);
    for (int t = 0; t < steps; ++t) {
      if (t < kMoveSteps) mocap[axis] += 0.01;
      DEMOGEN_ASSIGN_OR_RETURN(Vec3 hand, system.Step(mocap));
      curve.push_back((hand[axis] - start[axis]) * 1000);
    }
  }
  DEMOGEN_RETURN_IF_ERROR(system.Settle(kContactStart));
  std::vector<double>& contact = curves["contact z (mm)"];
  contact.push_back(system.Hand()[2] * 1000);
  const Vec3 target{kContactStart[0], kContactStart[1], kContactTarget};
  for (int t = 0; t < steps; ++t) {
    DEMOGEN_ASSIGN_OR_RETURN(Vec3 hand, system.Step(target));
    contact.push_back(hand[2] * 1000);
  }
  return curves;
}

// the curves of every system in one image per test, MetaWorld's (or the first system's) in black
void Plot(const std::vector<std::string>& systems, const std::vector<Curves>& all, const std::string& path) {
  const int w = 420, h = 300, pad = 40;
  const cv::Scalar colours[] = {{0, 0, 0}, {200, 80, 0}, {0, 120, 220}, {0, 160, 0}};
  std::vector<cv::Mat> panels;
  for (const auto& [test, unused] : all.front()) {
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    double lo = 1e9, hi = -1e9;
    size_t n = 0;
    for (const Curves& c : all) {
      for (double v : c.at(test)) lo = std::min(lo, v), hi = std::max(hi, v);
      n = std::max(n, c.at(test).size());
    }
    if (hi - lo < 1e-9) hi = lo + 1;
    auto px = [&](size_t i, double v) {
      return cv::Point(pad + static_cast<int>(static_cast<double>(i) / static_cast<double>(n - 1) * (w - 2 * pad)),
                       h - pad - static_cast<int>((v - lo) / (hi - lo) * (h - 2 * pad)));
    };
    cv::rectangle(img, {pad, pad}, {w - pad, h - pad}, {180, 180, 180});
    for (size_t s = 0; s < all.size(); ++s) {
      const auto& curve = all[s].at(test);
      for (size_t i = 1; i < curve.size(); ++i) cv::line(img, px(i - 1, curve[i - 1]), px(i, curve[i]), colours[s % 4], 2, cv::LINE_AA);
      cv::putText(img, systems[s], {pad + 5, pad + 15 + 15 * static_cast<int>(s)}, cv::FONT_HERSHEY_SIMPLEX, 0.4, colours[s % 4], 1,
                  cv::LINE_AA);
    }
    char range[96];
    std::snprintf(range, sizeof(range), "%s: %.1f .. %.1f over %zu control steps", test.c_str(), lo, hi, n - 1);
    cv::putText(img, range, {pad, h - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    panels.push_back(img);
  }
  cv::Mat row;
  cv::hconcat(panels, row);
  cv::imwrite(path, row);
}

}  // namespace

int main(int argc, char** argv) {
  std::string metaworld, csv, png;
  int steps = 40;
  double weld = 0;
  for (int i = 1; i < argc; ++i) {
    auto take = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[i]);
        std::exit(2);
      }
      *out = argv[++i];
    };
    std::string value;
    if (!std::strcmp(argv[i], "--metaworld")) take(&metaworld);
    else if (!std::strcmp(argv[i], "--csv")) take(&csv);
    else if (!std::strcmp(argv[i], "--png")) take(&png);
    else if (!std::strcmp(argv[i], "--steps")) take(&value), steps = std::max(10, std::atoi(value.c_str()));
    else if (!std::strcmp(argv[i], "--weld-time-constant")) take(&value), weld = std::atof(value.c_str());
    else {
      std::fprintf(stderr, "usage: step-response [--metaworld PATH/sawyer_reach_v2.xml] [--steps 40] [--csv FILE] [--png FILE] "
                           "[--weld-time-constant S]\n");
      return 2;
    }
  }
  auto suite = core::tasks::TaskSuite::Load((std::filesystem::path(core::ConfigsDir()) / "tasks").string());
  if (!suite.ok()) return std::fprintf(stderr, "%s\n", suite.status().ToString().c_str()), 1;
  auto reach = suite->Find("reach");
  if (!reach.ok()) return std::fprintf(stderr, "%s\n", reach.status().ToString().c_str()), 1;

  std::vector<std::string> names;
  std::vector<std::unique_ptr<Driven>> systems;
  if (!metaworld.empty()) {
    auto mw = MetaWorld::Load(metaworld);
    if (!mw.ok()) return std::fprintf(stderr, "--metaworld: %s\n", mw.status().ToString().c_str()), 1;
    names.push_back("MetaWorld v2 Sawyer (raw MuJoCo)");
    systems.push_back(std::move(*mw));
  }
  core::PluginRegistry registry;
  registry.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({}));
  registry.LoadAll();
  for (const auto* b : registry.List("simulator")) {
    auto sim = core::CreatePlugin<Simulator>(registry, *b, Config(), std::make_shared<core::PluginHost>(b->name, "", ""));
    if (!sim.ok()) return std::fprintf(stderr, "%s\n", sim.status().ToString().c_str()), 1;
    Scene scene = (*reach)->BuildScene();
    if (weld > 0) scene.gripper.weld_time_constant = weld;
    Status built = (*sim)->Build(scene);
    if (!built.ok()) return std::fprintf(stderr, "%s: %s\n", b->name.c_str(), built.ToString().c_str()), 1;
    names.push_back(b->name);
    systems.push_back(std::make_unique<Backend>(*sim, **reach));
  }
  std::vector<Curves> all;
  for (size_t s = 0; s < systems.size(); ++s) {
    auto curves = Measure(*systems[s], steps);
    if (!curves.ok()) return std::fprintf(stderr, "%s: %s\n", names[s].c_str(), curves.status().ToString().c_str()), 1;
    all.push_back(std::move(*curves));
  }

  std::printf("step-response: the hand after mocap steps, %d control steps (80 Hz); reference: %s\n", steps,
              metaworld.empty() ? "none (give --metaworld)" : names[0].c_str());
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "test,step";
    for (const auto& n : names) out << "," << n;
    out << "\n";
  }
  for (const auto& [test, unused] : all.front()) {
    std::printf("\n%-16s %5s", test.c_str(), "step");
    for (const auto& n : names) std::printf(" %18.18s", n.c_str());
    std::printf("\n");
    const size_t n = all.front().at(test).size();
    for (size_t i = 0; i < n; ++i) {
      if (out.is_open()) {
        out << test << "," << i;
        for (const Curves& c : all) out << "," << c.at(test)[i];
        out << "\n";
      }
      if (i > 12 && i % 5 != 0 && i + 1 != n) continue;
      std::printf("%-16s %5zu", "", i);
      for (const Curves& c : all) std::printf(" %18.2f", c.at(test)[i]);
      std::printf("\n");
    }
    if (!metaworld.empty()) {
      // the largest deviation from MetaWorld's curve, relative to its largest movement
      const auto& ref = all[0].at(test);
      double span = 0;
      for (double v : ref) span = std::max(span, std::abs(v - ref[0]));
      std::printf("%-16s %5s", "", "dev");
      std::printf(" %18s", "(reference)");
      for (size_t s = 1; s < all.size(); ++s) {
        double worst = 0;
        for (size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(all[s].at(test)[i] - ref[i]));
        std::printf(" %17.0f%%", 100.0 * worst / std::max(span, 1e-9));
      }
      std::printf("\n");
    }
  }
  if (!png.empty()) {
    Plot(names, all, png);
    std::printf("\nplot: %s\n", png.c_str());
  }
  return 0;
}
