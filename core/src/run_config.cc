// Run configuration: the host's own schemas, plugin resolution and the resolved snapshot.
#include "demogen/core/run_config.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <mutex>
#include <regex>
#include <sstream>

#include "config_impl.h"
#include "demogen/core/text.h"

namespace demogen::core {
namespace fs = std::filesystem;
namespace {

constexpr const char* kEngineSchema = R"schema(
[plugin_paths]
type = "string[]"
doc = "extra directories searched for plugin libraries, relative to the file that sets them"
default = []

[seed]
type = "int"
doc = "base seed of everything random in the run"
default = 0
min = 0

[log_level]
type = "string"
doc = "terminal log level"
default = "info"
choices = ["trace", "debug", "info", "warn", "error", "off"]

[runs_dir]
type = "string"
doc = "where run directories are created, relative to the working directory"
default = "runs"
)schema";

constexpr const char* kPluginSectionSchema = R"schema(
[plugin]
type = "string"
doc = "name of the plugin (see `demogen plugins list`)"
required = true

[library]
type = "string"
doc = "explicit path of the plugin's .so, relative to the file that sets it"
default = ""

[version]
type = "string"
doc = "version requirement, e.g. \">=0.1, <1\""
default = ""

[config]
type = "table"
doc = "the plugin's own settings (see `demogen plugins info NAME`)"
default = {}
)schema";

constexpr const char* kRunSchema = R"schema(
[job]
type = "string"
doc = "what `demogen run` does"
default = "experts"
)schema";

struct SectionRegistry {
  std::mutex mutex;
  std::map<std::string, SectionSchema> sections;
};
SectionRegistry& Sections() {
  static auto* r = new SectionRegistry;
  return *r;
}

Schema MustParse(const char* text, const char* name) {
  auto s = Schema::Parse(text, name);
  return s.ok() ? std::move(*s) : Schema();
}

// The file a key was set in ("" for --set or unknown), from its "file:line:col" location.
std::string FileOf(const SourceMap& sources, const std::string& path) {
  std::string loc = sources.Get(path);
  if (loc.rfind("--set", 0) == 0) return "";
  static const std::regex re(R"(^(.*):\d+:\d+$)");
  std::smatch m;
  if (std::regex_match(loc, m, re)) return m[1];
  return loc;
}

std::string ResolvePath(const SourceMap& sources, const std::string& key, const std::string& value) {
  if (value.empty() || fs::path(value).is_absolute()) return value;
  std::string file = FileOf(sources, key);
  fs::path base = file.empty() ? fs::current_path() : fs::path(file).parent_path();
  return (base / value).lexically_normal().string();
}

}  // namespace

void RegisterSection(SectionSchema section) {
  auto& r = Sections();
  std::lock_guard lock(r.mutex);
  r.sections[section.name] = std::move(section);
}

std::vector<SectionSchema> RegisteredSections() {
  auto& r = Sections();
  std::lock_guard lock(r.mutex);
  std::vector<SectionSchema> out;
  for (const auto& [name, s] : r.sections) out.push_back(s);
  return out;
}

Expected<bool> VersionSatisfies(const std::string& version, const std::string& requirement) {
  auto parse = [](const std::string& v, std::array<int, 3>* out) {
    static const std::regex re(R"(^\s*(\d+)(?:\.(\d+))?(?:\.(\d+))?(?:[-+].*)?\s*$)");
    std::smatch m;
    if (!std::regex_match(v, m, re)) return false;
    for (int i = 0; i < 3; ++i) (*out)[i] = m[i + 1].matched ? std::stoi(m[i + 1]) : 0;
    return true;
  };
  std::array<int, 3> have{};
  if (!parse(version, &have)) return InvalidArgumentError("unreadable version '" + version + "'");
  std::stringstream parts(requirement);
  for (std::string part; std::getline(parts, part, ',');) {
    static const std::regex clause(R"(^\s*(>=|<=|==|=|>|<|\^|~)?\s*([0-9][0-9.]*)\s*$)");
    std::smatch m;
    if (part.find_first_not_of(" \t") == std::string::npos) continue;
    if (!std::regex_match(part, m, clause)) {
      return InvalidArgumentError("unreadable version requirement '" + requirement +
                                  "'; write e.g. \">=0.1, <1\"");
    }
    std::array<int, 3> want{};
    parse(m[2], &want);
    std::string op = m[1].matched ? std::string(m[1]) : "==";
    bool ok = op == ">=" ? have >= want
              : op == "<=" ? have <= want
              : op == ">"  ? have > want
              : op == "<"  ? have < want
              : op == "^"  ? have >= want && have[0] == want[0]
              : op == "~"  ? have >= want && have[0] == want[0] && have[1] == want[1]
                           : have == want;
    if (!ok) return false;
  }
  return true;
}

