// demogen: the command-line front end. It parses arguments and calls core; nothing else.
//
// Exit codes: 0 success, 2 bad usage or configuration, 1 failure while running.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "demogen/core/config_file.h"
#include "demogen/core/job.h"
#include "demogen/core/jobs/builtin.h"
#include "demogen/core/jobs/generate.h"
#include "demogen/core/jobs/sweep.h"
#include "demogen/core/logging.h"
#include "demogen/core/paths.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/run_config.h"
#include "demogen/core/text.h"

namespace fs = std::filesystem;
using demogen::Status;
namespace core = demogen::core;

namespace {

constexpr const char* kPluginPathHelp =
    "A directory to search for plugins before engine.plugin_paths and DEMOGEN_PLUGIN_PATH (repeatable)";

constexpr int kOk = 0;
constexpr int kRuntimeError = 1;
constexpr int kUsageError = 2;

int Fail(const Status& s, int code) {
  std::cerr << "error: " << s.message() << "\n";
  return code;
}

// exit code for a Status from config loading/validation: input problems are usage errors
int ConfigExit(const Status& s) {
  using demogen::StatusCode;
  bool usage = s.code() == StatusCode::kInvalidArgument || s.code() == StatusCode::kNotFound ||
               s.code() == StatusCode::kFailedPrecondition;
  return Fail(s, usage ? kUsageError : kRuntimeError);
}

// a registry searching the --plugin-path directories, DEMOGEN_PLUGIN_PATH and the install directory
std::unique_ptr<core::PluginRegistry> MakeRegistry(const std::vector<std::string>& extra_paths) {
  core::PluginRegistry::SetCommandLineDirs(extra_paths);
  auto registry = std::make_unique<core::PluginRegistry>();
  registry->SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({}));
  return registry;
}

std::string FlagsText(uint64_t flags) {
  std::vector<std::string> names;
  if (flags & DEMOGEN_PLUGIN_FLAG_DETERMINISTIC) names.emplace_back("deterministic");
  if (flags & DEMOGEN_PLUGIN_FLAG_THREAD_SAFE) names.emplace_back("thread-safe");
  if (flags & DEMOGEN_PLUGIN_FLAG_NEEDS_GPU) names.emplace_back("needs-gpu");
  if (flags & DEMOGEN_PLUGIN_FLAG_ORACLE) names.emplace_back("oracle");
  if (flags & DEMOGEN_PLUGIN_FLAG_STATE_POLICY) names.emplace_back("state-policy");
  if (flags & DEMOGEN_PLUGIN_FLAG_LABELS_STATE) names.emplace_back("labels-state");
  return names.empty() ? "-" : core::Join(names, ",");
}

int PluginsList(const std::vector<std::string>& paths, bool json) {
  auto registry = MakeRegistry(paths);
  registry->LoadAll();
  auto plugins = registry->List();
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto* p : plugins) {
      out.push_back({{"name", p->name}, {"kind", p->kind}, {"version", p->version}, {"library", p->library_path},
                     {"description", p->description}, {"flags", FlagsText(p->flags)}});
    }
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("%-22s %-18s %-9s %s\n", "NAME", "KIND", "VERSION", "LIBRARY");
    for (const auto* p : plugins) {
      std::printf("%-22s %-18s %-9s %s\n", p->name.c_str(), p->kind.c_str(), p->version.c_str(), p->library_path.c_str());
    }
    if (plugins.empty()) {
      std::printf("(no plugins found)\nsearched:\n");
      for (const auto& d : registry->search_dirs()) std::printf("  %s  [%s]\n", d.path.c_str(), d.origin.c_str());
    }
  }
  for (const auto& w : registry->warnings()) std::cerr << "warning: " << w << "\n";
  // a library refused is part of the listing (on stdout), so a missing plugin is not a mystery
  for (const auto& r : registry->rejections()) {
    if (!r.plugin.empty()) continue;
    if (json) {
      std::cerr << "rejected: " << r.library_path << ": " << r.reason << "\n";
    } else {
      std::printf("rejected: %s: %s\n", r.library_path.c_str(), r.reason.c_str());
    }
  }
  return kOk;
}

