// The MuJoCo scene library: Scene -> MJCF, compilation from memory, the kinematic flavour
// other backends render with.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "demogen/mujoco/mjcf_builder.h"
#include "demogen/mujoco/offscreen_renderer.h"
#include "test_scenes.h"

namespace demogen::mujoco {
namespace {

using ::testing::HasSubstr;

TEST(MjcfBuilderTest, WritesMetaWorldPhysicsAndTheGripper) {
  auto xml = BuildMjcf(testing::WorkScene(), MjcfOptions{});
  ASSERT_TRUE(xml.ok()) << xml.status().ToString();
  EXPECT_THAT(*xml, HasSubstr("timestep=\"0.0025\""));
  EXPECT_THAT(
      *xml, HasSubstr("iterations=\"50\" tolerance=\"1e-10\" solver=\"Newton\" jacobian=\"dense\" "
                      "cone=\"elliptic\""));
  EXPECT_THAT(
      *xml,
      HasSubstr("<weld name=\"mocap_weld\" body1=\"mocap\" body2=\"hand\" solref=\"0.03 1\""));
  EXPECT_THAT(*xml, HasSubstr("<position name=\"r_close\" joint=\"r_close\" kp=\"400\""));
  EXPECT_THAT(*xml, HasSubstr("range=\"-0.03 0\""));  // l_close
  EXPECT_THAT(*xml, HasSubstr("offwidth=\"512\" offheight=\"512\""));
}

TEST(MjcfBuilderTest, CompiledModelHasTheSceneAndTheRobot) {
  auto model = CompileScene(testing::WorkScene(), MjcfOptions{});
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const mjModel* m = model->get();
  // hand free joint (7) + 2 fingers + box free joint (7) + hinge + slide
  EXPECT_EQ(m->nq, 18);
  EXPECT_EQ(m->nu, 2);
  EXPECT_EQ(m->nmocap, 1);
  EXPECT_EQ(m->opt.solver, mjSOL_NEWTON);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  const int r_close = mj_name2id(m, mjOBJ_JOINT, "r_close");
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * r_close + 1], 0.04);
  EXPECT_DOUBLE_EQ(m->dof_armature[m->jnt_dofadr[r_close]], 100);
  // the 4 cm box at density 1000 weighs 64 g
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "box")], 0.064, 1e-9);
  // an invisible site is in the hidden group
  EXPECT_EQ(m->site_group[mj_name2id(m, mjOBJ_SITE, "hidden_marker")], kHiddenGroup);
}

TEST(MjcfBuilderTest, ExplicitMassAndInertiaAreKept) {
  Scene scene = testing::WorkScene();
  scene.bodies[3].mass = 0.3;  // box: mass only, inertia from its geom
  scene.bodies[4].mass = 2.0;  // door: both
  scene.bodies[4].inertia = {0.01, 0.02, 0.03};
  auto model = CompileScene(scene, MjcfOptions{});
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const mjModel* m = model->get();
  const int box = mj_name2id(m, mjOBJ_BODY, "box");
  const int door = mj_name2id(m, mjOBJ_BODY, "door");
  EXPECT_NEAR(m->body_mass[box], 0.3, 1e-12);
  EXPECT_NEAR(m->body_inertia[3 * box], 0.3 * (0.04 * 0.04 + 0.04 * 0.04) / 12, 1e-12);
  EXPECT_NEAR(m->body_mass[door], 2.0, 1e-12);
  EXPECT_NEAR(m->body_inertia[3 * door + 2], 0.03, 1e-12);
}

