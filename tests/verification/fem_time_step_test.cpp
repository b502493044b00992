/// Verification of the FEM's dynamic time step (F6) and step memory (F7): the step comes from accuracy and
/// never from the output interval (issue 13, 1.2), it lands on load breakpoints, the automatic step is within
/// its stated tolerance of the exact response and of a finer step, outputs are sampled independently of the
/// steps, a tiny output interval is refused at once, and a Newton cut is kept (issue 13, 2.3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "fem_ref/fem.h"
#include "model/errors.h"
#include "model/reader.h"
#include "verification/fem_models.h"

namespace {

using fem_test::column;
using json = nlohmann::json;

constexpr double kL = 1.0, kE = 1e7, kRho = 100.0, kA = 1e-2, kI = 1e-5;  // the beam of fem_dynamics_test
constexpr double kTipMass = 20.0;  // 20 x the beam's 1 kg: an SDOF-like cantilever

/// Cantilever along x with a tip mass and a rectangular tip-load pulse in y (a step at 0, off at t_off).
json tip_mass_cantilever(double P, double t_off, json analysis) {
  return {{"schema", "memdem-model/1"},
          {"name", "tip_mass_cantilever"},
          {"materials", {{{"id", "m"}, {"E", kE}, {"nu", 0.3}, {"density", kRho}}}},
          {"sections", {{{"id", "s"}, {"shape", "general"}, {"A", kA}, {"Iy", kI}, {"Iz", kI}, {"J", 2 * kI},
                         {"shear_factor", 1.0}}}},
          {"nodes", {{{"id", "A"}, {"xyz", {0, 0, 0}}}, {{"id", "B"}, {"xyz", {kL, 0, 0}}}}},
          {"members", {{{"id", "b"}, {"nodes", {"A", "B"}}, {"section", "s"}, {"material", "m"}}}},
          {"supports", {{{"node", "A"}, {"dofs", "fixed"}}}},
          {"masses", {{{"node", "B"}, {"mass", kTipMass}}}},
          {"functions", {{{"id", "f"}, {"type", "step"}, {"t_end", t_off}}}},
          {"loads", {{{"node", "B"}, {"force", {0, P, 0}}, {"function", "f"}}}},
          {"stations", {{{"name", "tip"}, {"node", "B"}}}},
          {"analysis", analysis},
          {"discretization", {{"beam_theory", "euler_bernoulli"}, {"fem", {{"elements_per_member", 4}}}}}};
}

std::filesystem::path run_to(const memdem::model::Model& m, const std::string& tag, json* summary = nullptr) {
  const auto dir = std::filesystem::temp_directory_path() / ("memdem_fem_step_" + tag);
  std::filesystem::remove_all(dir);
  const json s = memdem::fem_ref::run(m, {dir});
  if (summary) *summary = s;
  return dir / "fem";
}

/// Largest |a_i - b_i| over the rows, relative to the largest |b_i|.
double max_difference_over_peak(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0, peak = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    d = std::max(d, std::abs(a[i] - b[i]));
    peak = std::max(peak, std::abs(b[i]));
  }
  return d / peak;
}

// F6 bounds the accumulated local error by time_tolerance (default 1e-3) relative to the response; the
// estimate is a leading-order Taylor term, so a factor 2 of slack. The old rule (dt = output interval
// T1/20) misses it by far: its period error (w h)^2/12 alone is 8e-3 per period.
constexpr double kAutoStepTol = 2e-3;

}  // namespace

