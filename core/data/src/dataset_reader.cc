// DatasetReader: opens, validates and streams a robomimic-layout HDF5 dataset.
#include "demogen/core/data/dataset_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "demogen/core/data/dataset_layout.h"
#include "hdf5_util.h"

namespace demogen::core::data {

using internal::H5Id;
using internal::Hdf5Error;
using internal::QuietHdf5;

using internal::DemoIndex;
using internal::IsDataset;
using internal::IsGroup;
using internal::LinkNames;
using internal::StringAttrs;

// what a demo can hold: 2^27 values in one low-dimensional array (1 GiB of doubles), frames of
// at most 16384 pixels a side
constexpr hsize_t kMaxArrayValues = hsize_t{1} << 27;
constexpr hsize_t kMaxFrameSide = 16384;

struct DatasetReader::Impl {
  std::filesystem::path path;
  H5Id file;
  H5Id data;
  std::vector<std::string> demos;
  std::string env_args;
  int64_t total = 0;
  double fps = 0;
  std::map<std::string, std::string> attributes;
  // the last image dataset read, kept open for the next frame
  mutable std::string frame_key;
  mutable H5Id frame_set;
  mutable std::vector<hsize_t> frame_dims;

  std::string Where(std::string_view demo) const { return path.string() + ": " + std::string(demo); }

  // opens data/<demo>, or says which demos exist
  Expected<H5Id> OpenDemo(std::string_view demo) const {
    if (std::find(demos.begin(), demos.end(), demo) == demos.end()) {
      std::string hint = demos.empty() ? "the file has no demos"
                                       : "demos are " + demos.front() + " .. " + demos.back();
      return NotFoundError(Where(demo) + ": no such demo (" + hint + ")");
    }
    H5Id group(H5Gopen2(data.get(), std::string(demo).c_str(), H5P_DEFAULT));
    if (!group.valid()) return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": cannot open the demo's group");
    return group;
  }

