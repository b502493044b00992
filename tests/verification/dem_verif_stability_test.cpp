/// Stability and failure paths of the DEM (issue 3, items 7-8), black box through memdem::dem::run:
/// 7. a dt 10 % above the reported dt_stable is refused unless allow_unstable_dt; 10 % below runs stably;
/// 8. a blow-up (allow_unstable_dt, 3 x dt_stable) and a static level that cannot converge end in a
///    NumericalError that says where and when, and the history written so far parses.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "dem_verif_models.h"
#include "dem_verif_reference.h"
#include "model/reader.h"

namespace memdem::dem_verif {
namespace {

constexpr std::array<bool, 6> kXYPlane{{true, true, false, false, false, true}};
/// Tip deflection of the step load / L (linear regime).
constexpr double kAmplitude = 1e-4;

/// An undamped chain cantilever (11 particles) under a step load shaped like its x-y mode 1: it vibrates as
/// u = u_st (1 - cos omega1 t), with constant amplitude if the integration is stable.
struct StepCase {
  model::Model m;
  double omega1 = 0;
};

StepCase make_step_case() {
  CantileverSpec c;
  c.L = 1.0;
  c.props = BeamProps::square(0.05);
  c.theory = model::BeamTheory::euler_bernoulli;
  c.particles = 11;
  StepCase sc;
  sc.m = make_chain_cantilever(c, "stability");
  const DiscreteModel d = restrict_dofs(assemble_discrete(sc.m), kXYPlane);
  const Modes md = solve_modes(d);
  sc.omega1 = md.omega(0);
  const int tip_uy = d.free_index(6 * (c.particles - 1) + 1);
  const double scale = kAmplitude * c.L * sc.omega1 * sc.omega1 / md.phi(tip_uy, 0);
  add_mode_shaped_loads(sc.m, d, md.phi.col(0), scale, -1);
  return sc;
}

/// The stable step the DEM reports (summary dt_stable) for the step case, from a run of T1 / 100.
double reported_stable_step(const StepCase& sc, const char* scratch) {
  model::Model probe = sc.m;
  const double T1 = 2 * kPi / sc.omega1;
  set_dynamic(probe, T1 / 100, T1 / 100);
  return run_dem(probe, scratch_dir(scratch)).at("dt_stable").get<double>();
}

/// Growth of the vibration amplitude allowed over the run for "stable": the mode-shaped step load gives a
/// constant amplitude up to sampling (T1/400: 3e-5) and the small out-of-mode content of the DEM.
constexpr double kNoGrowth = 1e-2;
constexpr double kEnergyBalance = 1e-3;

TEST(DemVerifStability, DtAboveStableLimitIsRefusedUnlessAllowed) {
  StepCase sc = make_step_case();
  const double T1 = 2 * kPi / sc.omega1;
  // Probe: the reported limit for this model.
  model::Model probe = sc.m;
  set_dynamic(probe, T1 / 100, T1 / 100);
  const nlohmann::json ps = run_dem(probe, scratch_dir("probe"));
  const double dt_stable = ps.at("dt_stable").get<double>();
  ASSERT_GT(dt_stable, 0);
  std::printf("[stability] dt_stable %.6e s, dt_stable_undamped %.6e s, omega_max %.6e, auto dt %.6e\n", dt_stable,
              ps.value("dt_stable_undamped", 0.0), ps.value("omega_max", 0.0), ps.value("dt", 0.0));
  EXPECT_LE(ps.value("dt", 1.0), dt_stable * (1 + 1e-12)) << "auto dt above the stable limit";

  // 10 % above: refused.
  {
    model::Model m = sc.m;
    set_dynamic(m, 50 * 1.1 * dt_stable, 1.1 * dt_stable, 1.1 * dt_stable);
    EXPECT_THROW(run_dem(m, scratch_dir("above")), NumericalError);
    try {
      run_dem(m, scratch_dir("above"));
    } catch (const NumericalError& e) {
      std::printf("[stability] refusal message: %s\n", e.what());
      EXPECT_TRUE(std::regex_search(std::string(e.what()), std::regex("dt|time step", std::regex::icase)))
          << e.what();
    }
  }
  // 10 % above with allow_unstable_dt: accepted (a few steps, too few for any growth to matter).
  {
    model::Model m = sc.m;
    m.analysis.dem.allow_unstable_dt = true;
    set_dynamic(m, 10 * 1.1 * dt_stable, 1.1 * dt_stable, 1.1 * dt_stable);
    nlohmann::json s;
    EXPECT_NO_THROW(s = run_dem(m, scratch_dir("allowed")));
    EXPECT_EQ(s.value("status", ""), "ok");
    EXPECT_NEAR(s.value("dt", 0.0), 1.1 * dt_stable, 1e-12 * dt_stable);
  }
  // 10 % below: runs, and the vibration neither grows nor loses energy over many periods.
  {
    model::Model m = sc.m;
    const double dt = 0.9 * dt_stable;
    set_dynamic(m, 10 * T1, T1 / 400, dt);
    const std::filesystem::path out = scratch_dir("below");
    const nlohmann::json s = run_dem(m, out);
    ASSERT_EQ(s.value("status", ""), "ok");
    EXPECT_NEAR(s.value("dt", 0.0), dt, 1e-12 * dt);
    const History h = read_history(out / "dem" / "history.csv");
    const std::vector<double>& t = h.col("time_s");
    const std::vector<double>& u = h.col("tip.uy_m");
    double first = 0, last = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] <= 2 * T1) first = std::max(first, std::abs(u[i]));
      if (t[i] >= 8 * T1) last = std::max(last, std::abs(u[i]));
    }
    const double balance = s.at("energy").value("balance_error", 1.0);
    std::printf("[stability] 0.9 dt_stable: %ld steps, peak |u| first 2 T1 %.6e, last 2 T1 %.6e (ratio %.6f), "
                "energy balance %.3e\n",
                s.value("steps", 0L), first, last, last / first, balance);
    EXPECT_LT(last / first, 1 + kNoGrowth);
    EXPECT_GT(last / first, 1 - kNoGrowth);
    EXPECT_LT(std::abs(balance), kEnergyBalance);
  }
}

