// demogen/core/plugin_registry.h: finding, checking and loading plugin libraries.
//
// Discovery order (first match wins): an explicit library path, the run config's
// `engine.plugin_paths`, DEMOGEN_PLUGIN_PATH (colon separated), the install directory.
// A library is recognised as a plugin by its "demogen" section symbol without running it;
// it is then opened with RTLD_NOW | RTLD_LOCAL and its handshake checked, in this order:
// library struct size, ABI major, ABI minor, SDK major, SDK minor, toolchain fingerprint,
// then per descriptor: struct size, kind, kind interface version, name, version, entry points,
// flags. Libraries are never unloaded; every object's deleter holds its library.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "demogen/config.h"
#include "demogen/core/schema.h"
#include "demogen/host_context.h"
#include "demogen/plugin_abi.h"
#include "demogen/status.h"

namespace demogen::core {

/// One directory the registry searches, and why.
struct SearchDir {
  std::string path;    // absolute
  std::string origin;  // "engine.plugin_paths", "DEMOGEN_PLUGIN_PATH", "install directory", ...
};

/// A loaded library (kept for the life of the process).
struct LoadedLibrary;

/// A plugin that passed every check.
struct PluginInfo {
  std::string name;
  std::string kind;
  std::string version;
  std::string description;
  std::string schema_text;
  uint64_t flags = 0;
  uint32_t kind_api_version = 0;
  std::string library_path;
  std::string sdk_version;
  std::string toolchain;
  std::string origin;  // which search directory (or "explicit library") it came from
  Schema schema;
  const DemogenPluginDescriptor* descriptor = nullptr;
  std::shared_ptr<LoadedLibrary> library;
};

/// A library or descriptor that was refused, with the reason.
struct Rejection {
  std::string library_path;
  std::string plugin;  // "" when the whole library was refused
  std::string reason;  // one line
  std::string fix;
};

/// Kinds the host knows, with their interface versions.
struct KindInfo {
  std::string kind;
  uint32_t api_version;
};
const std::vector<KindInfo>& KnownKinds();

/// The host's SDK version and toolchain fingerprint.
std::string HostSdkVersion();
std::string HostToolchain();

/// A registry of plugins. Thread-safe; loading is serialised.
class PluginRegistry {
 public:
  PluginRegistry() = default;
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  /// Sets the search directories (in precedence order). Does not load anything.
  void SetSearchDirs(std::vector<SearchDir> dirs);
  const std::vector<SearchDir>& search_dirs() const { return dirs_; }

  /// The default search directories: the command line's --plugin-path directories, then
  /// `config_paths` (already absolute), DEMOGEN_PLUGIN_PATH, then the install directory next
  /// to the running executable.
  static std::vector<SearchDir> DefaultSearchDirs(const std::vector<std::string>& config_paths);

  /// The directories of the command line's --plugin-path flags (made absolute), searched
  /// before everything else by every registry of this process. Set once, by the CLI.
  static void SetCommandLineDirs(const std::vector<std::string>& dirs);
  static std::vector<std::string> CommandLineDirs();

  /// Opens one library and registers its plugins. Returns the plugins it added; a library
  /// that fails a check returns FailedPrecondition/Unavailable/NotFound with the block
  /// message and is recorded in rejections().
  Expected<std::vector<const PluginInfo*>> LoadLibrary(const std::string& path,
                                                       const std::string& origin = "explicit library");

  /// Loads every plugin library in the search directories (each at most once).
  void LoadAll();

  /// Finds a plugin of `kind` named `name`. When `library` is non-empty only that file is
  /// considered; otherwise a library named like the plugin is tried first, then every
  /// library in the search directories. NotFound lists where it looked, what was rejected
  /// and the close names available of that kind.
  Expected<const PluginInfo*> Find(const std::string& kind, const std::string& name,
                                   const std::string& library = "");

  /// All registered plugins (optionally of one kind), sorted by kind then name.
  std::vector<const PluginInfo*> List(const std::string& kind = "") const;

  const std::vector<Rejection>& rejections() const { return rejections_; }
  /// Warnings such as duplicate names (the first, higher-precedence plugin is kept).
  const std::vector<std::string>& warnings() const { return warnings_; }

  /// Calls the descriptor's create with a validated config. The result's deleter calls the
  /// plugin's destroy and keeps the library loaded.
  Expected<std::shared_ptr<void>> CreateRaw(const PluginInfo& plugin, const Config& config,
                                            HostContext& host) const;

 private:
  Status CheckAndRegister(const std::string& path, const std::string& origin,
                          std::shared_ptr<LoadedLibrary> lib, std::vector<const PluginInfo*>* added);
  void Reject(const std::string& path, const std::string& plugin, const std::string& reason,
              const std::string& fix);

  mutable std::recursive_mutex mutex_;
  std::vector<SearchDir> dirs_;
  std::vector<std::unique_ptr<PluginInfo>> plugins_;
  std::vector<std::string> loaded_paths_;  // canonical paths already opened
  std::vector<Rejection> rejections_;
  std::vector<std::string> warnings_;
  bool loaded_all_ = false;
};

/// Formats a gz-style failure block:
///   Failed to load plugin for [kind]: (Reason: ...)
///   - Requested plugin : ...
Status PluginError(StatusCode code, const std::string& kind, const std::string& reason,
                   const std::vector<std::pair<std::string, std::string>>& lines);

}  // namespace demogen::core