  // reads a whole (N,) or (N, D) numeric dataset as doubles; D = 1 for (N,)
  Expected<std::vector<double>> ReadDoubles(hid_t demo_group, std::string_view demo, const std::string& key,
                                            hsize_t* rows, hsize_t* cols) const {
    if (!internal::Exists(demo_group, key) || !IsDataset(demo_group, key)) {
      return NotFoundError(Where(demo) + ": missing '" + key + "'");
    }
    H5Id set(H5Dopen2(demo_group, key.c_str(), H5P_DEFAULT));
    if (!set.valid()) return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": cannot open '" + key + "'");
    auto dims = internal::Dims(set.get());
    if (!dims || dims->empty() || dims->size() > 2) {
      return DataLossError(Where(demo) + ": '" + key + "' must have 1 or 2 dimensions");
    }
    *rows = (*dims)[0];
    *cols = dims->size() == 2 ? (*dims)[1] : 1;
    // a damaged header can claim any shape: refuse what no demo holds before allocating it
    if (*cols != 0 && *rows > kMaxArrayValues / *cols) {
      return DataLossError(Where(demo) + ": '" + key + "' claims " + std::to_string(*rows) + " x " +
                           std::to_string(*cols) + " values, more than a demo holds (damaged file?)");
    }
    std::vector<double> values(static_cast<size_t>(*rows * *cols));
    if (!values.empty() &&
        H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": cannot read '" + key + "' as numbers");
    }
    return values;
  }

  // rows of a dataset, or nullopt when it is not there
  std::optional<hsize_t> Rows(hid_t demo_group, const std::string& key) const {
    if (!internal::Exists(demo_group, key) || !IsDataset(demo_group, key)) return std::nullopt;
    H5Id set(H5Dopen2(demo_group, key.c_str(), H5P_DEFAULT));
    if (!set.valid()) {
      H5Eclear2(H5E_DEFAULT);
      return std::nullopt;
    }
    auto dims = internal::Dims(set.get());
    if (!dims || dims->empty()) return 0;
    return (*dims)[0];
  }

  // an attribute, if present, is of the kind the readers take it as
  Status CheckAttrKind(hid_t obj, std::string_view where, std::string_view name, H5T_class_t want) const {
    if (!internal::HasAttr(obj, name)) return OkStatus();
    H5Id attr(H5Aopen(obj, std::string(name).c_str(), H5P_DEFAULT));
    H5Id type(attr.valid() ? H5Aget_type(attr.get()) : H5I_INVALID_HID);
    H5Id space(attr.valid() ? H5Aget_space(attr.get()) : H5I_INVALID_HID);
    const H5T_class_t cls = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
    const bool scalar = space.valid() && H5Sget_simple_extent_npoints(space.get()) == 1;
    const bool ok = scalar && (want == H5T_STRING ? cls == H5T_STRING : (cls == H5T_INTEGER || (want == H5T_FLOAT && cls == H5T_FLOAT)));
    if (ok) return OkStatus();
    H5Eclear2(H5E_DEFAULT);
    const char* kind = want == H5T_STRING ? "one string" : want == H5T_INTEGER ? "one integer" : "one number";
    return DataLossError(std::string(where) + ": attribute '" + std::string(name) + "' is not " + kind);
  }

  // one per-step dataset: readable, numeric of 1 or 2 dimensions (images: uint8 (N, H, W, C)),
  // one row per action, and finite when it holds floats
  Status CheckStepDataset(hid_t g, std::string_view demo, const std::string& key, hsize_t n) const {
    if (!IsDataset(g, key)) return DataLossError(Where(demo) + ": '" + key + "' is not a dataset");
    H5Id set(H5Dopen2(g, key.c_str(), H5P_DEFAULT));
    if (!set.valid()) return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": '" + key + "' cannot be opened");
    auto dims = internal::Dims(set.get());
    H5Id type(H5Dget_type(set.get()));
    const H5T_class_t cls = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
    if (!dims) return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": the shape of '" + key + "' cannot be read");
    auto shape = [&] {
      std::string out = "(";
      for (size_t i = 0; i < dims->size(); ++i) out += (i ? ", " : "") + std::to_string((*dims)[i]);
      return out + (dims->size() == 1 ? ",)" : ")");
    };
    if (key.ends_with(kImageSuffix)) {
      if (dims->size() != 4 || cls != H5T_INTEGER || H5Tget_size(type.get()) != 1 || (*dims)[3] < 1 || (*dims)[3] > 4) {
        return DataLossError(Where(demo) + ": '" + key + "' is " + shape() + (cls == H5T_INTEGER ? " integer" : " non-integer") +
                             "; frames must be uint8 (N, H, W, C) with C 1 to 4");
      }
    } else {
      if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
        return DataLossError(Where(demo) + ": '" + key + "' does not hold numbers (HDF5 type class " + std::to_string(cls) + ")");
      }
      if (dims->empty() || dims->size() > 2) {
        return DataLossError(Where(demo) + ": '" + key + "' is " + (dims->empty() ? std::string("a scalar") : shape()) +
                             "; a per-step array is (N,) or (N, D)");
      }
    }
    if ((*dims)[0] != n) {
      return DataLossError(Where(demo) + ": '" + key + "' has " + std::to_string((*dims)[0]) + " rows but 'actions' has " +
                           std::to_string(n));
    }
    if (cls == H5T_FLOAT) {
      hsize_t rows = 0, cols = 0;
      DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> values, ReadDoubles(g, demo, key, &rows, &cols));
      DEMOGEN_RETURN_IF_ERROR(CheckFinite(demo, key, values, cols));
    }
    return OkStatus();
  }

  Status CheckFinite(std::string_view demo, const std::string& key, const std::vector<double>& values, hsize_t cols) const {
    for (size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        return DataLossError(Where(demo) + ": '" + key + "' row " + std::to_string(i / cols) + " column " +
                             std::to_string(i % cols) + " is " + (std::isnan(values[i]) ? "NaN" : "infinite"));
      }
    }
    return OkStatus();
  }

  Status ValidateDemo(std::string_view demo) const {
    QuietHdf5 quiet;
    DEMOGEN_ASSIGN_OR_RETURN(H5Id group, OpenDemo(demo));
    hid_t g = group.get();
    // required keys
    const std::vector<std::string> required = {std::string(kActions), std::string(kRewards), std::string(kDones),
                                               std::string(kObsGroup) + "/" + std::string(kStateKey)};
    for (const auto& key : required) {
      if (!internal::Exists(g, key) || !IsDataset(g, key)) return NotFoundError(Where(demo) + ": missing '" + key + "'");
    }
    // the attributes learners read, when present, are of the kind they read them as
    for (std::string_view attr : {kAttrTask, kAttrTaskGroup, kAttrInstruction, kAttrProvenance}) {
      DEMOGEN_RETURN_IF_ERROR(CheckAttrKind(g, Where(demo), attr, H5T_STRING));
    }
    for (std::string_view attr : {kAttrSeed, kAttrSuccess, kAttrNumSamples}) {
      DEMOGEN_RETURN_IF_ERROR(CheckAttrKind(g, Where(demo), attr, H5T_INTEGER));
    }
    // actions: the reference length, (N, A), and finite
    hsize_t n = 0, width = 0;
    {
      H5Id set(H5Dopen2(g, std::string(kActions).c_str(), H5P_DEFAULT));
      auto dims = set.valid() ? internal::Dims(set.get()) : std::nullopt;
      if (dims && dims->size() != 2) {
        return DataLossError(Where(demo) + ": 'actions' has " + std::to_string(dims->size()) +
                             " dimensions; actions are (N, A), one row per step");
      }
    }
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> actions, ReadDoubles(g, demo, std::string(kActions), &n, &width));
    DEMOGEN_RETURN_IF_ERROR(CheckFinite(demo, std::string(kActions), actions, width));
    if (auto samples = internal::ReadInt64Attr(g, kAttrNumSamples); !samples) {
      return NotFoundError(Where(demo) + ": missing attribute 'num_samples'");
    } else if (*samples != static_cast<int64_t>(n)) {
      return DataLossError(Where(demo) + ": attribute 'num_samples' is " + std::to_string(*samples) +
                           " but 'actions' has " + std::to_string(n) + " rows");
    }
    // every per-step dataset: numeric, one row per action, finite
    std::vector<std::string> keys = {std::string(kRewards), std::string(kDones)};
    if (internal::Exists(g, std::string(kSuccesses))) keys.emplace_back(kSuccesses);
    for (std::string_view sub : {kObsGroup, kNextObsGroup}) {
      std::string s(sub);
      if (!internal::Exists(g, s)) continue;
      if (!IsGroup(g, s)) return DataLossError(Where(demo) + ": '" + s + "' is not a group");
      H5Id obs(H5Gopen2(g, s.c_str(), H5P_DEFAULT));
      bool listed = false;
      auto names = LinkNames(obs.get(), &listed);
      if (!listed) return DataLossError(Where(demo) + ": '" + s + "' cannot be listed (damaged file?)");
      for (const auto& name : names) keys.push_back(s + "/" + name);
    }
    for (const auto& key : keys) DEMOGEN_RETURN_IF_ERROR(CheckStepDataset(g, demo, key, n));
    // obs/state: (N, D)
    {
      const std::string key = std::string(kObsGroup) + "/" + std::string(kStateKey);
      H5Id set(H5Dopen2(g, key.c_str(), H5P_DEFAULT));
      auto dims = set.valid() ? internal::Dims(set.get()) : std::nullopt;
      if (dims && dims->size() != 2) {
        return DataLossError(Where(demo) + ": '" + key + "' has " + std::to_string(dims->size()) +
                             " dimensions; states are (N, D)");
      }
    }
    // states may be a dummy (empty) array, as in robomimic's non-robosuite datasets
    if (auto rows = Rows(g, std::string(kStates)); rows && *rows != 0 && *rows != n) {
      return DataLossError(Where(demo) + ": '" + std::string(kStates) + "' has " + std::to_string(*rows) +
                           " rows but 'actions' has " + std::to_string(n));
    }
    return OkStatus();
  }

  Expected<FrameShape> Frames(std::string_view demo, std::string_view camera) const {
    QuietHdf5 quiet;
    DEMOGEN_RETURN_IF_ERROR(OpenFrames(demo, camera));
    return FrameShape{static_cast<int64_t>(frame_dims[0]), static_cast<int>(frame_dims[1]),
                      static_cast<int>(frame_dims[2]), static_cast<int>(frame_dims[3])};
  }

  // opens obs/<camera>_image of a demo unless it is the one already open
  Status OpenFrames(std::string_view demo, std::string_view camera) const {
    std::string key = std::string(kObsGroup) + "/" + ImageKey(camera);
    std::string full = std::string(demo) + "/" + key;
    if (frame_set.valid() && frame_key == full) return OkStatus();
    frame_set.reset();
    frame_key.clear();
    DEMOGEN_ASSIGN_OR_RETURN(H5Id group, OpenDemo(demo));
    if (!internal::Exists(group.get(), key) || !IsDataset(group.get(), key)) {
      return NotFoundError(Where(demo) + ": missing '" + key + "' (no frames of camera '" + std::string(camera) + "')");
    }
    H5Id set(H5Dopen2(group.get(), key.c_str(), H5P_DEFAULT));
    if (!set.valid()) return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": cannot open '" + key + "'");
    auto dims = internal::Dims(set.get());
    if (!dims || dims->size() != 4) return DataLossError(Where(demo) + ": '" + key + "' is not (N, H, W, C)");
    if ((*dims)[1] > kMaxFrameSide || (*dims)[2] > kMaxFrameSide || (*dims)[3] > 4) {
      return DataLossError(Where(demo) + ": '" + key + "' claims " + std::to_string((*dims)[1]) + " x " +
                           std::to_string((*dims)[2]) + " x " + std::to_string((*dims)[3]) +
                           " frames (at most " + std::to_string(kMaxFrameSide) + " pixels a side, 4 channels; damaged file?)");
    }
    H5Id type(H5Dget_type(set.get()));
    if (H5Tget_class(type.get()) != H5T_INTEGER || H5Tget_size(type.get()) != 1) {
      return DataLossError(Where(demo) + ": '" + key + "' is not uint8");
    }
    frame_set = std::move(set);
    frame_dims = *dims;
    frame_key = full;
    return OkStatus();
  }

  Expected<Image> ReadFrame(std::string_view demo, std::string_view camera, int64_t t) const {
    QuietHdf5 quiet;
    DEMOGEN_RETURN_IF_ERROR(OpenFrames(demo, camera));
    const std::string key = std::string(kObsGroup) + "/" + ImageKey(camera);
    if (t < 0 || static_cast<hsize_t>(t) >= frame_dims[0]) {
      return OutOfRangeError(Where(demo) + ": frame " + std::to_string(t) + " of '" + key + "' is outside 0.." +
                             std::to_string(static_cast<int64_t>(frame_dims[0]) - 1));
    }
    // one frame: one chunk of the file
    Image image;
    image.height = static_cast<int>(frame_dims[1]);
    image.width = static_cast<int>(frame_dims[2]);
    image.channels = static_cast<int>(frame_dims[3]);
    image.pixels.resize(static_cast<size_t>(image.height) * image.width * image.channels);
    H5Id file_space(H5Dget_space(frame_set.get()));
    hsize_t start[4] = {static_cast<hsize_t>(t), 0, 0, 0};
    hsize_t count[4] = {1, frame_dims[1], frame_dims[2], frame_dims[3]};
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    H5Id mem_space(H5Screate_simple(4, count, nullptr));
    if (H5Dread(frame_set.get(), H5T_NATIVE_UINT8, mem_space.get(), file_space.get(), H5P_DEFAULT,
                image.pixels.data()) < 0) {
      return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": cannot read frame " + std::to_string(t) + " of '" + key + "'");
    }
    return image;
  }
};

