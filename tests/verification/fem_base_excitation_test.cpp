/// Verification of the FEM base excitation (F4, relative formulation F = -M r a_g): a column with a heavy tip
/// mass under a harmonic ground acceleration against the single-mode steady state; the same column tuned to
/// Tn = 1 s, 2 % under the unscaled El Centro record against Chopra's spectral value; the six-storey frame of
/// data/models against its own first mode as an SDOF.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fem_ref/fem.h"
#include "model/reader.h"
#include "verification/fem_models.h"

namespace {

using fem_test::column;

using json = nlohmann::json;

// Column along +z, clamped at the base, steel-like, with a tip mass about 20 times its own mass: the first
// mode carries > 99 % of the mass (an SDOF-like structure) while the column is a real beam. Section y is
// global x (orientation): sway in x bends about section z (Iz = kI); Iy = 2 kI keeps the y sway apart (a
// square section would make modes 1 and 2 degenerate and the solver free to mix x and y).
constexpr double kL = 3.0, kE = 2e11, kRho = 7850, kA = 0.01, kI = 0.1 * 0.1 * 0.1 * 0.1 / 12;

json tip_mass_column(double tip_mass, json damping, json analysis) {
  return {{"schema", "memdem-model/1"},
          {"name", "tip_mass_column"},
          {"materials", {{{"id", "m"}, {"E", kE}, {"nu", 0.3}, {"density", kRho}}}},
          {"sections", {{{"id", "s"}, {"shape", "general"}, {"A", kA}, {"Iy", 2 * kI}, {"Iz", kI}, {"J", 2 * kI},
                         {"shear_factor", 1.2}}}},
          {"nodes", {{{"id", "base"}, {"xyz", {0, 0, 0}}}, {{"id", "top"}, {"xyz", {0, 0, kL}}}}},
          {"members", {{{"id", "col"}, {"nodes", {"base", "top"}}, {"section", "s"}, {"material", "m"},
                        {"orientation", {1, 0, 0}}}}},
          {"supports", {{{"node", "base"}, {"dofs", "fixed"}}}},
          {"masses", {{{"node", "top"}, {"mass", tip_mass}}}},
          {"damping", damping},
          {"stations", {{{"name", "top"}, {"node", "top"}}}},
          {"analysis", analysis},
          {"discretization", {{"beam_theory", "euler_bernoulli"},
                              {"fem", {{"elements_per_member", 4}, {"mass", "lumped"}}}}}};
}

json modal_analysis() { return {{"type", "modal"}, {"n_modes", 3}}; }

struct Mode1 {
  double omega = 0, gamma_phi_top = 0;  ///< [rad/s], Gamma_1 phi_1 at the top in x [-]
};
Mode1 mode1(const memdem::model::Model& m) {
  const json s = memdem::fem_ref::modal(m, 3, {});
  const json& md = s["modal"];
  return {md["omega_rad_s"][0].get<double>(),
          md["participation"][0][0].get<double>() * md["station_shapes"][0]["top"][0].get<double>()};
}

std::filesystem::path run_to(const memdem::model::Model& m, const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() / ("memdem_fem_base_" + tag);
  std::filesystem::remove_all(dir);
  memdem::fem_ref::run(m, {dir});
  return dir / "fem";
}

/// Peak |u| of the SDOF u'' + 2 xi w u' + w^2 u = -a_g(t) over [0, t_end], a_g piecewise linear as the
/// model's ground motion: average-acceleration Newmark with 20 substeps per record interval (period error
/// (w h)^2 / 12 < 1e-5 for the periods here). Independent of the FEM code.
double sdof_peak(const memdem::model::GroundMotion& gm, double w, double xi, double t_end, double* t_peak) {
  const double h = gm.dt / 20;
  const double c = 2 * xi * w, k = w * w, kh = k + 2 * c / h + 4 / (h * h);
  double u = 0, v = 0, a = -gm(0.0), peak = 0;
  const long n = std::lround(t_end / h);
  for (long i = 1; i <= n; ++i) {
    const double p = -gm(i * h);
    const double un = (p + 4 / (h * h) * u + 4 / h * v + a + c * (2 / h * u + v)) / kh;
    const double vn = 2 / h * (un - u) - v;
    a = 4 / (h * h) * (un - u) - 4 / h * v - a;
    u = un;
    v = vn;
    if (std::abs(u) > peak) peak = std::abs(u), *t_peak = i * h;
  }
  return peak;
}

// Brief: steady state against the single-mode closed form within 2 % (higher modes of the column add a
// quasi-static part of order (omega_1/omega_2)^2 ~ 1e-3; the transient has decayed to exp(-xi w1 t) ~ 4e-4).
constexpr double kSteadyStateTol = 2e-2;
// Brief: within 2-3 % of Chopra's D = 5.97 in at Tn = 1 s, xi = 2 % (the published value has 3 digits, 0.1 %;
// Newmark at dt = T/200 is within 1e-4 of the exact piecewise-linear solution).
constexpr double kSpectralTol = 2e-2;

}  // namespace