Expected<RunConfig> ResolveRunConfig(ConfigDocument doc, PluginRegistry* registry,
                                     const std::vector<std::string>& required_kinds) {
  std::vector<std::string> errors;
  toml::table& root = doc.table;
  const SourceMap& sources = doc.sources;
  auto where = [&](const std::string& p) {
    std::string loc = sources.Get(p);
    return loc.empty() ? std::string() : loc + ": ";
  };

  // top level: known sections only
  std::vector<std::string> known = {"name", "engine", "run", "provenance"};
  for (const auto& k : KnownKinds()) known.push_back(k.kind);
  for (const auto& s : RegisteredSections()) known.push_back(s.name);
  for (const auto& [key, node] : root) {
    std::string k(key.str());
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string hint = DidYouMean(k, known);
      errors.push_back(where(k) + k + ": unknown top-level key" +
                       (hint.empty() ? "; known: " + Join(known) : hint));
      continue;
    }
    if (k != "name" && !node.is_table()) {
      errors.push_back(where(k) + k + ": expected a table ([" + k + "])");
    }
    if (k == "name" && !node.is_string()) errors.push_back(where(k) + "name: expected a string");
  }
  if (!errors.empty()) return InvalidArgumentError(Join(errors, "\n"));
  // the engine's provenance table is informational (written into resolved configs)
  root.erase("provenance");

  auto validate = [&](const std::string& section, const Schema& schema) {
    if (!root.contains(section)) root.insert_or_assign(section, toml::table{});
    schema.Validate(root.get_as<toml::table>(section), section, sources, &errors);
  };
  static const Schema engine_schema = MustParse(kEngineSchema, "engine schema");
  static const Schema plugin_schema = MustParse(kPluginSectionSchema, "plugin section schema");
  static const Schema run_schema = MustParse(kRunSchema, "run schema");
  validate("engine", engine_schema);
  validate("run", run_schema);
  for (const auto& s : RegisteredSections()) {
    if (!root.contains(s.name)) continue;
    auto schema = Schema::Parse(s.schema_text, s.name + " schema");
    if (!schema.ok()) {
      errors.push_back(schema.status().message());
      continue;
    }
    validate(s.name, *schema);
  }
  for (const auto& k : KnownKinds()) {
    if (root.contains(k.kind)) validate(k.kind, plugin_schema);
  }
  for (const auto& k : required_kinds) {
    if (!root.contains(k)) {
      errors.push_back(where("") + k + ": missing section [" + k + "]; add [" + k + "] with plugin = \"...\" " +
                       "(see `demogen plugins list`)");
    }
  }
  // go on to the plugins even after errors, so that every problem is reported at once

  RunConfig run;
  run.name = root["name"].value_or(std::string("run"));
  const toml::table& engine = *root.get_as<toml::table>("engine");
  auto string_or = [](const toml::node& n, const std::string& fallback) { return n.value_or(fallback); };
  run.seed = engine["seed"].value_or(int64_t{0});
  run.log_level = engine["log_level"].value_or(std::string("info"));
  run.runs_dir = engine["runs_dir"].value_or(std::string("runs"));
  if (const toml::array* paths = engine.get_as<toml::array>("plugin_paths")) {
    for (const auto& p : *paths) {
      if (p.is_string()) run.plugin_paths.push_back(ResolvePath(sources, "engine.plugin_paths", string_or(p, "")));
    }
  }
  registry->SetSearchDirs(PluginRegistry::DefaultSearchDirs(run.plugin_paths));

  // each kind section: find the plugin, check its version, validate its config table
  for (const auto& k : KnownKinds()) {
    toml::table* section = root.get_as<toml::table>(k.kind);
    if (section == nullptr || !(*section)["plugin"].is_string()) continue;  // already reported
    std::string name = (*section)["plugin"].value_or(std::string());
    std::string library = ResolvePath(sources, k.kind + ".library", (*section)["library"].value_or(std::string()));
    if (!library.empty()) section->insert_or_assign("library", library);
    auto found = registry->Find(k.kind, name, library);
    if (!found.ok()) {
      errors.push_back(where(k.kind + ".plugin") + found.status().message());
      continue;
    }
    const PluginInfo* info = *found;
    std::string requirement = (*section)["version"].value_or(std::string());
    auto satisfied = VersionSatisfies(info->version, requirement);
    if (!satisfied.ok()) {
      errors.push_back(where(k.kind + ".version") + k.kind + ".version: " + satisfied.status().message());
      continue;
    }
    if (!*satisfied) {
      errors.push_back(where(k.kind + ".version") + k.kind + ".version: plugin '" + name + "' is version " +
                       info->version + ", which does not satisfy \"" + requirement + "\" (" + info->library_path + ")");
      continue;
    }
    toml::table* config = section->get_as<toml::table>("config");
    if (config == nullptr) continue;  // already reported: config must be a table
    size_t before = errors.size();
    info->schema.Validate(config, k.kind + ".config", sources, &errors);
    if (errors.size() != before) continue;
    run.plugins[k.kind] = ResolvedPlugin{k.kind, info, ConfigFromTable(*config)};
  }
  if (!errors.empty()) return InvalidArgumentError(Join(errors, "\n"));
  run.doc = std::move(doc);
  return run;
}