DatasetReader::DatasetReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DatasetReader::DatasetReader(DatasetReader&&) noexcept = default;
DatasetReader& DatasetReader::operator=(DatasetReader&&) noexcept = default;
DatasetReader::~DatasetReader() = default;

Expected<DatasetReader> DatasetReader::Open(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return NotFoundError(path.string() + ": no such file");
  QuietHdf5 quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return InvalidArgumentError(path.string() + ": not an HDF5 file");
  }
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  impl->file = H5Id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()));
  if (!impl->file.valid()) return Hdf5Error(StatusCode::kUnavailable, path.string() + ": cannot open");
  // a file that never committed lacks complete = 1
  auto complete = internal::ReadInt64Attr(impl->file.get(), kAttrComplete);
  if (!complete || *complete != 1) {
    return FailedPreconditionError(
        path.string() + ": incomplete dataset (root attribute 'complete' is " +
        (complete ? std::to_string(*complete) : std::string("missing")) +
        "; the write that made it never committed)");
  }
  if (!internal::Exists(impl->file.get(), kDataGroup) || !IsGroup(impl->file.get(), std::string(kDataGroup))) {
    return DataLossError(path.string() + ": missing the 'data' group");
  }
  impl->data = H5Id(H5Gopen2(impl->file.get(), std::string(kDataGroup).c_str(), H5P_DEFAULT));
  if (!impl->data.valid()) return Hdf5Error(StatusCode::kDataLoss, path.string() + ": cannot open 'data'");
  // data's attributes
  auto env_args = internal::ReadStringAttr(impl->data.get(), kAttrEnvArgs);
  if (!env_args) return DataLossError(path.string() + ": 'data' lacks the string attribute 'env_args'");
  if (Status shape = internal::CheckEnvArgs(*env_args); !shape.ok()) {
    return DataLossError(path.string() + ": 'data' attribute " + shape.message());
  }
  impl->env_args = *env_args;
  auto total = internal::ReadInt64Attr(impl->data.get(), kAttrTotal);
  if (!total) return DataLossError(path.string() + ": 'data' lacks the attribute 'total'");
  impl->total = *total;
  impl->fps = internal::ReadDoubleAttr(impl->data.get(), kAttrFps).value_or(0.0);
  impl->attributes = StringAttrs(impl->file.get());
  // demos sorted by index, not by name
  std::vector<std::pair<int64_t, std::string>> indexed;
  bool listed = false;
  std::vector<std::string> links = LinkNames(impl->data.get(), &listed);
  if (!listed) return DataLossError(path.string() + ": the 'data' group cannot be read (damaged file?)");
  for (auto& name : links) {
    if (auto index = DemoIndex(name)) indexed.emplace_back(*index, std::move(name));
  }
  std::sort(indexed.begin(), indexed.end());
  for (auto& [index, name] : indexed) impl->demos.push_back(std::move(name));
  return DatasetReader(std::move(impl));
}