TEST(FemBaseExcitation, HarmonicGroundAccelerationGivesTheSingleModeSteadyState) {
  const double xi = 0.05;
  auto m = fem_test::build(tip_mass_column(5000, {{"type", "none"}}, modal_analysis()));
  const Mode1 md = mode1(m);
  const double w1 = md.omega, T1 = 2 * M_PI / w1, w = 0.9 * w1, A = 0.01;  // A [m/s^2]: linear response
  const double duration = 28 * T1, dt = T1 / 100;
  m = fem_test::build(tip_mass_column(
      5000, {{"type", "rayleigh"}, {"xi", xi}, {"omega0", w1}},
      {{"type", "dynamic"}, {"duration", duration}, {"dt", dt}, {"output_interval", dt}}));
  memdem::model::GroundMotion gm;
  gm.file = "harmonic (test)";
  gm.dt = (2 * M_PI / w) / 400;
  gm.direction = Eigen::Vector3d::UnitX();
  gm.duration = duration + gm.dt;
  for (long k = 0; k * gm.dt <= gm.duration + gm.dt; ++k) gm.acc.push_back(A * std::sin(w * k * gm.dt));
  gm.integrate();
  m.ground_motions = {gm};
  const auto dir = run_to(m, "harmonic");
  const auto t = column(dir / "history.csv", "time_s"), u = column(dir / "history.csv", "top.ux_m");
  ASSERT_GT(t.size(), 2000u);
  double amp = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > duration - 3 * (2 * M_PI / w)) amp = std::max(amp, std::abs(u[i]));
  const double closed =
      std::abs(md.gamma_phi_top * A / std::complex<double>(w1 * w1 - w * w, 2 * xi * w1 * w));
  EXPECT_NEAR(amp / closed, 1.0, kSteadyStateTol);
  std::printf("harmonic base: omega1 %.5f rad/s, Gamma1 phi1(top) %.6f, steady amplitude %.6e m, closed form "
              "%.6e m, ratio %.5f\n",
              w1, md.gamma_phi_top, amp, closed, amp / closed);
}

TEST(FemBaseExcitation, ElCentroPeakOfAOneSecondTwoPercentColumnIsChoprasSpectralValue) {
  // Tune the tip mass so that T1 = 1 s: 1/omega^2 = (M + c)/k is linear in M (c: the column's share).
  auto period = [](double M) {
    return 2 * M_PI / mode1(fem_test::build(tip_mass_column(M, {{"type", "none"}}, modal_analysis()))).omega;
  };
  double Ma = 4000, Mb = 5000;
  for (int it = 0; it < 3; ++it) {
    const double Ta = period(Ma), Tb = period(Mb);
    const double M1 = Ma + (1.0 - Ta * Ta) * (Mb - Ma) / (Tb * Tb - Ta * Ta);  // T^2 linear in M
    Ma = Mb;
    Mb = M1;
  }
  const double tip = Mb;
  const auto mm = fem_test::build(tip_mass_column(tip, {{"type", "none"}}, modal_analysis()));
  const Mode1 md = mode1(mm);
  ASSERT_NEAR(2 * M_PI / md.omega, 1.0, 1e-6);
  const std::string record = std::string(MEMDEM_SHARED_DIR) + "/data/ground_motions/elcentro_1940_NS_peknold.dat";
  const double duration = 6.0;  // the 2 % peak of Tn = 1 s is at 4.82 s
  const double chopra = 5.97 * 0.0254;  // Chopra, Dynamics of Structures, Fig. 6.4.1: D = 5.97 in
  const double expected = md.gamma_phi_top * chopra;
  // The unscaled record drives the tip to 0.15 m (drift 5 %, rotation 0.075 rad): the stiffness part of
  // Rayleigh damping must then use the current tangent. The initial stiffness K0 is not objective: the
  // rigid rotation of the column gives the tip a vertical velocity 1.2 u u'/L, which K0's axial term EA/L
  // (3600 times the lateral stiffness here) damps as if it were stretching (measured: peak 19 % low).
  // At 1/1000 of the record both damping matrices are the linear C = alpha M + beta K0.
  for (const auto& [scale, matrix] : {std::pair<double, const char*>{1.0, "tangent"}, {1e-3, "initial"}}) {
    json doc = tip_mass_column(tip, {{"type", "rayleigh"}, {"xi", 0.02}, {"omega0", md.omega}},
                               {{"type", "dynamic"}, {"duration", duration}, {"dt", 0.005}, {"output_interval", 0.005},
                                {"fem", {{"damping_matrix", matrix}}}});
    doc["ground_motion"] = {{"file", record}, {"format", "values"}, {"dt", 0.02}, {"units", "g"}, {"scale", scale},
                            {"direction", {1, 0, 0}}, {"duration", duration}};
    const auto m = fem_test::build(doc);
    ASSERT_EQ(m.ground_motions.size(), 1u);
    double t_sdof = 0;
    const double sdof = sdof_peak(m.ground_motions[0], 2 * M_PI, 0.02, duration, &t_sdof);
    EXPECT_NEAR(sdof / (scale * chopra), 1.0, 2e-3) << "the record as read reproduces Chopra's value (3 digits)";
    const auto dir = run_to(m, "elcentro_sdof");
    const auto t = column(dir / "history.csv", "time_s"), u = column(dir / "history.csv", "top.ux_m");
    double peak = 0, t_peak = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::abs(u[i]) > peak) peak = std::abs(u[i]), t_peak = t[i];
    EXPECT_NEAR(peak / (scale * expected), 1.0, kSpectralTol) << "peak " << peak << " m at " << t_peak << " s";
    std::printf("El Centro x %.0e, Tn = 1 s, 2 %% (%s K): tip mass %.2f kg, Gamma1 phi1(top) %.6f, SDOF D %.5f m, "
                "FEM peak %.6g m at %.3f s, ratio to Gamma phi 5.97 in %.5f\n",
                scale, matrix, tip, md.gamma_phi_top, sdof / scale, peak, t_peak, peak / (scale * expected));
  }
}

