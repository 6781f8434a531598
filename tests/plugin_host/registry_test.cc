// Tests of plugin loading: the handshake's rejections, lifetime, guards and discovery.
#include <filesystem>
#include <memory>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"

namespace demogen::core {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string Fixture(const std::string& name) {
  std::string dir = std::string(DEMOGEN_FIXTURE_DIR) + (name == "fixture-duplicate" ? "/duplicate" : "");
  return dir + "/lib" + name + ".so";
}

std::shared_ptr<HostContext> TestHost() { return std::make_shared<PluginHost>("test", "", ""); }

TEST(PluginRegistryTest, LoadsEveryPluginOfALibrary) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(Fixture("fixture-expanders"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ASSERT_EQ(loaded->size(), 3u);
  const PluginInfo* echo = (*loaded)[0];
  EXPECT_EQ(echo->name, "fixture.echo");
  EXPECT_EQ(echo->kind, "prompt_expander");
  EXPECT_EQ(echo->version, "1.2.3");
  EXPECT_EQ(echo->flags, DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
  EXPECT_EQ(echo->toolchain, HostToolchain());
  EXPECT_EQ(echo->schema.keys(), (std::vector<std::string>{"prefix", "repeat", "mode"}));
  // loading the same file again adds nothing new
  auto again = registry.LoadLibrary(Fixture("fixture-expanders"));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(registry.List().size(), 3u);
}

struct Rejected {
  const char* fixture;
  const char* reason;
};

class RejectionTest : public ::testing::TestWithParam<Rejected> {};

TEST_P(RejectionTest, LibraryIsRefusedWithItsReason) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(Fixture(GetParam().fixture));
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.status().message(), HasSubstr(GetParam().reason));
  EXPECT_THAT(loaded.status().message(), HasSubstr(Fixture(GetParam().fixture)));
  EXPECT_THAT(loaded.status().message(), HasSubstr("- Fix"));
  ASSERT_FALSE(registry.rejections().empty());
  EXPECT_TRUE(registry.List().empty());
}

INSTANTIATE_TEST_SUITE_P(
    Handshake, RejectionTest,
    ::testing::Values(Rejected{"fixture-abi-major", "incompatible plugin ABI 2.0"},
                      Rejected{"fixture-abi-minor", "built for a newer plugin ABI 1.7"},
                      Rejected{"fixture-sdk-major", "built for SDK major version 7"},
                      Rejected{"fixture-sdk-minor", "built for a newer SDK"},
                      Rejected{"fixture-fingerprint", "built with an incompatible toolchain"},
                      Rejected{"fixture-no-entry", "no demogen_plugin_entry_v1 symbol"},
                      Rejected{"fixture-not-a-plugin", "not a DemoGen plugin"}),
    [](const auto& info) {
      std::string n = info.param.fixture;
      for (char& c : n) c = c == '-' ? '_' : c;
      return n;
    });

// the toolchain refusal says which setting differs and the value to build with
TEST(PluginRegistryTest, AToolchainRefusalNamesTheSettingAndTheValue) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(Fixture("fixture-fingerprint"));
  ASSERT_FALSE(loaded.ok());
  const std::string m = loaded.status().message();
  EXPECT_THAT(m, HasSubstr("C++ standard 17 -> 20 (set CMAKE_CXX_STANDARD 20"));
  EXPECT_THAT(m, HasSubstr("compiler clang -> gcc (configure with -DCMAKE_CXX_COMPILER=g++)"));
  EXPECT_THAT(m, Not(HasSubstr("SDK ABI")));  // what agrees is not listed
}

TEST(PluginRegistryTest, RejectsAWrongKindInterfaceVersionPerPlugin) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(Fixture("fixture-kind-version"));
  ASSERT_TRUE(loaded.ok());
  EXPECT_TRUE(loaded->empty());
  ASSERT_EQ(registry.rejections().size(), 1u);
  EXPECT_EQ(registry.rejections()[0].plugin, "fixture.handwritten");
  EXPECT_THAT(registry.rejections()[0].reason, HasSubstr("prompt_expander interface version 99, host has " + std::to_string(demogen::PromptExpander::kApiVersion)));
}