const std::filesystem::path& DatasetReader::path() const { return impl_->path; }
const std::vector<std::string>& DatasetReader::demos() const { return impl_->demos; }
const std::string& DatasetReader::env_args() const { return impl_->env_args; }
int64_t DatasetReader::total() const { return impl_->total; }
double DatasetReader::fps() const { return impl_->fps; }
const std::map<std::string, std::string>& DatasetReader::attributes() const { return impl_->attributes; }

Expected<DemoSummary> DatasetReader::Summary(std::string_view demo) const {
  QuietHdf5 quiet;
  DEMOGEN_ASSIGN_OR_RETURN(H5Id group, impl_->OpenDemo(demo));
  hid_t g = group.get();
  DemoSummary s;
  s.name = std::string(demo);
  s.num_samples = internal::ReadInt64Attr(g, kAttrNumSamples).value_or(0);
  s.task.name = internal::ReadStringAttr(g, kAttrTask).value_or("");
  s.task.group = internal::ReadStringAttr(g, kAttrTaskGroup).value_or("");
  s.task.instruction = internal::ReadStringAttr(g, kAttrInstruction).value_or("");
  s.seed = internal::ReadUint64Attr(g, kAttrSeed).value_or(0);
  s.provenance = internal::ReadStringAttr(g, kAttrProvenance).value_or("");
  s.success = internal::ReadInt64Attr(g, kAttrSuccess).value_or(0) != 0;
  // widths of actions and states, from their shapes
  auto columns = [&](const std::string& key) -> int64_t {
    if (!internal::Exists(g, key) || !IsDataset(g, key)) return 0;
    H5Id set(H5Dopen2(g, key.c_str(), H5P_DEFAULT));
    auto dims = set.valid() ? internal::Dims(set.get()) : std::nullopt;
    return dims && dims->size() == 2 ? static_cast<int64_t>((*dims)[1]) : 0;
  };
  s.action_dim = columns(std::string(kActions));
  s.state_dim = columns(std::string(kObsGroup) + "/" + std::string(kStateKey));
  // cameras: obs/<camera>_image datasets
  const std::string obs(kObsGroup);
  if (internal::Exists(g, obs) && IsGroup(g, obs)) {
    H5Id obs_group(H5Gopen2(g, obs.c_str(), H5P_DEFAULT));
    for (const auto& name : LinkNames(obs_group.get())) {
      if (name.size() > kImageSuffix.size() && name.ends_with(kImageSuffix)) {
        s.cameras.push_back(name.substr(0, name.size() - kImageSuffix.size()));
      }
    }
  }
  return s;
}