TEST(FemTimeStep, AutomaticStepFollowsTheExactPulseResponseOfATipMassCantilever) {
  // Guards issue 13, 1.2: the automatic step is set by accuracy (F6) and lands on the pulse's end (a load
  // jump, with the acceleration reset there), not by the output interval. Reference: the exact response of
  // the same discrete linear system by modal superposition over all its modes,
  // u_tip(t) = sum_k P phi_k^2 / w_k^2 [(1 - cos w_k t) - H(t - t_off) (1 - cos w_k (t - t_off))].
  const double P = 1e-3;  // tip deflection 3e-6 L: linear
  json modal_doc = tip_mass_cantilever(P, 1.0, {{"type", "modal"}, {"n_modes", 1}});
  const auto mm = fem_test::build(modal_doc);
  const json md = memdem::fem_ref::modal(mm, 24, {})["modal"];  // 4 elements: all 24 free DOFs
  ASSERT_EQ(md["omega_rad_s"].size(), 24u);
  const double T1 = 2 * M_PI / md["omega_rad_s"][0].get<double>();
  const double t_off = 0.77 * T1, duration = 2 * T1;
  const json an = {{"type", "dynamic"}, {"duration", duration}, {"dt", "auto"}, {"output_interval", T1 / 20}};
  json summary;
  const auto dir = run_to(fem_test::build(tip_mass_cantilever(P, t_off, an)), "pulse_auto", &summary);
  const auto t = column(dir / "history.csv", "time_s"), u = column(dir / "history.csv", "tip.uy_m");
  ASSERT_EQ(t.size(), 41u);
  std::vector<double> exact(t.size(), 0.0);
  for (std::size_t k = 0; k < md["omega_rad_s"].size(); ++k) {
    const double w = md["omega_rad_s"][k].get<double>(), phi = md["station_shapes"][k]["tip"][1].get<double>();
    for (std::size_t i = 0; i < t.size(); ++i) {
      double x = 1 - std::cos(w * t[i]);
      if (t[i] >= t_off) x -= 1 - std::cos(w * (t[i] - t_off));
      exact[i] += P * phi * phi / (w * w) * x;
    }
  }
  const double err = max_difference_over_peak(u, exact);
  EXPECT_LT(err, kAutoStepTol);
  const auto& d = summary["dynamic"];
  EXPECT_EQ(d.value("dt_rule", ""), "adaptive");
  EXPECT_LT(d.value("dt_max_s", INFINITY), T1 / 20);  // finer than the output interval
  std::printf("tip-mass pulse: T1 %.6g s, automatic step %.4g .. %.4g s (%ld steps, %ld rejected), max error / "
              "peak %.3e\n",
              T1, d.value("dt_min_s", NAN), d.value("dt_max_s", NAN), d.value("steps", 0L),
              d.value("rejected_steps", 0L), err);
}

TEST(FemTimeStep, OutputIntervalChangesNeitherTheStepsNorTheStatesAtCommonTimes) {
  // Guards issue 13, 1.2: on the six-storey frame under El Centro (2 s of it) an output interval of 0.01 s or
  // 0.1 s gives the same steps and bit-identical stations at the common output times (the rows are the
  // step-end states or their F6 interpolation, which reads only step ends). On 475f249 the step was the
  // output interval: the peak drift of the full record moved by -14 %.
  setenv("MEMDEM_DATA_PATH", MEMDEM_SHARED_DIR "/data/ground_motions", 1);
  memdem::model::Model m =
      memdem::model::load_model(std::string(MEMDEM_SOURCE_DIR) + "/data/models/frame6_elcentro.json");
  m.analysis.duration = 2.0;
  json s[2];
  std::filesystem::path dir[2];
  const double interval[2] = {0.01, 0.1};
  for (int k = 0; k < 2; ++k) {
    m.analysis.output_interval = interval[k];
    dir[k] = run_to(m, "frame_out" + std::to_string(k), &s[k]);
  }
  EXPECT_EQ(s[0]["dynamic"]["steps"], s[1]["dynamic"]["steps"]);
  EXPECT_EQ(s[0]["dynamic"].value("dt_min_s", 0.0), s[1]["dynamic"].value("dt_min_s", -1.0));
  EXPECT_EQ(s[0]["dynamic"].value("dt_max_s", 0.0), s[1]["dynamic"].value("dt_max_s", -1.0));
  const auto t0 = column(dir[0] / "history.csv", "time_s"), t1 = column(dir[1] / "history.csv", "time_s");
  ASSERT_EQ(t0.size(), 201u);
  ASSERT_EQ(t1.size(), 21u);
  int common = 0;
  for (const char* c : {"top_corner.ux_m", "top_corner.uy_m", "top_corner.rz_rad", "top_corner.x_m"}) {
    const auto u0 = column(dir[0] / "history.csv", c), u1 = column(dir[1] / "history.csv", c);
    common = 0;
    for (std::size_t j = 0; j < t1.size(); ++j)
      for (std::size_t i = 0; i < t0.size(); ++i)
        if (t0[i] == t1[j]) {
          EXPECT_EQ(u0[i], u1[j]) << c << " at t = " << t1[j];  // bit-identical
          ++common;
        }
  }
  EXPECT_GE(common, 15);  // k * 0.01 and k' * 0.1 are the same double for most common times

  // the automatic step is within kAutoStepTol of a fixed step four times finer than its largest step
  m.analysis.fem.dt = s[0]["dynamic"].value("dt_max_s", interval[0]) / 4;
  m.analysis.output_interval = interval[0];
  json sf;
  const auto fine = run_to(m, "frame_fine", &sf);
  EXPECT_EQ(sf["dynamic"].value("dt_rule", ""), "fixed");
  for (const char* c : {"top_corner.ux_m", "top_corner.ry_rad"}) {
    const double e = max_difference_over_peak(column(dir[0] / "history.csv", c), column(fine / "history.csv", c));
    EXPECT_LT(e, kAutoStepTol) << c;
    std::printf("frame 2 s, %s: automatic (%ld steps, dt %.3g .. %.3g s) vs dt / 4: max difference / peak %.3e\n", c,
                s[0]["dynamic"].value("steps", 0L), s[0]["dynamic"].value("dt_min_s", NAN),
                s[0]["dynamic"].value("dt_max_s", NAN), e);
  }
}