void PrintInfo(const core::PluginInfo& p) {
  std::cout << "name         : " << p.name << "\n"
            << "kind         : " << p.kind << " (interface version " << p.kind_api_version << ")\n"
            << "version      : " << p.version << "\n"
            << "description  : " << p.description << "\n"
            << "flags        : " << FlagsText(p.flags) << "\n"
            << "library      : " << p.library_path << "\n"
            << "found via    : " << p.origin << "\n"
            << "SDK version  : " << p.sdk_version << "\n"
            << "toolchain    : " << p.toolchain << "\n"
            << "config keys  :\n"
            << (p.schema.empty() ? std::string("  (none)\n") : p.schema.Describe());
}

// the plugin named `name` in the search path, or the report a run gives: where it looked, what
// it refused, what exists
demogen::Expected<const core::PluginInfo*> FindPluginByName(core::PluginRegistry& registry, const std::string& name) {
  registry.LoadAll();
  std::vector<std::string> names;
  for (const auto* p : registry.List()) {
    if (p->name == name) return p;
    names.push_back(p->name);
  }
  std::string report = "no plugin named '" + name + "'" + core::DidYouMean(name, names) +
                       "; found: " + (names.empty() ? "(none)" : core::Join(names));
  for (const auto& d : registry.search_dirs()) report += "\n- Searched : " + d.path + "  [" + d.origin + "]";
  for (const auto& r : registry.rejections()) {
    report += "\n- Rejected : " + r.library_path + (r.plugin.empty() ? "" : " [" + r.plugin + "]") + ": " + r.reason;
  }
  return demogen::NotFoundError(report);
}

int PluginsInfo(const std::string& name, const std::vector<std::string>& paths, bool schema_only) {
  auto registry = MakeRegistry(paths);
  auto found = FindPluginByName(*registry, name);
  if (!found.ok()) return Fail(found.status(), kUsageError);
  if (schema_only) std::cout << (*found)->schema_text;
  else PrintInfo(**found);
  return kOk;
}

// `target` is a library path, or a plugin's name looked up in the search path
int PluginsCheck(const std::string& target, std::string plugin, const std::string& config, const std::vector<std::string>& paths) {
  std::string library = target;
  std::error_code ec;
  if (!fs::is_regular_file(target, ec)) {
    auto registry = MakeRegistry(paths);
    auto found = FindPluginByName(*registry, target);
    if (!found.ok()) {
      return Fail(demogen::NotFoundError("'" + target + "' is neither a library file nor a plugin's name: " +
                                         found.status().message()),
                  kUsageError);
    }
    library = (*found)->library_path;
    if (plugin.empty()) plugin = target;
  }
  std::string checker = (fs::path(core::ExecutableDir()) / "demogen-plugin-check").string();
  if (!fs::exists(checker)) {
    return Fail(demogen::NotFoundError("the conformance runner '" + checker +
                                       "' is missing; build the target demogen-plugin-check"),
                kRuntimeError);
  }
  std::vector<std::string> args = {checker, "--library", library};
  if (!plugin.empty()) args.insert(args.end(), {"--plugin", plugin});
  if (!config.empty()) args.insert(args.end(), {"--config", config});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  execv(checker.c_str(), argv.data());
  return Fail(demogen::UnavailableError("cannot run '" + checker + "': " + std::strerror(errno)), kRuntimeError);
}

