// DatasetWriter: robomimic-layout HDF5, streamed frame by frame, committed by rename.
#include "demogen/core/data/dataset_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <ctime>
#include <set>
#include <system_error>
#include <utility>

#include <nlohmann/json.hpp>

#include "demogen/core/data/dataset_layout.h"
#include "demogen/version.h"
#include "hdf5_util.h"

namespace demogen::core::data {

using internal::H5Id;
using internal::Hdf5Error;
using internal::QuietHdf5;
using internal::CreateGroup;
using internal::SyncPath;
using internal::UtcTimestamp;
using internal::CheckEnvArgs;

namespace {

// the shape of one camera's frames, fixed by the first frame of the dataset
struct CameraShape {
  int height = 0;
  int width = 0;
  int channels = 0;
};

// writes a (rows, cols) or (rows,) array of doubles as float64 or float32
Status WriteArray(hid_t group, const std::string& name, const std::vector<double>& values, hsize_t rows,
                  hsize_t cols, bool float32) {
  std::vector<hsize_t> dims = {rows};
  if (cols > 0) dims.push_back(cols);
  H5Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  hid_t file_type = float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  H5Id set(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!set.valid()) return Hdf5Error(StatusCode::kInternal, "cannot create '" + name + "'");
  herr_t rc;
  if (float32) {
    std::vector<float> narrow(values.begin(), values.end());
    rc = H5Dwrite(set.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, narrow.data());
  } else {
    rc = H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  }
  if (rc < 0) return Hdf5Error(StatusCode::kInternal, "cannot write '" + name + "'");
  return OkStatus();
}

// writes a (rows,) uint8 array
Status WriteBytes(hid_t group, const std::string& name, const std::vector<uint8_t>& values) {
  hsize_t dims[1] = {values.size()};
  H5Id space(H5Screate_simple(1, dims, nullptr));
  H5Id set(H5Dcreate2(group, name.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                      H5P_DEFAULT));
  if (!set.valid() ||
      H5Dwrite(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    return Hdf5Error(StatusCode::kInternal, "cannot write '" + name + "'");
  }
  return OkStatus();
}

// writes a (n,) dataset of fixed-length strings, as robomimic's filter keys are
Status WriteStringList(hid_t group, const std::string& name, const std::vector<std::string>& values) {
  size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  std::vector<char> packed(values.size() * width, '\0');
  for (size_t i = 0; i < values.size(); ++i) std::copy(values[i].begin(), values[i].end(), &packed[i * width]);
  H5Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), width);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  hsize_t dims[1] = {values.size()};
  H5Id space(H5Screate_simple(1, dims, nullptr));
  H5Id set(H5Dcreate2(group, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!set.valid() ||
      (!values.empty() && H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()) < 0)) {
    return Hdf5Error(StatusCode::kInternal, "cannot write '" + name + "'");
  }
  return OkStatus();
}

// names of root attributes the writer owns
const std::set<std::string, std::less<>>& ReservedRootAttrs() {
  static const std::set<std::string, std::less<>> names = {
      std::string(kAttrProvenance), std::string(kAttrDemogenVersion), std::string(kAttrCreated),
      std::string(kAttrComplete)};
  return names;
}

bool AllFinite(std::span<const double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

Expected<std::string> MakeEnvArgs(std::string_view env_name, int type, std::string_view env_kwargs_json) {
  nlohmann::json kwargs = nlohmann::json::parse(env_kwargs_json, nullptr, /*allow_exceptions=*/false);
  if (kwargs.is_discarded() || !kwargs.is_object()) {
    return InvalidArgumentError("env_kwargs must be a JSON object, got: " + std::string(env_kwargs_json));
  }
  nlohmann::json j = {{"env_name", std::string(env_name)}, {"type", type}, {"env_kwargs", kwargs}};
  return j.dump();
}

struct DatasetWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path partial;
  DatasetInfo info;
  H5Id file;
  H5Id data;
  bool committed = false;
  bool failed = false;  // a write failed mid-way; the file is not trusted any more

  // fixed by the first step of the dataset
  bool shapes_fixed = false;
  int state_dim = -1;
  int action_dim = -1;
  std::map<std::string, CameraShape> cameras;

  int num_demos = 0;
  int64_t total = 0;
  std::set<std::string> demo_names;
  std::map<std::string, std::vector<std::string>> masks;

  // the open demo: its low-dim arrays are buffered, its frames written as they come
  bool demo_open = false;
  DemoInfo demo;
  std::string demo_name;
  H5Id demo_group;
  H5Id obs_group;
  std::map<std::string, H5Id> image_sets;
  std::vector<double> states;
  std::vector<double> actions;
  std::vector<double> rewards;
  std::vector<uint8_t> successes;
  int64_t steps = 0;

  std::string Where() const { return path.string() + ": " + demo_name; }
  std::string WhereStep() const { return Where() + " step " + std::to_string(steps); }

  void ClearDemo() {
    image_sets.clear();
    obs_group.reset();
    demo_group.reset();
    states.clear();
    actions.clear();
    rewards.clear();
    successes.clear();
    steps = 0;
    demo_open = false;
  }

  // creates obs/<camera>_image as (0, H, W, C), growable, one deflated chunk per frame
  Status CreateImageSet(const std::string& camera, const CameraShape& shape) {
    const std::string key = ImageKey(camera);
    hsize_t dims[4] = {0, hsize_t(shape.height), hsize_t(shape.width), hsize_t(shape.channels)};
    hsize_t max_dims[4] = {H5S_UNLIMITED, dims[1], dims[2], dims[3]};
    hsize_t chunk[4] = {1, dims[1], dims[2], dims[3]};
    H5Id space(H5Screate_simple(4, dims, max_dims));
    H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 4, chunk);
    if (info.compression_level > 0) {
      H5Pset_shuffle(dcpl.get());
      H5Pset_deflate(dcpl.get(), static_cast<unsigned>(info.compression_level));
    }
    // no chunk cache: each frame fills its chunk and goes straight to the file
    H5Id dapl(H5Pcreate(H5P_DATASET_ACCESS));
    H5Pset_chunk_cache(dapl.get(), 0, 0, 1.0);
    H5Id set(H5Dcreate2(obs_group.get(), key.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT, dcpl.get(),
                        dapl.get()));
    if (!set.valid()) return Hdf5Error(StatusCode::kInternal, Where() + ": cannot create 'obs/" + key + "'");
    image_sets[camera] = std::move(set);
    return OkStatus();
  }

