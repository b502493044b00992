// Run control (model/run_control.h) and output-folder ownership (model::RunFolder): no endless output loop, stop
// requests, locked folders, no stale outputs, no truncated CSV row on a full disk (issue 13, section 3).

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "model/errors.h"
#include "model/run_control.h"
#include "model/writers.h"
#include "test_files.h"

namespace fs = std::filesystem;
using memdem::model::OutputSchedule;
using memdem::model::RunFolder;
using memdem::testing::read_text;

namespace {

class RunFolderTest : public memdem::testing::TempDirTest {};

/// Counts the outputs a schedule asks for over n steps of size dt up to the end time.
long count_outputs(double interval, double dt, long n) {
  OutputSchedule s(interval);
  long rows = 0;
  for (long k = 1; k <= n; ++k) {
    const double t = k * dt;
    if (s.due(t, 1e-9 * dt)) {
      ++rows;
      s.advance(t, 1e-9 * dt);
    }
  }
  return rows;
}

}  // namespace

TEST(OutputSchedule, IntervalFarBelowTheStepGivesOneOutputPerStepAndEnds) {
  // The summing loop `while (next <= t) next += 1e-30` never ended (red team F31, F32).
  EXPECT_EQ(count_outputs(1e-30, 1e-5, 2000), 2000);
  EXPECT_EQ(count_outputs(1e-12, 1e-5, 2000), 2000);
}

TEST(OutputSchedule, OutputsAtMultiplesOfTheIntervalWithoutDrift) {
  // 0.01 s over 1e6 steps of 1e-5 s: exactly 1000 rows (a summed 0.01 drifts by ~1e-13 per add).
  EXPECT_EQ(count_outputs(0.01, 1e-5, 1000000), 1000);
  EXPECT_EQ(count_outputs(0.003, 0.001, 9), 3);
  EXPECT_EQ(count_outputs(0.0, 0.001, 100), 0);  // interval 0: never
}

TEST(RunControl, StopRequestThrowsInterruptedNamingSignalAndPlace) {
  memdem::model::request_stop(0);
  EXPECT_NO_THROW(memdem::model::check_stop("at t = 1 s"));
  memdem::model::request_stop(SIGTERM);
  try {
    memdem::model::check_stop("at t = 1.5 s, step 7");
    ADD_FAILURE() << "no Interrupted";
  } catch (const memdem::Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_NE(std::string(e.what()).find("SIGTERM at t = 1.5 s, step 7"), std::string::npos) << e.what();
  }
  memdem::model::request_stop(0);
}

TEST(RunControl, SignalHandlerRecordsTheSignalInsteadOfEndingTheProcess) {
  memdem::model::request_stop(0);
  memdem::model::install_stop_handlers();
  std::raise(SIGINT);
  EXPECT_EQ(memdem::model::stop_signal(), SIGINT);
  memdem::model::request_stop(0);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

TEST_F(RunFolderTest, EarlierOutputsAreRemovedAndTheSummarySaysRunning) {
  fs::create_directories(dir_ / "vtk");
  std::ofstream(dir_ / "summary.json") << R"({"status": "ok", "steps": 91170})";
  std::ofstream(dir_ / "history.csv") << "time_s\n0\n";
  std::ofstream(dir_ / "vtk" / "dem_00000.vtp") << "x";
  std::ofstream(dir_ / "series.pvd") << "x";
  std::ofstream(dir_ / "notes.txt") << "the user's own file";
  {
    RunFolder folder(dir_, {{"solver", "dem"}, {"status", "ok"}});
    EXPECT_FALSE(fs::exists(dir_ / "history.csv"));
    EXPECT_FALSE(fs::exists(dir_ / "vtk"));
    EXPECT_FALSE(fs::exists(dir_ / "series.pvd"));
    EXPECT_TRUE(fs::exists(dir_ / "notes.txt"));
    const auto s = nlohmann::json::parse(read_text(dir_ / "summary.json"));
    EXPECT_EQ(s.at("status"), "running");
    EXPECT_EQ(s.at("solver"), "dem");
    folder.write_summary({{"solver", "dem"}, {"status", "ok"}});
  }
  EXPECT_EQ(nlohmann::json::parse(read_text(dir_ / "summary.json")).at("status"), "ok");
}

TEST_F(RunFolderTest, ASecondRunIntoALockedFolderIsRefused) {
  RunFolder first(dir_, {{"solver", "dem"}});
  // flock locks are per open file description: a second process must be refused. Fork one.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int code = 0;
    try {
      RunFolder second(dir_, {{"solver", "dem"}});
      code = 10;  // not refused
    } catch (const memdem::InputError& e) {
      code = std::string(e.what()).empty() ? 11 : 0;
      if (e.problems().empty() || e.problems()[0].message.find("in use by another memdem run") == std::string::npos)
        code = 12;
    } catch (...) {
      code = 13;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: not refused, 12: message does not say why";
  EXPECT_EQ(nlohmann::json::parse(read_text(dir_ / "summary.json")).at("status"), "running");
}

TEST_F(RunFolderTest, FullDiskLeavesTheHistoryEndingWithAWholeRow) {
  // A file-size limit stands in for a full disk (write fails with EFBIG instead of ENOSPC); in a child process so
  // that the limit and SIGXFSZ do not touch the test runner.
  fs::create_directories(dir_);
  const fs::path file = dir_ / "history.csv";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {2000, 2000};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      memdem::model::HistoryWriter w(file, {"time_s", "a_m", "b_m"});
      for (int k = 0; k < 1000; ++k) w.write_row(std::vector<double>{k * 0.1 / 3, 1.0 / 3 + k, -2.0 / 7});
      ::_exit(20);  // the limit was never hit
    } catch (const std::runtime_error&) {
      ::_exit(0);
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const std::string text = read_text(file);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    int commas = 0;
    for (char c : line) commas += c == ',';
    EXPECT_EQ(commas, 2) << "partial row: " << line;
  }
}
