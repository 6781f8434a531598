// VideoWriter / ReadVideo: mp4 round trip, codec choice, atomic close.
#include <cstdio>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "data_test_util.h"
#include "demogen/core/data/video_writer.h"

namespace demogen::core::data {
namespace {

using ::testing::AnyOf;
using ::testing::Eq;
using ::testing::HasSubstr;
using testing::ScratchDir;

constexpr int kW = 64, kH = 48;

// frame t: left half red, right half blue, a green band that moves down one row per frame
Image ColourFrame(int t) {
  Image image;
  image.width = kW;
  image.height = kH;
  image.pixels.resize(kW * kH * 3);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      uint8_t* p = &image.pixels[(y * kW + x) * 3];
      bool band = y >= t % (kH - 8) && y < t % (kH - 8) + 8;
      if (band) {
        p[0] = 20, p[1] = 200, p[2] = 20;
      } else if (x < kW / 2) {
        p[0] = 210, p[1] = 30, p[2] = 30;
      } else {
        p[0] = 30, p[1] = 30, p[2] = 210;
      }
    }
  }
  return image;
}

// mean colour of a 6x6 patch centred on (x, y)
std::array<double, 3> Patch(const Image& image, int x, int y) {
  std::array<double, 3> sum{0, 0, 0};
  for (int dy = -3; dy < 3; ++dy)
    for (int dx = -3; dx < 3; ++dx)
      for (int c = 0; c < 3; ++c) sum[c] += image.at(x + dx, y + dy, c);
  for (auto& s : sum) s /= 36;
  return sum;
}

void ExpectColour(const std::array<double, 3>& got, std::array<double, 3> want, const std::string& what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 30) << what << " channel " << c;
}

void CheckRoundTrip(const std::filesystem::path& path, int frames) {
  auto video = ReadVideo(path);
  ASSERT_TRUE(video.ok()) << video.status().ToString();
  EXPECT_EQ(static_cast<int>(video->frames.size()), frames);
  EXPECT_NEAR(video->fps, 20, 0.01);
  for (int t : {0, frames / 2, frames - 1}) {
    const Image& f = video->frames[t];
    ASSERT_EQ(f.width, kW);
    ASSERT_EQ(f.height, kH);
    // a red pixel decoded as blue would mean RGB and BGR were mixed up
    int clear_row = (t % (kH - 8)) >= kH / 2 ? 8 : kH - 8;
    ExpectColour(Patch(f, kW / 4, clear_row), {210, 30, 30}, "red half, frame " + std::to_string(t));
    ExpectColour(Patch(f, 3 * kW / 4, clear_row), {30, 30, 210}, "blue half, frame " + std::to_string(t));
    ExpectColour(Patch(f, kW / 4, t % (kH - 8) + 4), {20, 200, 20}, "green band, frame " + std::to_string(t));
  }
}

TEST(VideoWriterTest, WritesAnMp4ThatReadsBackWithTheRightFramesAndColours) {
  ScratchDir dir;
  auto path = dir / "episode.mp4";
  auto writer = VideoWriter::Create(path, kW, kH);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  std::printf("[ figures  ] codec used: %s\n", writer->codec().c_str());
  ::testing::Test::RecordProperty("codec", writer->codec());
  EXPECT_THAT(writer->codec(), AnyOf(Eq("avc1"), Eq("H264"), Eq("X264"), Eq("mp4v")));
  for (int t = 0; t < 30; ++t) ASSERT_TRUE(writer->Write(ColourFrame(t)).ok());
  EXPECT_EQ(writer->frames_written(), 30);
  EXPECT_FALSE(std::filesystem::exists(path));  // not before Close()
  Status s = writer->Close();
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_TRUE(std::filesystem::exists(path));
  std::printf("[ figures  ] 30 frames %dx%d: %ju bytes\n", kW, kH, std::uintmax_t(std::filesystem::file_size(path)));
  EXPECT_FALSE(std::filesystem::exists(dir / "episode.partial.mp4"));
  CheckRoundTrip(path, 30);
}

TEST(VideoWriterTest, PrefersH264WhenTheFfmpegBuildHasIt) {
  // Debian's FFmpeg links libx264; when a build lacks it the fallback test below still holds
  ScratchDir dir;
  auto writer = VideoWriter::Create(dir / "h264.mp4", kW, kH, {.fps = 20, .codecs = {"avc1", "H264", "X264"}});
  if (!writer.ok()) {
    GTEST_SKIP() << "no H.264 encoder in this FFmpeg build: " << writer.status().ToString();
  }
  EXPECT_THAT(writer->codec(), AnyOf(Eq("avc1"), Eq("H264"), Eq("X264")));
}

TEST(VideoWriterTest, FallsBackToTheNextCodec) {
  ScratchDir dir;
  auto path = dir / "fallback.mp4";
  Video video;
  video.fps = 20;
  for (int t = 0; t < 12; ++t) video.frames.push_back(ColourFrame(t));
  auto codec = WriteVideo(path, video, {.fps = 20, .codecs = {"ZZZZ", "mp4v"}});
  ASSERT_TRUE(codec.ok()) << codec.status().ToString();
  EXPECT_EQ(*codec, "mp4v");
  CheckRoundTrip(path, 12);
}

TEST(VideoWriterTest, PadsOddSizesToEvenInsteadOfCropping) {
  ScratchDir dir;
  Video video;
  video.fps = 20;
  for (int t = 0; t < 6; ++t) video.frames.push_back(testing::MakeFrame(63, 47, 0, t));
  ASSERT_TRUE(WriteVideo(dir / "odd.mp4", video).ok());
  auto back = ReadVideo(dir / "odd.mp4");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->frames.size(), 6u);
  EXPECT_EQ(back->frames[0].width, 64);
  EXPECT_EQ(back->frames[0].height, 48);
}

TEST(VideoWriterTest, WriterDestroyedWithoutCloseLeavesNoFile) {
  ScratchDir dir;
  auto path = dir / "aborted.mp4";
  {
    auto writer = VideoWriter::Create(path, kW, kH);
    ASSERT_TRUE(writer.ok());
    for (int t = 0; t < 5; ++t) ASSERT_TRUE(writer->Write(ColourFrame(t)).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(VideoWriterTest, RefusesFramesOfAnotherSizeAndEmptyVideos) {
  ScratchDir dir;
  auto writer = VideoWriter::Create(dir / "size.mp4", kW, kH);
  ASSERT_TRUE(writer.ok());
  Image small = testing::MakeFrame(32, 32, 0, 0);
  Status s = writer->Write(small);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("frame 0 is 32x32 but the video is 64x48"));
  EXPECT_EQ(writer->Close().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(std::filesystem::exists(dir / "size.mp4"));
  EXPECT_EQ(WriteVideo(dir / "empty.mp4", Video{}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadVideo(dir / "missing.mp4").status().code(), StatusCode::kNotFound);
  EXPECT_THAT(VideoWriter::Create(dir / "noext", kW, kH).status().message(), HasSubstr("needs an extension"));
}

}  // namespace
}  // namespace demogen::core::data
