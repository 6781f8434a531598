// DatasetEpisodeSource on datasets the test writes with DatasetWriter (good and broken ones),
// the few-shot validation split, and the host TrainingMonitor's metrics lines and stops.
#include <hdf5.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/core/data/camera_metadata.h"
#include "demogen/core/data/dataset_layout.h"
#include "demogen/core/data/dataset_writer.h"
#include "demogen/core/data/episode_source.h"
#include "demogen/core/run_dir.h"
#include "demogen/core/training_monitor.h"

namespace demogen::core::data {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("demogen-learning-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

Episode MakeEpisode(const std::string& task, int index, int steps, bool video) {
  Episode e;
  e.task = {task, task.substr(0, task.find('-')), "do " + task};
  e.seed = static_cast<uint64_t>(index);
  for (int t = 0; t < steps; ++t) {
    std::vector<double> s(39);
    for (int i = 0; i < 39; ++i) s[i] = index * 10.0 + t + 0.01 * i;
    e.states.push_back(s);
    e.actions.push_back({0.1 * (t % 5), -0.2, 0.05 * index, t % 2 ? 1.0 : -1.0});
    e.rewards.push_back(-1.0 * t);
    e.successes.push_back(t == steps - 1);
    if (video) {
      Image frame;
      frame.width = 8;
      frame.height = 6;
      frame.pixels.assign(8 * 6 * 3, static_cast<uint8_t>(10 * index + t));
      e.video.frames.push_back(frame);
    }
  }
  return e;
}

// one dataset file of `per_task` episodes of each task, lengths 4 + i
fs::path WriteDataset(const fs::path& path, const std::vector<std::string>& tasks, int per_task,
                      const std::string& provenance = "expert", bool video = true) {
  DatasetInfo info;
  info.provenance = provenance;
  info.fps = 80;
  auto writer = DatasetWriter::Create(path, info);
  EXPECT_TRUE(writer.ok()) << writer.status().ToString();
  int index = 0;
  for (const auto& task : tasks) {
    for (int i = 0; i < per_task; ++i, ++index) {
      auto demo = writer->Append(MakeEpisode(task, index, 4 + i, video), "agentview");
      EXPECT_TRUE(demo.ok()) << demo.status().ToString();
    }
  }
  EXPECT_TRUE(writer->Commit().ok());
  return path;
}

// raw HDF5 edits, to make the broken files the source must refuse
class RawFile {
 public:
  explicit RawFile(const fs::path& path) : id_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~RawFile() {
    if (id_ >= 0) H5Fclose(id_);
  }
  void Delete(const std::string& name) { ASSERT_GE(H5Ldelete(id_, name.c_str(), H5P_DEFAULT), 0) << name; }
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
  // replaces the string attribute `attr` of the object at `object` ("data") with `value`
  void SetStringAttr(const std::string& object, const std::string& attr, const std::string& value) {
    hid_t obj = H5Oopen(id_, object.c_str(), H5P_DEFAULT);
    ASSERT_GE(obj, 0) << object;
    if (H5Aexists(obj, attr.c_str()) > 0) H5Adelete(obj, attr.c_str());
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size());
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, attr.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(a, type, value.data()), 0);
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    H5Oclose(obj);
  }
  // replaces (or adds) an integer attribute of the object at `object`
  void SetIntAttr(const std::string& object, const std::string& attr, int64_t value) {
    hid_t obj = H5Oopen(id_, object.c_str(), H5P_DEFAULT);
    ASSERT_GE(obj, 0) << object;
    if (H5Aexists(obj, attr.c_str()) > 0) H5Adelete(obj, attr.c_str());
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, attr.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &value), 0);
    H5Aclose(a);
    H5Sclose(space);
    H5Oclose(obj);
  }
  // a (rows, cols) float64 dataset of ones, NaN at row `nan_row`'s last column (none when -1)
  void WriteMatrix(const std::string& name, hsize_t rows, hsize_t cols, int nan_row, bool replace = false) {
    if (replace) Delete(name);
    std::vector<double> values(rows * cols, 1.0);
    if (nan_row >= 0) values[static_cast<size_t>(nan_row) * cols + cols - 1] = std::numeric_limits<double>::quiet_NaN();
    hsize_t dims[2] = {rows, cols};
    hid_t space = H5Screate_simple(2, dims, nullptr);
    hid_t set = H5Dcreate2(id_, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(set, 0) << name;
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Dclose(set);
    H5Sclose(space);
  }
  // replaces a dataset with a chunked one of shape `dims` that holds no data (HDF5 allocates
  // nothing until written): a header that claims more than any demo holds
  void ClaimShape(const std::string& name, const std::vector<hsize_t>& dims, hid_t type) {
    Delete(name);
    std::vector<hsize_t> chunk(dims.size(), 1);
    chunk.back() = dims.back() < 4 ? dims.back() : 4;
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, static_cast<int>(chunk.size()), chunk.data());
    hid_t set = H5Dcreate2(id_, name.c_str(), type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
    ASSERT_GE(set, 0) << name;
    H5Dclose(set);
    H5Pclose(plist);
    H5Sclose(space);
  }
  // replaces a dataset with `rows` fixed-length strings
  void WriteStrings(const std::string& name, hsize_t rows) {
    Delete(name);
    std::vector<char> text(rows * 4, 'x');
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 4);
    hid_t space = H5Screate_simple(1, &rows, nullptr);
    hid_t set = H5Dcreate2(id_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(set, 0) << name;
    ASSERT_GE(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), 0);
    H5Dclose(set);
    H5Sclose(space);
    H5Tclose(type);
  }
  void SetNan(const std::string& name, size_t index) {
    hid_t set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    hid_t space = H5Dget_space(set);
    std::vector<double> values(H5Sget_simple_extent_npoints(space));
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    values[index] = std::numeric_limits<double>::quiet_NaN();
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Sclose(space);
    H5Dclose(set);
  }

 private:
  hid_t id_;
};

