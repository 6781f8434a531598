// Tests of run configurations: extends chains, --set overrides, schema validation messages,
// plugin resolution and the resolved snapshot.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/config_struct.h"
#include "demogen/core/config_file.h"
#include "demogen/core/run_config.h"
#include "demogen/core/schema.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("demogen-config-" + std::to_string(::getpid()) + "-" +
                                                  std::to_string(counter_++))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return (path_ / name).string();
  }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

TEST(ConfigFileTest, ExtendsThenSetTakePrecedenceKeyByKey) {
  TempDir dir;
  dir.Write("base.toml", "name = \"base\"\n[engine]\nseed = 1\nlog_level = \"warn\"\n[prompt_expander]\nplugin = \"a\"\n");
  dir.Write("middle.toml", "extends = \"base.toml\"\n[engine]\nseed = 2\n");
  std::string top = dir.Write("top.toml", "extends = \"middle.toml\"\nname = \"top\"\n");
  auto doc = LoadConfigFile(top);
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->table["name"].value_or(std::string()), "top");
  EXPECT_EQ(doc->table["engine"]["seed"].value_or(0), 2);
  EXPECT_EQ(doc->table["engine"]["log_level"].value_or(std::string()), "warn");
  EXPECT_EQ(doc->chain.size(), 3u);
  // each key remembers the file and line it came from
  EXPECT_THAT(doc->sources.Get("engine.seed"), HasSubstr("middle.toml:3:"));
  EXPECT_THAT(doc->sources.Get("engine.log_level"), HasSubstr("base.toml:4:"));
  ASSERT_TRUE(ApplyOverride(&*doc, "engine.seed=7").ok());
  ASSERT_TRUE(ApplyOverride(&*doc, "prompt_expander.config.words=[\"x\", \"y\"]").ok());
  ASSERT_TRUE(ApplyOverride(&*doc, "name=plain words").ok());
  EXPECT_EQ(doc->table["engine"]["seed"].value_or(0), 7);
  EXPECT_EQ(doc->table["prompt_expander"]["config"]["words"].as_array()->size(), 2u);
  EXPECT_EQ(doc->table["name"].value_or(std::string()), "plain words");
  EXPECT_EQ(doc->sources.Get("engine.seed"), "--set engine.seed=7");
}

TEST(ConfigFileTest, ExtendsCycleAndMissingBaseAreErrors) {
  TempDir dir;
  dir.Write("a.toml", "extends = \"b.toml\"\n");
  std::string b = dir.Write("b.toml", "extends = \"a.toml\"\n");
  auto cycle = LoadConfigFile(b);
  ASSERT_FALSE(cycle.ok());
  EXPECT_THAT(cycle.status().message(), HasSubstr("cycle"));
  std::string c = dir.Write("c.toml", "\nextends = \"missing.toml\"\n");
  auto missing = LoadConfigFile(c);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("c.toml:2:"));
  EXPECT_THAT(missing.status().message(), HasSubstr("missing.toml"));
}

TEST(ConfigFileTest, SyntaxErrorNamesFileLineAndColumn) {
  TempDir dir;
  std::string f = dir.Write("bad.toml", "[engine]\nseed = = 3\n");
  auto doc = LoadConfigFile(f);
  ASSERT_FALSE(doc.ok());
  EXPECT_THAT(doc.status().message(), HasSubstr("bad.toml:2:"));
}

