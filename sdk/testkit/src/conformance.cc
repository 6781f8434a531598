// The conformance kit's target registry and helpers.
#include "demogen/testkit/conformance.h"

#include <filesystem>
#include <regex>

#include "config_impl.h"
#include "demogen/core/config_file.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/schema.h"
#include "demogen/core/text.h"
#include "demogen/video_generator.h"
#include "demogen/simulator.h"
#include "demogen/prompt_expander.h"
#include "demogen/policy_learner.h"
#include "demogen/dynamics_labeler.h"

namespace demogen::testkit {

std::string PluginTarget::TestName() const {
  std::string name = info ? info->name : "none";
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

std::vector<PluginTarget>& Targets() {
  static auto* targets = new std::vector<PluginTarget>;
  return *targets;
}

std::vector<PluginTarget> TargetsOfKind(const std::string& kind) {
  std::vector<PluginTarget> out;
  for (const auto& t : Targets()) {
    if (t.info->kind == kind) out.push_back(t);
  }
  return out;
}

std::vector<std::string> HostValidationErrors(const core::PluginInfo& info, const std::string& table_toml) {
  std::vector<std::string> errors;
  auto doc = core::LoadConfigText(table_toml, "<conformance>");
  if (!doc.ok()) return {doc.status().message()};
  info.schema.Validate(&doc->table, info.name, doc->sources, &errors);
  return errors;
}

Status CreateDirectly(const PluginTarget& target, const std::string& table_toml) {
  auto config = Config::Parse(table_toml, "<conformance>");
  if (!config.ok()) return config.status();
  core::PluginHost host("plugin." + target.info->name, "", "");
  auto made = target.registry->CreateRaw(*target.info, *config, host);
  return made.status();
}

Status LoadTargets(const std::string& library, const std::string& plugin, const std::string& config_file) {
  static auto* registry = new core::PluginRegistry;  // lives for the process, like the host's
  auto loaded = registry->LoadLibrary(library);
  if (!loaded.ok()) return loaded.status();
  if (loaded->empty()) {
    std::string why;
    for (const auto& r : registry->rejections()) why += "\n  " + r.plugin + ": " + r.reason;
    return FailedPreconditionError("library '" + library + "' registered no plugins" + why);
  }
  toml::table settings;
  if (!config_file.empty()) {
    auto doc = core::LoadConfigFile(config_file);
    if (!doc.ok()) return doc.status();
    settings = std::move(doc->table);
    // settings sit under a table named after each plugin; a key outside one would be ignored
    for (const auto& [key, value] : settings) {
      if (!value.is_table()) {
        return InvalidArgumentError(config_file + ": '" + std::string(key.str()) +
                                    "' is not inside a plugin's table; put each plugin's test settings under [<plugin "
                                    "name>], e.g. [" + (plugin.empty() ? loaded->front()->name : plugin) + "]");
      }
    }
  }
  std::vector<std::string> names;
  for (const core::PluginInfo* info : *loaded) {
    names.push_back(info->name);
    if (!plugin.empty() && info->name != plugin) continue;
    toml::table table;
    if (const toml::table* t = settings.get_as<toml::table>(info->name)) table = *t;
    std::vector<std::string> errors;
    core::SourceMap sources;
    sources.Record(table, info->name, config_file.empty() ? "<defaults>" : config_file);
    info->schema.Validate(&table, info->name, sources, &errors);
    if (!errors.empty()) {
      return InvalidArgumentError("test settings for '" + info->name + "' are invalid:\n" + core::Join(errors, "\n"));
    }
    Targets().push_back({registry, info, ConfigFromTable(table), library});
  }
  if (Targets().empty()) {
    return NotFoundError("library '" + library + "' has no plugin named '" + plugin + "'; it has " + core::Join(names));
  }
  return OkStatus();
}

::testing::AssertionResult IsWellFormedDescriptor(const core::PluginInfo& info) {
  static const std::regex name_re(R"(^[a-z0-9][a-z0-9._-]{0,63}$)");
  static const std::regex version_re(R"(^\d+\.\d+\.\d+([-+][0-9A-Za-z.+-]*)?$)");
  if (!std::regex_match(info.name, name_re)) {
    return ::testing::AssertionFailure() << "name '" << info.name << "' is not [a-z0-9._-]+";
  }
  if (!std::regex_match(info.version, version_re)) {
    return ::testing::AssertionFailure() << "version '" << info.version << "' is not MAJOR.MINOR.PATCH";
  }
  if (info.description.empty() || info.description.find('\n') != std::string::npos) {
    return ::testing::AssertionFailure() << "description must be one non-empty line";
  }
  bool kind_known = false;
  for (const auto& k : core::KnownKinds()) kind_known = kind_known || k.kind == info.kind;
  if (!kind_known) return ::testing::AssertionFailure() << "unknown kind '" << info.kind << "'";
  if ((info.flags & ~uint64_t{DEMOGEN_PLUGIN_KNOWN_FLAGS}) != 0) {
    return ::testing::AssertionFailure() << "unknown flag bits " << info.flags;
  }
  // the schema's defaults must validate against the schema itself
  auto errors = HostValidationErrors(info, "");
  for (const auto& e : errors) {
    if (e.find("missing required key") == std::string::npos) {
      return ::testing::AssertionFailure() << "defaults do not validate: " << e;
    }
  }
  for (const auto& key : info.schema.keys()) {
    const toml::table* entry = info.schema.table().get_as<toml::table>(key);
    auto doc = entry->get_as<std::string>("doc");
    if (doc == nullptr || doc->get().empty()) {
      return ::testing::AssertionFailure() << "config key '" << key << "' has no doc string";
    }
  }
  return ::testing::AssertionSuccess();
}

template <typename Iface>
Expected<std::shared_ptr<Iface>> Create(const PluginTarget& target, const Config& config) {
  auto host = std::make_shared<core::PluginHost>("plugin." + target.info->name, "", "");
  return core::CreatePlugin<Iface>(*target.registry, *target.info, config, host);
}
template Expected<std::shared_ptr<Simulator>> Create<Simulator>(const PluginTarget&, const Config&);
template Expected<std::shared_ptr<PromptExpander>> Create<PromptExpander>(const PluginTarget&, const Config&);
template Expected<std::shared_ptr<VideoGenerator>> Create<VideoGenerator>(const PluginTarget&, const Config&);
template Expected<std::shared_ptr<DynamicsLabeler>> Create<DynamicsLabeler>(const PluginTarget&, const Config&);
template Expected<std::shared_ptr<PolicyLearner>> Create<PolicyLearner>(const PluginTarget&, const Config&);

void PrintTo(const PluginTarget& target, std::ostream* out) {
  *out << (target.info ? target.info->name : "none") << " (" << target.library << ")";
}

}  // namespace demogen::testkit