TEST(DatasetEpisodeSourceTest, IndexesFilesAndReadsOneDemoAtATime) {
  Scratch dir;
  auto a = WriteDataset(dir / "a.hdf5", {"reach", "door-open"}, 3);
  auto b = WriteDataset(dir / "b.hdf5", {"reach"}, 2, "generated+labeler-idm", /*video=*/false);
  auto source = DatasetEpisodeSource::Open({a, b});
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  ASSERT_EQ(source->size(), 8u);
  auto info = source->Info(3);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->task.name, "door-open");
  EXPECT_EQ(info->task.instruction, "do door-open");
  EXPECT_EQ(info->length, 4u);
  EXPECT_TRUE(info->has_actions);
  EXPECT_TRUE(info->has_video);
  EXPECT_EQ(info->width, 8);
  EXPECT_EQ(info->height, 6);
  EXPECT_EQ(info->provenance, "expert");
  EXPECT_EQ(source->Info(6)->provenance, "generated+labeler-idm");
  EXPECT_FALSE(source->Info(6)->has_video);
  EXPECT_EQ(source->Info(8).status().code(), StatusCode::kOutOfRange);

  // arrays without and with frames
  auto plain = source->Read(2, false);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ(plain->actions.size(), 6u);
  EXPECT_EQ(plain->states.size(), 6u);
  EXPECT_DOUBLE_EQ(plain->states[1][2], 2 * 10.0 + 1 + 0.02);
  EXPECT_DOUBLE_EQ(plain->actions[3][0], 0.3);
  EXPECT_TRUE(plain->video.frames.empty());
  auto framed = source->Read(2, true);
  ASSERT_TRUE(framed.ok());
  ASSERT_EQ(framed->video.frames.size(), 6u);
  EXPECT_EQ(framed->video.frames[5].pixels[0], 10 * 2 + 5);
  EXPECT_DOUBLE_EQ(framed->video.fps, 80);
  EXPECT_TRUE(source->ValidateAll().ok());
  EXPECT_THAT(source->Describe(7), HasSubstr("b.hdf5: demo_1"));
}

