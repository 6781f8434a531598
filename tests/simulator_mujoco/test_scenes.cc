#include "test_scenes.h"

#include <string>

namespace demogen::testing {
namespace {

Geom Box(const std::string& name, Vec3 half, Vec3 pos, Rgba rgba) {
  Geom g;
  g.name = name;
  g.type = GeomType::kBox;
  g.size = half;
  g.pose.pos = pos;
  g.rgba = rgba;
  return g;
}

}  // namespace

Scene TableScene(const std::string& name) {
  Scene s;
  s.name = name;
  Body floor;
  floor.name = "floor";
  floor.geoms.push_back(Box("floor", {3, 3, 0.01}, {0, 0, -0.923}, {0.35f, 0.35f, 0.4f, 1}));
  Body table;
  table.name = "tablelink";
  table.pose.pos = {0, 0.6, 0};
  table.geoms.push_back(Box("table_top", {0.7, 0.4, 0.46}, {0, 0, -0.46}, {0.6f, 0.45f, 0.3f, 1}));
  Body walls;
  walls.name = "RetainingWall";
  walls.pose.pos = {0, 0.6, 0.06};
  const Rgba metal{0.7f, 0.7f, 0.72f, 1};
  walls.geoms.push_back(Box("wall_front", {0.7, 0.01, 0.06}, {0, -0.39, 0}, metal));
  walls.geoms.push_back(Box("wall_back", {0.7, 0.01, 0.06}, {0, 0.39, 0}, metal));
  walls.geoms.push_back(Box("wall_left", {0.01, 0.38, 0.06}, {-0.69, 0, 0}, metal));
  walls.geoms.push_back(Box("wall_right", {0.01, 0.38, 0.06}, {0.69, 0, 0}, metal));
  s.bodies = {floor, table, walls};
  return s;
}

Scene WorkScene() {
  Scene s = TableScene("work");

  Body box;
  box.name = "box";
  box.pose.pos = {0.25, 0.6, 0.02};
  Joint free;
  free.name = "box_free";
  free.type = JointType::kFree;
  box.joints.push_back(free);
  box.geoms.push_back(Box("box_geom", {0.02, 0.02, 0.02}, {0, 0, 0}, {1, 0, 0, 1}));
  s.bodies.push_back(box);

  Body door;
  door.name = "door";
  door.pose.pos = {-0.3, 0.85, 0.13};
  Joint hinge;
  hinge.name = "door_hinge";
  hinge.type = JointType::kHinge;
  hinge.axis = {0, 0, 1};
  hinge.anchor = {-0.15, 0, 0};
  hinge.limited = true;
  hinge.lower = -2;
  hinge.upper = 0;
  hinge.damping = 1;
  door.joints.push_back(hinge);
  door.geoms.push_back(Box("door_leaf", {0.15, 0.01, 0.12}, {0, 0, 0}, {0.3f, 0.32f, 0.35f, 1}));
  s.bodies.push_back(door);

  // a 6 cm tall block the fingers can push along +y, 12 cm in front of the hand start. It
  // floats 1 mm above the table: a body that cannot move along a contact's normal sticks in
  // MuJoCo's soft convex contacts (sliding makes normal force it cannot relieve)
  Body slider;
  slider.name = "slider";
  slider.pose.pos = {0, 0.72, 0.031};
  Joint slide;
  slide.name = "slider_y";
  slide.type = JointType::kSlide;
  slide.axis = {0, 1, 0};
  slide.limited = true;
  slide.lower = 0;
  slide.upper = 0.2;
  slide.damping = 2;
  slider.joints.push_back(slide);
  slider.geoms.push_back(Box("slider_geom", {0.08, 0.02, 0.03}, {0, 0, 0}, {0.4f, 0.65f, 0.4f, 1}));
  s.bodies.push_back(slider);

  Site goal;
  goal.name = "goal";
  goal.pos = {0.0, 0.6, 0.1};
  goal.radius = 0.02;
  goal.rgba = {0, 1, 0, 1};
  s.sites.push_back(goal);
  Site hidden;
  hidden.name = "hidden_marker";
  hidden.body = "door";
  hidden.pos = {0.1, -0.02, 0};
  hidden.visible = false;
  s.sites.push_back(hidden);
  return s;
}

}  // namespace demogen::testing