  // appends one frame to obs/<camera>_image
  Status WriteFrame(const std::string& camera, const Image& frame) {
    hid_t set = image_sets.at(camera).get();
    hsize_t new_dims[4] = {hsize_t(steps) + 1, hsize_t(frame.height), hsize_t(frame.width),
                           hsize_t(frame.channels)};
    if (H5Dset_extent(set, new_dims) < 0) {
      return Hdf5Error(StatusCode::kInternal, WhereStep() + ": cannot extend 'obs/" + ImageKey(camera) + "'");
    }
    H5Id file_space(H5Dget_space(set));
    hsize_t start[4] = {hsize_t(steps), 0, 0, 0};
    hsize_t count[4] = {1, new_dims[1], new_dims[2], new_dims[3]};
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    H5Id mem_space(H5Screate_simple(4, count, nullptr));
    if (H5Dwrite(set, H5T_NATIVE_UINT8, mem_space.get(), file_space.get(), H5P_DEFAULT, frame.pixels.data()) < 0) {
      return Hdf5Error(StatusCode::kInternal, WhereStep() + ": cannot write 'obs/" + ImageKey(camera) + "'");
    }
    return OkStatus();
  }

  // checks a step's frames against the cameras of the dataset (`expected`)
  Status CheckFrames(const std::map<std::string, Image>& frames,
                     const std::map<std::string, CameraShape>& expected) const {
    for (const auto& [camera, frame] : frames) {
      if (camera.empty() || camera.find('/') != std::string::npos) {
        return InvalidArgumentError(WhereStep() + ": camera name '" + camera + "' is empty or holds '/'");
      }
      auto it = expected.find(camera);
      if (it == expected.end()) {
        std::string known;
        for (const auto& [name, unused] : expected) known += (known.empty() ? "" : ", ") + name;
        return InvalidArgumentError(WhereStep() + ": camera '" + camera +
                                    "' was not in the first step of the dataset (cameras: " +
                                    (known.empty() ? "none" : known) + ")");
      }
      const CameraShape& s = it->second;
      if (frame.height <= 0 || frame.width <= 0 || frame.channels <= 0 ||
          frame.pixels.size() != size_t(frame.height) * frame.width * frame.channels) {
        return InvalidArgumentError(WhereStep() + ": camera '" + camera + "' frame of " +
                                    std::to_string(frame.width) + "x" + std::to_string(frame.height) + "x" +
                                    std::to_string(frame.channels) + " holds " +
                                    std::to_string(frame.pixels.size()) + " bytes");
      }
      if (frame.height != s.height || frame.width != s.width || frame.channels != s.channels) {
        return InvalidArgumentError(WhereStep() + ": camera '" + camera + "' frame is " +
                                    std::to_string(frame.width) + "x" + std::to_string(frame.height) + "x" +
                                    std::to_string(frame.channels) + " but the dataset's are " +
                                    std::to_string(s.width) + "x" + std::to_string(s.height) + "x" +
                                    std::to_string(s.channels));
      }
    }
    for (const auto& [camera, unused] : expected) {
      if (!frames.contains(camera)) {
        return InvalidArgumentError(WhereStep() + ": no frame for camera '" + camera +
                                    "' (every step must give a frame of every camera)");
      }
    }
    return OkStatus();
  }