// `demogen plugins new KIND NAME [DIR]`: a copy of KIND's template, renamed to NAME
int PluginsNew(const std::string& kind, const std::string& name, std::string dir) {
  static const std::regex valid_name("^[a-z0-9][a-z0-9._-]*$");
  if (!std::regex_match(name, valid_name)) {
    return Fail(demogen::InvalidArgumentError("plugin name '" + name +
                                              "': use lower-case letters, digits, '.', '-' and '_', e.g. lab.my-policy"),
                kUsageError);
  }
  const fs::path templates = core::TemplatesDir();
  std::vector<std::string> kinds;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(templates, ec)) {
    if (entry.is_directory()) kinds.push_back(entry.path().filename().string());
  }
  std::sort(kinds.begin(), kinds.end());
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
    return Fail(demogen::NotFoundError("no template for '" + kind + "' in " + templates.string() + "; templates: " +
                                       (kinds.empty() ? std::string("(none)") : core::Join(kinds))),
                kUsageError);
  }
  if (dir.empty()) dir = name;
  if (fs::exists(dir, ec)) {
    return Fail(demogen::FailedPreconditionError("'" + dir + "' exists; give a new folder (nothing was written)"),
                kUsageError);
  }
  const fs::path source = templates / kind;
  // the template's names, and what they become
  std::string target = name, project = name;
  for (char& c : target) c = c == '.' || c == '_' ? '-' : c;
  for (char& c : project) c = c == '.' || c == '-' ? '_' : c;
  std::ifstream marker(source / "TEMPLATE");
  std::string plugin_token, target_token, project_token;
  marker >> plugin_token >> target_token >> project_token;
  if (plugin_token.empty() || target_token.empty() || project_token.empty()) {
    return Fail(demogen::DataLossError((source / "TEMPLATE").string() +
                                       " must name the template's plugin, target and project"),
                kRuntimeError);
  }
  auto rename = [&](std::string text) {
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {plugin_token, name}, {target_token, target}, {project_token, project}}) {
      for (size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size()) text.replace(at, from.size(), to);
    }
    return text;
  };
  fs::create_directories(dir, ec);
  if (ec) return Fail(demogen::UnavailableError("cannot create '" + dir + "': " + ec.message()), kRuntimeError);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(source)) {
    const fs::path relative = fs::relative(entry.path(), source);
    if (relative == "TEMPLATE") continue;
    const fs::path to = fs::path(dir) / relative;
    if (entry.is_directory()) {
      fs::create_directories(to, ec);
      continue;
    }
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream out(to, std::ios::binary);
    out << rename(text.str());
    if (!out) return Fail(demogen::UnavailableError("cannot write '" + to.string() + "'"), kRuntimeError);
    ++files;
  }
  std::cout << "created " << dir << " (" << files << " files): the " << kind << " template as plugin '" << name
            << "'\nnext:\n  cmake -S " << dir << " -B " << dir << "/build -DCMAKE_PREFIX_PATH=<demogen prefix>\n"
            << "  cmake --build " << dir << "/build && ctest --test-dir " << dir << "/build\n"
            << "  demogen plugins list --plugin-path " << dir << "/build\n";
  return kOk;
}

// loads FILE with --set overrides and resolves it (plugins found, every table validated)
// `labels[i]`, when given and not empty, is what the user typed for sets[i] (a verb's flag)
demogen::Expected<core::RunConfig> Resolve(const std::string& file, const std::vector<std::string>& sets,
                                           core::PluginRegistry* registry, bool for_run,
                                           const std::vector<std::string>& labels = {}) {
  auto doc = core::LoadConfigFile(file);
  if (!doc.ok()) return doc.status();
  // a verb's flag that swaps a plugin (--generator X) leaves the base config's settings of the
  // plugin it replaces ([<kind>.config]) behind: they are another plugin's keys
  for (size_t i = 0; i < sets.size() && i < labels.size(); ++i) {
    if (labels[i].rfind("--", 0) != 0) continue;
    const size_t dot = sets[i].find(".plugin=");
    if (dot == std::string::npos || sets[i].find('.') != dot) continue;
    const std::string kind = sets[i].substr(0, dot);
    std::string plugin = sets[i].substr(dot + 8);
    if (plugin.size() >= 2 && plugin.front() == '"' && plugin.back() == '"') plugin = plugin.substr(1, plugin.size() - 2);
    toml::table* section = doc->table.get_as<toml::table>(kind);
    if (section == nullptr || (*section)["plugin"].value_or(std::string()) == plugin) continue;
    if (!section->contains("plugin")) continue;
    // the replaced plugin's settings, library and version requirement are not the new one's
    std::vector<std::string> dropped;
    for (const char* key : {"config", "library", "version"}) {
      if (section->contains(key)) {
        dropped.push_back(key == std::string("config") ? "[" + kind + ".config]" : kind + "." + key);
        section->erase(key);
      }
    }
    if (!dropped.empty()) {
      std::cerr << "note: " << labels[i] << ": the base config's " << core::Join(dropped) << " (for "
                << (*section)["plugin"].value_or(std::string("?")) << ") is not applied\n";
    }
  }
  for (size_t i = 0; i < sets.size(); ++i) {
    Status applied = i < labels.size() && !labels[i].empty() ? core::ApplyOverride(&*doc, sets[i], labels[i])
                                                             : core::ApplyOverride(&*doc, sets[i]);
    if (!applied.ok()) return applied;
  }
  return core::ResolveRunConfigForJob(std::move(*doc), registry, for_run);
}

