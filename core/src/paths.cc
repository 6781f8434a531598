// Locations of the engine's shipped files.
#include "demogen/core/paths.h"

#include <cstdlib>
#include <filesystem>

#define BOOST_DLL_USE_STD_FS 1
#include <boost/dll/runtime_symbol_info.hpp>

namespace demogen::core {
namespace fs = std::filesystem;

std::string ExecutableDir() {
  std::error_code ec;
  fs::path exe = boost::dll::program_location(ec);
  return ec ? fs::current_path().string() : exe.parent_path().string();
}

std::string ConfigsDir() {
  if (const char* env = std::getenv("DEMOGEN_DATA_DIR"); env != nullptr && *env != '\0') {
    return (fs::path(env) / "configs").string();
  }
  fs::path installed = fs::path(ExecutableDir()).parent_path() / "share" / "demogen" / "configs";
  std::error_code ec;
  if (fs::is_directory(installed, ec)) return installed.string();
  return (fs::path(DEMOGEN_SOURCE_DIR) / "configs").string();
}

std::string TemplatesDir() {
  if (const char* env = std::getenv("DEMOGEN_DATA_DIR"); env != nullptr && *env != '\0') {
    return (fs::path(env) / "templates").string();
  }
  fs::path installed = fs::path(ExecutableDir()).parent_path() / "share" / "demogen" / "templates";
  std::error_code ec;
  if (fs::is_directory(installed, ec)) return installed.string();
  return (fs::path(DEMOGEN_SOURCE_DIR) / "sdk" / "templates").string();
}

}  // namespace demogen::core
