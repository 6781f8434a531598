// generator-render's camera model and pose drawing: the projection against MuJoCo's free
// camera convention and against a frame the simulator rendered, and the rasteriser.
#include <cmath>

#include <gtest/gtest.h>

#include "demogen/camera_model.h"
#include "pose_drawing.h"
#include "test_fixture.h"

namespace demogen::generator_render {
namespace {

Camera TestCamera() {
  Camera c;
  c.width = 160;
  c.height = 120;
  return c;
}

TEST(CameraModelTest, LookatLandsInTheImageCentre) {
  for (double azimuth : {145.0, 0.0, 90.0, -60.0}) {
    Camera c = TestCamera();
    c.azimuth = azimuth;
    CameraModel camera(c);
    Projection p = camera.Project(c.lookat);
    ASSERT_TRUE(p.in_front);
    EXPECT_NEAR(p.u, 80.0, 1e-9) << "azimuth " << azimuth;
    EXPECT_NEAR(p.v, 60.0, 1e-9) << "azimuth " << azimuth;
    EXPECT_NEAR(p.depth, c.distance, 1e-9);
  }
}

TEST(CameraModelTest, APointAboveLookatLandsAboveTheCentre) {
  Camera c = TestCamera();
  CameraModel camera(c);
  Projection p = camera.Project({c.lookat[0], c.lookat[1], c.lookat[2] + 0.1});
  ASSERT_TRUE(p.in_front);
  EXPECT_LT(p.v, 60.0 - 1) << "rows run top-first: higher points have smaller rows";
  EXPECT_NEAR(p.u, 80.0, 1e-6) << "straight up stays on the centre column";
}

TEST(CameraModelTest, FovyMapsTheHalfHeightToTheImageEdge) {
  // a point at the top edge of the vertical field of view lands on row 0
  Camera c = TestCamera();
  c.fovy = 60;
  CameraModel camera(c);
  const double half = std::tan(30.0 * M_PI / 180.0) * c.distance;
  Vec3 top;
  for (int i = 0; i < 3; ++i) top[i] = c.lookat[i] + half * camera.up()[i];
  EXPECT_NEAR(camera.Project(top).v, 0.0, 1e-6);
  Vec3 right;
  for (int i = 0; i < 3; ++i) right[i] = c.lookat[i] + half * camera.right()[i];
  EXPECT_NEAR(camera.Project(right).u, 80.0 + 60.0, 1e-6) << "square pixels: same focal length across";
}

TEST(CameraModelTest, PointsBehindTheCameraAreNotInFront) {
  Camera c = TestCamera();
  CameraModel camera(c);
  Vec3 behind;
  for (int i = 0; i < 3; ++i) behind[i] = camera.eye()[i] - 0.5 * camera.forward()[i];
  EXPECT_FALSE(camera.Project(behind).in_front);
}

TEST(CameraModelTest, UnprojectInvertsProject) {
  Camera c = TestCamera();
  c.azimuth = 145;
  c.elevation = -25;
  CameraModel camera(c);
  for (const Vec3& world : {Vec3{0, 0.6, 0.2}, Vec3{-0.5, 0.4, 0.05}, Vec3{0.3, 0.9, 0.35}}) {
    Projection p = camera.Project(world);
    ASSERT_TRUE(p.in_front);
    Vec3 back = camera.Unproject(p.u, p.v, p.depth);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], world[i], 1e-9) << "axis " << i;
  }
  // a pixel further right at the same depth is further along the camera's right axis
  Vec3 a = camera.Unproject(80, 60, 1.0), b = camera.Unproject(90, 60, 1.0);
  double along = 0;
  for (int i = 0; i < 3; ++i) along += (b[i] - a[i]) * camera.right()[i];
  EXPECT_GT(along, 0);
}

// the centroid of the pure-green pixels of a frame (the drawer-open goal marker)
bool GreenCentroid(const Image& image, double* u, double* v) {
  double su = 0, sv = 0;
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (image.at(x, y, 1) > 150 && image.at(x, y, 0) < 90 && image.at(x, y, 2) < 90) {
        su += x + 0.5, sv += y + 0.5, ++n;
      }
    }
  }
  if (n < 4) return false;
  *u = su / n, *v = sv / n;
  return true;
}

