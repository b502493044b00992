/// The DEM static solver of issue 13, item 2.2 (dem/static_relaxation.h, doc/theory.md R1-R9): the stalls of
/// the secant-damped explicit relaxation of 475f249 on soft modes (a thin strip, a finely divided cantilever)
/// and what the preconditioned Newton-Krylov solver that replaces it must keep: large rotations with both bond
/// laws, an incremental-law equilibrium that does not depend on the solver's path, results independent of
/// the thread count, and a fast, named failure. Iteration counts are deterministic and asserted; wall times
/// are in bench/dem_static.cpp, never here.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "dem/discretize.h"
#include "dem/static_relaxation.h"
#include "dem/system.h"
#include "dem_verif_models.h"
#include "model/errors.h"
#include "model/reader.h"

namespace memdem::dem_verif {
namespace {

const std::filesystem::path kModels = std::filesystem::path(MEMDEM_SOURCE_DIR) / "data/models";

model::Model load(const std::string& file, const std::vector<std::string>& sets = {}) {
  std::vector<model::Override> ov;
  for (const auto& s : sets) ov.push_back(model::parse_override(s));
  return model::load_model(kModels / file, ov);
}

long total_steps(const nlohmann::json& s) {
  long n = 0;
  for (const auto& l : s.at("static").at("levels")) n += l.at("steps").get<long>();
  return n;
}

// ---- the stalls of 475f249 ------------------------------------------------------------------------------

/// Newton iterations allowed for the strip (measured: 9). The secant-damped relaxation of 475f249 stays at
/// residual 1.4e-4 after 2e6 steps on the same model (issue 13: 3e-4 on the strip).
constexpr long kStripIterations = 30;

TEST(DemStaticRelaxation, ThinStripConvergesWithinABoundOfIterations) {
  // Guards issue 13 item 2.2: data/models/strip_static.json (b/h = 1/50, loaded at half its lateral-torsional
  // critical load in the stiff plane, 1e-3 of that out of plane) to residual 1e-6.
  model::Model m = load("strip_static.json");
  m.analysis.dem.static_max_steps = kStripIterations;
  ASSERT_EQ(m.analysis.dem.static_tolerance, 1e-6);
  const nlohmann::json s = run_dem(m, scratch_dir("strip"));
  ASSERT_EQ(s.value("status", ""), "ok");
  const auto& lv = s.at("static").at("levels").at(0);
  const Eigen::Vector3d u = static_displacement(s, 0, "tip");
  std::printf("[strip] %ld iterations, residual %.3e, tip u (%.6e, %.6e, %.6e) m\n", lv.value("steps", -1L),
              lv.value("residual", -1.0), u.x(), u.y(), u.z());
  EXPECT_TRUE(lv.value("converged", false));
  EXPECT_LT(lv.value("residual", 1.0), 1e-6);
  EXPECT_LE(lv.value("steps", kStripIterations + 1), kStripIterations);
}

/// Refinement: particles per member 161 -> 641 (4x). The explicit relaxation needs ~N^2 more steps (its
/// slowest mode's pseudo-frequency falls like 1/N^2 against the fastest); the preconditioned solver's
/// iterations must grow at most linearly (measured: constant).
constexpr double kRefinementRatio = 640.0 / 160.0;
/// Iterations allowed per level, far below what 475f249 needs for 161 particles (it stops there).
constexpr long kRefinementCap = 2000;

TEST(DemStaticRelaxation, IterationsGrowAtMostLinearlyWithRefinement) {
  // Guards issue 13 item 2.2 (a 2001-particle static cantilever had not converged after 300 s): the shipped
  // cantilever with a tip load 100 times its linear check load (tip deflection 0.1 L: geometrically
  // nonlinear, so that Newton has work to do).
  long steps[2] = {0, 0};
  int k = 0;
  for (int n : {161, 641}) {
    model::Model m = load("cantilever.json", {"discretization.dem.particles_per_member=" + std::to_string(n),
                                              "loads[0].force=[0,0,-840]"});
    m.analysis.dem.static_max_steps = kRefinementCap;
    const nlohmann::json s = run_dem(m, scratch_dir("refine"));
    ASSERT_EQ(s.value("status", ""), "ok") << n;
    const auto& lv = s.at("static").at("levels").at(0);
    EXPECT_TRUE(lv.value("converged", false)) << n;
    steps[k++] = lv.value("steps", kRefinementCap);
    std::printf("[refinement] %d particles: %ld iterations (%ld Krylov), residual %.3e\n", n, lv.value("steps", -1L),
                lv.value("krylov_iterations", -1L), lv.value("residual", -1.0));
  }
  EXPECT_LE(static_cast<double>(steps[1]), kRefinementRatio * static_cast<double>(steps[0]));
}

// ---- what must keep working -------------------------------------------------------------------------------

/// Closure of data/models/rollup.json (full circle, no out-of-plane restraint: above the lateral-torsional
/// critical moment the planar equilibrium is a saddle) and agreement of the two bond laws [fraction of L]:
/// the 20-bond polygon closes exactly, so what remains is the residual (1e-6 of the load) and, for the
/// incremental law, its path (R6: 1e-7 L measured with increments of 0.01 rad). 475f249 reached 6e-7 L.
constexpr double kClosure = 1e-6;

TEST(DemStaticRelaxation, UnrestrainedRollUpClosesWithBothBondLaws) {
  Eigen::Vector3d tips[2][3];
  int k = 0;
  for (const char* law : {"incremental", "total"}) {
    const model::Model m = load("rollup.json", {std::string("discretization.dem.bond_law=\"") + law + "\""});
    const nlohmann::json s = run_dem(m, scratch_dir("rollup"));
    ASSERT_EQ(s.value("status", ""), "ok") << law;
    for (std::size_t l = 0; l < 3; ++l) tips[k][l] = static_position(s, l, "tip");
    std::printf("[rollup] %s: %ld iterations; tip at the full circle (%.3e, %.3e, %.3e) m\n", law, total_steps(s),
                tips[k][2].x(), tips[k][2].y(), tips[k][2].z());
    EXPECT_LT(tips[k][2].norm(), kClosure) << law;  // L = 1 m, root at the origin
    ++k;
  }
  for (std::size_t l = 0; l < 3; ++l) EXPECT_LT((tips[0][l] - tips[1][l]).norm(), kClosure) << "level " << l;
}

/// The incremental law's equilibrium must not depend on how the solver gets there: the increments' step
/// angle halved moves the bend's tip by less than this [m] (measured 5e-7 m; the path error falls like the
/// square of the angle, R6). For scale: at P = 300 N the total law's tip lies 1.0e-4 m away (3D rotations do
/// not commute, so the incremental law is path dependent), 475f249's secant relaxation's 1.2e-4 m (its
/// dynamic path).
constexpr double kPathIndependence = 3e-6;

TEST(DemStaticRelaxation, IncrementalLawEquilibriumDoesNotDependOnTheSolverPath) {
  const model::Model m = load("bend45_static.json", {"analysis.dem.static_tolerance=1e-8"});
  ASSERT_EQ(m.discretization.bond_law, model::BondLaw::incremental);
  Eigen::Vector3d tip[2];
  int k = 0;
  for (double angle : {0.01, 0.005}) {
    const dem::Discretization disc = dem::discretize(m);
    dem::System sys(m, disc);
    sys.threads = 1;
    dem::StaticRelaxation::Options opt = dem::StaticRelaxation::Options::from_model(m);
    opt.path_angle = angle;
    dem::StaticRelaxation relax(m, disc, sys, opt);
    for (double f : m.analysis.load_factors) ASSERT_TRUE(relax.relax(f).converged) << angle;
    const auto& st = disc.stations[1];
    ASSERT_EQ(st.name, "tip");
    tip[k++] = disc.particles.x0.col(st.p0) + sys.u.col(st.p0);
  }
  std::printf("[path] bend45 tip at 600 N: (%.9f, %.9f, %.9f) m, moved %.3e m by halving the angle\n", tip[0].x(),
              tip[0].y(), tip[0].z(), (tip[0] - tip[1]).norm());
  EXPECT_LT((tip[0] - tip[1]).norm(), kPathIndependence);
}

/// The explicit solvers kept for comparison reach the preconditioned solver's equilibrium: tip deflection
/// within this fraction (residual 1e-8 of the load on a statically determinate cantilever: ~1e-8; the
/// explicit solvers stop at the first step below it, from either side).
constexpr double kSameEquilibrium = 1e-6;

TEST(DemStaticRelaxation, ExplicitSolversReachTheSameEquilibrium) {
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const char* solver : {"preconditioned", "secant_damping", "kinetic_damping", "fire", "adaptive_damping"}) {
    const model::Model m = load("cantilever.json", {std::string("analysis.dem.static_solver=\"") + solver + "\"",
                                                    "analysis.dem.static_tolerance=1e-8"});
    const nlohmann::json s = run_dem(m, scratch_dir("explicit"));
    ASSERT_EQ(s.value("status", ""), "ok") << solver;
    EXPECT_EQ(s.value("static_solver", ""), solver);
    const Eigen::Vector3d u = static_displacement(s, 0, "tip");
    std::printf("[solvers] %-16s %7ld steps: tip uz %.12e m\n", solver, total_steps(s), u.z());
    if (ref.norm() == 0) ref = u;
    EXPECT_LT((u - ref).norm(), kSameEquilibrium * ref.norm()) << solver;
  }
}

TEST(DemStaticRelaxation, ResultsDoNotDependOnTheThreadCount) {
  // The K6 dome (3355 particles) with every loop parallel (parallel_minimum 1): the finite differences of
  // Newton-Krylov would amplify any non-deterministic sum.
  const model::Model m = load("k6_dome_static.json");
  Eigen::Matrix3Xd u[2];
  long steps[2] = {0, 0};
  for (int t : {1, 2}) {
    const dem::Discretization disc = dem::discretize(m);
    dem::System sys(m, disc);
    sys.threads = t;
    sys.parallel_minimum = 1;
    sys.total_law = m.discretization.bond_law == model::BondLaw::total;
    dem::StaticRelaxation relax(m, disc, sys, dem::StaticRelaxation::Options::from_model(m));
    for (double f : m.analysis.load_factors) {
      const dem::StaticLevel lv = relax.relax(f);
      ASSERT_TRUE(lv.converged) << f;
      steps[t - 1] += lv.steps;
    }
    u[t - 1] = sys.u;
  }
  std::printf("[threads] dome: %ld / %ld Newton iterations, max |u1 - u2| = %.3e m\n", steps[0], steps[1],
              (u[0] - u[1]).cwiseAbs().maxCoeff());
  EXPECT_EQ(steps[0], steps[1]);
  EXPECT_TRUE((u[0].array() == u[1].array()).all());
}

// ---- failures and input ----------------------------------------------------------------------------------

/// Newton iterations after which a mechanism must have been given up (measured: 1; 475f249 relaxed 2e6 steps
/// and said only "did not converge").
constexpr long kFailFast = 100;

TEST(DemStaticRelaxation, LoadedMechanismFailsFastNamingLevelResidualAndCause) {
  // A cantilever pinned (not clamped) at the root: a rigid rotation about the pin carries the tip load. The
  // reader refuses this model (model/structure_check.h), so the pin is set in memory past the reader: the
  // solver's own fail-fast is the second line of defence for mechanisms the topology check cannot see.
  model::Model m = load("cantilever.json");
  ASSERT_FALSE(m.supports.empty());
  for (int d = 3; d < 6; ++d) m.supports[0].fixed[d] = false;
  std::string what;
  try {
    run_dem(m, scratch_dir("mechanism"));
    ADD_FAILURE() << "a pinned cantilever converged";
  } catch (const NumericalError& e) {
    what = e.what();
  }
  std::printf("[mechanism] %s\n", what.c_str());
  EXPECT_TRUE(std::regex_search(what, std::regex("load factor 1"))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("residual [0-9]"))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("mechanism"))) << what;
  std::smatch it;
  ASSERT_TRUE(std::regex_search(what, it, std::regex("after ([0-9]+) iterations"))) << what;
  EXPECT_LE(std::stol(it[1]), kFailFast);
}

