// DatasetWriter streams: peak memory does not grow with the number or length of demos.
//
// Each test resets the process's peak RSS (VmHWM) first, so the figures hold whether the tests
// run one per process (CTest) or all in one.
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>

#include "data_test_util.h"
#include "demogen/core/data/dataset_reader.h"
#include "demogen/core/data/dataset_writer.h"

namespace demogen::core::data {
namespace {

using testing::MakeAction;
using testing::MakeState;
using testing::ScratchDir;

// a frame that compresses like a rendered scene: smooth shading, a moving block, a little noise
void FillFrame(Image& image, int demo, int t) {
  uint32_t noise = 2463534242u + demo * 7919u + t * 104729u;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      noise ^= noise << 13;
      noise ^= noise >> 17;
      noise ^= noise << 5;
      bool block = std::abs(x - (t * 3 + demo) % image.width) < 12 && std::abs(y - image.height / 2) < 12;
      uint8_t* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 3];
      p[0] = static_cast<uint8_t>(block ? 220 : x + (noise & 1));
      p[1] = static_cast<uint8_t>(block ? 40 : y);
      p[2] = static_cast<uint8_t>(block ? 40 : 128 + ((noise >> 1) & 1));
    }
  }
}

struct StreamFigures {
  double raw_mib = 0;
  double growth_mib = 0;
  double file_mib = 0;
  double seconds = 0;
};

// writes demos x steps frames of size x size, measuring peak RSS growth over the baseline
StreamFigures WriteAndMeasure(const std::filesystem::path& path, int demos, int steps, int size) {
  StreamFigures f;
  Image frame;
  frame.width = frame.height = size;
  frame.pixels.resize(static_cast<size_t>(size) * size * 3);
  std::map<std::string, Image> frames;
  frames["corner"] = frame;
  // warm up the libraries (HDF5, zlib) before the baseline, then reset the peak
  {
    ScratchDir warm("-warm-up");
    auto w = DatasetWriter::Create(warm / "warm.hdf5", {});
    EXPECT_TRUE(w.ok());
    EXPECT_TRUE(w->BeginDemo({}).ok());
    EXPECT_TRUE(w->AppendStep(MakeState(0, 0), MakeAction(0, 0), 0, false, frames).ok());
    EXPECT_TRUE(w->EndDemo().ok());
    EXPECT_TRUE(w->Commit().ok());
  }
  EXPECT_TRUE(testing::ResetPeakRss()) << "the kernel refused to reset VmHWM (/proc/self/clear_refs)";
  const long baseline = testing::PeakRssKiB();
  EXPECT_GT(baseline, 0);
  auto start = std::chrono::steady_clock::now();
  {
    DatasetInfo info;
    info.provenance = "streaming-test";
    auto writer = DatasetWriter::Create(path, info);
    if (!writer.ok()) {
      ADD_FAILURE() << writer.status().ToString();
      return f;
    }
    for (int d = 0; d < demos; ++d) {
      EXPECT_TRUE(writer->BeginDemo({{"door-open", "door", "open the door"}, uint64_t(d), ""}).ok());
      for (int t = 0; t < steps; ++t) {
        FillFrame(frames["corner"], d, t);
        Status s = writer->AppendStep(MakeState(d, t), MakeAction(d, t), 0, t == steps - 1, frames);
        if (!s.ok()) {
          ADD_FAILURE() << s.ToString();
          return f;
        }
      }
      EXPECT_TRUE(writer->EndDemo().ok());
    }
    Status s = writer->Commit();
    EXPECT_TRUE(s.ok()) << s.ToString();
  }
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  f.growth_mib = (testing::PeakRssKiB() - baseline) / 1024.0;
  f.raw_mib = double(demos) * steps * size * size * 3 / (1024.0 * 1024.0);
  f.file_mib = std::filesystem::file_size(path) / (1024.0 * 1024.0);
  return f;
}

void Report(const char* what, const StreamFigures& f, double bound_mib) {
  std::printf(
      "[ figures  ] %s: raw frames %.1f MiB, file %.1f MiB (%.1fx smaller), peak RSS growth %.1f MiB "
      "(bound %.0f MiB), %.1f s (%.1f MiB/s raw)\n",
      what, f.raw_mib, f.file_mib, f.raw_mib / f.file_mib, f.growth_mib, bound_mib, f.seconds,
      f.raw_mib / f.seconds);
  ::testing::Test::RecordProperty("peak_rss_growth_mib", std::to_string(f.growth_mib));
  ::testing::Test::RecordProperty("file_mib", std::to_string(f.file_mib));
}

// the memory bound, unless a sanitizer's own memory is in the figure (then the test says so
// and is reported as skipped, after everything else it checks)
void ExpectWithinBound(const StreamFigures& f, double bound_mib) {
  if (const char* sanitizer = testing::SanitizerName()) {
    GTEST_SKIP() << "peak RSS bound not checked under " << sanitizer
                 << ": its quarantine and shadow memory keep freed and touched memory resident, so the "
                 << f.growth_mib << " MiB growth measures the sanitizer (the release build checks the bound)";
  }
  EXPECT_LT(f.growth_mib, bound_mib) << "peak RSS grew by " << f.growth_mib << " MiB while writing " << f.raw_mib
                                     << " MiB of frames";
}

TEST(DatasetStreamingTest, PeakMemoryDoesNotGrowWithTheNumberOfDemos) {
  // 50 demos x 100 frames of 128x128 RGB: 234 MiB of raw frames
  ScratchDir dir;
  const double bound_mib = 24;
  StreamFigures f = WriteAndMeasure(dir / "many.hdf5", 50, 100, 128);
  Report("50 demos x 100 frames 128x128", f, bound_mib);
  // the file reads back
  auto reader = DatasetReader::Open(dir / "many.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->demos().size(), 50u);
  EXPECT_EQ(reader->total(), 5000);
  Image expected;
  expected.width = expected.height = 128;
  expected.pixels.resize(128 * 128 * 3);
  FillFrame(expected, 37, 63);
  EXPECT_EQ(reader->ReadFrame("demo_37", "corner", 63)->pixels, expected.pixels);
  ExpectWithinBound(f, bound_mib);
}

TEST(DatasetStreamingTest, PeakMemoryDoesNotGrowWithTheLengthOfADemo) {
  // one 500-step demo of 256x256 frames: 94 MiB of raw frames in a single demo
  ScratchDir dir;
  const double bound_mib = 16;
  StreamFigures f = WriteAndMeasure(dir / "long.hdf5", 1, 500, 256);
  Report("1 demo x 500 frames 256x256", f, bound_mib);
  auto reader = DatasetReader::Open(dir / "long.hdf5");
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->total(), 500);
  ExpectWithinBound(f, bound_mib);
}

}  // namespace
}  // namespace demogen::core::data
