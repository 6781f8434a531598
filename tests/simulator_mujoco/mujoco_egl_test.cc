// The EGL path of the renderer, in a process of its own (MuJoCo binds one GL platform per
// process). Without a GPU it runs on Mesa's software EGL device; without EGL it skips.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "demogen/mujoco/mjcf_builder.h"
#include "demogen/mujoco/offscreen_renderer.h"
#include "test_scenes.h"

namespace demogen::mujoco {
namespace {

class LineLogger final : public Logger {
 public:
  void Log(LogLevel, std::string_view message) override { last += std::string(message) + "\n"; }
  std::string last;
};

TEST(EglRendererTest, RendersTheSceneThroughEgl) {
  LineLogger logger;
  RendererOptions options;
  options.backend = "egl";
  auto renderer = OffscreenRenderer::Create(options, logger);
  if (!renderer.ok() && renderer.status().code() == StatusCode::kUnavailable) {
    GTEST_SKIP() << renderer.status().message();
  }
  ASSERT_TRUE(renderer.ok()) << renderer.status().ToString();
  EXPECT_EQ((*renderer)->backend(), "egl");
  EXPECT_FALSE((*renderer)->gl_renderer().empty());
  EXPECT_THAT(logger.last, ::testing::HasSubstr("MuJoCo renders with egl"));
  std::printf("EGL renderer: %s\n", (*renderer)->gl_renderer().c_str());

  auto model = CompileScene(testing::WorkScene(), MjcfOptions{});
  ASSERT_TRUE(model.ok());
  DataPtr data(mj_makeData(model->get()));
  const int hand_q = (*model)->jnt_qposadr[mj_name2id(model->get(), mjOBJ_JOINT, "hand_free")];
  data->qpos[hand_q + 1] = 0.6;
  data->qpos[hand_q + 2] = 0.2;
  mj_forward(model->get(), data.get());
  Camera camera;
  camera.width = camera.height = 128;
  auto image = (*renderer)->Render(model->get(), data.get(), camera);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  ASSERT_EQ(image->pixels.size(), 128u * 128u * 3u);
  int distinct = 0;
  for (size_t i = 3; i < image->pixels.size(); i += 3) {
    distinct += std::memcmp(&image->pixels[i], &image->pixels[0], 3) != 0;
  }
  EXPECT_GT(distinct, 128 * 128 / 4);
  // an OSMesa renderer cannot join this process now
  RendererOptions osmesa;
  osmesa.backend = "osmesa";
  EXPECT_EQ(OffscreenRenderer::Create(osmesa, logger).status().code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace demogen::mujoco