/// The reported limit is the real one, not only a safe bound: 10 % above it, with allow_unstable_dt, the
/// run diverges (central differences amplify the highest mode by ~2.4 per step at omega dt = 2.2, so
/// round-off reaches the runaway threshold within a few hundred steps).
constexpr int kStepsToDiverge = 2000;

TEST(DemVerifStability, TenPercentAboveTheReportedLimitDiverges) {
  StepCase sc = make_step_case();
  const double dt_stable = reported_stable_step(sc, "probe_sharp");
  model::Model m = sc.m;
  m.analysis.dem.allow_unstable_dt = true;
  const double dt = 1.1 * dt_stable;
  set_dynamic(m, kStepsToDiverge * dt, 100 * dt, dt);
  std::string what;
  try {
    run_dem(m, scratch_dir("sharp"));
  } catch (const NumericalError& e) {
    what = e.what();
  }
  std::printf("[stability] 1.1 dt_stable with allow_unstable_dt: %s\n", what.empty() ? "ran to the end" : what.c_str());
  EXPECT_FALSE(what.empty()) << "no divergence within " << kStepsToDiverge << " steps at 1.1 dt_stable";
}

// ---- 8. Failure paths -------------------------------------------------------------------------------------

TEST(DemVerifFailure, BlowUpThrowsNumericalErrorNamingTimeStepAndParticle) {
  StepCase sc = make_step_case();
  const double T1 = 2 * kPi / sc.omega1;
  const double dt_stable = reported_stable_step(sc, "probe8");

  model::Model m = sc.m;
  m.analysis.dem.allow_unstable_dt = true;
  const double dt = 3 * dt_stable;
  set_dynamic(m, 5 * T1, dt, dt);  // a history row every step, so rows exist before the blow-up
  const std::filesystem::path out = scratch_dir("blowup");
  std::string what;
  try {
    run_dem(m, out);
    ADD_FAILURE() << "dt = 3 dt_stable ran to the end without a NumericalError";
  } catch (const NumericalError& e) {
    what = e.what();
  }
  std::printf("[failure] blow-up message: %s\n", what.c_str());
  EXPECT_TRUE(std::regex_search(what, std::regex("step", std::regex::icase))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("particle", std::regex::icase))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("\\bt\\s*=|time", std::regex::icase))) << what;
  History h;
  ASSERT_NO_THROW(h = read_history(out / "dem" / "history.csv"));
  EXPECT_EQ(h.names.at(0), "time_s");
  EXPECT_NO_THROW(h.col("tip.uy_m"));
  std::printf("[failure] history rows written before the blow-up: %zu\n", h.n_rows());
  EXPECT_GT(h.n_rows(), 0u);
}