TEST(DemStaticRelaxation, NewtonFailureFallsBackToExplicitRelaxationAndHangsTheStripLikeACable) {
  // Red team C07: a 1 m cantilever strip b = 1e-8 m x h = 0.02 m, the tip load 8.4 N across its weak axis
  // (EI_weak = 3.5e-13 N m^2 against EA = 42 N, 1e14 apart): Newton fails at the first load increment (exit 3
  // before R9). Without bending stiffness the strip hangs from the root like a cable stretched by the load:
  // tip at z = -(L + P L / EA) = -1.2 m, x = 0 (the FEM reference: -1.2 m). The explicit fallback finds it.
  model::Model m = load("cantilever.json", {"sections[0].b=1e-8"});
  const double EA = m.materials.at(0).E * 1e-8 * 0.02;
  const double L = 1.0, P = 8.4;
  const nlohmann::json s = run_dem(m, scratch_dir("cable"));
  const nlohmann::json& lv = s.at("static").at("levels").at(0);
  EXPECT_TRUE(lv.value("converged", false));
  EXPECT_EQ(lv.value("fallback", ""), "secant_damping") << lv.dump();
  const auto pos = lv.at("stations").at("tip").at("position");
  std::printf("[cable] tip (%.9f, %.3e, %.9f) m, closed form (0, 0, %.9f) m; %ld fallback steps after %ld "
              "Newton iterations\n",
              pos.at(0).get<double>(), pos.at(1).get<double>(), pos.at(2).get<double>(), -(L + P * L / EA),
              lv.value("steps", 0L), lv.value("newton_iterations", 0L));
  // The residual tolerance 1e-6 of the load: the position to ~1e-5 of the length.
  EXPECT_NEAR(pos.at(2).get<double>(), -(L + P * L / EA), 1e-5);
  EXPECT_NEAR(pos.at(0).get<double>(), 0.0, 1e-4);
}

