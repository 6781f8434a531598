// Tests of the demogen command line: exit codes and the messages people read.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr together
};

Result Cli(const std::string& args) {
  std::string command = std::string(DEMOGEN_CLI) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  // the conformance kit's own GoogleTest output must not read as this test's skip marker
  for (size_t at; (at = r.output.find("[  SKIPPED ]")) != std::string::npos;) r.output.replace(at, 12, "[ skipped  ]");
  return r;
}

std::string WriteConfig(const std::string& name, const std::string& text) {
  fs::path dir = fs::temp_directory_path() / ("demogen-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

const std::string kFixtures = DEMOGEN_FIXTURE_DIR;

TEST(CliTest, MisspelledKeyFailsConfigCheckWithExitCode2) {
  std::string file = WriteConfig("misspelled.toml",
                                 "[engine]\nplugin_paths = [\"" + kFixtures + "\"]\n"
                                 "[prompt_expander]\nplugin = \"fixture.echo\"\n"
                                 "[prompt_expander.config]\nprefix = \"x\"\nrepaet = 2\n");
  Result r = Cli("config check " + file);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(file + ":7:1: prompt_expander.config.repaet: unknown key; did you mean 'repeat'?"));
}

TEST(CliTest, ValidConfigChecksOk) {
  std::string file = WriteConfig("good.toml",
                                 "[engine]\nplugin_paths = [\"" + kFixtures + "\"]\n"
                                 "[prompt_expander]\nplugin = \"fixture.echo\"\n");
  Result r = Cli("config check " + file + " --set prompt_expander.config.repeat=2");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[prompt_expander] fixture.echo 1.2.3"));
  Result bad = Cli("config check " + file + " --set prompt_expander.config.repeat=9");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--set prompt_expander.config.repeat=9: prompt_expander.config.repeat: 9 is out of range"));
}

TEST(CliTest, MissingPluginListsSearchedDirectoriesAndAvailablePlugins) {
  std::string file = WriteConfig("missing.toml",
                                 "[engine]\nplugin_paths = [\"" + kFixtures + "\"]\n"
                                 "[prompt_expander]\nplugin = \"fixture.ehco\"\n");
  Result r = Cli("config check " + file);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no plugin named 'fixture.ehco'"));
  EXPECT_THAT(r.output, HasSubstr(kFixtures + "  [engine.plugin_paths]"));
  EXPECT_THAT(r.output, HasSubstr("[install directory]"));
  EXPECT_THAT(r.output, HasSubstr("Available prompt_expander"));
  EXPECT_THAT(r.output, HasSubstr("fixture.echo"));
}

// every verb that loads plugins takes --plugin-path, searched first and named as such
TEST(CliTest, EveryVerbThatLoadsPluginsTakesPluginPath) {
  for (const char* verb : {"run", "config check", "experiment", "sweep", "experts", "collect", "generate", "train",
                           "label", "eval", "expand", "plan", "plugins list", "plugins info", "plugins check"}) {
    Result r = Cli(std::string(verb) + " --help");
    EXPECT_EQ(r.code, 0) << verb;
    EXPECT_THAT(r.output, HasSubstr("--plugin-path")) << verb;
  }
  // a config that names no plugin directory: the flag finds the plugin
  std::string file = WriteConfig("nopath.toml", "[prompt_expander]\nplugin = \"fixture.echo\"\n");
  Result without = Cli("config check " + file);
  EXPECT_EQ(without.code, 2) << without.output;
  EXPECT_THAT(without.output, HasSubstr("--plugin-path DIR"));  // the fix names the flag
  Result with = Cli("config check " + file + " --plugin-path " + kFixtures);
  EXPECT_EQ(with.code, 0) << with.output;
  EXPECT_THAT(with.output, HasSubstr("[prompt_expander] fixture.echo 1.2.3"));
  Result typo = Cli("config check " + file + " --plugin-path " + kFixtures + " --set prompt_expander.plugin=fixture.ehco");
  EXPECT_EQ(typo.code, 2);
  EXPECT_THAT(typo.output, HasSubstr(kFixtures + "  [--plugin-path]"));
}

// a verb's flag that sets a config key is what a message about that key names
TEST(CliTest, MessagesNameTheFlagTheUserTyped) {
  Result r = Cli("train --policy policy-nonexistent --datasets /nonexistent.hdf5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--policy policy-nonexistent: "));
  EXPECT_THAT(r.output, HasSubstr("no plugin named 'policy-nonexistent'"));
  EXPECT_THAT(r.output, Not(HasSubstr("--set policy_learner.plugin")));
  Result episodes = Cli("experts --episodes 0");
  EXPECT_EQ(episodes.code, 2) << episodes.output;
  EXPECT_THAT(episodes.output, HasSubstr("--episodes 0: experts.episodes"));
}

