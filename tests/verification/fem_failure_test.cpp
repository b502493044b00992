/// The FEM's failure paths: Newton failing for good throws NumericalError naming the load level (or time and
/// step) and the DOF with the largest residual; the program exits 3 for it and 2 for bad input (called by
/// path through std::system; skipped when the memdem program is not built).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "fem_ref/time_step.h"
#include "fem_ref/fem.h"
#include "model/errors.h"
#include "verification/fem_models.h"

namespace {

std::string numerical_error_of(const nlohmann::json& doc) {
  const auto m = fem_test::build(doc);
  try {
    memdem::fem_ref::run(m, {});
  } catch (const memdem::NumericalError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO EXCEPTION";
}

/// Writes `doc` to a temporary model file and runs `memdem fem` on it; returns the exit status, stderr and
/// stdout into `output`.
int run_program(const nlohmann::json& doc, const std::string& tag, std::string& output) {
  const auto dir = std::filesystem::temp_directory_path() / ("memdem_fem_cli_" + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "model.json") << doc.dump(1);
  const std::string cmd = std::string("\"") + MEMDEM_EXE + "\" fem \"" + (dir / "model.json").string() + "\" -o \"" +
                          (dir / "out").string() + "\" > \"" + (dir / "log.txt").string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(dir / "log.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  output = ss.str();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool have_program() { return std::filesystem::exists(MEMDEM_EXE); }

/// Far beyond the arch's limit load (3.81e-4 for E A = 1) in one load step with 3 iterations: no
/// equilibrium on the first branch, and 20 halvings never reach one Newton can find in 3 iterations.
nlohmann::json hopeless_arch() { return fem_test::shallow_arch_load_control(0.2, 1, 3); }

}  // namespace

TEST(FemFailure, NewtonFailureUnderLoadControlNamesTheLoadLevelAndTheDof) {
  const std::string msg = numerical_error_of(hopeless_arch());
  EXPECT_NE(msg.find("load factor"), std::string::npos) << msg;
  EXPECT_NE(msg.find("node C uy"), std::string::npos) << msg;  // the only loaded free DOF of the apex
  EXPECT_NE(msg.find("residual"), std::string::npos) << msg;
  std::printf("message: %s\n", msg.c_str());
}

TEST(FemFailure, NewtonFailureInDynamicsNamesTheTimeAndStep) {
  // The same arch loaded suddenly far beyond its limit load with 1 Newton iteration allowed per step.
  nlohmann::json doc = fem_test::shallow_arch_load_control(0.2, 1, 1);
  doc["functions"] = {{{"id", "f"}, {"type", "step"}}};
  doc["loads"][0]["function"] = "f";
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 1.0}, {"dt", 0.1}, {"output_interval", 0.1},
                     {"fem", {{"max_iterations", 1}, {"newton_tolerance", 1e-12}}}};
  const std::string msg = numerical_error_of(doc);
  EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("step"), std::string::npos) << msg;
  EXPECT_NE(msg.find("node C"), std::string::npos) << msg;
  std::printf("message: %s\n", msg.c_str());
}

TEST(FemFailureProgram, NewtonFailureExitsThreeWithTheMessage) {
  if (!have_program()) GTEST_SKIP() << MEMDEM_EXE << " not built";
  std::string out;
  EXPECT_EQ(run_program(hopeless_arch(), "newton", out), 3) << out;
  EXPECT_NE(out.find("load factor"), std::string::npos) << out;
  EXPECT_NE(out.find("node C uy"), std::string::npos) << out;
}

TEST(FemFailureProgram, BadInputExitsTwoNamingThePath) {
  if (!have_program()) GTEST_SKIP() << MEMDEM_EXE << " not built";
  nlohmann::json doc = hopeless_arch();
  doc["analysis"]["fem"]["max_iterations"] = 0;  // must be >= 1
  doc["materials"][0]["E"] = -1.0;               // must be > 0
  std::string out;
  EXPECT_EQ(run_program(doc, "bad", out), 2) << out;
  EXPECT_NE(out.find("max_iterations"), std::string::npos) << out;
  EXPECT_NE(out.find("materials[0].E"), std::string::npos) << out;
}