Status DatasetReader::ValidateDemo(std::string_view demo) const { return impl_->ValidateDemo(demo); }

Status DatasetReader::Validate() const {
  int64_t sum = 0;
  for (const auto& demo : impl_->demos) {
    DEMOGEN_RETURN_IF_ERROR(ValidateDemo(demo));
    DEMOGEN_ASSIGN_OR_RETURN(DemoSummary s, Summary(demo));
    sum += s.num_samples;
  }
  if (sum != impl_->total) {
    return DataLossError(impl_->path.string() + ": 'data' attribute 'total' is " + std::to_string(impl_->total) +
                         " but the demos hold " + std::to_string(sum) + " samples");
  }
  return OkStatus();
}

Expected<Episode> DatasetReader::ReadEpisode(std::string_view demo) const {
  DEMOGEN_RETURN_IF_ERROR(ValidateDemo(demo));
  DEMOGEN_ASSIGN_OR_RETURN(DemoSummary summary, Summary(demo));
  QuietHdf5 quiet;
  DEMOGEN_ASSIGN_OR_RETURN(H5Id group, impl_->OpenDemo(demo));
  hid_t g = group.get();
  Episode e;
  e.task = summary.task;
  e.seed = summary.seed;
  e.provenance = summary.provenance;
  // low-dim arrays, row by row
  auto split = [](const std::vector<double>& flat, hsize_t rows, hsize_t cols) {
    std::vector<std::vector<double>> out(rows);
    for (hsize_t r = 0; r < rows; ++r) out[r].assign(flat.begin() + r * cols, flat.begin() + (r + 1) * cols);
    return out;
  };
  hsize_t rows = 0, cols = 0;
  DEMOGEN_ASSIGN_OR_RETURN(auto actions, impl_->ReadDoubles(g, demo, std::string(kActions), &rows, &cols));
  e.actions = split(actions, rows, cols);
  DEMOGEN_ASSIGN_OR_RETURN(auto states,
                           impl_->ReadDoubles(g, demo, std::string(kObsGroup) + "/" + std::string(kStateKey), &rows, &cols));
  e.states = split(states, rows, cols);
  DEMOGEN_ASSIGN_OR_RETURN(e.rewards, impl_->ReadDoubles(g, demo, std::string(kRewards), &rows, &cols));
  // successes, or dones when the file has no successes (robomimic's convention)
  const std::string success_key = internal::Exists(g, std::string(kSuccesses)) ? std::string(kSuccesses) : std::string(kDones);
  DEMOGEN_ASSIGN_OR_RETURN(auto flags, impl_->ReadDoubles(g, demo, success_key, &rows, &cols));
  e.successes.reserve(flags.size());
  for (double f : flags) e.successes.push_back(f != 0 ? 1 : 0);
  e.video.fps = impl_->fps;
  return e;
}

