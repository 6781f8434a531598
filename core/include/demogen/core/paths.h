// demogen/core/paths.h: where the engine's own files are.
#pragma once

#include <string>

namespace demogen::core {

/// The directory holding the shipped configs (configs/): $DEMOGEN_DATA_DIR/configs, else
/// <prefix>/share/demogen/configs next to the running executable, else the source tree's
/// configs/ (for a build that was not installed).
std::string ConfigsDir();

/// The directory of the plugin templates, one folder per kind (`demogen plugins new`):
/// $DEMOGEN_DATA_DIR/templates, else <prefix>/share/demogen/templates, else the source
/// tree's sdk/templates/.
std::string TemplatesDir();

/// The directory of the running executable.
std::string ExecutableDir();

}  // namespace demogen::core
