// demogen/config_struct.h: plugin configuration as a plain struct with a visitor.
//
// A plugin declares its configuration once, as an aggregate with a Serialize visitor:
//
//   struct BulletConfig {
//     double timestep = 0.0025;
//     std::string solver = "sequential-impulse";
//     template <typename Archive> void Serialize(Archive* a) {
//       a->Visit(DEMOGEN_NVP(timestep), "physics step in seconds", demogen::Range{1e-5, 0.1});
//       a->Visit(DEMOGEN_NVP(solver), "constraint solver", demogen::Choices{{"sequential-impulse"}});
//     }
//   };
//
// The same visitor produces the schema the host validates against (SchemaWriter) and fills
// the struct from the validated table (ConfigReader), so the two cannot drift apart.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "demogen/config.h"
#include "demogen/status.h"

/// Expands to the name and address of a config field: `a->Visit(DEMOGEN_NVP(fps), "...")`.
#define DEMOGEN_NVP(field) #field, &(field)

namespace demogen {
inline namespace v1 {

/// Inclusive numeric bounds of a field.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};
/// The key must be given by the user; the struct's value is not a default.
struct Required {};
/// The allowed values of a string field.
struct Choices {
  std::vector<std::string> values;
};

/// A config struct with nothing to configure.
struct NoConfig {
  template <typename Archive>
  void Serialize(Archive*) {}
};

namespace internal {

template <typename T>
struct FieldType;
template <>
struct FieldType<bool> {
  static constexpr const char* kName = "bool";
};
template <>
struct FieldType<int> {
  static constexpr const char* kName = "int";
};
template <>
struct FieldType<int64_t> {
  static constexpr const char* kName = "int";
};
template <>
struct FieldType<double> {
  static constexpr const char* kName = "float";
};
template <>
struct FieldType<std::string> {
  static constexpr const char* kName = "string";
};
template <>
struct FieldType<std::vector<double>> {
  static constexpr const char* kName = "float[]";
};
template <>
struct FieldType<std::vector<int64_t>> {
  static constexpr const char* kName = "int[]";
};
template <>
struct FieldType<std::vector<std::string>> {
  static constexpr const char* kName = "string[]";
};

inline std::string TomlString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

inline std::string TomlFloat(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // the shortest of %.15g / %.17g that reads back exactly
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

inline std::string TomlValue(bool v) { return v ? "true" : "false"; }
inline std::string TomlValue(int v) { return std::to_string(v); }
inline std::string TomlValue(int64_t v) { return std::to_string(v); }
inline std::string TomlValue(double v) { return TomlFloat(v); }
inline std::string TomlValue(const std::string& v) { return TomlString(v); }
template <typename T>
std::string TomlValue(const std::vector<T>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + TomlValue(v[i]);
  return out + "]";
}

}  // namespace internal

/// Visitor that writes the TOML schema of a config struct: one table per key with `type`,
/// `doc`, and `default`, `min`, `max`, `required`, `choices` where they apply.
class SchemaWriter {
 public:
  template <typename T, typename... Options>
  void Visit(const char* name, T* field, const char* doc, const Options&... options) {
    text_ += std::string("[") + name + "]\n";
    text_ += std::string("type = \"") + internal::FieldType<T>::kName + "\"\n";
    text_ += "doc = " + internal::TomlString(doc) + "\n";
    required_ = false;
    (Apply<T>(options), ...);
    if (!required_) text_ += "default = " + internal::TomlValue(*field) + "\n";
    text_ += "\n";
  }
  const std::string& text() const { return text_; }

 private:
  template <typename T>
  void Apply(const Range& r) {
    // integer fields get integer bounds
    constexpr bool kIntegral = std::is_integral_v<T> || std::is_same_v<T, std::vector<int64_t>>;
    auto bound = [](double v) {
      return kIntegral ? std::to_string(static_cast<int64_t>(v)) : internal::TomlFloat(v);
    };
    if (std::isfinite(r.min)) text_ += "min = " + bound(r.min) + "\n";
    if (std::isfinite(r.max)) text_ += "max = " + bound(r.max) + "\n";
  }
  template <typename T>
  void Apply(const Required&) {
    required_ = true;
    text_ += "required = true\n";
  }
  template <typename T>
  void Apply(const Choices& c) {
    text_ += "choices = " + internal::TomlValue(c.values) + "\n";
  }

  std::string text_;
  bool required_ = false;
};

/// Visitor that fills a config struct from a Config table. Keys absent from the table keep
/// the struct's value. The host has validated the table against the schema before this
/// runs; the reader still checks types, ranges and choices so a plugin used without the host
/// (a unit test, a tool) gets the same errors.
class ConfigReader {
 public:
  explicit ConfigReader(const Config& config) : config_(config) {}

  template <typename T, typename... Options>
  void Visit(const char* name, T* field, const char*, const Options&... options) {
    visited_.emplace_back(name);
    if (!status_.ok()) return;
    if (!config_.Has(name)) {
      bool required = (std::is_same_v<Options, Required> || ...);
      if (required) status_ = InvalidArgumentError(std::string("missing required key '") + name + "'");
      return;
    }
    Status s = Read(name, field);
    ((s = s.ok() ? Check(name, *field, options) : s), ...);
    status_ = s;
  }
  const Status& status() const { return status_; }

  /// After the visit: an error for every key of the table the struct does not declare.
  Status CheckNoUnknownKeys() const {
    if (!status_.ok()) return status_;
    for (const std::string& key : config_.Keys()) {
      bool known = false;
      for (const std::string& v : visited_) known = known || v == key;
      if (!known) {
        std::string list;
        for (const std::string& v : visited_) list += (list.empty() ? "" : ", ") + v;
        return InvalidArgumentError("unknown config key '" + key + "'" +
                                    (list.empty() ? std::string("; this plugin takes no keys")
                                                  : "; known keys: " + list));
      }
    }
    return OkStatus();
  }

 private:
  Status Read(const char* name, bool* f) { return Assign(config_.GetBool(name), f); }
  Status Read(const char* name, int64_t* f) { return Assign(config_.GetInt(name), f); }
  Status Read(const char* name, int* f) {
    auto v = config_.GetInt(name);
    if (!v.ok()) return v.status();
    if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
      return OutOfRangeError(std::string("'") + name + "' does not fit a 32-bit integer");
    }
    *f = static_cast<int>(*v);
    return OkStatus();
  }
  Status Read(const char* name, double* f) { return Assign(config_.GetDouble(name), f); }
  Status Read(const char* name, std::string* f) { return Assign(config_.GetString(name), f); }
  Status Read(const char* name, std::vector<double>* f) { return Assign(config_.GetDoubleArray(name), f); }
  Status Read(const char* name, std::vector<int64_t>* f) { return Assign(config_.GetIntArray(name), f); }
  Status Read(const char* name, std::vector<std::string>* f) {
    return Assign(config_.GetStringArray(name), f);
  }
  template <typename V, typename T>
  static Status Assign(Expected<V> v, T* f) {
    if (!v.ok()) return v.status();
    *f = std::move(*v);
    return OkStatus();
  }

  template <typename T>
  static Status Check(const char* name, const T& v, const Range& r) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (v < r.min || v > r.max) {
        return OutOfRangeError(std::string("'") + name + "' = " + internal::TomlValue(v) +
                               " is outside [" + internal::TomlFloat(r.min) + ", " +
                               internal::TomlFloat(r.max) + "]");
      }
    } else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<int64_t>>) {
      for (auto x : v) {
        if (x < r.min || x > r.max) {
          return OutOfRangeError(std::string("'") + name + "' holds " + internal::TomlValue(x) +
                                 ", outside [" + internal::TomlFloat(r.min) + ", " +
                                 internal::TomlFloat(r.max) + "]");
        }
      }
    }
    return OkStatus();
  }
  template <typename T>
  static Status Check(const char* name, const T& v, const Choices& c) {
    if constexpr (std::is_same_v<T, std::string>) {
      for (const auto& allowed : c.values) {
        if (allowed == v) return OkStatus();
      }
      return InvalidArgumentError(std::string("'") + name + "' = \"" + v + "\" is not one of " +
                                  internal::TomlValue(c.values));
    }
    return OkStatus();
  }
  template <typename T>
  static Status Check(const char*, const T&, const Required&) {
    return OkStatus();
  }

  const Config& config_;
  Status status_;
  std::vector<std::string> visited_;
};

/// The schema text of config struct `C` with its default values.
template <typename C>
std::string SchemaOf() {
  C defaults{};
  SchemaWriter writer;
  defaults.Serialize(&writer);
  return writer.text();
}

/// Fills a `C` from `config`, starting from C's defaults.
template <typename C>
Expected<C> ReadConfig(const Config& config) {
  C value{};
  ConfigReader reader(config);
  value.Serialize(&reader);
  Status s = reader.CheckNoUnknownKeys();
  if (!s.ok()) return s;
  return value;
}

}  // namespace v1
}  // namespace demogen