  Status AppendStep(std::span<const double> state, std::span<const double> action, double reward, bool success,
                    const std::map<std::string, Image>& frames) {
    if (committed || failed) return FailedPreconditionError(path.string() + ": the writer is closed");
    if (!demo_open) return FailedPreconditionError(path.string() + ": AppendStep() before BeginDemo()");
    // widths and cameras are fixed by the first step of the dataset
    const int want_state = shapes_fixed ? state_dim : static_cast<int>(state.size());
    const int want_action = shapes_fixed ? action_dim : static_cast<int>(action.size());
    std::map<std::string, CameraShape> first_cameras;
    if (!shapes_fixed) {
      for (const auto& [camera, frame] : frames) first_cameras[camera] = {frame.height, frame.width, frame.channels};
    }
    if (state.empty() || static_cast<int>(state.size()) != want_state) {
      return InvalidArgumentError(WhereStep() + ": state has " + std::to_string(state.size()) +
                                  " values but the dataset's have " + std::to_string(want_state));
    }
    if (action.empty() || static_cast<int>(action.size()) != want_action) {
      return InvalidArgumentError(WhereStep() + ": action has " + std::to_string(action.size()) +
                                  " values but the dataset's have " + std::to_string(want_action));
    }
    if (!AllFinite(state)) return InvalidArgumentError(WhereStep() + ": state holds NaN or infinity");
    if (!AllFinite(action)) return InvalidArgumentError(WhereStep() + ": action holds NaN or infinity");
    if (!std::isfinite(reward)) return InvalidArgumentError(WhereStep() + ": reward is NaN or infinite");
    if (!info.allow_unnormalised_actions) {
      for (size_t i = 0; i < action.size(); ++i) {
        if (std::abs(action[i]) > 1.0 + 1e-9) {
          return InvalidArgumentError(WhereStep() + ": action[" + std::to_string(i) + "] = " +
                                      std::to_string(action[i]) +
                                      " is outside [-1, 1] (robomimic expects normalised actions; set "
                                      "DatasetInfo::allow_unnormalised_actions to store it anyway)");
        }
      }
    }
    DEMOGEN_RETURN_IF_ERROR(CheckFrames(frames, shapes_fixed ? cameras : first_cameras));
    if (!shapes_fixed) {
      state_dim = want_state;
      action_dim = want_action;
      cameras = std::move(first_cameras);
      shapes_fixed = true;
    }
    // frames go to the file now; the datasets are made on the demo's first step
    QuietHdf5 quiet;
    for (const auto& [camera, frame] : frames) {
      if (!image_sets.contains(camera)) DEMOGEN_RETURN_IF_ERROR(CreateImageSet(camera, cameras.at(camera)));
      Status s = WriteFrame(camera, frame);
      if (!s.ok()) {
        failed = true;
        return s;
      }
    }
    states.insert(states.end(), state.begin(), state.end());
    actions.insert(actions.end(), action.begin(), action.end());
    rewards.push_back(reward);
    successes.push_back(success ? 1 : 0);
    ++steps;
    return OkStatus();
  }

