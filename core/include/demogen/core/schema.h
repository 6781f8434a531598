// demogen/core/schema.h: validation of configuration tables against declared schemas.
//
// A schema is TOML text with one table per key (the format SchemaWriter emits):
//
//   [width]
//   type = "int"          # bool | int | float | string | float[] | int[] | string[] | table
//   doc = "frame width in pixels"
//   default = 128
//   min = 16
//   max = 512
//
// plus `required = true` and `choices = [...]` for strings.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "demogen/core/config_file.h"
#include "demogen/status.h"

namespace demogen::core {

class Schema {
 public:
  Schema() = default;

  /// Parses and checks a schema (types known, defaults of the declared type and in range).
  static Expected<Schema> Parse(std::string_view text, std::string_view source);

  /// Keys in declaration order.
  const std::vector<std::string>& keys() const { return keys_; }
  const toml::table& table() const { return table_; }
  bool empty() const { return keys_.empty(); }

  /// Checks `table` (found at dotted `path`, "" for the root) against the schema and fills
  /// defaults for absent optional keys. Each problem is appended to `errors` as
  /// "file:line:column: path.key: what is wrong; fix".
  void Validate(toml::table* table, const std::string& path, const SourceMap& sources,
                std::vector<std::string>* errors) const;

  /// A human-readable listing: "key  type  default  doc" lines.
  std::string Describe() const;

 private:
  toml::table table_;
  std::vector<std::string> keys_;
};

/// Joins a dotted path: ("a.b", "c") -> "a.b.c"; ("", "c") -> "c".
std::string JoinPath(const std::string& prefix, std::string_view key);

}  // namespace demogen::core