TEST(FemTimeStepProgram, TinyOutputIntervalIsRefusedAtOnce) {
  // Guards issue 13, 3 ("no hang"): output_interval 1e-30 s gives 1e27 rows; on 475f249 the next-output loop
  // `next_out += 1e-30` never advanced and the run never ended. Now exit 2 naming the key, within seconds.
  if (!std::filesystem::exists(MEMDEM_EXE)) GTEST_SKIP() << MEMDEM_EXE << " not built";
  const auto dir = std::filesystem::temp_directory_path() / "memdem_fem_step_tiny_interval";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "model.json")
      << tip_mass_cantilever(1e-3, 1.0, {{"type", "dynamic"}, {"duration", 1e-3}, {"dt", "auto"},
                                         {"output_interval", 1e-30}})
             .dump(1);
  // 60 s: far above the refusal (well under a second), far below the ctest time-out
  const std::string cmd = "timeout 60 \"" + std::string(MEMDEM_EXE) + "\" fem \"" + (dir / "model.json").string() +
                          "\" -o \"" + (dir / "out").string() + "\" > \"" + (dir / "log.txt").string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(dir / "log.txt");
  const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2) << log;  // 124 would be the time-out
  EXPECT_NE(log.find("analysis.output_interval"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "fem" / "history.csv"));
}

TEST(FemTimeStep, TinyVtkIntervalIsBadInputBeforeAnythingIsWritten) {
  // Guards issue 13, 3: a VTK interval of 1e-30 s would ask for 1e27 snapshots (475f249 wrote one per
  // output row instead, silently).
  json doc = tip_mass_cantilever(1e-3, 1.0, {{"type", "dynamic"}, {"duration", 1e-3}, {"dt", "auto"}});
  doc["output"] = {{"vtk_interval", 1e-30}};
  const auto dir = std::filesystem::temp_directory_path() / "memdem_fem_step_tiny_vtk";
  std::filesystem::remove_all(dir);
  try {
    memdem::fem_ref::run(fem_test::build(doc), {dir});
    ADD_FAILURE() << "no InputError";
  } catch (const memdem::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.vtk_interval"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "fem"));
}

TEST(FemTimeStep, NewtonCutIsKeptAndTheStepGrowsBack) {
  // Guards issue 13, 2.3: a suddenly loaded slender cantilever (linear tip deflection L / 2) with a fixed
  // step of T1 / 5 and 3 Newton iterations allowed: every full step fails. 475f249 forgot each cut at the
  // next step (2330 cuts for 540 steps, measured); the kept step needs a cut only where it has grown too far.
  const double EI = kE * kI, w1 = 1.875104069 * 1.875104069 * std::sqrt(EI / (kRho * kA)), T1 = 2 * M_PI / w1;
  json doc = tip_mass_cantilever(0.5 * 3 * EI, 10.0, {});
  doc.erase("masses");
  doc["discretization"]["fem"]["elements_per_member"] = 8;
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 2 * T1}, {"dt", T1 / 5}, {"output_interval", T1 / 5},
                     {"fem", {{"max_iterations", 3}}}};
  json s;
  const auto dir = run_to(fem_test::build(doc), "cut_kept", &s);
  const long steps = s["dynamic"]["steps"].get<long>(), cuts = s["newton"]["cuts"].get<long>();
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["dynamic"].value("newton_cuts", -1L), cuts);
  // a cut per 4 steps at most (measured 270 for 2146 steps; the step doubles after 3 to 64 easy steps)
  EXPECT_LT(cuts, steps / 4) << "cuts " << cuts << ", steps " << steps;
  EXPECT_LT(s["dynamic"].value("dt_max_s", INFINITY), T1 / 5);  // the full step never converged
  std::printf("kept cut: %ld steps, %ld cuts, %ld Newton iterations, step %.3g .. %.3g s\n", steps, cuts,
              s["newton"]["iterations_total"].get<long>(), s["dynamic"].value("dt_min_s", NAN),
              s["dynamic"].value("dt_max_s", NAN));
}