TEST(DemVerifFailure, StaticLevelThatCannotConvergeThrowsNamingTheLevel) {
  CantileverSpec c;
  c.particles = 11;
  model::Model m = make_cantilever(c, "static_no_convergence");
  add_load(m, 1, {0, 1e3, 0}, {0, 0, 0});
  set_static(m, {0.5, 1.0}, 1e-8);
  // One Newton iteration of the preconditioned solver cannot reach 1e-8 on this geometrically nonlinear
  // level (it takes 3); with the explicit relaxation of 475f249, 5 steps could not either.
  m.analysis.dem.static_max_steps = 1;
  std::string what;
  try {
    run_dem(m, scratch_dir("static_fail"));
    ADD_FAILURE() << "static_max_steps = 1 converged";
  } catch (const NumericalError& e) {
    what = e.what();
  }
  std::printf("[failure] static message: %s\n", what.c_str());
  EXPECT_TRUE(std::regex_search(what, std::regex("level|load factor", std::regex::icase))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("residual [0-9]"))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("within 1 iterations"))) << what;
}

// ---- 7/8 through the program: exit status 3 ----------------------------------------------------------------

/// A dynamic cantilever as a model file (schema memdem-model/1), for the `memdem dem` program.
const char* const kCliModel = R"({
  "schema": "memdem-model/1", "name": "cli_exit_status",
  "materials": [{"id": "mat", "E": 2.1e11, "nu": 0.3, "density": 7850}],
  "sections": [{"id": "sec", "shape": "rectangle", "b": 0.05, "h": 0.05}],
  "nodes": [{"id": "n0", "xyz": [0, 0, 0]}, {"id": "n1", "xyz": [1, 0, 0]}],
  "members": [{"id": "m1", "nodes": ["n0", "n1"], "section": "sec", "material": "mat"}],
  "supports": [{"node": "n0", "dofs": "fixed"}],
  "loads": [{"node": "n1", "force": [0, 100, 0]}],
  "analysis": {"type": "dynamic", "duration": 0.002, "dt": "auto", "output_interval": 1e-5, "dem": {}},
  "discretization": {"dem": {"particles_per_member": 11}},
  "stations": [{"name": "tip", "node": "n1"}]
})";