Expected<FrameShape> DatasetReader::Frames(std::string_view demo, std::string_view camera) const {
  return impl_->Frames(demo, camera);
}

Expected<Image> DatasetReader::ReadFrame(std::string_view demo, std::string_view camera, int64_t t) const {
  return impl_->ReadFrame(demo, camera, t);
}

Expected<std::vector<std::string>> DatasetReader::FilterKey(std::string_view name) const {
  QuietHdf5 quiet;
  const std::string key = std::string(kMaskGroup) + "/" + std::string(name);
  if (!internal::Exists(impl_->file.get(), key) || !IsDataset(impl_->file.get(), key)) {
    return NotFoundError(impl_->path.string() + ": missing filter key '" + key + "'");
  }
  H5Id set(H5Dopen2(impl_->file.get(), key.c_str(), H5P_DEFAULT));
  H5Id type(H5Dget_type(set.get()));
  auto dims = internal::Dims(set.get());
  if (!set.valid() || H5Tget_class(type.get()) != H5T_STRING || !dims || dims->size() != 1) {
    return DataLossError(impl_->path.string() + ": '" + key + "' is not a list of strings");
  }
  const size_t n = (*dims)[0];
  std::vector<std::string> out;
  if (n == 0) return out;
  if (H5Tis_variable_str(type.get()) > 0) {
    // variable-length strings: HDF5 allocates, we free
    std::vector<char*> ptrs(n, nullptr);
    H5Id mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    if (H5Dread(set.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) {
      return Hdf5Error(StatusCode::kDataLoss, impl_->path.string() + ": cannot read '" + key + "'");
    }
    for (char* p : ptrs) out.emplace_back(p != nullptr ? p : "");
    H5Id space(H5Dget_space(set.get()));
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptrs.data());
    return out;
  }
  // fixed-length strings, NUL-padded
  const size_t width = H5Tget_size(type.get());
  std::vector<char> packed(n * width);
  if (H5Dread(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()) < 0) {
    return Hdf5Error(StatusCode::kDataLoss, impl_->path.string() + ": cannot read '" + key + "'");
  }
  for (size_t i = 0; i < n; ++i) out.emplace_back(&packed[i * width], strnlen(&packed[i * width], width));
  return out;
}

std::vector<std::string> DatasetReader::FilterKeys() const {
  QuietHdf5 quiet;
  const std::string mask(kMaskGroup);
  if (!internal::Exists(impl_->file.get(), mask) || !IsGroup(impl_->file.get(), mask)) return {};
  H5Id group(H5Gopen2(impl_->file.get(), mask.c_str(), H5P_DEFAULT));
  return LinkNames(group.get());
}

}  // namespace demogen::core::data
