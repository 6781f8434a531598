// demogen-plugin-check: runs the conformance kit on a plugin library.
//
//   demogen-plugin-check --library PATH [--plugin NAME] [--config FILE] [gtest flags]
// Exit status: 0 when every test passed, 1 when a test failed, 2 for bad arguments.
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "demogen/core/logging.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/testkit/conformance.h"

int main(int argc, char** argv) {
  std::string library, plugin, config;
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    auto take = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::cerr << "error: " << argv[i] << " needs a value\n";
        std::exit(2);
      }
      *out = argv[++i];
    };
    if (std::strcmp(argv[i], "--library") == 0) take(&library);
    else if (std::strcmp(argv[i], "--plugin") == 0) take(&plugin);
    else if (std::strcmp(argv[i], "--config") == 0) take(&config);
    else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout << "usage: demogen-plugin-check --library PATH [--plugin NAME] [--config FILE] [gtest flags]\n"
                   "Runs the DemoGen conformance kit on the plugins of a library.\n";
      return 0;
    } else rest.push_back(argv[i]);
  }
  if (library.empty()) {
    std::cerr << "error: --library PATH is required\n";
    return 2;
  }
  demogen::core::InitLogging("warn");
  demogen::Status s = demogen::testkit::LoadTargets(library, plugin, config);
  if (!s.ok()) {
    std::cerr << "error: " << s.message() << "\n";
    return 2;
  }
  int n = static_cast<int>(rest.size());
  rest.push_back(nullptr);
  ::testing::InitGoogleTest(&n, rest.data());
  return RUN_ALL_TESTS() == 0 ? 0 : 1;
}