TEST(MjcfBuilderTest, AnExplicitInertiaIsAboutTheCollidingGeomsCentroid) {
  // a leaf hinged at its edge, as the doors of the task suite are: the inertia is about the
  // centre of mass, which sits at the colliding geoms' centroid (as simulator-bullet puts it),
  // not on the hinge, so the hinge sees I + m d^2
  Scene scene = testing::WorkScene();
  Body& door = scene.bodies[4];
  door.mass = 2.0;
  door.inertia = {0.01, 0.02, 0.03};
  door.geoms[0].pose.pos = {0.15, 0, 0};
  Geom visual = door.geoms[0];
  visual.name = "door_visual";
  visual.collide = false;
  visual.pose.pos = {0.5, 0, 0};  // drawn only: no weight in the centroid
  door.geoms.push_back(visual);
  auto model = CompileScene(scene, MjcfOptions{});
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const mjModel* m = model->get();
  const int id = mj_name2id(m, mjOBJ_BODY, "door");
  EXPECT_NEAR(m->body_ipos[3 * id], 0.15, 1e-9);
  EXPECT_NEAR(m->body_ipos[3 * id + 1], 0, 1e-9);
  EXPECT_NEAR(m->body_mass[id], 2.0, 1e-12);
}

TEST(MjcfBuilderTest, RejectsScenesItCannotExpress) {
  Scene reserved = testing::WorkScene();
  reserved.bodies[3].name = "hand";
  EXPECT_THAT(BuildMjcf(reserved, {}).status().message(),
              HasSubstr("body 'hand': the name is reserved"));

  Scene orphan = testing::WorkScene();
  orphan.bodies[4].parent = "nowhere";
  EXPECT_THAT(BuildMjcf(orphan, {}).status().message(), HasSubstr("parent 'nowhere'"));

  Scene twice = testing::WorkScene();
  twice.bodies[4].joints[0].name = "slider_y";
  EXPECT_THAT(BuildMjcf(twice, {}).status().message(),
              HasSubstr("joint 'slider_y' of body 'slider' is defined twice"));

  Scene limits = testing::WorkScene();
  limits.bodies[4].joints[0].lower = 1;
  EXPECT_THAT(BuildMjcf(limits, {}).status().message(),
              HasSubstr("joint 'door_hinge' of body 'door': lower limit"));

  Scene site = testing::WorkScene();
  site.sites[1].body = "ghost";
  EXPECT_THAT(BuildMjcf(site, {}).status().message(),
              HasSubstr("site 'hidden_marker': body 'ghost'"));
}

TEST(MjcfBuilderTest, LoadErrorsPointAtTheGeneratedLine) {
  const std::string xml =
      "<mujoco>\n"
      "  <worldbody>\n"
      "    <body name=\"lid\">\n"
      "      <geom name=\"knob\" type=\"box\" size=\"0.1 0.1\"/>\n"
      "    </body>\n"
      "  </worldbody>\n"
      "</mujoco>\n";
  auto model = LoadMjcf(xml);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(model.status().message(), HasSubstr("MuJoCo rejected the scene"));
  EXPECT_THAT(model.status().message(), HasSubstr("generated MJCF line 4"));
  EXPECT_THAT(model.status().message(), HasSubstr("(in body 'lid')"));
}

TEST(MjcfBuilderTest, KinematicFlavourMakesEveryBodyAMocapBody) {
  MjcfOptions options;
  options.kinematic = true;
  auto model = CompileScene(testing::WorkScene(), options);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const mjModel* m = model->get();
  EXPECT_EQ(m->nq, 0);
  EXPECT_EQ(m->neq, 0);
  for (const char* name : {"floor", "tablelink", "RetainingWall", "box", "door", "slider", "hand",
                           "rightclaw", "leftclaw"}) {
    const int body = mj_name2id(m, mjOBJ_BODY, name);
    ASSERT_GE(body, 0) << name;
    EXPECT_GE(m->body_mocapid[body], 0) << name;
  }
  for (int g = 0; g < m->ngeom; ++g) EXPECT_EQ(m->geom_contype[g] | m->geom_conaffinity[g], 0);
  DataPtr d(mj_makeData(m));
  const int door = mj_name2id(m, mjOBJ_BODY, "door");
  Pose pose;
  pose.pos = {0.1, 0.2, 0.3};
  ASSERT_TRUE(SetKinematicPose(m, d.get(), door, pose).ok());
  mj_kinematics(m, d.get());
  EXPECT_DOUBLE_EQ(d->xpos[3 * door + 2], 0.3);
  EXPECT_EQ(SetKinematicPose(m, d.get(), 0, pose).code(), StatusCode::kInvalidArgument);
}

