// Command-line habits (issue 13, section 3 "CLI habits"): global options after the subcommand, `--set` not
// greedy over MODEL, --version, unknown subcommands named, range messages with plain numbers, help texts that
// say what happens, -q silencing the timing line. Each test fails on 475f249.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "unit/cli_test_util.h"

namespace memdem::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kModels = fs::path(MEMDEM_SOURCE_DIR) / "data" / "models";
const std::string kCantilever = "'" + (kModels / "cantilever.json").string() + "'";

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// 475f249: "The following arguments were not expected: -q" (exit 2).
TEST(CliHabits, GlobalOptionsAfterTheSubcommand) {
  EXPECT_EQ(run_memdem("validate " + kCantilever + " -q", scratch_dir("habits_q_after")).status, 0);
  EXPECT_EQ(run_memdem("validate " + kCantilever + " --verbose", scratch_dir("habits_v_after")).status, 0);
  EXPECT_EQ(run_memdem("-q validate " + kCantilever, scratch_dir("habits_q_before")).status, 0);
}

// 475f249: `--set` took MODEL as a second override ("MODEL is required", exit 2).
TEST(CliHabits, SetIsNotGreedyOverTheModel) {
  const fs::path dir = scratch_dir("habits_set");
  const ProgramResult r =
      run_memdem("-q dem --set discretization.dem.particles_per_member=5 " + kCantilever + " -o out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "out" / "dem" / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in).value("n_particles", 0), 5);
  // Two overrides, each one value, before the model.
  EXPECT_EQ(run_memdem("validate --set discretization.dem.particles_per_member=5 --set "
                       "discretization.fem.elements_per_member=3 " + kCantilever,
                       scratch_dir("habits_set2"))
                .status,
            0);
  // A bad override still names its path.
  const ProgramResult bad = run_memdem(
      "validate --set discretization.dem.particles_per_member=1 " + kCantilever, scratch_dir("habits_set_bad"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_TRUE(contains(bad.err, "discretization.dem.particles_per_member")) << bad.err;
}

// 475f249: no --version ("The following arguments were not expected", exit 2).
TEST(CliHabits, VersionNamesProjectVersionAndGitHash) {
  const ProgramResult r = run_memdem("--version", scratch_dir("habits_version"));
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(memdem [0-9]+\.[0-9]+\.[0-9]+ \(git [0-9a-z-]+\))"))) << r.out;
}

// 475f249: "A subcommand is required" for `memdem run x.json`.
TEST(CliHabits, UnknownSubcommandIsNamedWithTheChoices) {
  const ProgramResult r = run_memdem("run x.json", scratch_dir("habits_unknown"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "unknown subcommand 'run'")) << r.err;
  EXPECT_TRUE(contains(r.err, "dem, fem")) << r.err;
  const ProgramResult g = run_memdem("generate tower -o t.json", scratch_dir("habits_unknown_kind"));
  EXPECT_EQ(g.status, 2);
  EXPECT_TRUE(contains(g.err, "unknown subcommand 'tower'")) << g.err;
  EXPECT_TRUE(contains(g.err, "cantilever")) << g.err;
}

// 475f249: "Value 0 not in range 2.225074e-308 to 1797693134862315708145274237317043567980705675258449965989..."
TEST(CliHabits, RangeMessagesNameTheBoundPlainly) {
  for (const std::string& args : {"modal -n 0 " + kCantilever, "dem --threads -1 " + kCantilever,
                                  "compare --tolerance -1 " + kCantilever}) {
    const ProgramResult r = run_memdem(args, scratch_dir("habits_range"));
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_FALSE(contains(r.err, "1797693")) << r.err;
    EXPECT_FALSE(contains(r.err, "e-308")) << r.err;
    EXPECT_TRUE(contains(r.err, "expected")) << r.err;
    constexpr std::size_t short_message = 200;  // one line naming the option, the bound and the value
    EXPECT_LT(r.err.size(), short_message) << r.err;
  }
}

// 475f249: "check a model; print every problem found (exit 2)", though a valid model exits 0.
TEST(CliHabits, HelpTextsSayWhatHappens) {
  const ProgramResult v = run_memdem("validate --help", scratch_dir("habits_help_validate"));
  EXPECT_FALSE(contains(v.out, "(exit 2)")) << v.out;
  EXPECT_TRUE(contains(v.out, "exit 0")) << v.out;
  const ProgramResult c = run_memdem("compare --help", scratch_dir("habits_help_compare"));
  EXPECT_TRUE(contains(c.out, "Exit status 4")) << c.out;
  EXPECT_TRUE(contains(c.out, "doc/reference-spec.md")) << c.out;
  const ProgramResult s = run_memdem("converge --help", scratch_dir("habits_help_converge"));
  EXPECT_TRUE(contains(s.out, "doc/study-schema.md")) << s.out;
  EXPECT_TRUE(contains(s.out, "--allow-run-as-root")) << s.out;
}

// 475f249: "memdem: done in ... s" printed under -q.
TEST(CliHabits, QuietSilencesTheTimingLine) {
  const std::string run = "dem " + kCantilever + " --set discretization.dem.particles_per_member=5 -o out";
  const ProgramResult loud = run_memdem(run, scratch_dir("habits_loud"));
  ASSERT_EQ(loud.status, 0) << loud.err;
  EXPECT_TRUE(contains(loud.err, "memdem: done in")) << loud.err;
  for (const std::string& args : {"-q " + run, run + " -q"}) {
    const ProgramResult quiet = run_memdem(args, scratch_dir("habits_quiet"));
    ASSERT_EQ(quiet.status, 0) << quiet.err;
    EXPECT_FALSE(contains(quiet.err, "memdem: done in")) << args << "\n" << quiet.err;
  }
}

}  // namespace
}  // namespace memdem::testing