// toml++ 3.3.0 (Debian 12) classifies a non-ASCII code point as whitespace or not through a
// table that reaches __builtin_unreachable() for most of U+00A1..U+0499 and some others
// (marzer/tomlplusplus#295, fixed upstream by #305; the task_toml and run_config fuzz targets
// found it, their reproducers are in tests/fuzz/corpus/). demogen::ParseToml
// (demogen/toml_parse.h) swaps those code points out for the parse and back in its result:
// text in strings and quoted keys, a syntax error anywhere else, under every sanitizer.
TEST(ConfigFileTest, NonAsciiTextParsesAsTomlSays) {
  auto doc = LoadConfigText("# caf\u00e9\nname = \"caf\u00e9 \u00a7 \u0416\"\n\"cl\u00e9\" = 1\n"
                            "s = \"\"\"\\\n\u00a7\"\"\"\n", "utf8.toml");
  ASSERT_TRUE(doc.ok()) << doc.status().ToString();
  EXPECT_EQ(doc->table["name"].value_or(std::string()), "caf\u00e9 \u00a7 \u0416");
  EXPECT_EQ(doc->table["cl\u00e9"].value_or(int64_t{0}), 1);
  EXPECT_EQ(doc->table["s"].value_or(std::string()), "\u00a7");
  // a table under such a key, an array of such strings, and the error text of a bad value
  auto nested = LoadConfigText("[\"t\u00e9\"]\nx = [\"\u00e9\", \"\u2d00\"]\n[\"t\u00e9\".\"\u00fc\"]\ny = 2\n", "utf8.toml");
  ASSERT_TRUE(nested.ok()) << nested.status().ToString();
  EXPECT_EQ(nested->table["t\u00e9"]["x"][1].value_or(std::string()), "\u2d00");
  EXPECT_EQ(nested->table["t\u00e9"]["\u00fc"]["y"].value_or(int64_t{0}), 2);
  EXPECT_EQ(nested->table.size(), 1u);
  for (const char* text : {"x = 1\u00e9\n", "\u00e9 = 1\n", "x\u00e9 = 1\n", "x = true\u00a7\n"}) {
    auto bad = LoadConfigText(text, "utf8.toml");
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_THAT(bad.status().message(), HasSubstr("utf8.toml:1:")) << text;
  }
}

TEST(ConfigFileTest, BadOverrideIsExplained) {
  auto doc = LoadConfigText("[engine]\nseed = 1\n", "t.toml");
  ASSERT_TRUE(doc.ok());
  Status s = ApplyOverride(&*doc, "engine.seed");
  EXPECT_THAT(s.message(), HasSubstr("expected dotted.key=value"));
  s = ApplyOverride(&*doc, "engine.seed.deep=1");
  EXPECT_THAT(s.message(), HasSubstr("'engine.seed' is a value, not a table"));
}

