// FramesWriter and FramesReader: generated demonstrations as frames only, committed by rename.
#include "demogen/core/data/frames_file.h"

#include <algorithm>
#include <set>
#include <system_error>
#include <utility>

#include "demogen/core/data/dataset_layout.h"
#include "demogen/version.h"
#include "hdf5_util.h"

namespace demogen::core::data {

using internal::CreateGroup;
using internal::H5Id;
using internal::Hdf5Error;
using internal::QuietHdf5;

namespace {

// what a frames demo may hold; anything else (actions, obs, rewards, ...) is refused on read
const std::set<std::string, std::less<>>& FramesDemoKeys() {
  static const std::set<std::string, std::less<>> keys = {std::string(kFrames), std::string(kPoseFrames),
                                                          std::string(kSampledFrames)};
  return keys;
}

// root attributes the writer owns
const std::set<std::string, std::less<>>& ReservedRootAttrs() {
  static const std::set<std::string, std::less<>> names = {
      std::string(kAttrProvenance), std::string(kAttrDemogenVersion), std::string(kAttrCreated),
      std::string(kAttrComplete), std::string(kAttrContent)};
  return names;
}

std::string SizeText(const Image& f) {
  return std::to_string(f.width) + "x" + std::to_string(f.height) + "x" + std::to_string(f.channels);
}

// checks that every frame of `video` is well formed and of the first frame's size
Status CheckVideo(const Video& video, const std::string& where, const std::string& key) {
  if (video.frames.empty()) return InvalidArgumentError(where + ": '" + key + "' has no frames");
  const Image& first = video.frames.front();
  for (size_t t = 0; t < video.frames.size(); ++t) {
    const Image& f = video.frames[t];
    if (f.width <= 0 || f.height <= 0 || f.channels <= 0 ||
        f.pixels.size() != static_cast<size_t>(f.width) * f.height * f.channels) {
      return InvalidArgumentError(where + ": '" + key + "' frame " + std::to_string(t) + " of " + SizeText(f) +
                                  " holds " + std::to_string(f.pixels.size()) + " bytes");
    }
    if (f.width != first.width || f.height != first.height || f.channels != first.channels) {
      return InvalidArgumentError(where + ": '" + key + "' frame " + std::to_string(t) + " is " + SizeText(f) +
                                  " but frame 0 is " + SizeText(first));
    }
  }
  return OkStatus();
}

// writes `video` as a (N, H, W, C) uint8 dataset, one deflated chunk per frame
Status WriteFrames(hid_t group, const std::string& key, const Video& video, int compression_level) {
  const Image& first = video.frames.front();
  hsize_t dims[4] = {video.frames.size(), hsize_t(first.height), hsize_t(first.width), hsize_t(first.channels)};
  hsize_t chunk[4] = {1, dims[1], dims[2], dims[3]};
  H5Id space(H5Screate_simple(4, dims, nullptr));
  H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_chunk(dcpl.get(), 4, chunk);
  if (compression_level > 0) {
    H5Pset_shuffle(dcpl.get());
    H5Pset_deflate(dcpl.get(), static_cast<unsigned>(compression_level));
  }
  // no chunk cache: each frame fills its chunk and goes straight to the file
  H5Id dapl(H5Pcreate(H5P_DATASET_ACCESS));
  H5Pset_chunk_cache(dapl.get(), 0, 0, 1.0);
  H5Id set(H5Dcreate2(group, key.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT, dcpl.get(), dapl.get()));
  if (!set.valid()) return Hdf5Error(StatusCode::kInternal, "cannot create '" + key + "'");
  H5Id mem_space(H5Screate_simple(4, chunk, nullptr));
  for (size_t t = 0; t < video.frames.size(); ++t) {
    H5Id file_space(H5Dget_space(set.get()));
    hsize_t start[4] = {hsize_t(t), 0, 0, 0};
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, chunk, nullptr);
    if (H5Dwrite(set.get(), H5T_NATIVE_UINT8, mem_space.get(), file_space.get(), H5P_DEFAULT,
                 video.frames[t].pixels.data()) < 0) {
      return Hdf5Error(StatusCode::kInternal, "cannot write frame " + std::to_string(t) + " of '" + key + "'");
    }
  }
  return OkStatus();
}

// writes a (n,) int64 dataset
Status WriteInt64s(hid_t group, const std::string& key, const std::vector<int64_t>& values) {
  hsize_t dims[1] = {values.size()};
  H5Id space(H5Screate_simple(1, dims, nullptr));
  H5Id set(H5Dcreate2(group, key.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!set.valid() ||
      (!values.empty() && H5Dwrite(set.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)) {
    return Hdf5Error(StatusCode::kInternal, "cannot write '" + key + "'");
  }
  return OkStatus();
}

}  // namespace

struct FramesWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path partial;
  FramesInfo info;
  H5Id file;
  H5Id data;
  bool committed = false;
  bool failed = false;  // a write failed mid-way; the file is not trusted any more
  bool shape_fixed = false;
  int height = 0, width = 0, channels = 0;
  int num_demos = 0;
  int64_t total = 0;

  Expected<std::string> WriteDemo(const FramesDemoInfo& demo, const Video& video, const Video& pose) {
    if (committed || failed) return FailedPreconditionError(path.string() + ": the writer is closed");
    const std::string name = DemoName(num_demos);
    const std::string where = path.string() + ": " + name;
    // everything is checked before the file is touched
    DEMOGEN_RETURN_IF_ERROR(CheckVideo(video, where, std::string(kFrames)));
    const Image& first = video.frames.front();
    if (shape_fixed && (first.height != height || first.width != width || first.channels != channels)) {
      return InvalidArgumentError(where + ": frames are " + SizeText(first) + " but the file's are " +
                                  std::to_string(width) + "x" + std::to_string(height) + "x" +
                                  std::to_string(channels));
    }
    if (!pose.frames.empty()) {
      DEMOGEN_RETURN_IF_ERROR(CheckVideo(pose, where, std::string(kPoseFrames)));
      const Image& p = pose.frames.front();
      if (pose.frames.size() != video.frames.size() || p.width != first.width || p.height != first.height ||
          p.channels != first.channels) {
        return InvalidArgumentError(where + ": the pose video has " + std::to_string(pose.frames.size()) +
                                    " frames of " + SizeText(p) + "; the video has " +
                                    std::to_string(video.frames.size()) + " of " + SizeText(first));
      }
    }
    const auto n = static_cast<int64_t>(video.frames.size());
    for (size_t i = 0; i < demo.sampled_frames.size(); ++i) {
      int64_t v = demo.sampled_frames[i];
      if (v < 0 || v >= n || (i > 0 && v <= demo.sampled_frames[i - 1])) {
        return InvalidArgumentError(where + ": sampled_frames[" + std::to_string(i) + "] = " + std::to_string(v) +
                                    " is outside 0.." + std::to_string(n - 1) + " or not increasing");
      }
    }
    std::vector<int64_t> sampled = demo.sampled_frames;
    if (sampled.empty()) {
      sampled.resize(static_cast<size_t>(n));
      for (int64_t t = 0; t < n; ++t) sampled[static_cast<size_t>(t)] = t;
    }

    QuietHdf5 quiet;
    H5Id group = CreateGroup(data.get(), name);
    Status s = group.valid() ? OkStatus() : Hdf5Error(StatusCode::kInternal, "cannot create the demo's group");
    if (s.ok()) s = WriteFrames(group.get(), std::string(kFrames), video, info.compression_level);
    if (s.ok() && !pose.frames.empty()) {
      s = WriteFrames(group.get(), std::string(kPoseFrames), pose, info.compression_level);
    }
    if (s.ok()) s = WriteInt64s(group.get(), std::string(kSampledFrames), sampled);
    hid_t g = group.get();
    if (s.ok()) s = internal::WriteInt64Attr(g, kAttrNumFrames, n);
    if (s.ok()) s = internal::WriteStringAttr(g, kAttrTask, demo.task.name);
    if (s.ok() && !demo.task.group.empty()) s = internal::WriteStringAttr(g, kAttrTaskGroup, demo.task.group);
    if (s.ok()) s = internal::WriteStringAttr(g, kAttrInstruction, demo.task.instruction);
    if (s.ok()) s = internal::WriteUint64Attr(g, kAttrSeed, demo.seed);
    if (s.ok()) s = internal::WriteStringAttr(g, kAttrProvenance, demo.provenance.empty() ? info.provenance : demo.provenance);
    if (s.ok() && video.fps > 0) s = internal::WriteDoubleAttr(g, kAttrFps, video.fps);
    group.reset();
    if (!s.ok()) {
      // drop what was written of the demo; if even that fails the file is not trusted
      if (H5Ldelete(data.get(), name.c_str(), H5P_DEFAULT) < 0) failed = true;
      H5Eclear2(H5E_DEFAULT);
      return s.WithPrefix(where);
    }
    if (!shape_fixed) {
      shape_fixed = true;
      height = first.height;
      width = first.width;
      channels = first.channels;
    }
    ++num_demos;
    total += n;
    return name;
  }

  Status Commit() {
    if (committed) return FailedPreconditionError(path.string() + ": already committed");
    if (failed) return FailedPreconditionError(path.string() + ": an earlier write failed; the file is not committed");
    QuietHdf5 quiet;
    // totals, then the mark that the file is whole
    Status s = internal::WriteInt64Attr(data.get(), kAttrTotal, total);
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
    if (Status synced = internal::SyncPath(partial); !synced.ok()) {
      failed = true;
      return synced;
    }
    std::error_code ec;
    std::filesystem::rename(partial, path, ec);
    if (ec) {
      failed = true;
      return InternalError("cannot rename " + partial.string() + " to " + path.string() + ": " + ec.message());
    }
    committed = true;
    return internal::SyncPath(path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path());
  }

  // closes everything and removes the partial file unless it is kept for debugging
  void Abort() {
    if (committed) return;
    QuietHdf5 quiet;
    data.reset();
    file.reset();
    H5Eclear2(H5E_DEFAULT);
    if (!info.keep_partial_on_abort) {
      std::error_code ec;
      std::filesystem::remove(partial, ec);
    }
  }
};

FramesWriter::FramesWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FramesWriter::FramesWriter(FramesWriter&&) noexcept = default;
FramesWriter& FramesWriter::operator=(FramesWriter&& other) noexcept {
  if (this != &other) {
    if (impl_) impl_->Abort();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
FramesWriter::~FramesWriter() {
  if (impl_) impl_->Abort();
}

Expected<FramesWriter> FramesWriter::Create(const std::filesystem::path& path, FramesInfo info) {
  // check the arguments before touching the disk
  if (path.empty() || !path.has_filename()) return InvalidArgumentError("frames path '" + path.string() + "' names no file");
  std::filesystem::path parent = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec)) {
    return NotFoundError(path.string() + ": folder " + parent.string() + " does not exist");
  }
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
  if (!impl->file.valid()) return Hdf5Error(StatusCode::kUnavailable, "cannot create " + impl->partial.string());
  // root attributes; `complete` stays 0 until Commit()
  hid_t root = impl->file.get();
  const FramesInfo& i = impl->info;
  Status s = internal::WriteStringAttr(root, kAttrProvenance, i.provenance);
  if (s.ok()) s = internal::WriteStringAttr(root, kAttrContent, kContentFrames);
  if (s.ok()) s = internal::WriteStringAttr(root, kAttrDemogenVersion, DEMOGEN_SDK_VERSION);
  if (s.ok()) s = internal::WriteStringAttr(root, kAttrCreated, internal::UtcTimestamp());
  if (s.ok()) s = internal::WriteInt64Attr(root, kAttrComplete, 0);
  for (const auto& [key, value] : i.attributes) {
    if (s.ok()) s = internal::WriteStringAttr(root, key, value);
  }
  impl->data = CreateGroup(root, std::string(kDataGroup));
  if (s.ok() && !impl->data.valid()) s = Hdf5Error(StatusCode::kInternal, "cannot create 'data'");
  if (s.ok()) s = internal::WriteInt64Attr(impl->data.get(), kAttrTotal, 0);
  if (!s.ok()) {
    impl->Abort();
    return s.WithPrefix(impl->partial.string());
  }
  return FramesWriter(std::move(impl));
}

Expected<std::string> FramesWriter::WriteDemo(const FramesDemoInfo& demo, const Video& video, const Video& pose_video) {
  if (!impl_) return FailedPreconditionError("WriteDemo() on a moved-from FramesWriter");
  return impl_->WriteDemo(demo, video, pose_video);
}

Status FramesWriter::Commit() {
  if (!impl_) return FailedPreconditionError("Commit() on a moved-from FramesWriter");
  return impl_->Commit();
}

int FramesWriter::num_demos() const { return impl_ ? impl_->num_demos : 0; }
int64_t FramesWriter::total_frames() const { return impl_ ? impl_->total : 0; }
const std::filesystem::path& FramesWriter::path() const {
  static const std::filesystem::path empty;
  return impl_ ? impl_->path : empty;
}
std::filesystem::path FramesWriter::partial_path() const { return impl_ ? impl_->partial : std::filesystem::path(); }

struct FramesReader::Impl {
  std::filesystem::path path;
  H5Id file;
  H5Id data;
  std::vector<std::string> demos;
  int64_t total = 0;
  std::map<std::string, std::string> attributes;

