// demogen/core/config_file.h: run configurations on disk.
//
// A run configuration is a TOML file that may start from another with `extends = "base.toml"`
// (a path relative to the file; a chain is allowed, a cycle is an error), then receives
// `--set dotted.key=value` overrides. Later sources win key by key; tables merge.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "demogen/status.h"

namespace demogen::core {

/// Where each dotted key of a merged table was last set: "file:line:column", or
/// "--set key=value" for overrides.
class SourceMap {
 public:
  void Set(const std::string& path, std::string location) { locations_[path] = std::move(location); }
  /// The location of `path`, else of its closest parent, else "".
  std::string Get(std::string_view path) const;
  /// Records every key of `table` (recursively) under `prefix` as coming from `file`.
  void Record(const toml::table& table, const std::string& prefix, const std::string& file);

 private:
  std::map<std::string, std::string, std::less<>> locations_;
};

/// A merged configuration and where its parts came from.
struct ConfigDocument {
  toml::table table;
  SourceMap sources;
  std::string path;                 // the file named on the command line (absolute)
  std::vector<std::string> chain;   // that file and every file it extends, most derived first
  std::vector<std::string> overrides;  // the --set arguments, in order
};

/// Reads `path` and the files it extends. InvalidArgument with file:line:column for syntax
/// errors, NotFound for a missing file.
Expected<ConfigDocument> LoadConfigFile(const std::string& path);

/// Parses a TOML document given as text (for tests and tools); `name` stands for its path.
Expected<ConfigDocument> LoadConfigText(std::string_view text, const std::string& name);

/// Applies one `dotted.key=value` override. The value is read as a TOML value (numbers,
/// booleans, strings in quotes, arrays); anything that does not parse is taken as a string.
Status ApplyOverride(ConfigDocument* doc, std::string_view assignment);
/// The same, recording the key as set by `source` (e.g. "--policy policy-bc": the flag a
/// verb translated into this override), so that messages name what the user typed.
Status ApplyOverride(ConfigDocument* doc, std::string_view assignment, const std::string& source);

/// Deep-merges `overlay` into `base` (tables merge, everything else is replaced).
void MergeInto(toml::table* base, const toml::table& overlay);

/// The table as TOML text with keys in a stable order, and the SHA-256 of that text.
std::string CanonicalToml(const toml::table& table);
std::string Sha256Hex(std::string_view data);

}  // namespace demogen::core