TEST(ConfigFileTest, HashIsStableAndSensitive) {
  auto a = LoadConfigText("b = 1\na = 2\n", "a.toml");
  auto b = LoadConfigText("a = 2\nb = 1\n", "b.toml");
  auto c = LoadConfigText("a = 2\nb = 3\n", "c.toml");
  EXPECT_EQ(Sha256Hex(CanonicalToml(a->table)), Sha256Hex(CanonicalToml(b->table)));
  EXPECT_NE(Sha256Hex(CanonicalToml(a->table)), Sha256Hex(CanonicalToml(c->table)));
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

struct ExampleConfig {
  double seconds = 4.0;
  int64_t fps = 24;
  std::string checkpoint;
  std::string solver = "newton";
  std::vector<double> gains = {1, 2};
  template <typename A>
  void Serialize(A* a) {
    a->Visit(DEMOGEN_NVP(seconds), "clip length", Range{0.1, 60});
    a->Visit(DEMOGEN_NVP(fps), "frames per second", Range{1, 240});
    a->Visit(DEMOGEN_NVP(checkpoint), "weights file", Required{});
    a->Visit(DEMOGEN_NVP(solver), "solver", Choices{{"newton", "cg", "pgs"}});
    a->Visit(DEMOGEN_NVP(gains), "gains", Range{0, 10});
  }
};

std::vector<std::string> Validate(const std::string& text) {
  auto schema = Schema::Parse(SchemaOf<ExampleConfig>(), "example");
  EXPECT_TRUE(schema.ok()) << schema.status().ToString();
  auto doc = LoadConfigText("[video_generator.config]\n" + text, "/cfg/run.toml");
  EXPECT_TRUE(doc.ok()) << doc.status().ToString();
  std::vector<std::string> errors;
  toml::table* table = doc->table["video_generator"]["config"].as_table();
  schema->Validate(table, "video_generator.config", doc->sources, &errors);
  return errors;
}

TEST(SchemaTest, UnknownKeyNamesFileLineColumnPathAndSuggestion) {
  auto errors = Validate("checkpoint = \"w.bin\"\nsecnds = 5.0\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "/cfg/run.toml:3:1: video_generator.config.secnds: unknown key; did you mean 'seconds'?");
}

TEST(SchemaTest, WrongTypeRangeChoiceAndMissingRequired) {
  auto errors = Validate("fps = \"fast\"\nseconds = 100\nsolver = \"newtn\"\ngains = [1, 20]\n");
  ASSERT_EQ(errors.size(), 5u);
  EXPECT_EQ(errors[0], "/cfg/run.toml:2:1: video_generator.config.fps: expected an integer, got a string ('fast')");
  EXPECT_EQ(errors[1], "/cfg/run.toml:3:1: video_generator.config.seconds: 100.0 is out of range; allowed [0.1, 60.0]");
  EXPECT_EQ(errors[2],
            "/cfg/run.toml:4:1: video_generator.config.solver: \"newtn\" is not one of newton, cg, pgs; did you mean "
            "'newton'?");
  EXPECT_THAT(errors[3], HasSubstr("video_generator.config.gains: [ 1.0, 20.0 ] is out of range; allowed [0.0, 10.0]"));
  EXPECT_THAT(errors[3], HasSubstr("/cfg/run.toml:5:1: "));
  EXPECT_THAT(errors[4], HasSubstr("/cfg/run.toml:1:"));
  EXPECT_THAT(errors[4], HasSubstr(": video_generator.config: missing required key 'checkpoint' (weights file)"));
}

TEST(SchemaTest, DefaultsAreFilledAndIntegersBecomeFloats) {
  auto schema = Schema::Parse(SchemaOf<ExampleConfig>(), "example");
  auto doc = LoadConfigText("checkpoint = \"w\"\nseconds = 5\n", "x.toml");
  std::vector<std::string> errors;
  schema->Validate(&doc->table, "", doc->sources, &errors);
  EXPECT_TRUE(errors.empty());
  EXPECT_TRUE(doc->table["seconds"].is_floating_point());
  EXPECT_EQ(doc->table["fps"].value_or(0), 24);
  EXPECT_EQ(doc->table["solver"].value_or(std::string()), "newton");
}

TEST(SchemaTest, ConfigReaderRefusesWhatTheStructDoesNotDeclare) {
  auto config = Config::Parse("checkpoint = \"w\"\nextra = 1\n");
  auto read = ReadConfig<ExampleConfig>(*config);
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.status().message(), HasSubstr("unknown config key 'extra'"));
  auto out_of_range = ReadConfig<ExampleConfig>(*Config::Parse("checkpoint = \"w\"\nfps = 1000\n"));
  EXPECT_THAT(out_of_range.status().message(), HasSubstr("'fps' = 1000 is outside [1.0, 240.0]"));
  auto good = ReadConfig<ExampleConfig>(*Config::Parse("checkpoint = \"w\"\nseconds = 2\n"));
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_DOUBLE_EQ(good->seconds, 2.0);
  EXPECT_EQ(good->checkpoint, "w");
}

TEST(RunConfigTest, ResolvesPluginsAndValidatesTheirTables) {
  TempDir dir;
  std::string file = dir.Write("run.toml",
                               "name = \"t\"\n"
                               "[engine]\nplugin_paths = [\"" DEMOGEN_FIXTURE_DIR "\"]\n"
                               "[prompt_expander]\nplugin = \"fixture.echo\"\nversion = \">=1.2, <2\"\n"
                               "[prompt_expander.config]\nrepeat = 3\n");
  auto doc = LoadConfigFile(file);
  ASSERT_TRUE(doc.ok());
  PluginRegistry registry;
  auto run = ResolveRunConfig(std::move(*doc), &registry);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  ASSERT_EQ(run->plugins.count("prompt_expander"), 1u);
  const ResolvedPlugin& p = run->plugins.at("prompt_expander");
  EXPECT_EQ(p.info->name, "fixture.echo");
  EXPECT_EQ(*p.config.GetInt("repeat"), 3);
  EXPECT_EQ(*p.config.GetString("prefix"), "echo");  // default filled
  std::string resolved = run->ResolvedToml();
  EXPECT_THAT(resolved, HasSubstr("prefix = 'echo'"));
  EXPECT_THAT(resolved, HasSubstr("config_hash = '" + run->Hash() + "'"));
  EXPECT_THAT(resolved, HasSubstr("libfixture-expanders.so"));
  EXPECT_THAT(resolved, HasSubstr("version = '1.2.3'"));
  // the resolved text reads back to the same hash
  auto again_doc = LoadConfigText(resolved, dir.Write("resolved.toml", resolved));
  ASSERT_TRUE(again_doc.ok()) << again_doc.status().ToString();
  PluginRegistry registry2;
  auto again = ResolveRunConfig(std::move(*again_doc), &registry2);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->Hash(), run->Hash());
}

