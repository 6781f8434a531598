// HDF5 helpers: identifiers, error capture, scalar attributes.
#include "hdf5_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>

#include <nlohmann/json.hpp>

#include "demogen/core/data/dataset_layout.h"

namespace demogen::core::data::internal {

bool H5Id::reset() {
  if (id_ < 0) return true;
  herr_t rc = -1;
  // close with the call matching the identifier's kind
  switch (H5Iget_type(id_)) {
    case H5I_FILE: rc = H5Fclose(id_); break;
    case H5I_GROUP: rc = H5Gclose(id_); break;
    case H5I_DATASET: rc = H5Dclose(id_); break;
    case H5I_DATASPACE: rc = H5Sclose(id_); break;
    case H5I_DATATYPE: rc = H5Tclose(id_); break;
    case H5I_GENPROP_LST: rc = H5Pclose(id_); break;
    case H5I_ATTR: rc = H5Aclose(id_); break;
    default: rc = H5Idec_ref(id_) < 0 ? -1 : 0; break;
  }
  id_ = H5I_INVALID_HID;
  return rc >= 0;
}

QuietHdf5::QuietHdf5() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietHdf5::~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

std::string TakeHdf5Error() {
  // walked from the API call inward; the first two entries say what failed and why
  std::vector<std::string> messages;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        auto* out = static_cast<std::vector<std::string>*>(data);
        if (err->desc != nullptr && std::strlen(err->desc) > 0 && out->size() < 2) {
          out->emplace_back(err->desc);
        }
        return 0;
      },
      &messages);
  H5Eclear2(H5E_DEFAULT);
  std::string text;
  for (const auto& m : messages) {
    if (!text.empty()) text += ": ";
    text += m;
  }
  return text;
}

Status Hdf5Error(StatusCode code, std::string what) {
  std::string reason = TakeHdf5Error();
  if (!reason.empty()) what += " (HDF5: " + reason + ")";
  return Status(code, std::move(what));
}