TEST(DemStaticRelaxation, AVanishingStiffnessFailsInsteadOfLoopingOnIncrementsBelowRoundOff) {
  // Red team B03 (E = 1e-300 Pa): the load increments of R5 fell below the resolution of the load factor and
  // Newton looped on them without counting an iteration (a hang). Now: the level fails, the fallback (R9)
  // diverges at once, NumericalError within a second.
  model::Model m = load("cantilever.json", {"materials[0].E=1e-300"});
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(run_dem(m, scratch_dir("e_tiny")), NumericalError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

TEST(DemStaticRelaxation, ProgramExitsWithStatusThreeWhenALevelDoesNotConverge) {
  if (!std::filesystem::exists(MEMDEM_EXE)) GTEST_SKIP() << MEMDEM_EXE << " not built (test_dem does not build it)";
  const std::filesystem::path out = scratch_dir("cli_static");
  const std::string cmd = std::string("\"") + MEMDEM_EXE + "\" dem \"" + (kModels / "strip_static.json").string() +
                          "\" -o \"" + out.string() + "\" --set analysis.dem.static_max_steps=2 > \"" +
                          (out / "cli.log").string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 3);
  std::ifstream in(out / "dem" / "summary.json");
  ASSERT_TRUE(in);
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s.value("status", ""), "failed");
  const std::string msg = s.value("message", "");
  EXPECT_TRUE(std::regex_search(msg, std::regex("load factor 1 within 2 iterations.*residual [0-9]"))) << msg;
}