TEST(RunConfigTest, ReportsEveryProblemAtOnce) {
  TempDir dir;
  std::string file = dir.Write("run.toml",
                               "[engin]\nseed = 1\n"
                               "[engine]\nplugin_paths = [\"" DEMOGEN_FIXTURE_DIR "\"]\nsed = 2\n");
  auto doc = LoadConfigFile(file);
  PluginRegistry registry;
  auto run = ResolveRunConfig(std::move(*doc), &registry);
  ASSERT_FALSE(run.ok());
  EXPECT_THAT(run.status().message(), HasSubstr("run.toml:1:2: engin: unknown top-level key; did you mean 'engine'?"));
  std::string file2 = dir.Write("run2.toml",
                                "[engine]\nplugin_paths = [\"" DEMOGEN_FIXTURE_DIR "\"]\nsed = 2\n"
                                "[prompt_expander]\nplugin = \"fixture.echo\"\n[prompt_expander.config]\nrepat = 2\n");
  auto doc2 = LoadConfigFile(file2);
  auto run2 = ResolveRunConfig(std::move(*doc2), &registry);
  ASSERT_FALSE(run2.ok());
  EXPECT_THAT(run2.status().message(), HasSubstr("run2.toml:3:1: engine.sed: unknown key; did you mean 'seed'?"));
  EXPECT_THAT(run2.status().message(),
              HasSubstr("run2.toml:7:1: prompt_expander.config.repat: unknown key; did you mean 'repeat'?"));
}

TEST(RunConfigTest, VersionRequirementIsChecked) {
  auto doc = LoadConfigText("[engine]\nplugin_paths = [\"" DEMOGEN_FIXTURE_DIR "\"]\n"
                            "[prompt_expander]\nplugin = \"fixture.echo\"\nversion = \">=2\"\n",
                            "/v.toml");
  PluginRegistry registry;
  auto run = ResolveRunConfig(std::move(*doc), &registry);
  ASSERT_FALSE(run.ok());
  EXPECT_THAT(run.status().message(), HasSubstr("is version 1.2.3, which does not satisfy \">=2\""));
  EXPECT_TRUE(*VersionSatisfies("1.2.3", ">=1.2, <2"));
  EXPECT_FALSE(*VersionSatisfies("2.0.0", ">=1.2, <2"));
  EXPECT_TRUE(*VersionSatisfies("1.4.0", "^1.2"));
  EXPECT_FALSE(VersionSatisfies("1.0.0", "about one").ok());
}

TEST(RunConfigTest, RequiredKindMissingIsNamed) {
  auto doc = LoadConfigText("name = \"x\"\n", "/r.toml");
  PluginRegistry registry;
  auto run = ResolveRunConfig(std::move(*doc), &registry, {"simulator"});
  ASSERT_FALSE(run.ok());
  EXPECT_THAT(run.status().message(), HasSubstr("simulator: missing section [simulator]"));
}

}  // namespace
}  // namespace demogen::core