TEST(FemFailure, HopelessDynamicStepStopsAtTheFloorInBoundedWork) {
  // Guards issue 13, 2.3: a step that can never converge (a tolerance below round-off) is halved down to the
  // floor (cap / 2^30) and the run stops there, with the time, the step, the floor and the number of cuts in
  // the message, after 30 + 1 attempts of max_iterations (1) each. 475f249 gave up after 10 cuts, above
  // the floor, without naming it.
  nlohmann::json doc = fem_test::shallow_arch_load_control(0.2, 1, 1);
  doc["functions"] = {{{"id", "f"}, {"type", "step"}}};
  doc["loads"][0]["function"] = "f";
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 1.0}, {"dt", 0.1}, {"output_interval", 0.1},
                     {"fem", {{"max_iterations", 1}, {"newton_tolerance", 1e-30}}}};
  const auto dir = std::filesystem::temp_directory_path() / "memdem_fem_hopeless_dynamic";
  std::filesystem::remove_all(dir);
  std::string msg;
  try {
    memdem::fem_ref::run(fem_test::build(doc), {dir});
  } catch (const memdem::NumericalError& e) {
    msg = e.what();
  }
  for (const char* part : {"t = 0 s", "floor", "cuts in a row", "dt ", "relative residual"})
    EXPECT_NE(msg.find(part), std::string::npos) << part << " in: " << msg;
  std::ifstream in(dir / "fem" / "summary.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["status"], "failed");
  // 0.1 s halved kFloorHalvings + 1 times: below 0.1 / 2^30 (the dynamic floor, fem_ref/time_step.h)
  constexpr int kCuts = memdem::fem_ref::StepController::kFloorHalvings + 1;
  EXPECT_EQ(s["newton"]["cuts"].get<int>(), kCuts);
  EXPECT_LE(s["newton"]["iterations_total"].get<int>(), kCuts);
}

TEST(FemFailure, ArcLengthFailureNamesTheStepLoadFactorAndArcLength) {
  // Guards issue 13, 2.1: on 475f249 a failed arc-length run said "Newton did not converge after repeated
  // step cuts: " and nothing more.
  nlohmann::json doc = fem_test::stiff_axial_cantilever("arc_length");
  doc["analysis"]["fem"]["max_iterations"] = 1;
  doc["analysis"]["fem"]["newton_tolerance"] = 1e-14;
  const std::string msg = numerical_error_of(doc);
  for (const char* part : {"arc-length", "load factor", "arc length", "floor", "relative residual", "vertex"})
    EXPECT_NE(msg.find(part), std::string::npos) << part << " in: " << msg;
}

TEST(FemInput, ConsistentMassIsRefusedForDynamicAnalysesAndKeptForModal) {
  // Guards issue 13, 1.3: the consistent matrix on (a, R A) is a small-rotation form; on 475f249 a dynamic run
  // used it silently (the 45-degree bend's tip history then sits far from lumped mass and the DEM).
  nlohmann::json doc = fem_test::bend45(8, {1}, 1);
  doc["discretization"]["fem"]["mass"] = "consistent";
  doc["functions"] = {{{"id", "f"}, {"type", "step"}}};
  doc["loads"][0]["function"] = "f";
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 0.01}, {"dt", "auto"}};
  const auto dir = std::filesystem::temp_directory_path() / "memdem_fem_consistent_dynamic";
  std::filesystem::remove_all(dir);
  const auto m = fem_test::build(doc);
  try {
    memdem::fem_ref::run(m, {dir});
    ADD_FAILURE() << "no InputError";
  } catch (const memdem::InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("discretization.fem.mass"), std::string::npos) << w;
    EXPECT_NE(w.find("consistent"), std::string::npos) << w;
    EXPECT_NE(w.find("modal"), std::string::npos) << w;  // says where it is still right
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "fem"));  // nothing written
  // the modal analysis of the same model keeps the consistent matrix (exact at the reference state)
  const nlohmann::json md = memdem::fem_ref::modal(m, 2, {});
  EXPECT_EQ(md["modal"]["mass_matrix"], "consistent");
}

TEST(FemInput, KinsolWithArcLengthIsBadInput) {
  // Guards issue 13, 2.1: KINSOL cannot solve the arc-length constraint; on 475f249 the combination ran the
  // built-in Newton for the path and KINSOL for the last correction, without saying so.
  nlohmann::json doc = fem_test::stiff_axial_cantilever("arc_length");
  doc["analysis"]["fem"]["nonlinear_solver"] = "kinsol";
  try {
    memdem::fem_ref::run(fem_test::build(doc), {});
    ADD_FAILURE() << "no InputError";
  } catch (const memdem::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("analysis.fem.nonlinear_solver"), std::string::npos) << e.what();
  }
}

TEST(FemFailureProgram, ConsistentMassInADynamicRunExitsTwo) {
  if (!have_program()) GTEST_SKIP() << MEMDEM_EXE << " not built";
  nlohmann::json doc = fem_test::bend45(8, {1}, 1);
  doc["discretization"]["fem"]["mass"] = "consistent";
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 0.01}, {"dt", "auto"}};
  std::string out;
  EXPECT_EQ(run_program(doc, "consistent", out), 2) << out;
  EXPECT_NE(out.find("discretization.fem.mass"), std::string::npos) << out;
}
