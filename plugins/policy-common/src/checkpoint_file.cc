// policy-common: reading and writing a checkpoint's JSON header.
#include "demogen/policy_common/checkpoint_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace demogen::policy_common {

Status WriteCheckpointHeader(const std::string& plugin, const std::string& dir, const std::string& header_file,
                             const nlohmann::ordered_json& header) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return UnavailableError(plugin + ": cannot create checkpoint directory " + dir + ": " + ec.message());
  std::string path = dir + "/" + header_file;
  std::ofstream out(path);
  out << header.dump(2) << "\n";
  out.close();
  if (!out) return UnavailableError(plugin + ": cannot write " + path);
  return OkStatus();
}

Expected<nlohmann::json> ReadCheckpointHeader(const std::string& plugin, const std::string& dir,
                                              const std::string& header_file, const std::string& weights_file) {
  std::string path = dir + "/" + header_file;
  if (!std::filesystem::is_directory(dir)) {
    return InvalidArgumentError(plugin + ": " + dir + " is not a " + plugin + " checkpoint (expected a directory holding " +
                                header_file + " and " + weights_file + ")");
  }
  std::ifstream in(path);
  if (!in) return NotFoundError(plugin + ": no checkpoint header " + path);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgumentError(plugin + ": " + path + " is not a valid checkpoint header: not JSON");
  return j;
}

}  // namespace demogen::policy_common
