// FramesWriter / FramesReader: frames-only files of generated demos, round trips, refusals,
// and the commit discipline (no complete-looking file before Commit()).
#include "demogen/core/data/frames_file.h"

#include <hdf5.h>

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "data_test_util.h"
#include "demogen/core/data/dataset_writer.h"

namespace demogen::core::data {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::MakeFrame;
using testing::ScratchDir;

Video MakeVideo(int demo, int frames, int width = 8, int height = 6, double fps = 80) {
  Video v;
  v.fps = fps;
  for (int t = 0; t < frames; ++t) v.frames.push_back(MakeFrame(width, height, demo, t));
  return v;
}

FramesDemoInfo DemoInfo(uint64_t seed, std::vector<int64_t> sampled = {}) {
  return {{"reach", "reach", "reach the goal"}, seed, "", std::move(sampled)};
}

TEST(FramesFileTest, RoundTripKeepsFramesPoseFramesSampledIndicesAndAttributes) {
  ScratchDir dir;
  const auto path = dir / "frames.hdf5";
  {
    auto writer = FramesWriter::Create(path, {"generated+fixture", {{"sentence", "reach it"}}});
    ASSERT_TRUE(writer.ok()) << writer.status().message();
    auto d0 = writer->WriteDemo(DemoInfo(7, {0, 2, 4}), MakeVideo(0, 5), MakeVideo(1, 5));
    ASSERT_TRUE(d0.ok()) << d0.status().message();
    EXPECT_EQ(*d0, "demo_0");
    auto d1 = writer->WriteDemo(DemoInfo(8), MakeVideo(2, 3, 8, 6, 26.5));
    ASSERT_TRUE(d1.ok()) << d1.status().message();
    EXPECT_EQ(*d1, "demo_1");
    EXPECT_EQ(writer->total_frames(), 8);
    ASSERT_TRUE(writer->Commit().ok());
  }
  auto reader = FramesReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_THAT(reader->demos(), ElementsAre("demo_0", "demo_1"));
  EXPECT_EQ(reader->total(), 8);
  EXPECT_EQ(reader->attributes().at("provenance"), "generated+fixture");
  EXPECT_EQ(reader->attributes().at("content"), "frames");
  EXPECT_EQ(reader->attributes().at("sentence"), "reach it");

  auto s0 = reader->Summary("demo_0");
  ASSERT_TRUE(s0.ok()) << s0.status().message();
  EXPECT_EQ(s0->num_frames, 5);
  EXPECT_EQ(s0->width, 8);
  EXPECT_EQ(s0->height, 6);
  EXPECT_EQ(s0->channels, 3);
  EXPECT_DOUBLE_EQ(s0->fps, 80);
  EXPECT_TRUE(s0->has_pose_frames);
  EXPECT_THAT(s0->sampled_frames, ElementsAre(0, 2, 4));
  EXPECT_EQ(s0->task.name, "reach");
  EXPECT_EQ(s0->task.instruction, "reach the goal");
  EXPECT_EQ(s0->seed, 7u);
  EXPECT_EQ(s0->provenance, "generated+fixture");  // the file's, as the demo gave none

  // no sampled indices given: the whole video is the clip
  auto s1 = reader->Summary("demo_1");
  ASSERT_TRUE(s1.ok()) << s1.status().message();
  EXPECT_FALSE(s1->has_pose_frames);
  EXPECT_THAT(s1->sampled_frames, ElementsAre(0, 1, 2));
  EXPECT_DOUBLE_EQ(s1->fps, 26.5);

  auto frame = reader->ReadFrame("demo_0", 3);
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  EXPECT_EQ(frame->pixels, MakeFrame(8, 6, 0, 3).pixels);
  auto pose = reader->ReadFrame("demo_0", 4, /*pose=*/true);
  ASSERT_TRUE(pose.ok()) << pose.status().message();
  EXPECT_EQ(pose->pixels, MakeFrame(8, 6, 1, 4).pixels);
  EXPECT_EQ(reader->ReadFrame("demo_0", 5).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(reader->ReadFrame("demo_1", 0, /*pose=*/true).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(reader->Summary("demo_2").status().code(), StatusCode::kNotFound);
}

TEST(FramesFileTest, NothingLooksCompleteBeforeCommitAndAnAbortRemovesThePartialFile) {
  ScratchDir dir;
  const auto path = dir / "frames.hdf5";
  {
    auto writer = FramesWriter::Create(path, {"generated+fixture"});
    ASSERT_TRUE(writer.ok()) << writer.status().message();
    ASSERT_TRUE(writer->WriteDemo(DemoInfo(0), MakeVideo(0, 2)).ok());
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(std::filesystem::exists(writer->partial_path()));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir / "frames.hdf5.partial"));
}

TEST(FramesFileTest, ReaderRefusesAPartialFile) {
  ScratchDir dir;
  const auto path = dir / "frames.hdf5";
  FramesInfo info{"generated+fixture"};
  info.keep_partial_on_abort = true;
  {
    auto writer = FramesWriter::Create(path, info);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->WriteDemo(DemoInfo(0), MakeVideo(0, 2)).ok());
  }
  auto partial = FramesReader::Open(dir / "frames.hdf5.partial");
  EXPECT_EQ(partial.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(partial.status().message(), HasSubstr("never committed"));
}

TEST(FramesFileTest, RefusedDemosLeaveNoTraceAndTheWriterGoesOn) {
  ScratchDir dir;
  const auto path = dir / "frames.hdf5";
  auto writer = FramesWriter::Create(path, {"generated+fixture"});
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->WriteDemo(DemoInfo(0), MakeVideo(0, 3)).ok());

  auto empty = writer->WriteDemo(DemoInfo(1), Video{});
  EXPECT_THAT(empty.status().message(), HasSubstr("'frames' has no frames"));
  Video mixed = MakeVideo(1, 3);
  mixed.frames[2] = MakeFrame(4, 6, 1, 2);
  EXPECT_THAT(writer->WriteDemo(DemoInfo(1), mixed).status().message(), HasSubstr("frame 2 is 4x6x3 but frame 0 is 8x6x3"));
  EXPECT_THAT(writer->WriteDemo(DemoInfo(1), MakeVideo(1, 3, 10, 6)).status().message(),
              HasSubstr("frames are 10x6x3 but the file's are 8x6x3"));
  EXPECT_THAT(writer->WriteDemo(DemoInfo(1), MakeVideo(1, 3), MakeVideo(1, 2)).status().message(),
              HasSubstr("the pose video has 2 frames"));
  EXPECT_THAT(writer->WriteDemo(DemoInfo(1, {0, 3}), MakeVideo(1, 3)).status().message(),
              HasSubstr("sampled_frames[1] = 3 is outside 0..2"));
  EXPECT_THAT(writer->WriteDemo(DemoInfo(1, {1, 1}), MakeVideo(1, 3)).status().message(), HasSubstr("not increasing"));

  auto next = writer->WriteDemo(DemoInfo(1), MakeVideo(1, 2));
  ASSERT_TRUE(next.ok()) << next.status().message();
  EXPECT_EQ(*next, "demo_1");
  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_EQ(writer->WriteDemo(DemoInfo(2), MakeVideo(2, 2)).status().code(), StatusCode::kFailedPrecondition);
  auto reader = FramesReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_THAT(reader->demos(), ElementsAre("demo_0", "demo_1"));
  EXPECT_EQ(reader->total(), 5);
}

TEST(FramesFileTest, ReservedAttributesAndMissingFoldersAreRefused) {
  ScratchDir dir;
  EXPECT_THAT(FramesWriter::Create(dir / "f.hdf5", {"x", {{"content", "other"}}}).status().message(),
              HasSubstr("reserved"));
  EXPECT_EQ(FramesWriter::Create(dir / "missing" / "f.hdf5", {"x"}).status().code(), StatusCode::kNotFound);
}

TEST(FramesFileTest, ReaderRefusesARobomimicDataset) {
  ScratchDir dir;
  const auto path = dir / "expert.hdf5";
  {
    DatasetInfo info;
    info.provenance = "expert";
    auto writer = DatasetWriter::Create(path, info);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  auto reader = FramesReader::Open(path);
  EXPECT_EQ(reader.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(reader.status().message(), HasSubstr("not a frames file"));
  EXPECT_THAT(reader.status().message(), HasSubstr("DatasetReader"));
}

TEST(FramesFileTest, ReaderRefusesADemoThatHoldsActions) {
  ScratchDir dir;
  const auto path = dir / "frames.hdf5";
  {
    auto writer = FramesWriter::Create(path, {"generated+fixture"});
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->WriteDemo(DemoInfo(0), MakeVideo(0, 2)).ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  // someone adds actions to a generated demo afterwards
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  hsize_t dims[2] = {2, 4};
  hid_t space = H5Screate_simple(2, dims, nullptr);
  hid_t set = H5Dcreate2(file, "data/demo_0/actions", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(set, 0);
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(file);

  auto reader = FramesReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  auto summary = reader->Summary("demo_0");
  EXPECT_EQ(summary.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(summary.status().message(), HasSubstr("holds 'actions'"));
  EXPECT_THAT(summary.status().message(), HasSubstr("only as video"));
}

}  // namespace
}  // namespace demogen::core::data
