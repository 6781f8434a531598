// dataset-fuzz-seeds OUTDIR: writes the dataset fuzz target's seeds as the engine writes its
// files: a robomimic dataset of two short demos with frames, states and a filter key, and a
// frames file of one generated demo with its pose video. Small (4x4 frames, a few steps), so
// a fuzzer's mutations stay fast; rerun it after a change of the layout.
#include <cstdio>
#include <filesystem>
#include <string>

#include "demogen/core/data/camera_metadata.h"
#include "demogen/core/data/dataset_writer.h"
#include "demogen/core/data/frames_file.h"

namespace d = demogen::core::data;

namespace {

demogen::Image Frame(int value) {
  demogen::Image image;
  image.width = 4;
  image.height = 4;
  image.channels = 3;
  image.pixels.assign(4 * 4 * 3, static_cast<uint8_t>(value));
  return image;
}

demogen::Episode Demo(int index, int steps) {
  demogen::Episode e;
  e.task = {"reach", "reach", "reach the goal"};
  e.seed = static_cast<uint64_t>(index);
  e.provenance = "expert";
  for (int t = 0; t < steps; ++t) {
    e.states.push_back({0.1 * t, -0.2, 0.3, 1.0, 0.5 * index});
    e.actions.push_back({0.1 * t, -0.1, 0.0, t % 2 ? 1.0 : -1.0});
    e.rewards.push_back(-1.0);
    e.successes.push_back(t == steps - 1);
    e.video.frames.push_back(Frame(20 * t + index));
  }
  return e;
}

int Fail(const demogen::Status& s) {
  std::fprintf(stderr, "dataset-fuzz-seeds: %s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  // a robomimic dataset, with the camera in env_args as `demogen collect` records it
  d::DatasetInfo info;
  info.provenance = "expert";
  info.fps = 80;
  demogen::Camera camera;
  camera.width = 4;
  camera.height = 4;
  auto env_args = d::MakeEnvArgs("reach", 2, std::string("{\"camera\": ") + d::CameraJson(camera, "agentview") + "}");
  if (!env_args.ok()) return Fail(env_args.status());
  info.env_args = *env_args;
  auto writer = d::DatasetWriter::Create(dir / "dataset.hdf5", info);
  if (!writer.ok()) return Fail(writer.status());
  for (int i = 0; i < 2; ++i) {
    if (auto demo = writer->Append(Demo(i, 2 + i), "agentview"); !demo.ok()) return Fail(demo.status());
  }
  if (auto s = writer->SetFilterKey("train", {"demo_0"}); !s.ok()) return Fail(s);
  if (auto s = writer->Commit(); !s.ok()) return Fail(s);
  // a frames file of one generated demo with its pose video and a sampled clip
  auto frames = d::FramesWriter::Create(dir / "frames.hdf5", {.provenance = "generated+generator-render"});
  if (!frames.ok()) return Fail(frames.status());
  demogen::Video video, pose;
  video.fps = 80;
  for (int t = 0; t < 3; ++t) {
    video.frames.push_back(Frame(40 * t));
    pose.frames.push_back(Frame(255 - 40 * t));
  }
  d::FramesDemoInfo demo;
  demo.task = {"reach", "reach", "reach the goal"};
  demo.sampled_frames = {0, 2};
  if (auto written = frames->WriteDemo(demo, video, pose); !written.ok()) return Fail(written.status());
  if (auto s = frames->Commit(); !s.ok()) return Fail(s);
  std::printf("wrote %s and %s\n", (dir / "dataset.hdf5").c_str(), (dir / "frames.hdf5").c_str());
  return 0;
}
