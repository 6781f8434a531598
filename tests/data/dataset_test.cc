// DatasetWriter / DatasetReader: round trip, atomic commit, and the errors of bad files.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include "data_test_util.h"
#include "demogen/core/data/dataset_layout.h"
#include "demogen/core/data/dataset_reader.h"
#include "demogen/core/data/dataset_writer.h"

namespace demogen::core::data {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::MakeAction;
using testing::MakeFrame;
using testing::MakeState;
using testing::ScratchDir;

constexpr int kCornerW = 32, kCornerH = 24, kTopW = 16, kTopH = 16;

DatasetInfo TestInfo() {
  DatasetInfo info;
  info.env_args = MakeEnvArgs("door-open-v2", kEnvTypeGym, R"({"camera": "corner"})").value();
  info.provenance = "expert";
  info.attributes["run_id"] = "run-42";
  info.fps = 80;
  return info;
}

DemoInfo TestDemo(int d) {
  DemoInfo demo;
  demo.task = {"door-open", "door", "open the door"};
  demo.seed = 1000 + d;
  return demo;
}

// writes demos of the given lengths with two cameras; demo d succeeds unless d == 2
Status WriteDemos(DatasetWriter& writer, const std::vector<int>& lengths, bool with_frames = true) {
  for (int d = 0; d < static_cast<int>(lengths.size()); ++d) {
    DEMOGEN_RETURN_IF_ERROR(writer.BeginDemo(TestDemo(d)));
    for (int t = 0; t < lengths[d]; ++t) {
      std::map<std::string, Image> frames;
      if (with_frames) {
        frames["corner"] = MakeFrame(kCornerW, kCornerH, d, t);
        frames["topview"] = MakeFrame(kTopW, kTopH, d + 50, t);
      }
      bool success = d != 2 && t == lengths[d] - 1;
      DEMOGEN_RETURN_IF_ERROR(writer.AppendStep(MakeState(d, t), MakeAction(d, t), 0.5 * t, success, frames));
    }
    auto name = writer.EndDemo();
    if (!name.ok()) return name.status();
  }
  return OkStatus();
}

// writes and commits a small dataset; returns its path
std::filesystem::path WriteSmallDataset(const ScratchDir& dir, const std::vector<int>& lengths = {5, 7, 3}) {
  auto path = dir / "small.hdf5";
  auto writer = DatasetWriter::Create(path, TestInfo());
  EXPECT_TRUE(writer.ok()) << writer.status().ToString();
  Status s = WriteDemos(*writer, lengths);
  EXPECT_TRUE(s.ok()) << s.ToString();
  EXPECT_TRUE(writer->Commit().ok());
  return path;
}

// raw HDF5 edits, to make the broken files a reader must refuse
class RawFile {
 public:
  explicit RawFile(const std::filesystem::path& path) : id_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~RawFile() {
    if (id_ >= 0) H5Fclose(id_);
  }
  hid_t id() const { return id_; }
  void Delete(const std::string& name) { ASSERT_GE(H5Ldelete(id_, name.c_str(), H5P_DEFAULT), 0) << name; }
  void DeleteAttr(const std::string& obj, const std::string& name) {
    ASSERT_GE(H5Adelete_by_name(id_, obj.c_str(), name.c_str(), H5P_DEFAULT), 0) << name;
  }
  // replaces a dataset with a (rows,) float64 array
  void ReplaceVector(const std::string& name, hsize_t rows) {
    Delete(name);
    std::vector<double> values(rows, 1.0);
    hid_t space = H5Screate_simple(1, &rows, nullptr);
    hid_t set = H5Dcreate2(id_, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(set, 0);
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Dclose(set);
    H5Sclose(space);
  }
  // reads a whole dataset as doubles
  std::vector<double> ReadDoubles(const std::string& name) {
    hid_t set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    hid_t space = H5Dget_space(set);
    std::vector<double> values(H5Sget_simple_extent_npoints(space));
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    H5Sclose(space);
    H5Dclose(set);
    return values;
  }
  void WriteDoubles(const std::string& name, const std::vector<double>& values) {
    hid_t set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Dclose(set);
  }

 private:
  hid_t id_;
};

TEST(DatasetTest, RoundTripKeepsValuesAttributesAndFrames) {
  ScratchDir dir;
  auto path = dir / "small.hdf5";
  {
    auto writer = DatasetWriter::Create(path, TestInfo());
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    ASSERT_TRUE(WriteDemos(*writer, {5, 7, 3}).ok());
    EXPECT_EQ(writer->num_demos(), 3);
    EXPECT_EQ(writer->total_samples(), 15);
    ASSERT_TRUE(writer->SetFilterKey("train", {"demo_0", "demo_1"}).ok());
    ASSERT_TRUE(writer->SetFilterKey("valid", {"demo_2"}).ok());
    Status s = writer->Commit();
    ASSERT_TRUE(s.ok()) << s.ToString();
  }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_TRUE(reader->Validate().ok()) << reader->Validate().ToString();
  EXPECT_THAT(reader->demos(), ElementsAre("demo_0", "demo_1", "demo_2"));
  EXPECT_EQ(reader->total(), 15);
  EXPECT_EQ(reader->fps(), 80);
  EXPECT_THAT(reader->env_args(), HasSubstr(R"("env_name":"door-open-v2")"));
  EXPECT_EQ(reader->attributes().at("provenance"), "expert");
  EXPECT_EQ(reader->attributes().at("run_id"), "run-42");
  EXPECT_FALSE(reader->attributes().at("demogen_version").empty());
  EXPECT_THAT(reader->attributes().at("created"), HasSubstr("T"));
  EXPECT_THAT(reader->FilterKeys(), ElementsAre("train", "valid"));
  EXPECT_THAT(reader->FilterKey("train").value(), ElementsAre("demo_0", "demo_1"));
  EXPECT_THAT(reader->FilterKey("valid").value(), ElementsAre("demo_2"));

  const std::vector<int> lengths = {5, 7, 3};
  for (int d = 0; d < 3; ++d) {
    const std::string demo = DemoName(d);
    auto summary = reader->Summary(demo);
    ASSERT_TRUE(summary.ok());
    EXPECT_EQ(summary->num_samples, lengths[d]);
    EXPECT_EQ(summary->task.name, "door-open");
    EXPECT_EQ(summary->task.group, "door");
    EXPECT_EQ(summary->task.instruction, "open the door");
    EXPECT_EQ(summary->seed, 1000u + d);
    EXPECT_EQ(summary->provenance, "expert");
    EXPECT_EQ(summary->success, d != 2);
    EXPECT_THAT(summary->cameras, ElementsAre("corner", "topview"));

    auto episode = reader->ReadEpisode(demo);
    ASSERT_TRUE(episode.ok()) << episode.status().ToString();
    ASSERT_EQ(episode->actions.size(), size_t(lengths[d]));
    ASSERT_EQ(episode->states.size(), size_t(lengths[d]));
    EXPECT_EQ(episode->task.instruction, "open the door");
    EXPECT_EQ(episode->seed, 1000u + d);
    for (int t = 0; t < lengths[d]; ++t) {
      EXPECT_EQ(episode->states[t], MakeState(d, t));
      EXPECT_EQ(episode->actions[t], MakeAction(d, t));
      EXPECT_EQ(episode->rewards[t], 0.5 * t);
      EXPECT_EQ(episode->successes[t], (d != 2 && t == lengths[d] - 1) ? 1 : 0);
    }
    // frames, lazily and in any order
    auto shape = reader->Frames(demo, "corner");
    ASSERT_TRUE(shape.ok());
    EXPECT_EQ(shape->frames, lengths[d]);
    EXPECT_EQ(shape->height, kCornerH);
    EXPECT_EQ(shape->width, kCornerW);
    EXPECT_EQ(shape->channels, 3);
    for (int t = lengths[d] - 1; t >= 0; --t) {
      auto corner = reader->ReadFrame(demo, "corner", t);
      ASSERT_TRUE(corner.ok()) << corner.status().ToString();
      EXPECT_EQ(corner->pixels, MakeFrame(kCornerW, kCornerH, d, t).pixels) << demo << " t=" << t;
      auto top = reader->ReadFrame(demo, "topview", t);
      ASSERT_TRUE(top.ok());
      EXPECT_EQ(top->pixels, MakeFrame(kTopW, kTopH, d + 50, t).pixels);
    }
  }
  auto outside = reader->ReadFrame("demo_0", "corner", 5);
  EXPECT_EQ(outside.status().code(), StatusCode::kOutOfRange);
  EXPECT_THAT(outside.status().message(), HasSubstr("demo_0"));
  auto no_camera = reader->ReadFrame("demo_0", "wrist", 0);
  EXPECT_EQ(no_camera.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(no_camera.status().message(), HasSubstr("'obs/wrist_image'"));
  auto no_demo = reader->ReadEpisode("demo_9");
  EXPECT_EQ(no_demo.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(no_demo.status().message(), HasSubstr("demo_9: no such demo"));
}

TEST(DatasetTest, NextObsIsShiftedAndDonesMarkTheLastStep) {
  ScratchDir dir;
  auto path = dir / "episode.hdf5";
  Episode e;
  e.task = {"drawer-close", "drawer", "close the drawer"};
  e.seed = 9;
  e.provenance = "generated+labeler-idm";
  for (int t = 0; t < 4; ++t) {
    e.states.push_back(MakeState(0, t));
    e.actions.push_back(MakeAction(0, t));
    e.rewards.push_back(t);
    e.successes.push_back(t == 3);
    e.video.frames.push_back(MakeFrame(8, 6, 0, t));
  }
  e.states.push_back(MakeState(0, 4));  // the state after the last action
  {
    auto writer = DatasetWriter::Create(path, TestInfo());
    ASSERT_TRUE(writer.ok());
    auto name = writer->Append(e, "corner");
    ASSERT_TRUE(name.ok()) << name.status().ToString();
    EXPECT_EQ(*name, "demo_0");
    ASSERT_TRUE(writer->Commit().ok());
  }
  {
    RawFile raw(path);
    auto next = raw.ReadDoubles("data/demo_0/next_obs/state");
    ASSERT_EQ(next.size(), 4u * 39);
    for (int t = 0; t < 4; ++t) EXPECT_EQ(next[t * 39], MakeState(0, t + 1)[0]) << t;
    auto dones = raw.ReadDoubles("data/demo_0/dones");
    EXPECT_THAT(dones, ElementsAre(0, 0, 0, 1));
    auto states = raw.ReadDoubles("data/demo_0/states");
    EXPECT_EQ(states, raw.ReadDoubles("data/demo_0/obs/state"));
  }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  auto summary = reader->Summary("demo_0");
  EXPECT_EQ(summary->provenance, "generated+labeler-idm");
  auto frame = reader->ReadFrame("demo_0", "corner", 2);
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->pixels, e.video.frames[2].pixels);
}

TEST(DatasetTest, DemosAreListedByIndexNotByName) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir, std::vector<int>(12, 1));
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  ASSERT_EQ(reader->demos().size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(reader->demos()[i], DemoName(i));
}

TEST(DatasetTest, DiscardedDemoGivesItsNameAndSpaceToTheNext) {
  ScratchDir dir;
  auto path = dir / "discard.hdf5";
  auto writer = DatasetWriter::Create(path, TestInfo());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->BeginDemo(TestDemo(0)).ok());
  for (int t = 0; t < 20; ++t) {
    ASSERT_TRUE(writer->AppendStep(MakeState(0, t), MakeAction(0, t), 0, false,
                                   {{"corner", MakeFrame(kCornerW, kCornerH, 0, t)},
                                    {"topview", MakeFrame(kTopW, kTopH, 0, t)}})
                    .ok());
  }
  ASSERT_TRUE(writer->DiscardDemo().ok());
  ASSERT_TRUE(WriteDemos(*writer, {20}).ok());
  EXPECT_EQ(writer->num_demos(), 1);
  ASSERT_TRUE(writer->Commit().ok());
  // the same demo written alone: the discarded one's space was reused
  auto alone = dir / "alone.hdf5";
  {
    auto w = DatasetWriter::Create(alone, TestInfo());
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(WriteDemos(*w, {20}).ok());
    ASSERT_TRUE(w->Commit().ok());
  }
  std::printf("[ figures  ] with a discarded demo: %ju bytes, without: %ju bytes\n",
              std::uintmax_t(std::filesystem::file_size(path)), std::uintmax_t(std::filesystem::file_size(alone)));
  EXPECT_LT(std::filesystem::file_size(path), std::filesystem::file_size(alone) * 5 / 4);
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_THAT(reader->demos(), ElementsAre("demo_0"));
  EXPECT_EQ(reader->total(), 20);
  EXPECT_TRUE(reader->Validate().ok());
  EXPECT_EQ(reader->ReadFrame("demo_0", "corner", 3)->pixels, MakeFrame(kCornerW, kCornerH, 0, 3).pixels);
}

TEST(DatasetTest, WriterRefusesBadSteps) {
  ScratchDir dir;
  auto writer = DatasetWriter::Create(dir / "bad.hdf5", TestInfo());
  ASSERT_TRUE(writer.ok());
  auto state = MakeState(0, 0);
  auto action = MakeAction(0, 0);
  EXPECT_EQ(writer->AppendStep(state, action, 0, false).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(writer->BeginDemo(TestDemo(0)).ok());
  EXPECT_EQ(writer->EndDemo().status().code(), StatusCode::kFailedPrecondition);
  // NaN and out-of-range actions
  auto nan_action = action;
  nan_action[1] = std::numeric_limits<double>::quiet_NaN();
  Status s = writer->AppendStep(state, nan_action, 0, false);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("demo_0 step 0: action holds NaN"));
  auto big_action = action;
  big_action[0] = 2.5;
  EXPECT_THAT(writer->AppendStep(state, big_action, 0, false).message(), HasSubstr("outside [-1, 1]"));
  // the first good step fixes widths and cameras
  ASSERT_TRUE(writer->AppendStep(state, action, 0, false, {{"corner", MakeFrame(8, 8, 0, 0)}}).ok());
  EXPECT_THAT(writer->AppendStep(MakeState(0, 1, 38), action, 0, false, {{"corner", MakeFrame(8, 8, 0, 1)}}).message(),
              HasSubstr("state has 38 values but the dataset's have 39"));
  EXPECT_THAT(writer->AppendStep(state, action, 0, false).message(), HasSubstr("no frame for camera 'corner'"));
  EXPECT_THAT(writer->AppendStep(state, action, 0, false, {{"corner", MakeFrame(8, 6, 0, 1)}}).message(),
              HasSubstr("frame is 8x6x3 but the dataset's are 8x8x3"));
  EXPECT_THAT(writer->AppendStep(state, action, 0, false,
                                 {{"corner", MakeFrame(8, 8, 0, 1)}, {"wrist", MakeFrame(8, 8, 0, 1)}})
                  .message(),
              HasSubstr("camera 'wrist' was not in the first step"));
  EXPECT_THAT(writer->Commit().message(), HasSubstr("EndDemo() or DiscardDemo() before Commit()"));
  ASSERT_TRUE(writer->EndDemo().ok());
  ASSERT_TRUE(writer->SetFilterKey("train", {"demo_0", "demo_7"}).ok());
  EXPECT_THAT(writer->Commit().message(), HasSubstr("'mask/train' names 'demo_7'"));
  // the writer is still usable once the key is right
  ASSERT_TRUE(writer->SetFilterKey("train", {"demo_0"}).ok());
  Status commit = writer->Commit();
  EXPECT_TRUE(commit.ok()) << commit.ToString();
  EXPECT_EQ(writer->Commit().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(writer->BeginDemo(TestDemo(1)).code(), StatusCode::kFailedPrecondition);
}

TEST(DatasetTest, CreateRefusesBadEnvArgsAndMissingFolders) {
  ScratchDir dir;
  DatasetInfo info = TestInfo();
  info.env_args = "{not json";
  EXPECT_THAT(DatasetWriter::Create(dir / "a.hdf5", info).status().message(), HasSubstr("not valid JSON"));
  info.env_args = R"({"env_name": "x", "env_kwargs": {}})";
  EXPECT_THAT(DatasetWriter::Create(dir / "a.hdf5", info).status().message(), HasSubstr("'type'"));
  EXPECT_EQ(DatasetWriter::Create(dir / "no" / "such" / "a.hdf5", TestInfo()).status().code(),
            StatusCode::kNotFound);
  info = TestInfo();
  info.attributes["complete"] = "1";
  EXPECT_THAT(DatasetWriter::Create(dir / "a.hdf5", info).status().message(), HasSubstr("reserved"));
  EXPECT_FALSE(std::filesystem::exists(dir / "a.hdf5"));
  EXPECT_FALSE(std::filesystem::exists(dir / "a.hdf5.partial"));
}

TEST(DatasetTest, WriterDestroyedWithoutCommitLeavesNoFile) {
  ScratchDir dir;
  auto path = dir / "aborted.hdf5";
  {
    auto writer = DatasetWriter::Create(path, TestInfo());
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(WriteDemos(*writer, {3, 2}).ok());
    EXPECT_TRUE(std::filesystem::exists(writer->partial_path()));
    EXPECT_FALSE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir / "aborted.hdf5.partial"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(DatasetTest, KeptPartialFileIsRefusedAsIncomplete) {
  ScratchDir dir;
  auto path = dir / "kept.hdf5";
  DatasetInfo info = TestInfo();
  info.keep_partial_on_abort = true;
  {
    auto writer = DatasetWriter::Create(path, info);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(WriteDemos(*writer, {3}).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  ASSERT_TRUE(std::filesystem::exists(dir / "kept.hdf5.partial"));
  auto reader = DatasetReader::Open(dir / "kept.hdf5.partial");
  EXPECT_EQ(reader.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(reader.status().message(), HasSubstr("incomplete dataset"));
}

TEST(DatasetTest, ExistingFileIsUntouchedUntilCommit) {
  ScratchDir dir;
  auto path = dir / "data.hdf5";
  {
    std::ofstream old(path, std::ios::binary);
    old << "the previous dataset";
  }
  {
    auto writer = DatasetWriter::Create(path, TestInfo());
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(WriteDemos(*writer, {3}).ok());
    EXPECT_EQ(testing::ReadBytes(path), "the previous dataset");
  }
  // an abandoned writer does not touch it either
  EXPECT_EQ(testing::ReadBytes(path), "the previous dataset");
  auto writer = DatasetWriter::Create(path, TestInfo());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(WriteDemos(*writer, {3}).ok());
  EXPECT_EQ(testing::ReadBytes(path), "the previous dataset");
  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "data.hdf5.partial"));
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->total(), 3);
}

TEST(DatasetTest, ProcessKilledMidWriteLeavesNoFinalFile) {
  ScratchDir dir;
  auto path = dir / "killed.hdf5";
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // the child writes two demos and dies without Commit() or destructors
    auto writer = DatasetWriter::Create(path, TestInfo());
    if (!writer.ok() || !WriteDemos(*writer, {4, 4}).ok()) _exit(2);
    _exit(1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 1) << "the child could not write";
  EXPECT_FALSE(std::filesystem::exists(path));
  // what it left under the temporary name is not taken for a dataset
  ASSERT_TRUE(std::filesystem::exists(dir / "killed.hdf5.partial"));
  auto reader = DatasetReader::Open(dir / "killed.hdf5.partial");
  EXPECT_FALSE(reader.ok());
}

TEST(DatasetReaderTest, RefusesFileWithoutCompleteMark) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir);
  { RawFile(path).DeleteAttr(".", "complete"); }
  auto reader = DatasetReader::Open(path);
  EXPECT_EQ(reader.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(reader.status().message(), HasSubstr("small.hdf5: incomplete dataset (root attribute 'complete' is missing"));
}

TEST(DatasetReaderTest, RefusesFileWithoutDataGroup) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir);
  { RawFile(path).Delete("data"); }
  auto reader = DatasetReader::Open(path);
  EXPECT_EQ(reader.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(reader.status().message(), HasSubstr("missing the 'data' group"));
}

TEST(DatasetReaderTest, RefusesNonHdf5AndMissingFiles) {
  ScratchDir dir;
  EXPECT_EQ(DatasetReader::Open(dir / "none.hdf5").status().code(), StatusCode::kNotFound);
  {
    std::ofstream text(dir / "text.hdf5");
    text << "hello";
  }
  EXPECT_THAT(DatasetReader::Open(dir / "text.hdf5").status().message(), HasSubstr("not an HDF5 file"));
}

TEST(DatasetReaderTest, NamesTheDemoAndKeyOfAMissingDataset) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir);
  { RawFile(path).Delete("data/demo_1/rewards"); }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(reader->ValidateDemo("demo_0").ok());
  Status s = reader->ValidateDemo("demo_1");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("small.hdf5: demo_1: missing 'rewards'"));
  EXPECT_THAT(reader->ReadEpisode("demo_1").status().message(), HasSubstr("demo_1: missing 'rewards'"));
  EXPECT_THAT(reader->Validate().message(), HasSubstr("demo_1: missing 'rewards'"));
}