TEST(PluginRegistryTest, APluginWhoseLibraryWasRefusedGetsThatFixNotASearchHint) {
  PluginRegistry registry;
  registry.SetSearchDirs({{std::string(DEMOGEN_FIXTURE_DIR), "test"}});
  auto found = registry.Find("prompt_expander", "fixture-abi-major");  // a library named after it, refused
  ASSERT_FALSE(found.ok());
  EXPECT_THAT(found.status().message(), HasSubstr("libfixture-abi-major.so was found and refused: rebuild"));
  EXPECT_THAT(found.status().message(), Not(HasSubstr("add the plugin's directory")));
  // a plugin that is nowhere still gets the search hint
  auto nowhere = registry.Find("prompt_expander", "fixture.nowhere");
  ASSERT_FALSE(nowhere.ok());
  EXPECT_THAT(nowhere.status().message(), HasSubstr("add the plugin's directory"));
}

TEST(PluginRegistryTest, AcceptsAHandWrittenDescriptorThatIsRight) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(Fixture("fixture-valid"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ASSERT_EQ(loaded->size(), 1u);
  // its create returns null with code UNIMPLEMENTED and no message
  auto made = registry.CreateRaw(*(*loaded)[0], Config(), *TestHost());
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kUnimplemented);
  EXPECT_THAT(made.status().message(), HasSubstr("create returned no object and no message"));
}

TEST(PluginRegistryTest, MissingFileIsNotFound) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary("/nonexistent/libnothing.so");
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(loaded.status().message(), HasSubstr("no such file"));
}

TEST(PluginRegistryTest, ObjectOutlivesItsRegistry) {
  std::shared_ptr<PromptExpander> expander;
  {
    PluginRegistry registry;
    auto loaded = registry.LoadLibrary(Fixture("fixture-expanders"));
    ASSERT_TRUE(loaded.ok());
    auto made = CreatePlugin<PromptExpander>(registry, *(*loaded)[0], Config(), TestHost());
    ASSERT_TRUE(made.ok()) << made.status().ToString();
    expander = *made;
  }
  auto out = expander->Expand("open the door");
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->text, "echo open the door");
}

TEST(PluginRegistryTest, ConfigReachesThePlugin) {
  PluginRegistry registry;
  auto loaded = registry.LoadLibrary(Fixture("fixture-expanders"));
  ASSERT_TRUE(loaded.ok());
  auto config = Config::Parse("prefix = \"say\"\nrepeat = 2\nmode = \"emphasis\"\n");
  ASSERT_TRUE(config.ok());
  auto made = CreatePlugin<PromptExpander>(registry, *(*loaded)[0], *config, TestHost());
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  auto out = (*made)->Expand("close");
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->text, "say (close) (close)");
}

TEST(PluginRegistryTest, PluginThatThrowsBecomesAnInternalErrorNamingIt) {
  PluginRegistry registry;
  ASSERT_TRUE(registry.LoadLibrary(Fixture("fixture-expanders")).ok());
  auto info = registry.Find("prompt_expander", "fixture.throwing");
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  auto made = CreatePlugin<PromptExpander>(registry, **info, Config(), TestHost());
  ASSERT_TRUE(made.ok());
  auto out = (*made)->Expand("anything");
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kInternal);
  EXPECT_THAT(out.status().message(), HasSubstr("fixture.throwing: Expand threw an exception: expander exploded"));
  auto plan = (*made)->Plan(ExpandedPrompt{}, Scene{});
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("fixture.throwing: Plan threw a non-standard exception"));
}

TEST(PluginRegistryTest, CreateErrorCarriesThePluginsMessage) {
  PluginRegistry registry;
  ASSERT_TRUE(registry.LoadLibrary(Fixture("fixture-expanders")).ok());
  auto info = registry.Find("prompt_expander", "fixture.failing");
  ASSERT_TRUE(info.ok());
  auto config = Config::Parse("endpoint = \"http://127.0.0.1:9\"\n");
  auto made = CreatePlugin<PromptExpander>(registry, **info, *config, TestHost());
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(made.status().message(), HasSubstr("plugin 'fixture.failing'"));
  EXPECT_THAT(made.status().message(), HasSubstr("failed to create: cannot reach http://127.0.0.1:9"));
}