TEST(CameraModelTest, ProjectionMatchesTheSimulatorsRenderedFrame) {
  // the drawer-open goal marker (a green site) at two seeds that place it left and right
  auto sim = testing::MakeSimulator();
  ASSERT_TRUE(sim);
  auto task = testing::Suite().Find("drawer-open");
  ASSERT_TRUE(task.ok());
  Scene scene = (*task)->BuildScene();
  ASSERT_TRUE(sim->Build(scene).ok());
  size_t goal = 0;
  while (goal < scene.sites.size() && scene.sites[goal].name != "goal") ++goal;
  ASSERT_LT(goal, scene.sites.size());

  Camera c;
  c.width = 160;
  c.height = 120;
  CameraModel camera(c);
  std::vector<double> projected_u, rendered_u;
  for (uint64_t seed : {0, 1, 2, 3, 5, 8}) {
    auto layout = (*task)->SampleLayout(seed);
    ASSERT_TRUE(layout.ok());
    ASSERT_TRUE(sim->Reset(*layout).ok());
    auto r = sim->Read();
    auto frame = sim->Render(c);
    ASSERT_TRUE(r.ok() && frame.ok());
    Projection p = camera.Project(r->sites[goal]);
    double u = 0, v = 0;
    ASSERT_TRUE(GreenCentroid(*frame, &u, &v)) << "seed " << seed << ": the green marker is not in the frame";
    EXPECT_NEAR(p.u, u, 2.0) << "seed " << seed;
    EXPECT_NEAR(p.v, v, 2.0) << "seed " << seed;
    projected_u.push_back(p.u);
    rendered_u.push_back(u);
  }
  // left and right agree between every pair of seeds that differ by more than a few pixels
  for (size_t i = 0; i < projected_u.size(); ++i) {
    for (size_t j = 0; j < projected_u.size(); ++j) {
      if (std::abs(rendered_u[i] - rendered_u[j]) > 4) {
        EXPECT_EQ(projected_u[i] < projected_u[j], rendered_u[i] < rendered_u[j]) << i << " vs " << j;
      }
    }
  }
}

TEST(PoseDrawingTest, DiscsAndStrokesFillOnlyTheirPixels) {
  Camera c = TestCamera();
  CameraModel camera(c);
  Image image = BlackImage(camera);
  ASSERT_EQ(image.pixels.size(), 160u * 120u * 3u);
  FillDisc(&image, 20.5, 30.5, 3, {255, 0, 0});
  EXPECT_EQ(image.at(20, 30, 0), 255);
  EXPECT_EQ(image.at(23, 30, 0), 255);   // on the rim
  EXPECT_EQ(image.at(24, 30, 0), 0);     // just outside
  EXPECT_EQ(image.at(20, 30, 1), 0);
  FillStroke(&image, 50, 60.5, 90, 60.5, 1, {0, 0, 255});
  EXPECT_EQ(image.at(70, 60, 2), 255);
  EXPECT_EQ(image.at(70, 63, 2), 0);
  // shapes partly off the frame are clipped, not a crash
  FillDisc(&image, -5, -5, 10, {1, 2, 3});
  FillStroke(&image, -100, 500, 500, -100, 2, {1, 2, 3});
  EXPECT_EQ(image.at(0, 0, 2), 3);
}

TEST(PoseDrawingTest, TheGripperIsDrawnWhereItProjects) {
  Camera c = TestCamera();
  CameraModel camera(c);
  Vec3 hand = c.lookat;
  Vec3 right = {hand[0], hand[1] - 0.03, hand[2] - 0.045};
  Vec3 left = {hand[0], hand[1] + 0.03, hand[2] - 0.045};
  PoseStyle style;
  Image image = DrawGripperPose(camera, hand, right, left, style);
  EXPECT_EQ(image.at(80, 60, 0), 255) << "the hand disc at the image centre";
  Projection r = camera.Project(right);
  Projection l = camera.Project(left);
  EXPECT_EQ(image.at(static_cast<int>(r.u), static_cast<int>(r.v), 0), style.right_finger[0]);
  EXPECT_EQ(image.at(static_cast<int>(l.u), static_cast<int>(l.v), 1), style.left_finger[1]);
  EXPECT_EQ(image.at(0, 0, 0), 0);
  EXPECT_EQ(image.at(159, 119, 0), 0);
}

}  // namespace
}  // namespace demogen::generator_render