  Expected<std::string> EndDemo(std::span<const double> final_state) {
    if (committed || failed) return FailedPreconditionError(path.string() + ": the writer is closed");
    if (!demo_open) return FailedPreconditionError(path.string() + ": EndDemo() without BeginDemo()");
    if (steps == 0) {
      return FailedPreconditionError(Where() + ": a demo needs at least one step (call DiscardDemo() to drop it)");
    }
    if (!final_state.empty() &&
        (static_cast<int>(final_state.size()) != state_dim || !AllFinite(final_state))) {
      return InvalidArgumentError(Where() + ": final state has " + std::to_string(final_state.size()) +
                                  " values (the dataset's have " + std::to_string(state_dim) +
                                  ") or holds NaN");
    }
    QuietHdf5 quiet;
    const hsize_t n = static_cast<hsize_t>(steps);
    const bool f32 = info.float32;
    // next_obs/state: states shifted by one, the final state (or the last one again) at the end
    std::vector<double> next(states.begin() + state_dim, states.end());
    if (final_state.empty()) {
      next.insert(next.end(), states.end() - state_dim, states.end());
    } else {
      next.insert(next.end(), final_state.begin(), final_state.end());
    }
    std::vector<uint8_t> dones(n, 0);
    if (!dones.empty()) dones[n - 1] = 1;
    H5Id next_obs = CreateGroup(demo_group.get(), std::string(kNextObsGroup));
    Status s = next_obs.valid() ? OkStatus() : Hdf5Error(StatusCode::kInternal, "cannot create 'next_obs'");
    if (s.ok()) s = WriteArray(demo_group.get(), std::string(kActions), actions, n, action_dim, f32);
    if (s.ok()) s = WriteArray(obs_group.get(), std::string(kStateKey), states, n, state_dim, f32);
    if (s.ok()) s = WriteArray(next_obs.get(), std::string(kStateKey), next, n, state_dim, f32);
    if (s.ok() && info.write_states) s = WriteArray(demo_group.get(), std::string(kStates), states, n, state_dim, f32);
    if (s.ok()) s = WriteArray(demo_group.get(), std::string(kRewards), rewards, n, 0, f32);
    if (s.ok()) s = WriteBytes(demo_group.get(), std::string(kDones), dones);
    if (s.ok()) s = WriteBytes(demo_group.get(), std::string(kSuccesses), successes);
    // the demo's attributes
    hid_t g = demo_group.get();
    const bool any_success = std::any_of(successes.begin(), successes.end(), [](uint8_t v) { return v != 0; });
    if (s.ok()) s = internal::WriteInt64Attr(g, kAttrNumSamples, steps);
    if (s.ok()) s = internal::WriteStringAttr(g, kAttrTask, demo.task.name);
    if (s.ok() && !demo.task.group.empty()) s = internal::WriteStringAttr(g, kAttrTaskGroup, demo.task.group);
    if (s.ok()) s = internal::WriteStringAttr(g, kAttrInstruction, demo.task.instruction);
    if (s.ok()) s = internal::WriteUint64Attr(g, kAttrSeed, demo.seed);
    if (s.ok()) {
      s = internal::WriteStringAttr(g, kAttrProvenance, demo.provenance.empty() ? info.provenance : demo.provenance);
    }
    if (s.ok()) s = internal::WriteInt64Attr(g, kAttrSuccess, any_success ? 1 : 0);
    if (!s.ok()) {
      failed = true;
      return s.WithPrefix(Where());
    }
    std::string name = demo_name;
    total += steps;
    ++num_demos;
    demo_names.insert(name);
    ClearDemo();
    return name;
  }

