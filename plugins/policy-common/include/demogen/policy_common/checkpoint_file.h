// policy-common: the JSON header of a checkpoint directory (header + weights file).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "demogen/status.h"

namespace demogen::policy_common {

/// Creates `dir` if needed and writes `header` as `dir/<header_file>`. Errors start with
/// "<plugin>: " and name the path.
Status WriteCheckpointHeader(const std::string& plugin, const std::string& dir, const std::string& header_file,
                             const nlohmann::ordered_json& header);

/// The parsed `dir/<header_file>`. InvalidArgument when `dir` is not a directory (the message
/// says it should hold `header_file` and `weights_file`) or the file is not JSON; NotFound when
/// the header is missing.
Expected<nlohmann::json> ReadCheckpointHeader(const std::string& plugin, const std::string& dir,
                                              const std::string& header_file, const std::string& weights_file);

}  // namespace demogen::policy_common
