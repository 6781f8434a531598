// Plugin discovery, handshake checks and loading. The only file that uses Boost.DLL.
#include "demogen/core/plugin_registry.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#define BOOST_DLL_USE_STD_FS 1
#include <boost/dll/library_info.hpp>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include "demogen/core/text.h"
#include "demogen/dynamics_labeler.h"
#include "demogen/policy_learner.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/version.h"
#include "demogen/video_generator.h"

namespace demogen::core {
namespace fs = std::filesystem;

struct LoadedLibrary {
  std::string path;
  boost::dll::shared_library handle;
};

const std::vector<KindInfo>& KnownKinds() {
  static const std::vector<KindInfo> kinds = {
      {std::string(Simulator::kKind), Simulator::kApiVersion},
      {std::string(PromptExpander::kKind), PromptExpander::kApiVersion},
      {std::string(VideoGenerator::kKind), VideoGenerator::kApiVersion},
      {std::string(DynamicsLabeler::kKind), DynamicsLabeler::kApiVersion},
      {std::string(PolicyLearner::kKind), PolicyLearner::kApiVersion},
  };
  return kinds;
}

std::string HostSdkVersion() { return DEMOGEN_SDK_VERSION; }
std::string HostToolchain() { return DEMOGEN_TOOLCHAIN_FINGERPRINT; }

Status PluginError(StatusCode code, const std::string& kind, const std::string& reason,
                   const std::vector<std::pair<std::string, std::string>>& lines) {
  std::ostringstream out;
  out << "Failed to load plugin for [" << kind << "]: (Reason: " << reason << ")";
  size_t width = 0;
  for (const auto& [label, value] : lines) width = std::max(width, label.size());
  for (const auto& [label, value] : lines) {
    out << "\n- " << label << std::string(width - label.size(), ' ') << " : " << value;
  }
  return Status(code, out.str());
}

namespace {

struct Version {
  int major = -1, minor = -1, patch = -1;
};
bool ParseVersion(const char* text, Version* v) {
  if (text == nullptr) return false;
  static const std::regex re(R"(^(\d+)\.(\d+)\.(\d+)([-+][0-9A-Za-z.+-]*)?$)");
  std::cmatch m;
  if (!std::regex_match(text, m, re)) return false;
  v->major = std::stoi(m[1]);
  v->minor = std::stoi(m[2]);
  v->patch = std::stoi(m[3]);
  return true;
}

bool ValidName(const char* name) {
  if (name == nullptr || *name == '\0' || std::strlen(name) > 64) return false;
  static const std::regex re(R"(^[a-z0-9][a-z0-9._-]*$)");
  return std::regex_match(name, re);
}

std::string Canonical(const std::string& path) {
  std::error_code ec;
  fs::path c = fs::canonical(path, ec);
  return ec ? fs::absolute(path).lexically_normal().string() : c.string();
}

std::string InstallPluginDir() {
  // <prefix>/bin/demogen -> <prefix>/lib/demogen/plugins
  std::error_code ec;
  fs::path exe = boost::dll::program_location(ec);
  if (ec) return "";
  return (exe.parent_path().parent_path() / "lib" / "demogen" / "plugins").string();
}

}  // namespace

void PluginRegistry::SetSearchDirs(std::vector<SearchDir> dirs) {
  std::lock_guard lock(mutex_);
  dirs_ = std::move(dirs);
  loaded_all_ = false;
}

namespace {
// "gcc;libstdc++;cxx11abi=1;cxx=202002;sdk-abi=1" -> its fields
std::vector<std::string> ToolchainFields(const std::string& fingerprint) {
  std::vector<std::string> out;
  std::stringstream s(fingerprint);
  for (std::string f; std::getline(s, f, ';');) out.push_back(f);
  return out;
}

// what to change so that a plugin's toolchain matches the host's, setting by setting
std::string ToolchainFix(const std::string& plugin, const std::string& host) {
  auto p = ToolchainFields(plugin), h = ToolchainFields(host);
  std::vector<std::string> fixes;
  auto value = [](const std::vector<std::string>& fields, const std::string& key) -> std::string {
    for (const auto& f : fields) {
      if (f.rfind(key + "=", 0) != 0) continue;
      std::string v = f.substr(key.size() + 1);  // "202002L", "1u": the literal's suffix is not the value
      while (!v.empty() && std::isalpha(static_cast<unsigned char>(v.back()))) v.pop_back();
      return v;
    }
    return "";
  };
  if (!p.empty() && !h.empty() && p[0] != h[0]) {
    fixes.push_back("compiler " + p[0] + " -> " + h[0] + " (configure with -DCMAKE_CXX_COMPILER=" +
                    (h[0] == "gcc" ? "g++" : h[0] == "clang" ? "clang++" : h[0]) + ")");
  }
  const std::string pc = value(p, "cxx"), hc = value(h, "cxx");
  if (pc != hc) {
    auto standard = [](const std::string& v) {
      return v == "201703" ? "17" : v == "202002" ? "20" : v == "202302" ? "23" : v == "201402" ? "14" : v;
    };
    fixes.push_back("C++ standard " + std::string(standard(pc)) + " -> " + standard(hc) + " (set CMAKE_CXX_STANDARD " +
                    standard(hc) + "; demogen_add_plugin sets the engine's)");
  }
  const std::string pl = p.size() > 1 ? p[1] : "", hl = h.size() > 1 ? h[1] : "";
  const std::string pa = value(p, "cxx11abi"), ha = value(h, "cxx11abi");
  if (pl != hl) {
    fixes.push_back("standard library " + pl + " -> " + hl + (hl == "libstdc++" ? " (no -stdlib=libc++)" : ""));
  } else if (pa != ha) fixes.push_back("_GLIBCXX_USE_CXX11_ABI " + pa + " -> " + ha + " (define _GLIBCXX_USE_CXX11_ABI=" + ha + ")");
  const std::string ps = value(p, "sdk-abi"), hs = value(h, "sdk-abi");
  if (ps != hs) fixes.push_back("SDK ABI " + ps + " -> " + hs + " (rebuild against this SDK)");
  if (fixes.empty()) return "build the plugin with the same compiler, standard library and C++ standard as the engine";
  return "rebuild with " + Join(fixes, "; ");
}

std::mutex& CommandLineMutex() {
  static std::mutex m;
  return m;
}
std::vector<std::string>& CommandLineList() {
  static auto* dirs = new std::vector<std::string>;
  return *dirs;
}
}  // namespace

void PluginRegistry::SetCommandLineDirs(const std::vector<std::string>& dirs) {
  std::lock_guard lock(CommandLineMutex());
  CommandLineList().clear();
  for (const auto& d : dirs) CommandLineList().push_back(fs::absolute(d).lexically_normal().string());
}

std::vector<std::string> PluginRegistry::CommandLineDirs() {
  std::lock_guard lock(CommandLineMutex());
  return CommandLineList();
}

std::vector<SearchDir> PluginRegistry::DefaultSearchDirs(const std::vector<std::string>& config_paths) {
  std::vector<SearchDir> dirs;
  for (const auto& p : CommandLineDirs()) dirs.push_back({p, "--plugin-path"});
  for (const auto& p : config_paths) dirs.push_back({p, "engine.plugin_paths"});
  if (const char* env = std::getenv("DEMOGEN_PLUGIN_PATH")) {
    std::stringstream s(env);
    for (std::string p; std::getline(s, p, ':');) {
      if (!p.empty()) dirs.push_back({fs::absolute(p).lexically_normal().string(), "DEMOGEN_PLUGIN_PATH"});
    }
  }
  std::string install = InstallPluginDir();
  if (!install.empty()) dirs.push_back({install, "install directory"});
  return dirs;
}

void PluginRegistry::Reject(const std::string& path, const std::string& plugin, const std::string& reason,
                            const std::string& fix) {
  rejections_.push_back({path, plugin, reason, fix});
}

Expected<std::vector<const PluginInfo*>> PluginRegistry::LoadLibrary(const std::string& path,
                                                                     const std::string& origin) {
  std::lock_guard lock(mutex_);
  const std::string canonical = Canonical(path);
  std::vector<const PluginInfo*> added;
  if (std::find(loaded_paths_.begin(), loaded_paths_.end(), canonical) != loaded_paths_.end()) {
    for (const auto& p : plugins_) {
      if (p->library_path == canonical) added.push_back(p.get());
    }
    return added;
  }
  auto fail = [&](StatusCode code, const std::string& reason, const std::string& fix,
                  std::vector<std::pair<std::string, std::string>> extra = {}) -> Status {
    Reject(canonical, "", reason, fix);
    std::vector<std::pair<std::string, std::string>> lines = {{"Library", canonical}};
    lines.insert(lines.end(), extra.begin(), extra.end());
    lines.emplace_back("Fix", fix);
    return PluginError(code, "library", reason, lines);
  };
  if (!fs::is_regular_file(canonical)) {
    return fail(StatusCode::kNotFound, "no such file", "check the path (it is taken relative to the config file)");
  }

  // recognise a plugin by its section symbol without running any of its code
  try {
    boost::dll::library_info info(fs::path(canonical), /*throw_if_not_native=*/true);
    auto symbols = info.symbols(DEMOGEN_PLUGIN_SECTION);
    if (std::find(symbols.begin(), symbols.end(), DEMOGEN_PLUGIN_ENTRY_SYMBOL) == symbols.end()) {
      return fail(StatusCode::kFailedPrecondition,
                  "not a DemoGen plugin: no " DEMOGEN_PLUGIN_ENTRY_SYMBOL " symbol in section '" DEMOGEN_PLUGIN_SECTION "'",
                  "declare the library's plugins with DEMOGEN_PLUGIN(...) and DEMOGEN_PLUGIN_LIBRARY()");
    }
  } catch (const std::exception& e) {
    return fail(StatusCode::kFailedPrecondition, std::string("not a loadable shared library (") + e.what() + ")",
                "point at a .so built with demogen_add_plugin()");
  }

  // open it: RTLD_NOW reports missing symbols here, by name; NODELETE keeps it mapped forever
  auto lib = std::make_shared<LoadedLibrary>();
  lib->path = canonical;
  try {
    lib->handle.load(fs::path(canonical),
                     static_cast<boost::dll::load_mode::type>(RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE));
  } catch (const std::exception& e) {
    return fail(StatusCode::kUnavailable, "the library could not be opened",
                "install the libraries it links against, or rebuild it against this SDK",
                {{"Loader error", e.what()}});
  }
  loaded_paths_.push_back(canonical);
  std::vector<const PluginInfo*> out;
  Status s = CheckAndRegister(canonical, origin, lib, &out);
  if (!s.ok()) return s;
  return out;
}

Status PluginRegistry::CheckAndRegister(const std::string& path, const std::string& origin,
                                        std::shared_ptr<LoadedLibrary> lib,
                                        std::vector<const PluginInfo*>* added) {
  auto fail = [&](const std::string& reason, const std::string& fix,
                  std::vector<std::pair<std::string, std::string>> extra = {}) -> Status {
    Reject(path, "", reason, fix);
    std::vector<std::pair<std::string, std::string>> lines = {{"Library", path}};
    lines.insert(lines.end(), extra.begin(), extra.end());
    lines.emplace_back("Fix", fix);
    return PluginError(StatusCode::kFailedPrecondition, "library", reason, lines);
  };
  const void* entry_ptr = nullptr;
  try {
    entry_ptr = lib->handle.get<const void*>(DEMOGEN_PLUGIN_ENTRY_SYMBOL);
  } catch (const std::exception& e) {
    return fail(std::string("entry symbol not resolvable: ") + e.what(), "rebuild with DEMOGEN_PLUGIN_LIBRARY()");
  }
  auto entry = reinterpret_cast<DemogenPluginEntryFn>(const_cast<void*>(entry_ptr));
  const DemogenPluginLibrary* info = entry == nullptr ? nullptr : entry();
  if (info == nullptr) return fail("the entry function returned no library description", "rebuild with DEMOGEN_PLUGIN_LIBRARY()");

  // 1. the library struct must cover every field this host reads
  constexpr uint32_t kMinLibrarySize = offsetof(DemogenPluginLibrary, plugins) + sizeof(void*);
  if (info->struct_size < kMinLibrarySize) {
    return fail("library description too small (" + std::to_string(info->struct_size) + " bytes, need " +
                    std::to_string(kMinLibrarySize) + ")",
                "rebuild the plugin against this SDK");
  }
  const std::string host_abi = std::to_string(DEMOGEN_PLUGIN_ABI_MAJOR) + "." + std::to_string(DEMOGEN_PLUGIN_ABI_MINOR);
  const std::string plugin_abi = std::to_string(info->abi_major) + "." + std::to_string(info->abi_minor);
  // 2. ABI major must match
  if (info->abi_major != DEMOGEN_PLUGIN_ABI_MAJOR) {
    return fail("incompatible plugin ABI " + plugin_abi + " (host " + host_abi + ")",
                "rebuild the plugin against SDK " + HostSdkVersion(),
                {{"Plugin ABI", plugin_abi}, {"Host ABI", host_abi}});
  }
  // 3. ABI minor must not be newer
  if (info->abi_minor > DEMOGEN_PLUGIN_ABI_MINOR) {
    return fail("built for a newer plugin ABI " + plugin_abi + " (host " + host_abi + ")",
                "rebuild the plugin against SDK " + HostSdkVersion() + ", or upgrade the engine",
                {{"Plugin ABI", plugin_abi}, {"Host ABI", host_abi}});
  }
  // 4, 5. SDK: same major, minor not newer
  Version sdk;
  if (!ParseVersion(info->sdk_version, &sdk)) {
    return fail("unreadable SDK version", "rebuild the plugin against SDK " + HostSdkVersion());
  }
  if (sdk.major != DEMOGEN_SDK_VERSION_MAJOR) {
    return fail("built for SDK major version " + std::to_string(sdk.major),
                "rebuild the plugin against SDK " + HostSdkVersion(),
                {{"Plugin SDK", info->sdk_version}, {"Host SDK", HostSdkVersion()}});
  }
  if (sdk.minor > DEMOGEN_SDK_VERSION_MINOR) {
    return fail("built for a newer SDK",
                "rebuild the plugin against SDK " + HostSdkVersion() + ", or upgrade the engine",
                {{"Plugin SDK", std::string(info->sdk_version) + "   Host SDK: " + HostSdkVersion() +
                                    "   (plugin minor must be <= host)"}});
  }
  // 6. toolchain fingerprint
  if (info->toolchain == nullptr || HostToolchain() != info->toolchain) {
    return fail("built with an incompatible toolchain", ToolchainFix(info->toolchain ? info->toolchain : "", HostToolchain()),
                {{"Plugin toolchain", info->toolchain ? info->toolchain : "(none)"}, {"Host toolchain", HostToolchain()}});
  }

  // per descriptor
  constexpr uint32_t kMinDescriptorSize = offsetof(DemogenPluginDescriptor, destroy) + sizeof(void*);
  for (uint32_t i = 0; i < info->num_plugins; ++i) {
    const DemogenPluginDescriptor* d = info->plugins == nullptr ? nullptr : info->plugins[i];
    std::string label = (d && d->struct_size >= kMinDescriptorSize && d->name) ? d->name : "#" + std::to_string(i);
    auto reject = [&](const std::string& reason, const std::string& fix) {
      Reject(path, label, reason, fix);
      warnings_.push_back("plugin '" + label + "' in " + path + " rejected: " + reason);
    };
    if (d == nullptr || d->struct_size < kMinDescriptorSize) {
      reject("descriptor missing or too small", "rebuild the plugin against this SDK");
      continue;
    }
    const KindInfo* kind = nullptr;
    for (const auto& k : KnownKinds()) {
      if (d->kind != nullptr && k.kind == d->kind) kind = &k;
    }
    if (kind == nullptr) {
      std::vector<std::string> names;
      for (const auto& k : KnownKinds()) names.push_back(k.kind);
      reject(std::string("unknown kind '") + (d->kind ? d->kind : "") + "'", "use one of " + Join(names));
      continue;
    }
    if (d->kind_api_version != kind->api_version) {
      reject("built against " + kind->kind + " interface version " + std::to_string(d->kind_api_version) +
                 ", host has " + std::to_string(kind->api_version),
             "rebuild the plugin against SDK " + HostSdkVersion());
      continue;
    }
    if (!ValidName(d->name)) {
      reject("invalid plugin name (use [a-z0-9._-], at most 64 characters)", "rename the plugin");
      continue;
    }
    Version pv;
    if (!ParseVersion(d->version, &pv)) {
      reject(std::string("invalid plugin version '") + (d->version ? d->version : "") + "' (use MAJOR.MINOR.PATCH)",
             "fix the version string in DEMOGEN_PLUGIN");
      continue;
    }
    if (d->create == nullptr || d->destroy == nullptr) {
      reject("descriptor lacks create or destroy", "declare the plugin with DEMOGEN_PLUGIN");
      continue;
    }
    if ((d->flags & ~uint64_t{DEMOGEN_PLUGIN_KNOWN_FLAGS}) != 0) {
      reject("unknown flag bits", "use only DEMOGEN_PLUGIN_FLAG_* values");
      continue;
    }
    auto schema = Schema::Parse(d->config_schema ? d->config_schema : "", std::string(d->name) + " config schema");
    if (!schema.ok()) {
      reject(schema.status().message(), "fix the plugin's config struct");
      continue;
    }
    // duplicates: the first registered (higher precedence) wins
    auto same = std::find_if(plugins_.begin(), plugins_.end(), [&](const auto& p) { return p->name == d->name; });
    if (same != plugins_.end()) {
      warnings_.push_back("duplicate plugin name '" + std::string(d->name) + "': using " + (*same)->library_path +
                          " (" + (*same)->origin + "), ignoring " + path + " (" + origin + ")");
      Reject(path, d->name, "duplicate name; " + (*same)->library_path + " is used", "rename one of the plugins");
      continue;
    }
    auto p = std::make_unique<PluginInfo>();
    p->name = d->name;
    p->kind = d->kind;
    p->version = d->version;
    p->description = d->description ? d->description : "";
    p->schema_text = d->config_schema ? d->config_schema : "";
    p->flags = d->flags;
    p->kind_api_version = d->kind_api_version;
    p->library_path = path;
    p->sdk_version = info->sdk_version;
    p->toolchain = info->toolchain;
    p->origin = origin;
    p->schema = std::move(*schema);
    p->descriptor = d;
    p->library = lib;
    added->push_back(p.get());
    plugins_.push_back(std::move(p));
  }
  return OkStatus();
}

void PluginRegistry::LoadAll() {
  std::lock_guard lock(mutex_);
  if (loaded_all_) return;
  for (const auto& dir : dirs_) {
    std::error_code ec;
    if (!fs::is_directory(dir.path, ec)) continue;
    std::vector<std::string> here;
    for (const auto& e : fs::directory_iterator(dir.path, ec)) {
      if (e.path().extension() == ".so" && e.is_regular_file(ec)) here.push_back(e.path().string());
    }
    std::sort(here.begin(), here.end());
    for (const auto& file : here) {
      // peek first so that non-plugin libraries in the folder are skipped quietly
      bool is_plugin = false;
      try {
        boost::dll::library_info info(fs::path(file), true);
        auto symbols = info.symbols(DEMOGEN_PLUGIN_SECTION);
        is_plugin = std::find(symbols.begin(), symbols.end(), DEMOGEN_PLUGIN_ENTRY_SYMBOL) != symbols.end();
      } catch (const std::exception&) {
      }
      if (is_plugin) (void)LoadLibrary(file, dir.origin + " " + dir.path);
    }
  }
  loaded_all_ = true;
}

Expected<const PluginInfo*> PluginRegistry::Find(const std::string& kind, const std::string& name,
                                                 const std::string& library) {
  std::lock_guard lock(mutex_);
  auto lookup = [&]() -> const PluginInfo* {
    for (const auto& p : plugins_) {
      if (p->name == name && (library.empty() || p->library_path == Canonical(library))) return p.get();
    }
    return nullptr;
  };
  auto wrong_kind = [&](const PluginInfo* p) {
    return PluginError(StatusCode::kInvalidArgument, kind, "plugin '" + name + "' is a " + p->kind,
                       {{"Requested plugin", name}, {"Resolved library", p->library_path},
                        {"Fix", "choose a plugin of kind " + kind + " (demogen plugins list)"}});
  };
  if (!library.empty()) {
    auto loaded = LoadLibrary(library, "explicit library");
    if (!loaded.ok()) return loaded.status();
    if (const PluginInfo* p = lookup()) return p->kind == kind ? Expected<const PluginInfo*>(p) : wrong_kind(p);
    std::vector<std::string> names;
    for (const PluginInfo* p : *loaded) names.push_back(p->name + " (" + p->kind + ")");
    return PluginError(StatusCode::kNotFound, kind, "library has no plugin named '" + name + "'",
                       {{"Requested plugin", name}, {"Resolved library", Canonical(library)},
                        {"Plugins in it", names.empty() ? "(none)" : Join(names)}});
  }
  if (const PluginInfo* p = lookup()) return p->kind == kind ? Expected<const PluginInfo*>(p) : wrong_kind(p);
  // fast path: a library named after the plugin
  for (const auto& dir : dirs_) {
    for (const std::string& file : {"lib" + name + ".so", name + ".so"}) {
      fs::path candidate = fs::path(dir.path) / file;
      std::error_code ec;
      if (fs::is_regular_file(candidate, ec)) (void)LoadLibrary(candidate.string(), dir.origin + " " + dir.path);
      if (const PluginInfo* p = lookup()) return p->kind == kind ? Expected<const PluginInfo*>(p) : wrong_kind(p);
    }
  }
  LoadAll();
  if (const PluginInfo* p = lookup()) return p->kind == kind ? Expected<const PluginInfo*>(p) : wrong_kind(p);

  // not found: say where we looked, what was refused, and what exists
  std::vector<std::pair<std::string, std::string>> lines = {{"Requested plugin", name}};
  if (dirs_.empty()) lines.emplace_back("Searched", "(no search directories)");
  for (const auto& dir : dirs_) {
    std::error_code ec;
    lines.emplace_back("Searched", dir.path + "  [" + dir.origin + "]" + (fs::is_directory(dir.path, ec) ? "" : " (missing)"));
  }
  for (const auto& r : rejections_) {
    lines.emplace_back("Rejected", r.library_path + (r.plugin.empty() ? "" : " [" + r.plugin + "]") + ": " + r.reason);
  }
  std::vector<std::string> same_kind, all;
  for (const auto& p : plugins_) {
    all.push_back(p->name);
    if (p->kind == kind) same_kind.push_back(p->name);
  }
  lines.emplace_back("Available " + kind, same_kind.empty() ? "(none)" : Join(same_kind));
  auto close = ClosestMatches(name, all, 3);
  if (!close.empty()) lines.emplace_back("Did you mean", Join(close));
  // a library that holds the plugin (or is named after it) was found and refused: its fix, not
  // advice to add a directory that was searched
  const Rejection* found = nullptr;
  for (const auto& r : rejections_) {
    const std::string file = fs::path(r.library_path).filename().string();
    if (r.plugin == name || file == "lib" + name + ".so" || file == name + ".so") found = &r;
  }
  if (found != nullptr) {
    lines.emplace_back("Fix", found->library_path + " was found and refused: " +
                                  (found->fix.empty() ? "rebuild it against this SDK" : found->fix));
  } else {
    lines.emplace_back("Fix", "add the plugin's directory with --plugin-path DIR, engine.plugin_paths or "
                              "DEMOGEN_PLUGIN_PATH, or set " + kind + ".library to its .so");
  }
  return PluginError(StatusCode::kNotFound, kind, "no plugin named '" + name + "'", lines);
}

std::vector<const PluginInfo*> PluginRegistry::List(const std::string& kind) const {
  std::lock_guard lock(mutex_);
  std::vector<const PluginInfo*> out;
  for (const auto& p : plugins_) {
    if (kind.empty() || p->kind == kind) out.push_back(p.get());
  }
  std::sort(out.begin(), out.end(), [](const PluginInfo* a, const PluginInfo* b) {
    return std::tie(a->kind, a->name) < std::tie(b->kind, b->name);
  });
  return out;
}

Expected<std::shared_ptr<void>> PluginRegistry::CreateRaw(const PluginInfo& plugin, const Config& config,
                                                          HostContext& host) const {
  DemogenStatusOut status{};
  void* object = plugin.descriptor->create(&host, &config, &status);
  if (object == nullptr) {
    status.message[sizeof status.message - 1] = '\0';
    StatusCode code = static_cast<StatusCode>(status.code);
    std::string message = status.message;
    if (code == StatusCode::kOk) code = StatusCode::kInternal;
    if (message.empty()) message = "create returned no object and no message";
    return Status(code, "plugin '" + plugin.name + "' (" + plugin.library_path + ") failed to create: " + message);
  }
  auto destroy = plugin.descriptor->destroy;
  std::shared_ptr<LoadedLibrary> keep = plugin.library;
  return std::shared_ptr<void>(object, [destroy, keep](void* p) { destroy(p); });
}

}  // namespace demogen::core