// another backend's path: copy world poses into the kinematic flavour and render it; the
// frame matches MuJoCo's own model in the same state
TEST(OffscreenRendererTest, KinematicCopyRendersLikeTheDynamicModel) {
  const Scene scene = testing::WorkScene();
  auto dynamic = CompileScene(scene, MjcfOptions{});
  MjcfOptions kin_options;
  kin_options.kinematic = true;
  auto kinematic = CompileScene(scene, kin_options);
  ASSERT_TRUE(dynamic.ok() && kinematic.ok());
  const mjModel* md = dynamic->get();
  const mjModel* mk = kinematic->get();
  DataPtr dd(mj_makeData(md));
  DataPtr dk(mj_makeData(mk));
  const int door_q = md->jnt_qposadr[mj_name2id(md, mjOBJ_JOINT, "door_hinge")];
  dd->qpos[door_q] = -0.7;
  mj_forward(md, dd.get());
  for (int b = 1; b < md->nbody; ++b) {
    const char* name = mj_id2name(md, mjOBJ_BODY, b);
    const int k = mj_name2id(mk, mjOBJ_BODY, name);
    if (k < 0) continue;  // the dynamic flavour's mocap target
    Pose world;
    for (int i = 0; i < 3; ++i) world.pos[i] = dd->xpos[3 * b + i];
    for (int i = 0; i < 4; ++i) world.quat[i] = dd->xquat[4 * b + i];
    ASSERT_TRUE(SetKinematicPose(mk, dk.get(), k, world).ok()) << name;
  }
  mj_forward(mk, dk.get());

  auto renderer = OffscreenRenderer::Create(RendererOptions{}, NullLogger());
  ASSERT_TRUE(renderer.ok()) << renderer.status().ToString();
  Camera camera;
  camera.width = camera.height = 96;
  auto a = (*renderer)->Render(md, dd.get(), camera);
  auto b = (*renderer)->Render(mk, dk.get(), camera);
  ASSERT_TRUE(a.ok() && b.ok());
  int different = 0;
  for (size_t i = 0; i < a->pixels.size(); ++i)
    different += std::abs(a->pixels[i] - b->pixels[i]) > 8;
  EXPECT_LT(different, static_cast<int>(a->pixels.size() / 200));
  // and the door's angle shows
  dd->qpos[door_q] = 0;
  mj_forward(md, dd.get());
  auto closed = (*renderer)->Render(md, dd.get(), camera);
  ASSERT_TRUE(closed.ok());
  EXPECT_NE(closed->pixels, a->pixels);
}

// MuJoCo binds one GL platform per process; asking for the other one is refused, not garbled
TEST(OffscreenRendererTest, ASecondGlPlatformInOneProcessIsRefused) {
  auto first = OffscreenRenderer::Create(RendererOptions{}, NullLogger());
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  RendererOptions other;
  other.backend = (*first)->backend() == "osmesa" ? "egl" : "osmesa";
  auto second = OffscreenRenderer::Create(other, NullLogger());
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(second.status().message(), HasSubstr("binds one platform per process"));
  // the same platform again is fine
  RendererOptions same;
  same.backend = (*first)->backend();
  EXPECT_TRUE(OffscreenRenderer::Create(same, NullLogger()).ok());
}

TEST(OffscreenRendererTest, RejectsAnUnknownBackend) {
  RendererOptions options;
  options.backend = "vulkan";
  auto renderer = OffscreenRenderer::Create(options, NullLogger());
  EXPECT_EQ(renderer.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(renderer.status().message(), HasSubstr("vulkan"));
}

}  // namespace
}  // namespace demogen::mujoco