bool Exists(hid_t loc, std::string_view name) {
  std::string n(name);
  // check each path component, as H5Lexists requires the parents to exist
  size_t start = 0;
  while (true) {
    size_t slash = n.find('/', start);
    std::string prefix = n.substr(0, slash);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

bool HasAttr(hid_t obj, std::string_view name) {
  htri_t r = H5Aexists(obj, std::string(name).c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

namespace {

// creates (replacing) a scalar attribute of `type` and writes `value` as `mem_type`
Status WriteScalarAttr(hid_t obj, std::string_view name, hid_t file_type, hid_t mem_type,
                       const void* value) {
  std::string n(name);
  if (HasAttr(obj, n) && H5Adelete(obj, n.c_str()) < 0) {
    return Hdf5Error(StatusCode::kInternal, "cannot replace attribute '" + n + "'");
  }
  H5Id space(H5Screate(H5S_SCALAR));
  H5Id attr(H5Acreate2(obj, n.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!attr.valid() || H5Awrite(attr.get(), mem_type, value) < 0) {
    return Hdf5Error(StatusCode::kInternal, "cannot write attribute '" + n + "'");
  }
  return OkStatus();
}

// opens an attribute or returns an invalid id
H5Id OpenAttr(hid_t obj, std::string_view name) {
  if (!HasAttr(obj, name)) return H5Id();
  H5Id attr(H5Aopen(obj, std::string(name).c_str(), H5P_DEFAULT));
  if (!attr.valid()) H5Eclear2(H5E_DEFAULT);
  return attr;
}

// reads a numeric scalar attribute converted to `mem_type`
template <typename T>
std::optional<T> ReadNumberAttr(hid_t obj, std::string_view name, hid_t mem_type) {
  H5Id attr = OpenAttr(obj, name);
  if (!attr.valid()) return std::nullopt;
  H5Id type(H5Aget_type(attr.get()));
  H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) return std::nullopt;
  H5Id space(H5Aget_space(attr.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return std::nullopt;
  T value{};
  if (H5Aread(attr.get(), mem_type, &value) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
  return value;
}

}  // namespace

Status WriteStringAttr(hid_t obj, std::string_view name, std::string_view value) {
  // variable-length UTF-8, which h5py reads as str
  H5Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  std::string copy(value);
  const char* ptr = copy.c_str();
  return WriteScalarAttr(obj, name, type.get(), type.get(), &ptr);
}

Status WriteInt64Attr(hid_t obj, std::string_view name, int64_t value) {
  return WriteScalarAttr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

Status WriteUint64Attr(hid_t obj, std::string_view name, uint64_t value) {
  return WriteScalarAttr(obj, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}

Status WriteDoubleAttr(hid_t obj, std::string_view name, double value) {
  return WriteScalarAttr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

std::optional<std::string> ReadStringAttr(hid_t obj, std::string_view name) {
  H5Id attr = OpenAttr(obj, name);
  if (!attr.valid()) return std::nullopt;
  H5Id type(H5Aget_type(attr.get()));
  if (H5Tget_class(type.get()) != H5T_STRING) return std::nullopt;
  H5Id space(H5Aget_space(attr.get()));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return std::nullopt;
  if (H5Tis_variable_str(type.get()) > 0) {
    // variable-length: HDF5 allocates the buffer, we free it
    H5Id mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* ptr = nullptr;
    if (H5Aread(attr.get(), mem.get(), &ptr) < 0) {
      H5Eclear2(H5E_DEFAULT);
      return std::nullopt;
    }
    std::string value = ptr != nullptr ? std::string(ptr) : std::string();
    H5free_memory(ptr);
    return value;
  }
  // fixed-length (numpy bytes): may be padded with NULs
  size_t size = H5Tget_size(type.get());
  std::string buffer(size, '\0');
  if (H5Aread(attr.get(), type.get(), buffer.data()) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
  buffer.resize(std::strlen(buffer.c_str()));
  return buffer;
}

std::optional<int64_t> ReadInt64Attr(hid_t obj, std::string_view name) {
  return ReadNumberAttr<int64_t>(obj, name, H5T_NATIVE_INT64);
}

std::optional<uint64_t> ReadUint64Attr(hid_t obj, std::string_view name) {
  return ReadNumberAttr<uint64_t>(obj, name, H5T_NATIVE_UINT64);
}

std::optional<double> ReadDoubleAttr(hid_t obj, std::string_view name) {
  return ReadNumberAttr<double>(obj, name, H5T_NATIVE_DOUBLE);
}

std::optional<std::vector<hsize_t>> Dims(hid_t dataset) {
  H5Id space(H5Dget_space(dataset));
  if (!space.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
  int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::optional<int64_t> DemoIndex(std::string_view name) {
  if (!name.starts_with(kDemoPrefix)) return std::nullopt;
  std::string_view digits = name.substr(kDemoPrefix.size());
  if (digits.empty()) return std::nullopt;
  int64_t value = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return value;
}

std::vector<std::string> LinkNames(hid_t group, bool* listed) {
  std::vector<std::string> names;
  herr_t result = H5Literate(
      group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  H5Eclear2(H5E_DEFAULT);
  if (listed != nullptr) *listed = result >= 0;
  return names;
}

std::map<std::string, std::string> StringAttrs(hid_t obj) {
  std::vector<std::string> names;
  H5Aiterate2(
      obj, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  H5Eclear2(H5E_DEFAULT);
  std::map<std::string, std::string> out;
  for (const auto& n : names) {
    if (auto v = ReadStringAttr(obj, n)) out[n] = *v;
  }
  return out;
}

bool IsDataset(hid_t loc, const std::string& name) {
  H5O_info_t info;
  if (H5Oget_info_by_name2(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  return info.type == H5O_TYPE_DATASET;
}

bool IsGroup(hid_t loc, const std::string& name) {
  H5O_info_t info;
  if (H5Oget_info_by_name2(loc, name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  return info.type == H5O_TYPE_GROUP;
}

H5Id CreateGroup(hid_t loc, const std::string& name) {
  return H5Id(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
}

Status SyncPath(const std::filesystem::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return DataLossError("cannot open " + path.string() + " to sync it: " + std::strerror(errno));
  int synced = ::fsync(fd);
  int error = errno;
  ::close(fd);
  if (synced != 0) return DataLossError("cannot sync " + path.string() + " to disk: " + std::strerror(error));
  return OkStatus();
}

std::string UtcTimestamp() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

Status CheckEnvArgs(std::string_view text) {
  const std::string shown(text.substr(0, 200));
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgumentError("env_args is not valid JSON: " + shown);
  if (!j.is_object()) return InvalidArgumentError("env_args must be a JSON object: " + shown);
  if (!j.contains("env_name") || !j["env_name"].is_string()) {
    return InvalidArgumentError("env_args lacks the string 'env_name' (robomimic needs it): " + shown);
  }
  if (!j.contains("type") || !j["type"].is_number_integer()) {
    return InvalidArgumentError(
        "env_args lacks the integer 'type' (robomimic's EnvType: 1 robosuite, 2 gym, 3 ig_momart): " + shown);
  }
  if (!j.contains("env_kwargs") || !j["env_kwargs"].is_object()) {
    return InvalidArgumentError("env_args lacks the object 'env_kwargs': " + shown);
  }
  return OkStatus();
}

}  // namespace demogen::core::data::internal