TEST(FemBaseExcitation, SixStoreyFrameTopFollowsItsFirstModeAsAnSdof) {
  // data/models/frame6_elcentro.json (paper 4.2): El Centro N-S scaled to 1.5 g, Rayleigh alpha, beta. The
  // top-corner x displacement is dominated by mode 1 (x translation): Gamma1 phi1(top) times the SDOF peak
  // with omega1 and xi(omega1) = alpha/(2 omega1) + beta omega1/2.
  const auto m = memdem::model::load_model(std::string(MEMDEM_SOURCE_DIR) + "/data/models/frame6_elcentro.json");
  ASSERT_EQ(m.ground_motions.size(), 1u);
  const json ms = memdem::fem_ref::modal(m, 6, {})["modal"];
  const double w1 = ms["omega_rad_s"][0].get<double>();
  const double gp = ms["participation"][0][0].get<double>() * ms["station_shapes"][0]["top_corner"][0].get<double>();
  const double xi1 = m.damping.alpha / (2 * w1) + m.damping.beta * w1 / 2;
  double t_sdof = 0;
  const double sdof = gp * sdof_peak(m.ground_motions[0], w1, xi1, m.analysis.duration, &t_sdof);
  const auto dir = run_to(m, "frame6");
  const auto t = column(dir / "history.csv", "time_s"), u = column(dir / "history.csv", "top_corner.ux_m");
  double peak = 0, t_peak = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (std::abs(u[i]) > peak) peak = std::abs(u[i]), t_peak = t[i];
  // Mode 1 carries ~ 80 % of the x mass; the x modes 4, 7, ... (T <= 0.32 s, xi >= 8 %) add a few per cent
  // at the top, and the drift ratio ~ 3 % adds geometric nonlinearity of the same order: 5 %.
  constexpr double kModeOneTol = 5e-2;
  EXPECT_NEAR(peak / sdof, 1.0, kModeOneTol);
  EXPECT_NEAR(t_peak, t_sdof, 0.1);  // same cycle of the record
  std::printf("frame6: omega1 %.5f rad/s (T1 %.5f s), xi1 %.5f, Gamma1 phi1(top corner) %.5f, effective mass x "
              "%.4f of total; mode-1 SDOF peak %.5f m at %.2f s, full FEM %.5f m at %.2f s (ratio %.4f)\n",
              w1, 2 * M_PI / w1, xi1, gp,
              ms["effective_mass"][0][0].get<double>() / ms["total_mass_kg"][0].get<double>(), sdof, t_sdof, peak,
              t_peak, peak / sdof);
}
