// demogen/config.h: the read-only configuration view a plugin receives.
//
// A Config is a validated TOML table owned by the SDK library; no toml++ type crosses the
// plugin boundary. Plugins normally never read it by hand: the config struct declared with
// DEMOGEN_PLUGIN is filled from it (see demogen/config_struct.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "demogen/export.h"
#include "demogen/status.h"

namespace demogen {
inline namespace v1 {

/// An immutable TOML table. Cheap to copy (shared, immutable storage).
class DEMOGEN_API Config {
 public:
  /// An empty table.
  Config();
  ~Config();
  Config(const Config&);
  Config& operator=(const Config&);
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;

  /// Parses TOML text. `source` names the text in error messages (a file path, "<string>").
  static Expected<Config> Parse(std::string_view toml_text, std::string_view source = "<string>");

  /// True when `key` (a dotted path, "a.b.c") exists.
  bool Has(std::string_view key) const;

  /// Top-level keys in document order.
  std::vector<std::string> Keys() const;

  /// Typed lookups of a dotted path. NotFound when absent, InvalidArgument on a type mismatch.
  /// Integers convert to double; nothing else converts.
  Expected<bool> GetBool(std::string_view key) const;
  Expected<int64_t> GetInt(std::string_view key) const;
  Expected<double> GetDouble(std::string_view key) const;
  Expected<std::string> GetString(std::string_view key) const;
  Expected<std::vector<double>> GetDoubleArray(std::string_view key) const;
  Expected<std::vector<int64_t>> GetIntArray(std::string_view key) const;
  Expected<std::vector<std::string>> GetStringArray(std::string_view key) const;
  Expected<Config> GetTable(std::string_view key) const;

  /// The TOML type name of a key's value ("string", "integer", "float", "boolean", "array",
  /// "table", ...), or "" when absent.
  std::string TypeOf(std::string_view key) const;

  /// The table as TOML text.
  std::string ToToml() const;

  /// Host-side access to the underlying storage (opaque to plugins).
  struct Impl;
  explicit Config(std::shared_ptr<const Impl> impl);
  const Impl* impl() const { return impl_.get(); }

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace v1
}  // namespace demogen