TEST(DatasetReaderTest, NamesTheRowOfANanAction) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir);
  {
    RawFile raw(path);
    auto actions = raw.ReadDoubles("data/demo_2/actions");
    actions[2 * 4 + 1] = std::numeric_limits<double>::quiet_NaN();
    raw.WriteDoubles("data/demo_2/actions", actions);
  }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  auto episode = reader->ReadEpisode("demo_2");
  EXPECT_EQ(episode.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(episode.status().message(), HasSubstr("demo_2: 'actions' row 2 column 1 is NaN"));
}

TEST(DatasetReaderTest, NamesMismatchedLengths) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir);  // demo_1 has 7 steps
  { RawFile(path).ReplaceVector("data/demo_1/rewards", 6); }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  Status s = reader->ValidateDemo("demo_1");
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr("small.hdf5: demo_1: 'rewards' has 6 rows but 'actions' has 7"));
}

TEST(DatasetReaderTest, NamesShortImageDatasetsAndBadTotals) {
  ScratchDir dir;
  auto path = WriteSmallDataset(dir);
  {
    RawFile raw(path);
    raw.ReplaceVector("data/demo_0/obs/corner_image", 4);  // wrong rank and length
    hid_t data = H5Gopen2(raw.id(), "data", H5P_DEFAULT);
    int64_t total = 99;
    hid_t attr = H5Aopen(data, "total", H5P_DEFAULT);
    H5Awrite(attr, H5T_NATIVE_INT64, &total);
    H5Aclose(attr);
    H5Gclose(data);
  }
  {
    auto reader = DatasetReader::Open(path);
    ASSERT_TRUE(reader.ok());
    EXPECT_THAT(reader->ValidateDemo("demo_0").message(),
                HasSubstr("demo_0: 'obs/corner_image' is (4,) non-integer; frames must be uint8 (N, H, W, C)"));
    EXPECT_THAT(reader->ReadFrame("demo_0", "corner", 0).status().message(), HasSubstr("is not (N, H, W, C)"));
  }
  { RawFile(path).Delete("data/demo_0"); }
  auto again = DatasetReader::Open(path);
  ASSERT_TRUE(again.ok());
  EXPECT_THAT(again->Validate().message(), HasSubstr("'total' is 99 but the demos hold 10 samples"));
}

TEST(DatasetTest, Float32StorageRoundTripsWithinPrecision) {
  ScratchDir dir;
  auto path = dir / "f32.hdf5";
  DatasetInfo info = TestInfo();
  info.float32 = true;
  info.compression_level = 0;
  {
    auto writer = DatasetWriter::Create(path, info);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(WriteDemos(*writer, {3}).ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  {
    RawFile raw(path);
    hid_t set = H5Dopen2(raw.id(), "data/demo_0/actions", H5P_DEFAULT);
    hid_t type = H5Dget_type(set);
    EXPECT_EQ(H5Tget_size(type), 4u);
    H5Tclose(type);
    H5Dclose(set);
  }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  auto e = reader->ReadEpisode("demo_0");
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->states[2][5], MakeState(0, 2)[5], 1e-5);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(e->actions[1][i], MakeAction(0, 1)[i], 1e-6);
  EXPECT_EQ(reader->ReadFrame("demo_0", "corner", 1)->pixels, MakeFrame(kCornerW, kCornerH, 0, 1).pixels);
}

}  // namespace
}  // namespace demogen::core::data
