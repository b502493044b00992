// The program under signals, stale folders, tiny output intervals and structures it must refuse (issue 13,
// sections 2.4-2.5 and 3). These run the real program: a signal handler, a lock or a summary file is only
// tested when a process owns it.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace fs = std::filesystem;
using memdem::testing::read_text;
using memdem::testing::run_memdem;
using memdem::testing::scratch_dir;

extern char** environ;

namespace {

const std::string kModels = MEMDEM_SOURCE_DIR "/data/models/";
/// Longest a test waits for a run to write its first rows or to stop after a signal [s].
constexpr double kPatience = 60;

/// Starts `memdem ARGS...` in `dir` (stdout/stderr into files), returns its pid.
pid_t spawn_memdem(const std::vector<std::string>& args, const fs::path& dir) {
  std::vector<std::string> argv_s{MEMDEM_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, (dir / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (dir / "stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;  // the test runner may ignore SIGINT (a background job): give the child default dispositions
  sigemptyset(&none);
  sigset_t all;
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, MEMDEM_EXE, &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

/// Number of lines of a file (0 if it does not exist).
long lines_of(const fs::path& p) {
  std::ifstream in(p);
  long n = 0;
  std::string s;
  while (std::getline(in, s)) ++n;
  return n;
}

/// Runs a long bend45 dynamic DEM run into `out`, sends `sig` once it has written `rows` history rows, and
/// returns the exit status (-1 if it did not stop in time).
int interrupt_run(const fs::path& dir, const fs::path& out, int sig, long rows, const std::string& solver = "dem") {
  // The FEM's steps are error-controlled (F6) on the whole duration: a long run with dense output rows.
  const std::vector<std::string> sets =
      solver == "dem" ? std::vector<std::string>{"--set", "analysis.duration=1000"}
                      : std::vector<std::string>{"--set", "analysis.duration=100", "--set", "analysis.output_interval=1e-4"};
  std::vector<std::string> args{solver, kModels + "bend45_dynamic.json"};
  args.insert(args.end(), sets.begin(), sets.end());
  args.insert(args.end(), {"-o", out.string()});
  const pid_t pid = spawn_memdem(args, dir);
  if (pid < 0) return -2;
  const auto t0 = std::chrono::steady_clock::now();
  auto waited = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  while (lines_of(out / solver / "history.csv") < rows && waited() < kPatience)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, sig);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (waited() > 2 * kPatience) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

}  // namespace

TEST(CliRunControl, SigintStopsTheRunWithAnInterruptedSummaryAndWholeRows) {
  // Red team Part 3: SIGINT ended the process at once, with no message and no summary.json.
  const fs::path dir = scratch_dir("sigint");
  EXPECT_EQ(interrupt_run(dir, dir / "out", SIGINT, 50), 130);
  const auto s = nlohmann::json::parse(read_text(dir / "out" / "dem" / "summary.json"));
  EXPECT_EQ(s.at("status"), "interrupted");
  EXPECT_GT(s.at("time_reached_s").get<double>(), 0.0);
  EXPECT_NE(s.at("message").get<std::string>().find("SIGINT"), std::string::npos);
  const std::string hist = read_text(dir / "out" / "dem" / "history.csv");
  ASSERT_FALSE(hist.empty());
  EXPECT_EQ(hist.back(), '\n');
  EXPECT_NE(read_text(dir / "stderr.txt").find("interrupted by SIGINT"), std::string::npos);
}

TEST(CliRunControl, SigtermOfAReRunLeavesNoStaleOkSummary) {
  // Red team 5a: an interrupted re-run left the previous "ok" summary beside the new, partial history.
  const fs::path dir = scratch_dir("sigterm_rerun");
  ASSERT_EQ(run_memdem("dem " + kModels + "bend45_dynamic.json --set analysis.duration=0.002 -o out", dir).status, 0);
  ASSERT_EQ(nlohmann::json::parse(read_text(dir / "out" / "dem" / "summary.json")).at("status"), "ok");
  EXPECT_EQ(interrupt_run(dir, dir / "out", SIGTERM, 20), 143);
  EXPECT_EQ(nlohmann::json::parse(read_text(dir / "out" / "dem" / "summary.json")).at("status"), "interrupted");
}

TEST(CliRunControl, TheFemStopsOnSigintAndSigtermWithAnInterruptedSummaryAndWholeRows) {
  // Red team Part 3 (sigint_fem, sigterm_fem): the FEM ran on to the end after SIGINT (exit 0, status "ok")
  // and died of SIGTERM with no summary.json.
  for (const auto& [sig, code, name] : {std::tuple{SIGINT, 130, "SIGINT"}, std::tuple{SIGTERM, 143, "SIGTERM"}}) {
    const fs::path dir = scratch_dir(std::string("fem_") + name);
    EXPECT_EQ(interrupt_run(dir, dir / "out", sig, 30, "fem"), code) << name << ": " << read_text(dir / "stderr.txt");
    const auto s = nlohmann::json::parse(read_text(dir / "out" / "fem" / "summary.json"));
    EXPECT_EQ(s.at("status"), "interrupted") << name;
    EXPECT_GT(s.value("time_reached_s", 0.0), 0.0) << name;
    EXPECT_LT(s.value("time_reached_s", 1e9), 100.0) << name;
    EXPECT_NE(s.at("message").get<std::string>().find(name), std::string::npos) << s.at("message");
    EXPECT_TRUE(s.contains("dynamic")) << name << ": the step record of the part that ran";
    const std::string hist = read_text(dir / "out" / "fem" / "history.csv");
    ASSERT_FALSE(hist.empty());
    EXPECT_EQ(hist.back(), '\n');
    EXPECT_GE(lines_of(dir / "out" / "fem" / "history.csv"), 30);
  }
}

TEST(CliRunControl, ModalWritesItsOwnFolderAndLeavesTheFemRunAlone) {
  // Red team Part 3 (modal_after_fem): memdem modal overwrote the FEM run's summary.json in <out>/fem.
  const fs::path dir = scratch_dir("modal_after_fem");
  ASSERT_EQ(run_memdem("fem " + kModels + "bend45_dynamic.json --set analysis.duration=0.002 -o out", dir).status, 0);
  const auto r = run_memdem("modal " + kModels + "bend45_dynamic.json -n 2 -o out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("out/modal"), std::string::npos) << r.out;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir / "out" / "fem" / "summary.json")).at("analysis"), "dynamic");
  const auto m = nlohmann::json::parse(read_text(dir / "out" / "modal" / "summary.json"));
  EXPECT_EQ(m.at("status"), "ok");
  EXPECT_EQ(m.at("modal").at("frequencies_hz").size(), 2u);
}

TEST(CliRunControl, ASecondRunIntoTheSameFolderIsRefused) {
  // Red team 5d: two runs into one folder both exited 0 and mixed their rows.
  const fs::path dir = scratch_dir("two_writers");
  const pid_t first = spawn_memdem({"dem", kModels + "bend45_dynamic.json", "--set", "analysis.duration=1000", "-o",
                                    (dir / "out").string()}, dir);
  ASSERT_GT(first, 0);
  const auto t0 = std::chrono::steady_clock::now();
  while (lines_of(dir / "out" / "dem" / "history.csv") < 5 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < kPatience)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const fs::path dir2 = dir / "second";
  const auto r = run_memdem("dem " + kModels + "bend45_dynamic.json --set analysis.duration=0.002 -o ../out", dir2);
  ::kill(first, SIGINT);
  int status = 0;
  ::waitpid(first, &status, 0);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("in use by another memdem run"), std::string::npos) << r.err;
}

TEST(CliRunControl, AnOutputIntervalFarBelowTheStepEndsWithOneRowPerStep) {
  // Red team F31 / F32: an output or VTK interval of 1e-30 s never finished.
  const fs::path dir = scratch_dir("tiny_interval");
  const auto r = run_memdem("dem " + kModels + "bend45_dynamic.json --set analysis.duration=0.0005 "
                            "--set analysis.output_interval=1e-30 --set output.vtk_interval=1e-30 -o out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = nlohmann::json::parse(read_text(dir / "out" / "dem" / "summary.json"));
  EXPECT_EQ(lines_of(dir / "out" / "dem" / "history.csv"), s.at("steps").get<long>() + 2);  // header, t = 0
}

TEST(CliRunControl, AMechanismIsRefusedByEveryCommandBeforeAnyOutput) {
  // Red team D23: validate 0, then DEM 27 s of relaxation and exit 3, FEM exit 3 "singular tangent?".
  const fs::path dir = scratch_dir("mechanism");
  for (const char* cmd : {"validate", "dem", "fem", "compare"}) {
    const std::string out = std::string(cmd) == "validate" ? "" : " -o out";
    const auto r = run_memdem(std::string(cmd) + " " + kModels + "cantilever.json --set supports[0].dofs=pinned" + out, dir);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("mechanism"), std::string::npos) << cmd << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliRunControl, ANonSquareRectangleRunsWithTheTotalLawChosenAndSaidSo) {
  // Red team C07 / newcomer friction 1: the default law refused every non-square rectangle.
  const fs::path dir = scratch_dir("rectangle");
  const auto r = run_memdem("dem " + kModels + "cantilever.json --set sections[0].h=0.04 -o out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = nlohmann::json::parse(read_text(dir / "out" / "dem" / "summary.json"));
  EXPECT_EQ(s.at("bond_law"), "total");
  EXPECT_NE(s.at("bond_law_source").get<std::string>().find("Iy != Iz"), std::string::npos);
}

TEST(CliRunControl, AutoDampingIsBitIdenticalForAnyThreadCountEvenWithAThreadedBlas) {
  // Red team 8 / issue 13 (1.4): with OpenBLAS behind libblas.so.3 the FEM modal analysis that resolves omega0
  // "auto" summed by thread, so the DEM history of k6_dome_impact differed between 1 and 2 threads. Run it under
  // OpenBLAS when the machine has it (Debian libopenblas0-pthread), else under whatever BLAS is installed.
  const std::string openblas = "/usr/lib/x86_64-linux-gnu/openblas-pthread";
  const std::string lib = fs::exists(openblas + "/libblas.so.3") ? "LD_LIBRARY_PATH=" + openblas + " " : "";
  const fs::path dir = scratch_dir("threads_auto_damping");
  std::string hist[2];
  double omega0[2] = {0, 0};
  for (int t = 1; t <= 2; ++t) {
    const std::string out = "t" + std::to_string(t);
    const std::string cmd = "cd '" + dir.string() + "' && " + lib + "OMP_NUM_THREADS=" + std::to_string(t) + " '" +
                            MEMDEM_EXE "' -q dem " + kModels + "k6_dome_impact.json --set analysis.duration=0.0005 -o " +
                            out + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    hist[t - 1] = read_text(dir / out / "dem" / "history.csv");
    omega0[t - 1] = nlohmann::json::parse(read_text(dir / out / "dem" / "summary.json"))
                        .at("damping").at("omega0_rad_s").get<double>();
  }
  EXPECT_EQ(omega0[0], omega0[1]);
  EXPECT_TRUE(hist[0] == hist[1]) << "histories differ between 1 and 2 threads" << (lib.empty() ? "" : " (OpenBLAS)");
}