  std::string Where(const std::string& demo) const { return path.string() + ": " + demo; }

  Expected<H5Id> OpenDemo(const std::string& demo) const {
    if (std::find(demos.begin(), demos.end(), demo) == demos.end()) {
      std::string hint = demos.empty() ? "the file has no demos" : "demos are " + demos.front() + " .. " + demos.back();
      return NotFoundError(Where(demo) + ": no such demo (" + hint + ")");
    }
    H5Id group(H5Gopen2(data.get(), demo.c_str(), H5P_DEFAULT));
    if (!group.valid()) return Hdf5Error(StatusCode::kDataLoss, Where(demo) + ": cannot open the demo's group");
    return group;
  }
};

FramesReader::FramesReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FramesReader::FramesReader(FramesReader&&) noexcept = default;
FramesReader& FramesReader::operator=(FramesReader&&) noexcept = default;
FramesReader::~FramesReader() = default;

Expected<FramesReader> FramesReader::Open(const std::filesystem::path& path) {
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
  auto complete = internal::ReadInt64Attr(impl->file.get(), kAttrComplete);
  if (!complete || *complete != 1) {
    return FailedPreconditionError(path.string() + ": incomplete frames file (root attribute 'complete' is " +
                                   (complete ? std::to_string(*complete) : std::string("missing")) +
                                   "; the write that made it never committed)");
  }
  auto content = internal::ReadStringAttr(impl->file.get(), kAttrContent);
  if (!content || *content != kContentFrames) {
    return InvalidArgumentError(path.string() + ": not a frames file (root attribute 'content' is " +
                                (content ? "'" + *content + "'" : std::string("missing")) +
                                "); a robomimic dataset is read with DatasetReader");
  }
  if (!internal::IsGroup(impl->file.get(), std::string(kDataGroup))) {
    return DataLossError(path.string() + ": missing the 'data' group");
  }
  impl->data = H5Id(H5Gopen2(impl->file.get(), std::string(kDataGroup).c_str(), H5P_DEFAULT));
  if (!impl->data.valid()) return Hdf5Error(StatusCode::kDataLoss, path.string() + ": cannot open 'data'");
  auto total = internal::ReadInt64Attr(impl->data.get(), kAttrTotal);
  if (!total) return DataLossError(path.string() + ": 'data' lacks the attribute 'total'");
  impl->total = *total;
  impl->attributes = internal::StringAttrs(impl->file.get());
  // demos sorted by index, not by name
  bool listed = false;
  std::vector<std::string> links = internal::LinkNames(impl->data.get(), &listed);
  if (!listed) return DataLossError(path.string() + ": the 'data' group cannot be read (damaged file?)");
  std::vector<std::pair<int64_t, std::string>> indexed;
  for (auto& name : links) {
    if (auto index = internal::DemoIndex(name)) indexed.emplace_back(*index, std::move(name));
  }
  std::sort(indexed.begin(), indexed.end());
  for (auto& [index, name] : indexed) impl->demos.push_back(std::move(name));
  return FramesReader(std::move(impl));
}

const std::filesystem::path& FramesReader::path() const { return impl_->path; }
const std::vector<std::string>& FramesReader::demos() const { return impl_->demos; }
int64_t FramesReader::total() const { return impl_->total; }
const std::map<std::string, std::string>& FramesReader::attributes() const { return impl_->attributes; }

namespace {

// a damaged header can claim any frame size: refuse what no video holds before allocating it
Status CheckFrameShape(const std::vector<hsize_t>& dims, const std::string& where, std::string_view key) {
  constexpr hsize_t kMaxSide = 16384;
  if (dims[1] == 0 || dims[2] == 0 || dims[1] > kMaxSide || dims[2] > kMaxSide || dims[3] < 1 || dims[3] > 4) {
    return DataLossError(where + ": '" + std::string(key) + "' claims " + std::to_string(dims[1]) + " x " +
                         std::to_string(dims[2]) + " x " + std::to_string(dims[3]) +
                         " frames (1 to 16384 pixels a side, 1 to 4 channels; damaged file?)");
  }
  return OkStatus();
}

}  // namespace

Expected<FramesDemoSummary> FramesReader::Summary(const std::string& demo) const {
  QuietHdf5 quiet;
  DEMOGEN_ASSIGN_OR_RETURN(H5Id group, impl_->OpenDemo(demo));
  hid_t g = group.get();
  // frames only: a generated demo must not carry anything to take actions from
  for (const std::string& key : internal::LinkNames(g)) {
    if (!FramesDemoKeys().contains(key)) {
      return DataLossError(impl_->Where(demo) + ": holds '" + key +
                           "'; a frames file holds only frames, pose_frames and sampled_frames "
                           "(generated demos reach learners only as video)");
    }
  }
  if (!internal::IsDataset(g, std::string(kFrames))) return DataLossError(impl_->Where(demo) + ": missing 'frames'");
  FramesDemoSummary s;
  s.name = demo;
  H5Id frames(H5Dopen2(g, std::string(kFrames).c_str(), H5P_DEFAULT));
  auto dims = frames.valid() ? internal::Dims(frames.get()) : std::nullopt;
  if (!dims || dims->size() != 4) return DataLossError(impl_->Where(demo) + ": 'frames' is not an (N, H, W, C) array");
  DEMOGEN_RETURN_IF_ERROR(CheckFrameShape(*dims, impl_->Where(demo), "frames"));
  s.num_frames = static_cast<int64_t>((*dims)[0]);
  s.height = static_cast<int>((*dims)[1]);
  s.width = static_cast<int>((*dims)[2]);
  s.channels = static_cast<int>((*dims)[3]);
  if (internal::IsDataset(g, std::string(kPoseFrames))) {
    H5Id pose(H5Dopen2(g, std::string(kPoseFrames).c_str(), H5P_DEFAULT));
    auto pose_dims = pose.valid() ? internal::Dims(pose.get()) : std::nullopt;
    if (!pose_dims || *pose_dims != *dims) {
      return DataLossError(impl_->Where(demo) + ": 'pose_frames' does not have the shape of 'frames'");
    }
    s.has_pose_frames = true;
  }
  if (internal::IsDataset(g, std::string(kSampledFrames))) {
    H5Id set(H5Dopen2(g, std::string(kSampledFrames).c_str(), H5P_DEFAULT));
    auto sdims = set.valid() ? internal::Dims(set.get()) : std::nullopt;
    if (!sdims || sdims->size() != 1) return DataLossError(impl_->Where(demo) + ": 'sampled_frames' is not a list");
    if ((*sdims)[0] > (*dims)[0]) {
      return DataLossError(impl_->Where(demo) + ": 'sampled_frames' holds " + std::to_string((*sdims)[0]) +
                           " indices, more than the " + std::to_string((*dims)[0]) + " frames");
    }
    s.sampled_frames.resize((*sdims)[0]);
    if (!s.sampled_frames.empty() &&
        H5Dread(set.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.sampled_frames.data()) < 0) {
      return Hdf5Error(StatusCode::kDataLoss, impl_->Where(demo) + ": cannot read 'sampled_frames'");
    }
    for (int64_t v : s.sampled_frames) {
      if (v < 0 || v >= s.num_frames) {
        return DataLossError(impl_->Where(demo) + ": 'sampled_frames' holds " + std::to_string(v) +
                             ", outside the " + std::to_string(s.num_frames) + " frames");
      }
    }
  }
  auto n = internal::ReadInt64Attr(g, kAttrNumFrames);
  if (!n || *n != s.num_frames) {
    return DataLossError(impl_->Where(demo) + ": attribute 'num_frames' does not match 'frames' (" +
                         std::to_string(s.num_frames) + " rows)");
  }
  s.fps = internal::ReadDoubleAttr(g, kAttrFps).value_or(0.0);
  s.task.name = internal::ReadStringAttr(g, kAttrTask).value_or("");
  s.task.group = internal::ReadStringAttr(g, kAttrTaskGroup).value_or("");
  s.task.instruction = internal::ReadStringAttr(g, kAttrInstruction).value_or("");
  s.seed = internal::ReadUint64Attr(g, kAttrSeed).value_or(0);
  s.provenance = internal::ReadStringAttr(g, kAttrProvenance).value_or("");
  return s;
}

Expected<Image> FramesReader::ReadFrame(const std::string& demo, int64_t t, bool pose) const {
  QuietHdf5 quiet;
  DEMOGEN_ASSIGN_OR_RETURN(H5Id group, impl_->OpenDemo(demo));
  const std::string key(pose ? kPoseFrames : kFrames);
  if (!internal::IsDataset(group.get(), key)) return NotFoundError(impl_->Where(demo) + ": no '" + key + "'");
  H5Id set(H5Dopen2(group.get(), key.c_str(), H5P_DEFAULT));
  auto dims = set.valid() ? internal::Dims(set.get()) : std::nullopt;
  if (!dims || dims->size() != 4) return DataLossError(impl_->Where(demo) + ": '" + key + "' is not an (N, H, W, C) array");
  DEMOGEN_RETURN_IF_ERROR(CheckFrameShape(*dims, impl_->Where(demo), key));
  if (t < 0 || static_cast<hsize_t>(t) >= (*dims)[0]) {
    return OutOfRangeError(impl_->Where(demo) + ": frame " + std::to_string(t) + " of '" + key + "' is outside 0.." +
                           std::to_string(static_cast<int64_t>((*dims)[0]) - 1));
  }
  Image image;
  image.height = static_cast<int>((*dims)[1]);
  image.width = static_cast<int>((*dims)[2]);
  image.channels = static_cast<int>((*dims)[3]);
  image.pixels.resize(static_cast<size_t>(image.height) * image.width * image.channels);
  H5Id file_space(H5Dget_space(set.get()));
  hsize_t start[4] = {static_cast<hsize_t>(t), 0, 0, 0};
  hsize_t count[4] = {1, (*dims)[1], (*dims)[2], (*dims)[3]};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  H5Id mem_space(H5Screate_simple(4, count, nullptr));
  if (H5Dread(set.get(), H5T_NATIVE_UINT8, mem_space.get(), file_space.get(), H5P_DEFAULT, image.pixels.data()) < 0) {
    return Hdf5Error(StatusCode::kDataLoss, impl_->Where(demo) + ": cannot read frame " + std::to_string(t) + " of '" + key + "'");
  }
  return image;
}

}  // namespace demogen::core::data
