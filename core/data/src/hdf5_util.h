// hdf5_util.h: owned HDF5 identifiers, quiet error capture and attribute helpers over the
// HDF5 C API (internal to the dataset layer).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <hdf5.h>

#include "demogen/status.h"

namespace demogen::core::data::internal {

/// An owned hid_t (file, group, dataset, dataspace, datatype, property list or attribute),
/// closed with the matching H5?close. Move-only.
class H5Id {
 public:
  H5Id() = default;
  explicit H5Id(hid_t id) : id_(id) {}
  H5Id(H5Id&& other) noexcept : id_(other.release()) {}
  H5Id& operator=(H5Id&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = other.release();
    }
    return *this;
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  ~H5Id() { reset(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() {
    hid_t id = id_;
    id_ = H5I_INVALID_HID;
    return id;
  }
  /// Closes the identifier; returns false when HDF5 reports a failure.
  bool reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// Turns off HDF5's automatic printing of its error stack for the current thread while alive.
class QuietHdf5 {
 public:
  QuietHdf5();
  ~QuietHdf5();
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// The innermost messages of the current thread's HDF5 error stack ("" when empty), and clears
/// the stack.
std::string TakeHdf5Error();

/// An error whose message is `what`, followed by the HDF5 reason when there is one.
Status Hdf5Error(StatusCode code, std::string what);

/// True when `name` is a link in `loc`.
bool Exists(hid_t loc, std::string_view name);
/// True when `name` is an attribute of `obj`.
bool HasAttr(hid_t obj, std::string_view name);

/// Scalar attributes (created or replaced).
Status WriteStringAttr(hid_t obj, std::string_view name, std::string_view value);
Status WriteInt64Attr(hid_t obj, std::string_view name, int64_t value);
Status WriteUint64Attr(hid_t obj, std::string_view name, uint64_t value);
Status WriteDoubleAttr(hid_t obj, std::string_view name, double value);

/// Scalar attributes; nullopt when absent or of another kind. Strings may be variable- or
/// fixed-length; numbers of any integer or float type are converted.
std::optional<std::string> ReadStringAttr(hid_t obj, std::string_view name);
std::optional<int64_t> ReadInt64Attr(hid_t obj, std::string_view name);
std::optional<uint64_t> ReadUint64Attr(hid_t obj, std::string_view name);
std::optional<double> ReadDoubleAttr(hid_t obj, std::string_view name);

/// Dimensions of a dataset (empty for a scalar); nullopt on failure.
std::optional<std::vector<hsize_t>> Dims(hid_t dataset);

/// True when `name` in `loc` is a dataset / a group.
bool IsDataset(hid_t loc, const std::string& name);
bool IsGroup(hid_t loc, const std::string& name);

/// Creates group `name` in `loc` (invalid on failure).
H5Id CreateGroup(hid_t loc, const std::string& name);

/// Names of the links in a group, in HDF5's (alphabetical) order; *listed says whether HDF5
/// could iterate the group at all (a damaged group is not an empty one).
std::vector<std::string> LinkNames(hid_t group, bool* listed = nullptr);

/// The string attributes of an object, by name.
std::map<std::string, std::string> StringAttrs(hid_t obj);

/// The index of "demo_<n>", or nullopt for any other name.
std::optional<int64_t> DemoIndex(std::string_view name);

/// Flushes a file or folder to disk (a commit by rename is only as durable as this).
Status SyncPath(const std::filesystem::path& path);

/// Checks robomimic's env_args shape: {"env_name": str, "type": int, "env_kwargs": {...}}.
Status CheckEnvArgs(std::string_view text);

/// The current UTC time, "2026-12-12T05:42:36Z".
std::string UtcTimestamp();

}  // namespace demogen::core::data::internal