TEST(DemStaticRelaxation, StaticSolverKeyIsReadAndMassScalingRefusedWhereItDoesNotApply) {
  EXPECT_EQ(load("cantilever.json").analysis.dem.static_solver, model::DemStaticSolver::preconditioned);
  EXPECT_EQ(load("cantilever.json", {"analysis.dem.static_solver=\"fire\""}).analysis.dem.static_solver,
            model::DemStaticSolver::fire);
  EXPECT_THROW(load("cantilever.json", {"analysis.dem.static_solver=\"newton\""}), InputError);
  // mass_scaling false means real masses for an explicit relaxation; the preconditioned solver has none.
  const model::Model m = load("cantilever.json", {"analysis.dem.mass_scaling=false"});
  EXPECT_THROW(dem::StaticRelaxation::Options::from_model(m), InputError);
  const model::Model e = load("cantilever.json", {"analysis.dem.mass_scaling=false",
                                                  "analysis.dem.static_solver=\"secant_damping\""});
  EXPECT_FALSE(dem::StaticRelaxation::Options::from_model(e).mass_scaling);
  // The default static_max_steps depends on the solver: Newton iterations or explicit steps.
  EXPECT_EQ(dem::StaticRelaxation::Options::from_model(load("cantilever.json")).max_steps, 10000);
  EXPECT_EQ(dem::StaticRelaxation::Options::from_model(e).max_steps, 2000000);
}

}  // namespace
}  // namespace memdem::dem_verif