Expected<Config> RunConfig::Section(const std::string& name) const {
  const toml::table* t = doc.table.get_as<toml::table>(name);
  if (t == nullptr) return NotFoundError("the run config has no [" + name + "] section");
  return ConfigFromTable(*t);
}

std::string RunConfig::Hash() const { return Sha256Hex(CanonicalToml(doc.table)); }

std::string RunConfig::ResolvedToml() const {
  toml::table provenance;
  provenance.insert_or_assign("config_hash", Hash());
  provenance.insert_or_assign("config_file", doc.path);
  toml::array chain;
  for (const auto& f : doc.chain) chain.push_back(f);
  provenance.insert_or_assign("extends_chain", chain);
  toml::array overrides;
  for (const auto& o : doc.overrides) overrides.push_back(o);
  provenance.insert_or_assign("overrides", overrides);
  provenance.insert_or_assign("host_sdk_version", HostSdkVersion());
  provenance.insert_or_assign("host_toolchain", HostToolchain());
  toml::table plugins;
  for (const auto& [section, p] : this->plugins) {
    toml::table t;
    t.insert_or_assign("name", p.info->name);
    t.insert_or_assign("version", p.info->version);
    t.insert_or_assign("library", p.info->library_path);
    t.insert_or_assign("sdk_version", p.info->sdk_version);
    t.insert_or_assign("toolchain", p.info->toolchain);
    plugins.insert_or_assign(section, t);
  }
  provenance.insert_or_assign("plugins", plugins);
  std::ostringstream out;
  out << "# Resolved by demogen: every default filled in. Runnable as is; [provenance] is\n"
      << "# informational and ignored when the file is read back.\n";
  out << CanonicalToml(doc.table) << "\n";
  toml::table wrapper;
  wrapper.insert_or_assign("provenance", provenance);
  out << wrapper << "\n";
  return out.str();
}

}  // namespace demogen::core