  Status DiscardDemo() {
    if (!demo_open) return FailedPreconditionError(path.string() + ": DiscardDemo() without an open demo");
    QuietHdf5 quiet;
    std::string name = demo_name;
    ClearDemo();
    if (H5Ldelete(data.get(), name.c_str(), H5P_DEFAULT) < 0) {
      failed = true;
      return Hdf5Error(StatusCode::kInternal, path.string() + ": cannot remove '" + name + "'");
    }
    return OkStatus();
  }

  Status Commit() {
    if (committed) return FailedPreconditionError(path.string() + ": already committed");
    if (failed) return FailedPreconditionError(path.string() + ": an earlier write failed; the dataset is not committed");
    if (demo_open) return FailedPreconditionError(Where() + ": EndDemo() or DiscardDemo() before Commit()");
    // filter keys name demos of the file
    for (const auto& [name, demos] : masks) {
      for (const auto& d : demos) {
        if (!demo_names.contains(d)) {
          return InvalidArgumentError(path.string() + ": filter key 'mask/" + name + "' names '" + d +
                                      "', which is not a demo of the file");
        }
      }
    }
    QuietHdf5 quiet;
    Status s = OkStatus();
    if (!masks.empty()) {
      H5Id mask = CreateGroup(file.get(), std::string(kMaskGroup));
      if (!mask.valid()) s = Hdf5Error(StatusCode::kInternal, path.string() + ": cannot create 'mask'");
      for (const auto& [name, demos] : masks) {
        if (s.ok()) s = WriteStringList(mask.get(), name, demos);
      }
    }
    // totals, then the mark that the file is whole
    if (s.ok()) s = internal::WriteInt64Attr(data.get(), kAttrTotal, total);
    if (s.ok()) s = internal::WriteInt64Attr(file.get(), kAttrComplete, 1);
    if (s.ok() && H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) {
      s = Hdf5Error(StatusCode::kInternal, path.string() + ": cannot flush");
    }
    data.reset();
    if (s.ok() && !file.reset()) s = Hdf5Error(StatusCode::kInternal, path.string() + ": cannot close");
    file.reset();
    if (!s.ok()) {
      failed = true;
      return s;
    }
    // the rename is the commit: readers see the old file or the whole new one
    if (Status synced = SyncPath(partial); !synced.ok()) {
      failed = true;
      return synced;
    }
    std::error_code ec;
    std::filesystem::rename(partial, path, ec);
    if (ec) {
      failed = true;
      return InternalError("cannot rename " + partial.string() + " to " + path.string() + ": " + ec.message());
    }
    // the file is in place; a directory that cannot be synced is reported, not undone
    committed = true;
    return SyncPath(path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path());
  }

  // closes everything and removes the partial file unless it is kept for debugging
  void Abort() {
    if (committed) return;
    QuietHdf5 quiet;
    ClearDemo();
    data.reset();
    file.reset();
    H5Eclear2(H5E_DEFAULT);
    if (!info.keep_partial_on_abort) {
      std::error_code ec;
      std::filesystem::remove(partial, ec);
    }
  }
};