TEST(PluginRegistryTest, CreateWithoutRequiredKeyFailsInsideThePluginToo) {
  PluginRegistry registry;
  ASSERT_TRUE(registry.LoadLibrary(Fixture("fixture-expanders")).ok());
  auto info = registry.Find("prompt_expander", "fixture.failing");
  ASSERT_TRUE(info.ok());
  auto made = CreatePlugin<PromptExpander>(registry, **info, Config(), TestHost());
  ASSERT_FALSE(made.ok());
  EXPECT_THAT(made.status().message(), HasSubstr("missing required key 'endpoint'"));
}

TEST(PluginRegistryTest, WrongKindIsRefused) {
  PluginRegistry registry;
  ASSERT_TRUE(registry.LoadLibrary(Fixture("fixture-expanders")).ok());
  auto info = registry.Find("simulator", "fixture.echo");
  ASSERT_FALSE(info.ok());
  EXPECT_THAT(info.status().message(), HasSubstr("plugin 'fixture.echo' is a prompt_expander"));
}

TEST(PluginRegistryTest, FindSearchesDirectoriesAndReportsDuplicates) {
  // two directories, both holding a plugin named fixture.echo: the first wins
  namespace fs = std::filesystem;
  fs::path root = fs::temp_directory_path() / ("demogen-discovery-" + std::to_string(::getpid()));
  fs::create_directories(root / "a");
  fs::create_directories(root / "b");
  fs::copy_file(Fixture("fixture-expanders"), root / "a" / "libfixture-expanders.so", fs::copy_options::overwrite_existing);
  fs::copy_file(Fixture("fixture-duplicate"), root / "b" / "libfixture-duplicate.so", fs::copy_options::overwrite_existing);
  fs::copy_file(Fixture("fixture-not-a-plugin"), root / "b" / "libfixture-not-a-plugin.so", fs::copy_options::overwrite_existing);
  PluginRegistry registry;
  registry.SetSearchDirs({{(root / "a").string(), "first"}, {(root / "b").string(), "second"}});
  registry.LoadAll();
  auto echo = registry.Find("prompt_expander", "fixture.echo");
  ASSERT_TRUE(echo.ok()) << echo.status().ToString();
  EXPECT_EQ((*echo)->version, "1.2.3");
  ASSERT_FALSE(registry.warnings().empty());
  EXPECT_THAT(registry.warnings().back(), HasSubstr("duplicate plugin name 'fixture.echo'"));
  // the non-plugin library in the folder is skipped without being opened
  for (const auto& r : registry.rejections()) EXPECT_THAT(r.library_path, Not(HasSubstr("not-a-plugin")));
  fs::remove_all(root);
}

TEST(PluginRegistryTest, MissingPluginListsWhereItLookedAndWhatExists) {
  PluginRegistry registry;
  registry.SetSearchDirs({{DEMOGEN_FIXTURE_DIR, "test fixtures"}, {"/nonexistent/dir", "DEMOGEN_PLUGIN_PATH"}});
  auto found = registry.Find("prompt_expander", "fixture.ecko");
  ASSERT_FALSE(found.ok());
  const std::string m = found.status().message();
  EXPECT_EQ(found.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(m, HasSubstr("Failed to load plugin for [prompt_expander]: (Reason: no plugin named 'fixture.ecko')"));
  EXPECT_THAT(m, HasSubstr(std::string(": ") + DEMOGEN_FIXTURE_DIR + "  [test fixtures]"));
  EXPECT_THAT(m, HasSubstr("- Searched "));
  EXPECT_THAT(m, HasSubstr("/nonexistent/dir  [DEMOGEN_PLUGIN_PATH] (missing)"));
  EXPECT_THAT(m, HasSubstr("Available prompt_expander"));
  EXPECT_THAT(m, HasSubstr("fixture.echo"));
  EXPECT_THAT(m, HasSubstr("Did you mean"));
  EXPECT_THAT(m, HasSubstr("incompatible plugin ABI"));  // the rejected fixtures are listed
}

TEST(PluginRegistryTest, ExplicitLibraryIsUsedAsGiven) {
  PluginRegistry registry;
  auto found = registry.Find("prompt_expander", "fixture.echo", Fixture("fixture-duplicate"));
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ((*found)->version, "9.0.0");
}

}  // namespace
}  // namespace demogen::core
