// The plot step names the real cause of a failure (issue 13, section 3: on a full disk 475f249 warned
// "plots skipped ... python3 with matplotlib needed", whatever the plotting subprocess had said).
#include <gtest/gtest.h>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "compare/compare.h"
#include "unit/cli_test_util.h"

namespace memdem::compare {
namespace {

namespace fs = std::filesystem;

/// Runs run_plot_script with $MEMDEM_PLOT_SCRIPT set to `script` and returns what it logged.
std::string plot_warnings(const fs::path& script, const fs::path& dir, std::vector<std::string>& files) {
  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>("plots_test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  spdlog::set_default_logger(logger);
  setenv("MEMDEM_PLOT_SCRIPT", script.c_str(), 1);
  files = run_plot_script("compare", dir);
  unsetenv("MEMDEM_PLOT_SCRIPT");
  spdlog::set_default_logger(previous);
  return log.str();
}

TEST(ComparePlots, FailureOfThePlotScriptIsReportedWithItsOwnError) {
  const fs::path dir = memdem::testing::scratch_dir("plots_disk_full");
  const fs::path script = dir / "fake_plots.py";
  // What matplotlib's savefig raises on a full disk, as the last line of the traceback.
  std::ofstream(script) << "import sys\n"
                           "sys.stderr.write('Traceback (most recent call last):\\n  File \"x\", line 1\\n')\n"
                           "sys.stderr.write(\"OSError: [Errno 28] No space left on device: 'history_tip.png'\\n\")\n"
                           "sys.exit(1)\n";
  std::vector<std::string> files;
  const std::string warnings = plot_warnings(script, dir, files);
  EXPECT_TRUE(files.empty());
  EXPECT_NE(warnings.find("No space left on device"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("exit status 1"), std::string::npos) << warnings;
  EXPECT_EQ(warnings.find("matplotlib needed"), std::string::npos) << warnings;
}

TEST(ComparePlots, ScriptThatSucceedsListsItsFiles) {
  const fs::path dir = memdem::testing::scratch_dir("plots_ok");
  const fs::path script = dir / "fake_plots.py";
  std::ofstream(script) << "import json, sys, os\n"
                           "json.dump({'files': ['a.png']}, open(os.path.join(sys.argv[2], 'plots.json'), 'w'))\n";
  std::vector<std::string> files;
  const std::string warnings = plot_warnings(script, dir, files);
  ASSERT_EQ(files.size(), 1u) << warnings;
  EXPECT_EQ(files[0], "a.png");
  EXPECT_TRUE(warnings.empty()) << warnings;
}

}  // namespace
}  // namespace memdem::compare