DatasetWriter::DatasetWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DatasetWriter::DatasetWriter(DatasetWriter&&) noexcept = default;
DatasetWriter& DatasetWriter::operator=(DatasetWriter&& other) noexcept {
  if (this != &other) {
    if (impl_) impl_->Abort();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
DatasetWriter::~DatasetWriter() {
  if (impl_) impl_->Abort();
}

Expected<DatasetWriter> DatasetWriter::Create(const std::filesystem::path& path, DatasetInfo info) {
  // check the arguments before touching the disk
  if (path.empty() || !path.has_filename()) return InvalidArgumentError("dataset path '" + path.string() + "' names no file");
  std::filesystem::path parent = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec)) {
    return NotFoundError(path.string() + ": folder " + parent.string() + " does not exist");
  }
  if (info.env_args.empty()) {
    DEMOGEN_ASSIGN_OR_RETURN(info.env_args, MakeEnvArgs("", kEnvTypeGym));
  }
  DEMOGEN_RETURN_IF_ERROR(CheckEnvArgs(info.env_args).WithPrefix(path.string()));
  if (info.compression_level < 0 || info.compression_level > 9) {
    return InvalidArgumentError(path.string() + ": compression_level " + std::to_string(info.compression_level) +
                                " is outside 0..9");
  }
  for (const auto& [key, value] : info.attributes) {
    if (ReservedRootAttrs().contains(key) || key.empty()) {
      return InvalidArgumentError(path.string() + ": attribute '" + key + "' is empty or reserved by the writer");
    }
  }

  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->partial = path;
  impl->partial += ".partial";
  impl->info = std::move(info);
  QuietHdf5 quiet;
  // strong close: closing the file closes every object still open in it
  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  impl->file = H5Id(H5Fcreate(impl->partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!impl->file.valid()) {
    return Hdf5Error(StatusCode::kUnavailable, "cannot create " + impl->partial.string());
  }
  // root attributes; `complete` stays 0 until Commit()
  hid_t root = impl->file.get();
  const DatasetInfo& i = impl->info;
  Status s = internal::WriteStringAttr(root, kAttrProvenance, i.provenance);
  if (s.ok()) s = internal::WriteStringAttr(root, kAttrDemogenVersion, DEMOGEN_SDK_VERSION);
  if (s.ok()) s = internal::WriteStringAttr(root, kAttrCreated, UtcTimestamp());
  if (s.ok()) s = internal::WriteInt64Attr(root, kAttrComplete, 0);
  for (const auto& [key, value] : i.attributes) {
    if (s.ok()) s = internal::WriteStringAttr(root, key, value);
  }
  // the data group
  impl->data = CreateGroup(root, std::string(kDataGroup));
  if (s.ok() && !impl->data.valid()) s = Hdf5Error(StatusCode::kInternal, "cannot create 'data'");
  if (s.ok()) s = internal::WriteStringAttr(impl->data.get(), kAttrEnvArgs, i.env_args);
  if (s.ok()) s = internal::WriteInt64Attr(impl->data.get(), kAttrTotal, 0);
  if (s.ok() && i.fps > 0) s = internal::WriteDoubleAttr(impl->data.get(), kAttrFps, i.fps);
  if (!s.ok()) {
    impl->Abort();
    return s.WithPrefix(impl->partial.string());
  }
  return DatasetWriter(std::move(impl));
}

Status DatasetWriter::BeginDemo(const DemoInfo& demo) {
  if (!impl_) return FailedPreconditionError("BeginDemo() on a moved-from DatasetWriter");
  Impl& m = *impl_;
  if (m.committed || m.failed) return FailedPreconditionError(m.path.string() + ": the writer is closed");
  if (m.demo_open) return FailedPreconditionError(m.Where() + ": BeginDemo() while this demo is open");
  QuietHdf5 quiet;
  m.demo_name = DemoName(m.num_demos);
  m.demo = demo;
  m.demo_group = CreateGroup(m.data.get(), m.demo_name);
  if (m.demo_group.valid()) m.obs_group = CreateGroup(m.demo_group.get(), std::string(kObsGroup));
  if (!m.demo_group.valid() || !m.obs_group.valid()) {
    m.failed = true;
    return Hdf5Error(StatusCode::kInternal, m.Where() + ": cannot create the demo's groups");
  }
  m.demo_open = true;
  return OkStatus();
}

Status DatasetWriter::AppendStep(std::span<const double> state, std::span<const double> action, double reward,
                                 bool success, const std::map<std::string, Image>& frames) {
  if (!impl_) return FailedPreconditionError("AppendStep() on a moved-from DatasetWriter");
  return impl_->AppendStep(state, action, reward, success, frames);
}

Status DatasetWriter::AppendStep(const Observation& observation, const Action& action, double reward,
                                 bool success) {
  return AppendStep(observation.state, action, reward, success, observation.images);
}

Expected<std::string> DatasetWriter::EndDemo(std::span<const double> final_state) {
  if (!impl_) return FailedPreconditionError("EndDemo() on a moved-from DatasetWriter");
  return impl_->EndDemo(final_state);
}

Status DatasetWriter::DiscardDemo() {
  if (!impl_) return FailedPreconditionError("DiscardDemo() on a moved-from DatasetWriter");
  return impl_->DiscardDemo();
}

Expected<std::string> DatasetWriter::Append(const Episode& episode, std::string_view camera) {
  if (!impl_) return FailedPreconditionError("Append() on a moved-from DatasetWriter");
  const size_t n = episode.actions.size();
  const std::string where = impl_->path.string() + ": episode of task '" + episode.task.name + "' seed " +
                            std::to_string(episode.seed);
  // the aligned arrays must agree before anything is written
  if (n == 0) return InvalidArgumentError(where + ": has no actions");
  if (episode.states.size() != n && episode.states.size() != n + 1) {
    return InvalidArgumentError(where + ": has " + std::to_string(episode.states.size()) + " states for " +
                                std::to_string(n) + " actions (expected " + std::to_string(n) + " or " +
                                std::to_string(n + 1) + ")");
  }
  if (episode.rewards.size() != n) {
    return InvalidArgumentError(where + ": has " + std::to_string(episode.rewards.size()) + " rewards for " +
                                std::to_string(n) + " actions");
  }
  if (!episode.successes.empty() && episode.successes.size() != n) {
    return InvalidArgumentError(where + ": has " + std::to_string(episode.successes.size()) +
                                " successes for " + std::to_string(n) + " actions");
  }
  const auto& frames = episode.video.frames;
  if (!frames.empty() && frames.size() < n) {
    return InvalidArgumentError(where + ": has " + std::to_string(frames.size()) + " video frames for " +
                                std::to_string(n) + " actions");
  }
  DemoInfo info{episode.task, episode.seed, episode.provenance};
  DEMOGEN_RETURN_IF_ERROR(BeginDemo(info));
  // one step at a time, as a producer would
  std::map<std::string, Image> step_frames;
  for (size_t t = 0; t < n; ++t) {
    step_frames.clear();
    if (!frames.empty()) step_frames.emplace(std::string(camera), frames[t]);
    bool success = !episode.successes.empty() && episode.successes[t] != 0;
    Status s = AppendStep(episode.states[t], episode.actions[t], episode.rewards[t], success, step_frames);
    if (!s.ok()) {
      (void)DiscardDemo();
      return s;
    }
  }
  std::span<const double> final_state;
  if (episode.states.size() == n + 1) final_state = episode.states.back();
  auto name = EndDemo(final_state);
  if (!name.ok() && impl_->demo_open) (void)DiscardDemo();
  return name;
}

Status DatasetWriter::SetFilterKey(std::string_view name, std::vector<std::string> demos) {
  if (!impl_) return FailedPreconditionError("SetFilterKey() on a moved-from DatasetWriter");
  if (name.empty() || name.find('/') != std::string_view::npos) {
    return InvalidArgumentError(impl_->path.string() + ": filter key '" + std::string(name) +
                                "' is empty or holds '/'");
  }
  impl_->masks[std::string(name)] = std::move(demos);
  return OkStatus();
}

Status DatasetWriter::Commit() {
  if (!impl_) return FailedPreconditionError("Commit() on a moved-from DatasetWriter");
  return impl_->Commit();
}

int DatasetWriter::num_demos() const { return impl_ ? impl_->num_demos : 0; }
int64_t DatasetWriter::total_samples() const { return impl_ ? impl_->total : 0; }
const std::filesystem::path& DatasetWriter::path() const {
  static const std::filesystem::path empty;
  return impl_ ? impl_->path : empty;
}
std::filesystem::path DatasetWriter::partial_path() const { return impl_ ? impl_->partial : std::filesystem::path(); }

}  // namespace demogen::core::data