int ConfigCheck(const std::string& file, const std::vector<std::string>& sets) {
  core::PluginRegistry registry;
  auto run = Resolve(file, sets, &registry, /*for_run=*/false);
  if (!run.ok()) return ConfigExit(run.status());
  std::cout << "ok: " << file << "\n";
  for (const auto& [section, p] : run->plugins) {
    std::cout << "  [" << section << "] " << p.info->name << " " << p.info->version << "  (" << p.info->library_path << ")\n";
  }
  std::cout << "  config hash " << run->Hash() << "\n";
  return kOk;
}

int Run(const std::string& file, const std::vector<std::string>& sets, const std::string& out,
        const std::vector<std::string>& labels = {}) {
  core::PluginRegistry registry;
  auto run = Resolve(file, sets, &registry, /*for_run=*/true, labels);
  if (!run.ok()) return ConfigExit(run.status());
  core::InitLogging(run->log_level);
  Status s = core::RunJob(*run, registry, out);
  core::FlushLogs();
  if (!s.ok()) return Fail(s, s.code() == demogen::StatusCode::kInvalidArgument ? kUsageError : kRuntimeError);
  return kOk;
}

// `text` as a TOML basic string: "open the \"red\" door"
std::string TomlString(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

// "a,b" -> ["a", "b"]
std::string TomlArray(const std::string& comma_list) {
  std::string array = "[";
  std::stringstream items(comma_list);
  bool first = true;
  for (std::string item; std::getline(items, item, ',');) {
    array += (first ? "\"" : ", \"") + item + "\"";
    first = false;
  }
  return array + "]";
}

// the flags of a job verb, kept alive while CLI11 parses into them
struct VerbState {
  const core::Job* job = nullptr;
  std::string base_config;
  std::vector<std::string> values;  // one per job flag
  std::vector<std::string> sets;
  std::string out;
  std::vector<std::string> plugin_paths;
};

int RunVerb(const VerbState& v) {
  std::string file = v.base_config.empty() ? (fs::path(core::ConfigsDir()) / v.job->default_config).string()
                                           : v.base_config;
  std::vector<std::string> sets = {"run.job=\"" + v.job->name + "\""};
  std::vector<std::string> labels = {"demogen " + v.job->name};
  for (size_t i = 0; i < v.job->flags.size(); ++i) {
    const core::JobFlag& f = v.job->flags[i];
    if (v.values[i].empty()) continue;
    std::string value = v.values[i];
    if (f.positional) {
      value = TomlString(value);
    } else if (f.list) {
      value = TomlArray(value);
    }
    sets.push_back(f.key + "=" + value);
    // messages about this key name the flag the user typed, not the override it became
    labels.push_back(f.positional ? "\"" + v.values[i] + "\"" : f.toggle ? "--" + f.name : "--" + f.name + " " + v.values[i]);
  }
  sets.insert(sets.end(), v.sets.begin(), v.sets.end());
  core::PluginRegistry::SetCommandLineDirs(v.plugin_paths);
  return Run(file, sets, v.out, labels);
}

void AddJobVerbs(CLI::App& app, std::vector<std::unique_ptr<VerbState>>* states, int* result) {
  for (const std::string& name : core::JobNames()) {
    const core::Job* job = *core::FindJob(name);
    if (job->default_config.empty()) continue;
    auto state = std::make_unique<VerbState>();
    state->job = job;
    state->values.resize(job->flags.size());
    auto* verb = app.add_subcommand(job->name, job->doc);
    for (size_t i = 0; i < job->flags.size(); ++i) {
      const core::JobFlag& f = job->flags[i];
      if (f.toggle) {
        std::string* value = &state->values[i];
        verb->add_flag_callback("--" + f.name, [value] { *value = "true"; }, f.help + "  (sets " + f.key + " = true)");
        continue;
      }
      verb->add_option(f.positional ? f.name : "--" + f.name, state->values[i], f.help + "  (sets " + f.key + ")");
    }
    verb->add_option("--config", state->base_config,
                     "Start from this run config instead of configs/" + job->default_config);
    verb->add_option("--set", state->sets, "Override a value: dotted.key=value (repeatable)");
    verb->add_option("--out", state->out, "Run directory to use instead of runs/<name>-<time>");
    verb->add_option("--plugin-path", state->plugin_paths, kPluginPathHelp);
    VerbState* raw = state.get();
    verb->callback([raw, result] { *result = RunVerb(*raw); });
    states->push_back(std::move(state));
  }
}

// the arguments of `demogen expand` and `demogen plan`
struct SentenceArgs {
  std::string sentence;
  std::string expander;
  std::string examples;  // "a,b"
  uint64_t seed = 0;
  bool json = false;
  std::string base_config;
  std::vector<std::string> sets;
  std::vector<std::string> plugin_paths;
};

// expands (and with `plan`, plans) a sentence with the generate job's config; no run directory
int ExpandOrPlan(const SentenceArgs& a, bool plan) {
  std::string file = a.base_config.empty() ? (fs::path(core::ConfigsDir()) / "generate.toml").string() : a.base_config;
  std::vector<std::string> sets = {"run.job=\"generate\""};
  std::vector<std::string> labels = {plan ? "demogen plan" : "demogen expand"};
  if (!a.expander.empty()) {
    sets.push_back("prompt_expander.plugin=" + TomlString(a.expander));
    labels.push_back("--expander " + a.expander);
  }
  if (!a.examples.empty()) {
    sets.push_back("generate.examples=" + TomlArray(a.examples));
    labels.push_back("--examples " + a.examples);
  }
  sets.insert(sets.end(), a.sets.begin(), a.sets.end());
  core::PluginRegistry::SetCommandLineDirs(a.plugin_paths);
  core::PluginRegistry registry;
  auto run = Resolve(file, sets, &registry, /*for_run=*/true, labels);
  if (!run.ok()) return ConfigExit(run.status());
  core::InitLogging(run->log_level);
  auto exit_code = [](const Status& s) {
    return s.code() == demogen::StatusCode::kInvalidArgument ? kUsageError : kRuntimeError;
  };
  std::string out;
  if (plan) {
    auto preview = core::PlanSentence(*run, registry, a.sentence, a.seed);
    core::FlushLogs();
    if (!preview.ok()) return Fail(preview.status(), exit_code(preview.status()));
    out = a.json ? core::PlanPreviewJson(*preview) + "\n" : core::PlanPreviewText(*preview);
  } else {
    auto expansion = core::ExpandSentence(*run, registry, a.sentence);
    core::FlushLogs();
    if (!expansion.ok()) return Fail(expansion.status(), exit_code(expansion.status()));
    out = a.json ? core::ExpansionJson(*expansion) + "\n" : core::ExpansionText(*expansion);
  }
  std::fputs(out.c_str(), stdout);
  return kOk;
}

void AddSentenceVerbs(CLI::App& app, SentenceArgs* args, int* result) {
  auto common = [args](CLI::App* verb) {
    verb->add_option("sentence", args->sentence, "The task sentence, e.g. \"open the door\"")->required();
    verb->add_option("--expander", args->expander, "Prompt expander plugin (sets prompt_expander.plugin)");
    verb->add_flag("--json", args->json, "Print JSON");
    verb->add_option("--config", args->base_config, "Start from this run config instead of configs/generate.toml");
    verb->add_option("--set", args->sets, "Override a value: dotted.key=value (repeatable)");
    verb->add_option("--plugin-path", args->plugin_paths, kPluginPathHelp);
  };
  auto* expand = app.add_subcommand("expand", "Expand a task sentence: emphasised text, objects, actions, context, task");
  common(expand);
  expand->callback([args, result] { *result = ExpandOrPlan(*args, /*plan=*/false); });
  auto* plan = app.add_subcommand("plan", "Plan the motion for a task sentence in one seeded scene of the matched task");
  common(plan);
  plan->add_option("--examples", args->examples,
                   "Few-shot examples: other-fold (default), own-fold, or comma-separated task/set names "
                   "(sets generate.examples)");
  plan->add_option("--seed", args->seed, "Episode seed of the scene (demo i of generate uses generate.first_seed + i + engine.seed)");
  plan->callback([args, result] { *result = ExpandOrPlan(*args, /*plan=*/true); });
}

}  // namespace