TEST(DatasetEpisodeSourceTest, FiltersTasksAndReadsFolders) {
  Scratch dir;
  fs::create_directories(dir / "datasets");
  WriteDataset(dir / "datasets" / "reach.hdf5", {"reach"}, 2);
  WriteDataset(dir / "datasets" / "door-open.hdf5", {"door-open"}, 3);
  EpisodeSourceOptions options;
  options.tasks = {"door-open"};
  auto source = DatasetEpisodeSource::Open({dir / "datasets"}, options);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  ASSERT_EQ(source->size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(source->Info(i)->task.name, "door-open");
  EXPECT_EQ(source->files().size(), 2u);

  options.tasks = {"window-open"};
  auto none = DatasetEpisodeSource::Open({dir / "datasets"}, options);
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(none.status().message(), HasSubstr("they hold: door-open, reach"));

  auto missing = DatasetEpisodeSource::Open({dir / "nope.hdf5"});
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(missing.status().message(), HasSubstr("nope.hdf5: no such dataset file"));
  fs::create_directories(dir / "empty");
  EXPECT_THAT(DatasetEpisodeSource::Open({dir / "empty"}).status().message(), HasSubstr("empty: the folder holds no *.hdf5 dataset (it holds nothing)"));
  // a folder of the wrong files says what it found; an unfinished write says so
  fs::create_directories(dir / "unfinished");
  std::ofstream(dir / "unfinished" / "reach.hdf5.partial") << "x";
  std::ofstream(dir / "unfinished" / "notes.txt") << "x";
  const std::string unfinished = DatasetEpisodeSource::Open({dir / "unfinished"}).status().message();
  EXPECT_THAT(unfinished, HasSubstr("(it holds notes.txt, reach.hdf5.partial)"));
  EXPECT_THAT(unfinished, HasSubstr("a *.partial file is a dataset whose writer never finished"));
}

TEST(DatasetEpisodeSourceTest, TheFramesCameraComesFromEnvArgsAndBadEnvArgsAreRefused) {
  Scratch dir;
  // a dataset that records its camera, as `demogen collect` writes it
  DatasetInfo info;
  info.provenance = "expert";
  Camera camera;
  camera.width = 8;
  camera.height = 6;
  camera.distance = 1.25;
  info.env_args = *MakeEnvArgs("reach", kEnvTypeGym, std::string("{\"camera\": ") + CameraJson(camera, "agentview") + "}");
  const fs::path path = dir / "camera.hdf5";
  {
    auto writer = DatasetWriter::Create(path, info);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    ASSERT_TRUE(writer->Append(MakeEpisode("reach", 0, 4, true), "agentview").ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  {
    auto source = DatasetEpisodeSource::Open({path});  // closed again before the raw edit below
    ASSERT_TRUE(source.ok()) << source.status().ToString();
    for (bool with_video : {true, false}) {
      auto e = source->Read(0, with_video);
      ASSERT_TRUE(e.ok());
      ASSERT_TRUE(e->video.camera.has_value()) << "with_video " << with_video;
      EXPECT_EQ(e->video.camera->width, 8);
      EXPECT_DOUBLE_EQ(e->video.camera->distance, 1.25);
    }
  }
  // another camera's name: the frames of "agentview" have no known camera
  EpisodeSourceOptions other;
  other.camera = "agentview";
  auto renamed = WriteDataset(dir / "plain.hdf5", {"reach"}, 1);
  auto plain = DatasetEpisodeSource::Open({renamed}, other);
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->Read(0, true)->video.camera.has_value());
  // env_args that is not JSON, or not robomimic's object, is refused at open, naming the file
  { RawFile(path).SetStringAttr("data", "env_args", "{not json"); }
  auto broken = DatasetEpisodeSource::Open({path});
  EXPECT_EQ(broken.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(broken.status().message(), HasSubstr("camera.hdf5: 'data' attribute env_args is not valid JSON: {not json"));
  { RawFile(path).SetStringAttr("data", "env_args", R"({"env_name": "reach", "type": 2})"); }
  EXPECT_THAT(DatasetEpisodeSource::Open({path}).status().message(),
              HasSubstr("camera.hdf5: 'data' attribute env_args lacks the object 'env_kwargs'"));
}

// a dataset of one task whose demo_1 a raw edit breaks: the source refuses it at open, naming
// the file, the demo and the key, before anything reads an episode
std::string RefusalOf(const Scratch& dir, const std::string& name, const std::function<void(RawFile&)>& edit) {
  auto path = WriteDataset(dir / (name + ".hdf5"), {"reach"}, 3);
  {
    RawFile raw(path);
    edit(raw);
  }
  auto source = DatasetEpisodeSource::Open({path});
  EXPECT_FALSE(source.ok()) << name << " was opened";
  if (source.ok()) return "";
  EXPECT_EQ(source.status().code(), StatusCode::kInvalidArgument) << source.status().ToString();
  return source.status().message();
}

TEST(DatasetEpisodeSourceTest, BrokenDemosAreRefusedAtOpenNamingFileDemoAndKey) {
  Scratch dir;
  // row 2, column 3 of demo_1's actions (4 columns)
  EXPECT_THAT(RefusalOf(dir, "nan-action", [](RawFile& r) { r.SetNan("data/demo_1/actions", 2 * 4 + 3); }),
              HasSubstr("nan-action.hdf5: demo_1: 'actions' row 2 column 3 is NaN"));
  EXPECT_THAT(RefusalOf(dir, "missing", [](RawFile& r) { r.Delete("data/demo_1/rewards"); }),
              HasSubstr("missing.hdf5: demo_1: missing 'rewards'"));
  EXPECT_THAT(RefusalOf(dir, "short", [](RawFile& r) { r.ReplaceVector("data/demo_1/dones", 3); }),
              HasSubstr("short.hdf5: demo_1: 'dones' has 3 rows but 'actions' has 5"));
  // demo_1 has 5 steps of 39 states: row 2, column 5
  EXPECT_THAT(RefusalOf(dir, "nan-state", [](RawFile& r) { r.SetNan("data/demo_1/obs/state", 39 * 2 + 5); }),
              HasSubstr("nan-state.hdf5: demo_1: 'obs/state' row 2 column 5 is NaN"));
  EXPECT_THAT(RefusalOf(dir, "nan-reward", [](RawFile& r) { r.SetNan("data/demo_1/rewards", 4); }),
              HasSubstr("nan-reward.hdf5: demo_1: 'rewards' row 4 column 0 is NaN"));
  // every obs key, not only the state a learner reads today
  EXPECT_THAT(RefusalOf(dir, "nan-obs", [](RawFile& r) { r.WriteMatrix("data/demo_1/obs/extra", 5, 2, 3); }),
              HasSubstr("nan-obs.hdf5: demo_1: 'obs/extra' row 3 column 1 is NaN"));
  EXPECT_THAT(RefusalOf(dir, "wrong-rows", [](RawFile& r) { r.WriteMatrix("data/demo_1/next_obs/extra", 4, 2, -1); }),
              HasSubstr("wrong-rows.hdf5: demo_1: 'next_obs/extra' has 4 rows but 'actions' has 5"));
  EXPECT_THAT(RefusalOf(dir, "text", [](RawFile& r) { r.WriteStrings("data/demo_1/rewards", 5); }),
              HasSubstr("text.hdf5: demo_1: 'rewards' does not hold numbers"));
  EXPECT_THAT(RefusalOf(dir, "flat-actions", [](RawFile& r) { r.ReplaceVector("data/demo_1/actions", 5); }),
              HasSubstr("flat-actions.hdf5: demo_1: 'actions' has 1 dimensions; actions are (N, A)"));
  EXPECT_THAT(RefusalOf(dir, "frames", [](RawFile& r) { r.WriteMatrix("data/demo_1/obs/corner_image", 5, 3, -1); }),
              HasSubstr("frames.hdf5: demo_1: 'obs/corner_image' is (5, 3) non-integer; frames must be uint8 (N, H, W, C)"));
  // a damaged header's shape is refused before anything is allocated for it
  EXPECT_THAT(RefusalOf(dir, "huge-actions",
                        [](RawFile& r) { r.ClaimShape("data/demo_1/actions", {hsize_t{1} << 40, 4}, H5T_IEEE_F64LE); }),
              HasSubstr("huge-actions.hdf5: demo_1: 'actions' claims 1099511627776 x 4 values, more than a demo holds"));
  EXPECT_THAT(RefusalOf(dir, "huge-frames",
                        [](RawFile& r) {
                          r.ClaimShape("data/demo_1/obs/agentview_image", {5, 100000, 100000, 3}, H5T_STD_U8LE);
                        }),
              HasSubstr("huge-frames.hdf5: demo_1: 'obs/agentview_image' claims 100000 x 100000 x 3 frames"));
  // attributes of the wrong kind are not read as absent
  EXPECT_THAT(RefusalOf(dir, "task-attr", [](RawFile& r) { r.SetIntAttr("data/demo_1", "task", 3); }),
              HasSubstr("task-attr.hdf5: demo_1: attribute 'task' is not one string"));
  EXPECT_THAT(RefusalOf(dir, "seed-attr", [](RawFile& r) { r.SetStringAttr("data/demo_1", "seed", "seven"); }),
              HasSubstr("seed-attr.hdf5: demo_1: attribute 'seed' is not one integer"));
  // the message says how to go on
  EXPECT_THAT(RefusalOf(dir, "fix", [](RawFile& r) { r.Delete("data/demo_1/dones"); }),
              HasSubstr("(fix: re-create the dataset, or leave the file out)"));
  // a demo the task filter leaves out is not read
  auto path = WriteDataset(dir / "two-tasks.hdf5", {"reach", "push"}, 1);
  { RawFile(path).SetNan("data/demo_1/actions", 0); }
  EpisodeSourceOptions reach_only;
  reach_only.tasks = {"reach"};
  EXPECT_TRUE(DatasetEpisodeSource::Open({path}, reach_only).ok());
  EXPECT_FALSE(DatasetEpisodeSource::Open({path}).ok());
}

TEST(DatasetEpisodeSourceTest, MismatchedDatasetsAreRefusedNamingBoth) {
  Scratch dir;
  auto four = WriteDataset(dir / "a.hdf5", {"reach"}, 1);
  auto six = WriteDataset(dir / "b.hdf5", {"push"}, 2);
  {
    RawFile raw(six);
    raw.WriteMatrix("data/demo_1/actions", 5, 6, -1, /*replace=*/true);
  }
  auto mixed = DatasetEpisodeSource::Open({four, six});
  ASSERT_FALSE(mixed.ok());
  EXPECT_THAT(mixed.status().message(),
              HasSubstr("b.hdf5: demo_1: 'actions' has 6 columns but " + four.string() + ": demo_0 has 4"));
  // within one file every demo has the same state layout
  auto states = WriteDataset(dir / "states.hdf5", {"reach"}, 2);
  { RawFile(states).WriteMatrix("data/demo_1/obs/state", 5, 7, -1, /*replace=*/true); }
  EXPECT_THAT(DatasetEpisodeSource::Open({states}).status().message(),
              HasSubstr("states.hdf5: demo_1: 'obs/state' has 7 columns but demo_0 has 39"));
  // a filter that matches nothing names the files and what they hold
  EpisodeSourceOptions door;
  door.tasks = {"door-open"};
  EXPECT_THAT(DatasetEpisodeSource::Open({four}, door).status().message(),
              HasSubstr("no episodes to read: " + four.string() + " hold 1 demos and none of the selected tasks (they hold: reach)"));
}

TEST(SplitValidationTest, HoldsOutTheLastExpertEpisodesOfFewShotTasksOnly) {
  Scratch dir;
  auto experts = WriteDataset(dir / "experts.hdf5", {"reach", "door-open", "drawer-open"}, 3);
  auto one = WriteDataset(dir / "one.hdf5", {"window-open"}, 1);
  auto generated = WriteDataset(dir / "gen.hdf5", {"door-close"}, 3, "generated+labeler-idm", false);
  auto source = DatasetEpisodeSource::Open({experts, one, generated});
  ASSERT_TRUE(source.ok());
  ASSERT_EQ(source->size(), 13u);
  auto split = SplitValidation(*source, 2, /*excluded_tasks=*/{"drawer-open"});
  ASSERT_TRUE(split.ok()) << split.status().ToString();
  // reach and door-open give their last 2; drawer-open is excluded, window-open has one
  // episode only, door-close is generated
  EXPECT_THAT(split->validation_tasks, ElementsAre("reach", "door-open"));
  ASSERT_EQ(split->validation.size(), 4u);
  EXPECT_EQ(split->train.size(), 9u);
  std::vector<uint64_t> seeds;
  for (size_t i = 0; i < split->validation.size(); ++i) seeds.push_back(split->validation.Info(i)->seed);
  EXPECT_THAT(seeds, ElementsAre(1, 2, 4, 5));
  // every validation task keeps training episodes
  for (size_t i = 0; i < split->validation.size(); ++i) {
    const std::string task = split->validation.Info(i)->task.name;
    bool trained = false;
    for (size_t j = 0; j < split->train.size(); ++j) trained = trained || split->train.Info(j)->task.name == task;
    EXPECT_TRUE(trained) << task;
  }
  // the subsets read the same arrays
  auto v = split->validation.Read(0, true);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->seed, 1u);
  EXPECT_EQ(v->video.frames.size(), 5u);

  auto none = SplitValidation(*source, 0);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->validation.size(), 0u);
  EXPECT_EQ(none->train.size(), 13u);
  EXPECT_FALSE(SplitValidation(*source, -1).ok());
}

TEST(SplitHeldOutTasksTest, NothingOfAHeldOutTaskTrainsAndItsExpertsValidate) {
  Scratch dir;
  auto experts = WriteDataset(dir / "experts.hdf5", {"reach", "door-open", "drawer-open"}, 3);
  auto play = WriteDataset(dir / "play.hdf5", {"reach", "door-open"}, 2, "play");
  auto generated = WriteDataset(dir / "gen.hdf5", {"door-open"}, 2, "generated+labeler-idm", false);
  auto source = DatasetEpisodeSource::Open({experts, play, generated});
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  ASSERT_EQ(source->size(), 15u);
  auto split = SplitHeldOutTasks(*source, {"door-open"});
  ASSERT_TRUE(split.ok()) << split.status().ToString();
  EXPECT_THAT(split->validation_tasks, ElementsAre("door-open"));
  // door-open's three expert episodes validate; its play and generated episodes do not train
  ASSERT_EQ(split->validation.size(), 3u);
  for (size_t i = 0; i < split->validation.size(); ++i) {
    EXPECT_EQ(split->validation.Info(i)->task.name, "door-open");
    EXPECT_EQ(split->validation.Info(i)->provenance, "expert");
  }
  ASSERT_EQ(split->train.size(), 8u);  // reach 3 + 2 play, drawer-open 3
  for (size_t i = 0; i < split->train.size(); ++i) EXPECT_NE(split->train.Info(i)->task.name, "door-open");

  // a task evaluated zero-shot, one without experts, or all of them: refused, saying why
  auto zero_shot = SplitHeldOutTasks(*source, {"door-open"}, /*excluded_tasks=*/{"door-open"});
  ASSERT_FALSE(zero_shot.ok());
  EXPECT_THAT(zero_shot.status().message(), HasSubstr("'door-open' is evaluated zero-shot"));
  auto absent = SplitHeldOutTasks(*source, {"window-open"});
  ASSERT_FALSE(absent.ok());
  EXPECT_THAT(absent.status().message(), HasSubstr("'window-open' has no expert episode"));
  auto all = SplitHeldOutTasks(*source, {"reach", "door-open", "drawer-open"});
  ASSERT_FALSE(all.ok());
  EXPECT_THAT(all.status().message(), HasSubstr("leaves no episode to train on"));
}

TEST(HostTrainingMonitorTest, AppendsEveryReportToMetrics) {
  Scratch dir;
  auto run = RunDirectory::Create("", "", (dir / "run").string());
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  {
    HostTrainingMonitor monitor(run->get());
    monitor.Report(1, 3, {{"loss", 0.5}});
    monitor.Report(2, 3, {{"loss", 0.25}, {"val_loss", std::numeric_limits<double>::quiet_NaN()}});
    monitor.Report(3, 3, {{"loss", 0.125}, {"done", 7}});
    EXPECT_EQ(monitor.reports(), 3);
    EXPECT_EQ(monitor.last_done(), 3);
    EXPECT_FALSE(monitor.StopRequested());
    EXPECT_TRUE(monitor.write_status().ok());
  }
  std::ifstream in(dir / "run" / "metrics.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0]["event"], "train.report");
  EXPECT_EQ(lines[0]["done"], 1);
  EXPECT_EQ(lines[0]["total"], 3);
  EXPECT_DOUBLE_EQ(lines[0]["loss"].get<double>(), 0.5);
  EXPECT_TRUE(lines[1]["val_loss"].is_null()) << "a NaN must be written as null, JSON has no NaN";
  EXPECT_EQ(lines[2]["done"], 3) << "a metric named like a field must not overwrite it";
  EXPECT_EQ(lines[2]["metric.done"], 7);
  EXPECT_GE(lines[2]["elapsed_s"].get<double>(), 0.0);
}

TEST(HostTrainingMonitorTest, StopsOnTheFirstInterruptAndOnTheTimeLimit) {
  {
    HostTrainingMonitor monitor(nullptr);
    EXPECT_FALSE(monitor.StopRequested());
    std::raise(SIGINT);  // the first Ctrl-C: a graceful stop, not the end of the process
    EXPECT_TRUE(monitor.StopRequested());
    EXPECT_EQ(monitor.stop_reason(), "interrupt");
  }
  {
    // the handler is gone with the monitor; a new one starts without a stop
    HostTrainingMonitor monitor(nullptr);
    EXPECT_FALSE(monitor.StopRequested());
    EXPECT_EQ(monitor.stop_reason(), "");
  }
  TrainingMonitorOptions options;
  options.time_limit_s = 0.05;
  options.handle_interrupt = false;
  HostTrainingMonitor limited(nullptr, options);
  EXPECT_FALSE(limited.StopRequested());
  ::usleep(80 * 1000);
  EXPECT_TRUE(limited.StopRequested());
  EXPECT_EQ(limited.stop_reason(), "time limit");
}

}  // namespace
}  // namespace demogen::core::data
