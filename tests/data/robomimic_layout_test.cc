// A dataset written by DatasetWriter, opened by Python's h5py as robomimic would open it.
//
// python3 with h5py is part of the setup (Debian python3-h5py); when it is missing this test
// fails rather than skips, so a broken setup cannot pass for a working one.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "data_test_util.h"
#include "demogen/core/data/dataset_writer.h"

#ifndef DEMOGEN_PYTHON3
#define DEMOGEN_PYTHON3 "python3"
#endif

namespace demogen::core::data {
namespace {

using testing::MakeAction;
using testing::MakeFrame;
using testing::MakeState;
using testing::ScratchDir;

// runs a command and returns its exit status and output (stdout and stderr)
std::pair<int, std::string> RunCommand(const std::string& command) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

TEST(RobomimicLayoutTest, H5pyReadsTheRobomimicLayout) {
  const std::string python = DEMOGEN_PYTHON3;
  // the interpreter and h5py first, with a message that says how to fix the setup
  auto [probe_rc, probe_out] = RunCommand(Quote(python) + " -c 'import h5py, numpy; print(h5py.__version__)'");
  ASSERT_EQ(probe_rc, 0) << "python3 with h5py is required for this test and is part of the setup:\n"
                         << "- Interpreter : " << python << "\n"
                         << "- Output      : " << probe_out
                         << "- Fix         : apt-get install python3-h5py (tools/setup installs it)";

  ScratchDir dir;
  auto path = dir / "robomimic.hdf5";
  const int kDemos = 3, kH = 20, kW = 28;
  {
    DatasetInfo info;
    info.env_args = MakeEnvArgs("door-open-v2", 2, R"({"render_size": 20})").value();
    info.provenance = "expert";
    auto writer = DatasetWriter::Create(path, info);
    ASSERT_TRUE(writer.ok()) << writer.status().ToString();
    for (int d = 0; d < kDemos; ++d) {
      ASSERT_TRUE(writer->BeginDemo({{"door-open", "door", "open the door"}, uint64_t(d), ""}).ok());
      for (int t = 0; t < 4 + d; ++t) {
        ASSERT_TRUE(writer->AppendStep(MakeState(d, t), MakeAction(d, t), 0.1 * t, false,
                                       {{"corner", MakeFrame(kW, kH, d, t)}})
                        .ok());
      }
      ASSERT_TRUE(writer->EndDemo().ok());
    }
    ASSERT_TRUE(writer->SetFilterKey("train", {"demo_0", "demo_1"}).ok());
    ASSERT_TRUE(writer->SetFilterKey("valid", {"demo_2"}).ok());
    ASSERT_TRUE(writer->Commit().ok());
  }
  const std::string script = std::string(DEMOGEN_SOURCE_DIR) + "/tests/data/check_robomimic_layout.py";
  auto [rc, out] = RunCommand(Quote(python) + " " + Quote(script) + " " + Quote(path.string()) + " corner " +
                       std::to_string(kH) + " " + std::to_string(kW) + " 39 4 " + std::to_string(kDemos));
  std::printf("%s", out.c_str());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("layout OK: 3 demos, 15 samples"), std::string::npos) << out;
}

}  // namespace
}  // namespace demogen::core::data
