// bench-simulator-bullet: env-steps/s of the Bullet backend on a representative scene (a
// table, a hinged door, a spring button, a free puck and the gripper), no rendering.
//
// Prints the figure with the numbers it stands against: MuJoCo 2.2.2 on MetaWorld scenes
// (about 12,900 env-steps/s per core, spec performance-and-ecosystem §A1) and raw Bullet with
// 10 resting boxes (18,600-54,000 substeps/s, §A2).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bullet_simulator.h"
#include "demogen/host_context.h"
#include "demogen/logger.h"

namespace {

using demogen::Body;
using demogen::Geom;
using demogen::GeomType;
using demogen::Joint;
using demogen::JointType;

class BenchHost final : public demogen::HostContext {
 public:
  demogen::Logger& logger() override { return demogen::NullLogger(); }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }
};

Geom Box(const std::string& name, demogen::Vec3 half, demogen::Vec3 pos) {
  Geom g;
  g.name = name;
  g.type = GeomType::kBox;
  g.size = half;
  g.pose.pos = pos;
  return g;
}

demogen::Scene BenchScene() {
  demogen::Scene scene;
  scene.name = "bench";
  Body table;
  table.name = "table";
  table.geoms.push_back(Box("top", {0.7, 0.4, 0.46}, {0, 0.6, -0.46}));
  for (double x : {-0.69, 0.69}) table.geoms.push_back(Box("wall_x", {0.01, 0.38, 0.06}, {x, 0.6, 0.06}));
  for (double y : {0.21, 0.99}) table.geoms.push_back(Box("wall_y", {0.7, 0.01, 0.06}, {0, y, 0.06}));
  scene.bodies.push_back(table);

  Body door;
  door.name = "door";
  door.pose.pos = {-0.2, 0.85, 0.13};
  Joint hinge;
  hinge.name = "door_hinge";
  hinge.type = JointType::kHinge;
  hinge.limited = true;
  hinge.lower = 0;
  hinge.upper = 1.5;
  hinge.damping = 2;
  door.joints.push_back(hinge);
  door.geoms.push_back(Box("leaf", {0.18, 0.01, 0.12}, {0.18, 0, 0}));
  scene.bodies.push_back(door);

  Body button;
  button.name = "button";
  button.pose.pos = {0.3, 0.8, 0.1};
  button.mass = 0.01;
  Joint slide;
  slide.name = "button_slide";
  slide.type = JointType::kSlide;
  slide.axis = {0, -1, 0};
  slide.limited = true;
  slide.lower = -0.1;
  slide.upper = 0;
  slide.damping = 1;
  slide.stiffness = 0.5;
  slide.spring_ref = 0.5;
  button.joints.push_back(slide);
  button.geoms.push_back(Box("cap", {0.04, 0.01, 0.04}, {0, 0, 0}));
  scene.bodies.push_back(button);

  Body puck;
  puck.name = "puck";
  puck.pose.pos = {0, 0.62, 0.02};
  puck.mass = 0.75;
  Joint free;
  free.name = "puck_free";
  free.type = JointType::kFree;
  puck.joints.push_back(free);
  Geom cyl;
  cyl.name = "puck_geom";
  cyl.type = GeomType::kCylinder;
  cyl.size = {0.02, 0.02, 0};
  puck.geoms.push_back(cyl);
  scene.bodies.push_back(puck);
  return scene;
}

// steps episode-like trajectories (descend on the puck, grasp, drag it, let go; a Reset with
// its 50 settling steps every 200 steps, not counted as env steps)
double EnvStepsPerSecond(demogen::bullet::BulletConfig config, int steps) {
  BenchHost host;
  auto sim = demogen::bullet::BulletSimulator::Create(host, config);
  if (!sim.ok() || !(*sim)->Build(BenchScene()).ok()) {
    std::fprintf(stderr, "bench: cannot build the scene\n");
    std::exit(1);
  }
  demogen::Layout layout;
  layout.mocap = {0, 0.6, 0.2};
  if (!(*sim)->Reset(layout).ok()) std::exit(1);
  auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    int phase = i % 200;
    demogen::Control c;
    c.mocap = {-0.006 + 0.1 * std::sin(i * 0.01), 0.62 + 0.001 * std::min(phase, 100), phase < 40 ? 0.2 - phase * 0.004 : 0.05};
    c.grip = phase > 50 && phase < 170 ? 1 : -1;
    if (!(*sim)->Step(c).ok()) std::exit(1);
    if (phase == 199 && !(*sim)->Reset(layout).ok()) std::exit(1);
  }
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return steps / seconds;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
  const demogen::bullet::BulletConfig defaults;
  demogen::bullet::BulletConfig config;
  std::printf("bench-simulator-bullet: %d env steps (5 substeps of 2.5 ms each), 1 thread, no rendering\n", steps);
  std::printf("scene: table + 4 walls, hinged door, spring button, free puck, gripper (hand + 2 fingers)\n\n");
  for (int iters : {10, defaults.solver_iterations, 50}) {
    for (bool history_free : {true, false}) {
      config.solver_iterations = iters;
      config.history_free_steps = history_free;
      double rate = EnvStepsPerSecond(config, steps);
      bool is_default = iters == defaults.solver_iterations && history_free == defaults.history_free_steps;
      std::printf("  solver_iterations %3d, history_free_steps %-5s : %8.0f env-steps/s (%7.0f substeps/s, %6.1f us/env-step)%s\n",
                  iters, history_free ? "true" : "false", rate, rate * 5, 1e6 / rate,
                  is_default ? "  <- default" : "");
    }
  }
  std::printf("\ncompare: MuJoCo 2.2.2 raw mj_step on sawyer_pick_place_v3: ~12,900 env-steps/s per core\n");
  std::printf("         Python MetaWorld v2: ~450 env-steps/s; raw Bullet, 10 resting boxes: 18,600 (50 iters) - 54,000 (10 iters) substeps/s\n");
  return 0;
}
