// The configuration a checkpoint was trained with, from its train run's resolved config.
#include "demogen/core/jobs/trained_plugin.h"

#include <sstream>

#include "demogen/core/config_file.h"

namespace demogen::core {

Expected<TrainedPlugin> ReadTrainedPlugin(const std::filesystem::path& checkpoint, std::string_view kind_name) {
  const std::filesystem::path file = checkpoint.parent_path() / "config.resolved.toml";
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    return NotFoundError("no " + file.string() + " beside the checkpoint " + checkpoint.string());
  }
  DEMOGEN_ASSIGN_OR_RETURN(ConfigDocument doc, LoadConfigFile(file.string()));
  const std::string kind(kind_name);
  const toml::table* section = doc.table[kind].as_table();
  const auto plugin = section ? (*section)["plugin"].value<std::string>() : std::nullopt;
  if (!plugin) {
    return InvalidArgumentError(file.string() + " has no [" + kind +
                                "] plugin: the checkpoint beside it was not saved by a `demogen train` of that kind");
  }
  TrainedPlugin out;
  out.plugin = *plugin;
  out.resolved_config = file;
  if (const toml::table* config = (*section)["config"].as_table(); config != nullptr && !config->empty()) {
    // the resolved config writes the plugin's table inline ({ key = value, ... }), which toml++
    // would print back inline, not as the document Config::Parse reads
    toml::table document = *config;
    document.is_inline(false);
    std::ostringstream text;
    text << document;
    auto parsed = Config::Parse(text.str(), file.string() + " [" + kind + ".config]");
    if (!parsed.ok()) return parsed.status();
    out.config = std::move(*parsed);
  }
  return out;
}

Expected<CheckpointConfig> ConfigForCheckpoint(const std::string& job, const std::string& checkpoint,
                                               std::string_view kind, const std::string& plugin,
                                               const std::string& flag, Config run_config, bool from_checkpoint) {
  CheckpointConfig out{std::move(run_config), "this run's [" + std::string(kind) + ".config]"};
  if (!from_checkpoint) return out;
  auto trained = ReadTrainedPlugin(checkpoint, kind);
  if (trained.ok()) {
    if (trained->plugin != plugin) {
      return InvalidArgumentError(job + ".checkpoint: " + checkpoint + " was trained by " + trained->plugin + " (" +
                                  trained->resolved_config.string() + "), not " + plugin + ". Fix: " + flag + " " +
                                  trained->plugin + ", or give a checkpoint of " + plugin);
    }
    out.config = std::move(trained->config);
    out.source = trained->resolved_config.string();
  } else if (trained.status().code() != StatusCode::kNotFound) {
    return trained.status().WithPrefix(job + ".checkpoint");
  }
  return out;
}

}  // namespace demogen::core