TEST(CliTest, PluginsListAndInfo) {
  Result list = Cli("plugins list --plugin-path " + kFixtures + " --json");
  EXPECT_EQ(list.code, 0) << list.output;
  EXPECT_THAT(list.output, HasSubstr("\"name\": \"fixture.echo\""));
  EXPECT_THAT(list.output, HasSubstr("\"kind\": \"prompt_expander\""));
  EXPECT_THAT(list.output, HasSubstr("rejected: " + kFixtures + "/libfixture-abi-major.so"));
  // the table form lists a refused library on stdout, beside the plugins
  Result table = Cli("plugins list --plugin-path " + kFixtures + " 2>/dev/null | cat");
  EXPECT_EQ(table.code, 0) << table.output;
  EXPECT_THAT(table.output, HasSubstr("rejected: " + kFixtures + "/libfixture-abi-major.so"));
  Result info = Cli("plugins info fixture.echo --plugin-path " + kFixtures);
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_THAT(info.output, HasSubstr("repeat (int) = 1  min 1  max 5"));
  Result unknown = Cli("plugins info fixture.ech --plugin-path " + kFixtures);
  EXPECT_EQ(unknown.code, 2);
  EXPECT_THAT(unknown.output, HasSubstr("did you mean 'fixture.echo'?"));
  EXPECT_THAT(unknown.output, HasSubstr("- Searched : " + kFixtures + "  [--plugin-path]"));
  EXPECT_THAT(unknown.output, HasSubstr("- Rejected : " + kFixtures + "/libfixture-abi-major.so"));
}

TEST(CliTest, PluginsCheckRunsTheConformanceKit) {
  Result good = Cli("plugins check " + kFixtures + "/libfixture-expanders.so --plugin fixture.echo");
  EXPECT_EQ(good.code, 0) << good.output;
  EXPECT_THAT(good.output, HasSubstr("GenericConformance"));
  EXPECT_THAT(good.output, HasSubstr("PASSED"));
  Result bad = Cli("plugins check " + kFixtures + "/libfixture-abi-major.so");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("incompatible plugin ABI"));
  // a plugin that throws from its calls, or cannot be created, fails the kit
  Result throwing = Cli("plugins check " + kFixtures + "/libfixture-expanders.so --plugin fixture.throwing");
  EXPECT_EQ(throwing.code, 1) << throwing.output;
  EXPECT_THAT(throwing.output, HasSubstr("threw"));
  Result unset = Cli("plugins check " + kFixtures + "/libfixture-expanders.so --plugin fixture.failing");
  EXPECT_EQ(unset.code, 2) << unset.output;
  EXPECT_THAT(unset.output, HasSubstr("missing required key 'endpoint'"));
  std::string settings = WriteConfig("kit.toml", "[\"fixture.failing\"]\nendpoint = \"http://127.0.0.1:9\"\n");
  Result failing = Cli("plugins check " + kFixtures + "/libfixture-expanders.so --plugin fixture.failing --config " +
                       settings);
  EXPECT_EQ(failing.code, 1) << failing.output;
  EXPECT_THAT(failing.output, HasSubstr("CreatesAndDestroysRepeatedly"));
  EXPECT_THAT(failing.output, HasSubstr("cannot reach http://127.0.0.1:9"));
  // a plugin's name instead of a library: found in the search path (--plugin-path too)
  Result named = Cli("plugins check fixture.echo --plugin-path " + kFixtures);
  EXPECT_EQ(named.code, 0) << named.output;
  EXPECT_THAT(named.output, HasSubstr("GenericConformance"));
  Result typo = Cli("plugins check fixture.ech --plugin-path " + kFixtures);
  EXPECT_EQ(typo.code, 2) << typo.output;
  EXPECT_THAT(typo.output, HasSubstr("'fixture.ech' is neither a library file nor a plugin's name"));
  EXPECT_THAT(typo.output, HasSubstr("did you mean 'fixture.echo'"));
}

TEST(CliTest, EveryVerbHasHelpAndBadUsageIsExitCode2) {
  for (const char* verb : {"--help", "plugins --help", "plugins list --help", "plugins info --help",
                           "plugins check --help", "config --help", "config check --help", "run --help",
                           "experts --help", "collect --help"}) {
    Result r = Cli(verb);
    EXPECT_EQ(r.code, 0) << verb << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("Usage:")) << verb;
  }
  EXPECT_EQ(Cli("no-such-verb").code, 2);
  EXPECT_EQ(Cli("config check").code, 2);
  Result missing = Cli("config check /nonexistent.toml");
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.output, HasSubstr("does not exist"));
}

}  // namespace