/// Runs `memdem dem FILE -o OUT --set ...` and returns its exit status (-1 if it did not exit normally).
int run_cli(const std::filesystem::path& file, const std::filesystem::path& out, const std::string& sets) {
  std::filesystem::create_directories(out);
  const std::string cmd = std::string("\"") + MEMDEM_EXE + "\" dem \"" + file.string() + "\" -o \"" + out.string() +
                          "\" " + sets + " > \"" + (out / "cli.log").string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(DemVerifFailure, ProgramExitsWithStatusThreeOnRefusedDtAndBlowUp) {
  if (!std::filesystem::exists(MEMDEM_EXE)) GTEST_SKIP() << MEMDEM_EXE << " not built (test_dem does not build it)";
  const std::filesystem::path dir = scratch_dir("cli");
  const std::filesystem::path file = dir / "cli_exit_status.json";
  std::ofstream(file) << kCliModel;
  // The reported limit of this very model, from the program's own summary (dt auto).
  ASSERT_EQ(run_cli(file, dir / "auto", ""), 0);
  std::ifstream summary_file(dir / "auto" / "dem" / "summary.json");
  const double dt_stable = nlohmann::json::parse(summary_file).at("dt_stable").get<double>();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", 1.1 * dt_stable);
  EXPECT_EQ(run_cli(file, dir / "above", std::string("--set analysis.dt=") + buf), 3);
  std::snprintf(buf, sizeof buf, "%.17g", 0.9 * dt_stable);
  EXPECT_EQ(run_cli(file, dir / "below", std::string("--set analysis.dt=") + buf), 0);
  std::snprintf(buf, sizeof buf, "%.17g", 3 * dt_stable);
  EXPECT_EQ(run_cli(file, dir / "blowup",
                    std::string("--set analysis.dt=") + buf + " --set analysis.dem.allow_unstable_dt=true"),
            3);
  EXPECT_NO_THROW(read_history(dir / "blowup" / "dem" / "history.csv"));
}

TEST(DemVerifBondLawEnergy, TheTotalLawConservesEnergyOnTheUndampedBendOverTenSeconds) {
  // Found while closing issue 13: the torques of the total law (D9) were the energy's derivatives only to
  // first order in the relative rotation, and the undamped step load of data/models/bend45_dynamic.json with
  // it gained energy the load did not put in (balance error 0.81 at t = 0.9 s, status "ok") and diverged at
  // t = 1.4-1.8 s whatever dt_safety. With the exact derivatives its balance error stays at 1.4e-4 over 10 s
  // (the incremental law: 2.1e-4).
  const std::filesystem::path file = std::filesystem::path(MEMDEM_SOURCE_DIR) / "data/models/bend45_dynamic.json";
  model::Model m = model::load_model(file, {model::parse_override("analysis.duration=10"),
                                            model::parse_override("analysis.output_interval=0.01"),
                                            model::parse_override("discretization.dem.bond_law=\"total\"")});
  const nlohmann::json s = run_dem(m, scratch_dir("energy_total"));
  const double err = s.at("energy").at("balance_error").get<double>();
  std::printf("[energy] total law, 10 s: balance error %.3e\n", err);
  EXPECT_LT(err, 1e-3);
}

TEST(DemVerifFailure, AnEnergyBalanceOffByTwoPercentStopsTheRunNamingTheEnergies) {
  // The guard (D14) against any energy the particles gain or lose unaccounted: with a step 5 % above the
  // stable limit (allowed explicitly) the unstable mode grows from round-off; the balance guard stops the run
  // at the first row past 2 %, rows before the runaway guard (kinetic energy 1e6 x the input) would.
  StepCase sc = make_step_case();
  const double T1 = 2 * kPi / sc.omega1;
  const double dt_stable = reported_stable_step(sc, "probe_energy");
  model::Model m = sc.m;
  m.analysis.dem.allow_unstable_dt = true;
  set_dynamic(m, 200 * T1, 1.05 * dt_stable, 1.05 * dt_stable);  // a row (and a look) every step
  std::string what;
  try {
    run_dem(m, scratch_dir("energy_guard"));
    ADD_FAILURE() << "a step above the stable limit ran 200 periods without a NumericalError";
  } catch (const NumericalError& e) {
    what = e.what();
  }
  std::printf("[energy] %s\n", what.c_str());
  EXPECT_TRUE(std::regex_search(what, std::regex("energy balance violated at t = [0-9.e+-]+ s"))) << what;
  EXPECT_TRUE(std::regex_search(what, std::regex("kinetic [0-9.e+-]+ J, strain"))) << what;
}

}  // namespace
}  // namespace memdem::dem_verif