int main(int argc, char** argv) {
  core::RegisterBuiltinJobs();
  core::InitLogging("info");

  CLI::App app{"demogen: teach a robot a novel skill from one sentence"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("demogen ") + core::HostSdkVersion());
  int result = kOk;

  // plugins
  auto* plugins = app.add_subcommand("plugins", "List, describe and check plugins");
  plugins->require_subcommand(1);
  std::vector<std::string> plugin_paths;
  bool json = false;
  auto* list = plugins->add_subcommand("list", "List the plugins found (name, kind, version, library)");
  list->add_option("--plugin-path", plugin_paths, "Extra directories to search (before DEMOGEN_PLUGIN_PATH)");
  list->add_flag("--json", json, "Print JSON");
  list->callback([&] { result = PluginsList(plugin_paths, json); });

  std::string info_name;
  bool schema_only = false;
  auto* info = plugins->add_subcommand("info", "Show a plugin's descriptor and config schema");
  info->add_option("name", info_name, "Plugin name")->required();
  info->add_option("--plugin-path", plugin_paths, "Extra directories to search");
  info->add_flag("--schema", schema_only, "Print only the config schema (TOML)");
  info->callback([&] { result = PluginsInfo(info_name, plugin_paths, schema_only); });

  std::string check_lib, check_plugin, check_config;
  auto* check = plugins->add_subcommand("check", "Run the conformance kit on a plugin library, or on a plugin by name");
  check->add_option("library", check_lib, "Path of the plugin's .so, or a plugin's name (searched as `plugins list` searches)")
      ->required();
  check->add_option("--plugin", check_plugin, "Only this plugin of the library");
  check->add_option("--config", check_config, "TOML file with a [<plugin name>] table of test settings");
  check->add_option("--plugin-path", plugin_paths, "Extra directories to search for a plugin named by name");
  check->callback([&] { result = PluginsCheck(check_lib, check_plugin, check_config, plugin_paths); });

  std::string new_kind, new_name, new_dir;
  auto* create = plugins->add_subcommand("new", "Start a plugin project from a kind's template (sdk/templates/<kind>)");
  create->add_option("kind", new_kind, "The kind whose template to copy, e.g. prompt-expander (an unknown one lists the templates)")
      ->required();
  create->add_option("name", new_name, "The new plugin's name, e.g. lab.my-expander")->required();
  create->add_option("dir", new_dir, "Folder to create (default: the name)");
  create->callback([&] { result = PluginsNew(new_kind, new_name, new_dir); });

  // config
  auto* config = app.add_subcommand("config", "Validate configurations");
  config->require_subcommand(1);
  std::string config_file;
  std::vector<std::string> sets;
  auto* ccheck = config->add_subcommand("check", "Validate a run config (and the plugins it names); runs nothing");
  ccheck->add_option("file", config_file, "Run config (TOML)")->required();
  ccheck->add_option("--set", sets, "Override a value: dotted.key=value (repeatable)");
  ccheck->add_option("--plugin-path", plugin_paths, kPluginPathHelp);
  ccheck->callback([&] {
    core::PluginRegistry::SetCommandLineDirs(plugin_paths);
    result = ConfigCheck(config_file, sets);
  });

  // run
  std::string out_dir;
  auto* run = app.add_subcommand("run", "Run the job a config describes, in a new run directory");
  run->add_option("file", config_file, "Run config (TOML)")->required();
  run->add_option("--set", sets, "Override a value: dotted.key=value (repeatable)");
  run->add_option("--out", out_dir, "Run directory to use instead of runs/<name>-<time>");
  run->add_option("--plugin-path", plugin_paths, kPluginPathHelp);
  run->callback([&] {
    core::PluginRegistry::SetCommandLineDirs(plugin_paths);
    result = Run(config_file, sets, out_dir);
  });

  // the paper's experiment: `demogen run FILE` with run.job = "experiment"
  auto* experiment = app.add_subcommand(
      "experiment", "Run the paper's experiment a config describes (configs/experiments/paper.toml): every split's "
                    "stages, cached under <runs_dir>/stages, and its tables");
  experiment->add_option("file", config_file, "Experiment config (TOML)")->required();
  experiment->add_option("--set", sets, "Override a value: dotted.key=value (repeatable)");
  experiment->add_option("--out", out_dir, "Run directory to use instead of runs/<name>-<time>");
  experiment->add_option("--plugin-path", plugin_paths, kPluginPathHelp);
  experiment->callback([&] {
    core::PluginRegistry::SetCommandLineDirs(plugin_paths);
    std::vector<std::string> all = {"run.job=\"experiment\""};
    all.insert(all.end(), sets.begin(), sets.end());
    result = Run(config_file, all, out_dir);
  });

  // a grid of experiments
  core::SweepOptions sweep_options;
  std::vector<std::string> axis_texts;
  auto* sweep = app.add_subcommand(
      "sweep", "Run a grid of experiments (--axis KEY=v1,v2 ..., --seeds N) with a local process pool or a Slurm "
               "job array, and write one comparison table");
  sweep->add_option("files", sweep_options.config_files,
                    "Experiment config(s) (TOML); several form an axis of their own, e.g. the paper's and an ablation's")
      ->required();
  sweep->add_option("--axis", axis_texts, "An axis of the grid: dotted.key=v1,v2,... (repeatable)");
  sweep->add_option("--seeds", sweep_options.seeds, "Seeds per point: engine.seed = 0 .. N-1 (default 1)");
  sweep->add_option("--launcher", sweep_options.launcher, "local (a process pool, the default) or slurm (sbatch job arrays)");
  sweep->add_option("--jobs", sweep_options.jobs, "Points running at once (default 1)");
  sweep->add_option("--sbatch-arg", sweep_options.sbatch_args, "An extra sbatch argument, e.g. --sbatch-arg=--partition=gpu (repeatable)")
      ->allow_extra_args(false);
  sweep->add_option("--set", sweep_options.sets, "Override a value in every point: dotted.key=value (repeatable)");
  sweep->add_option("--out", sweep_options.out, "Sweep folder to use instead of runs/sweep-<name>-<time>");
  sweep->add_option("--plugin-path", plugin_paths, kPluginPathHelp);
  sweep->callback([&] {
    core::PluginRegistry::SetCommandLineDirs(plugin_paths);
    for (const auto& text : axis_texts) {
      auto axis = core::ParseSweepAxis(text);
      if (!axis.ok()) {
        result = Fail(axis.status(), kUsageError);
        return;
      }
      sweep_options.axes.push_back(*axis);
    }
    Status s = core::RunSweep(sweep_options);
    core::FlushLogs();
    if (!s.ok()) result = ConfigExit(s);
  });

  // one verb per job, each a shortcut for a config
  std::vector<std::unique_ptr<VerbState>> verb_states;
  AddJobVerbs(app, &verb_states, &result);

  // previews of the generate job's first stages, without a run directory
  SentenceArgs sentence_args;
  AddSentenceVerbs(app, &sentence_args, &result);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? kOk : kUsageError;
  }
  return result;
}
