/// Verification of the FEM dynamics (F4): suddenly loaded cantilever (benchmarks.md section 3), energy of a
/// nonlinear free vibration, Rayleigh decay at omega0.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "fem_ref/fem.h"
#include "verification/fem_models.h"

namespace {

using fem_test::column;

constexpr double kL = 1.0, kE = 1e7, kRho = 100.0, kA = 1e-2, kI = 1e-5;  // slender: r/L = 0.03
constexpr double kBeta1 = 1.875104069;
double omega1(double I = kI) { return kBeta1 * kBeta1 * std::sqrt(kE * I / (kRho * kA * std::pow(kL, 4))); }

nlohmann::json cantilever(int n_el, const char* mass, nlohmann::json function, double P, double duration,
                          double dt, nlohmann::json damping = {{"type", "none"}}, double I = kI) {
  return {{"schema", "memdem-model/1"},
          {"name", "cantilever_dyn"},
          {"materials", {{{"id", "m"}, {"E", kE}, {"nu", 0.3}, {"density", kRho}}}},
          {"sections", {{{"id", "s"}, {"shape", "general"}, {"A", kA}, {"Iy", I}, {"Iz", I}, {"J", 2 * I},
                         {"shear_factor", 1.0}}}},
          {"nodes", {{{"id", "A"}, {"xyz", {0, 0, 0}}}, {{"id", "B"}, {"xyz", {kL, 0, 0}}}}},
          {"members", {{{"id", "b"}, {"nodes", {"A", "B"}}, {"section", "s"}, {"material", "m"}}}},
          {"supports", {{{"node", "A"}, {"dofs", "fixed"}}}},
          {"functions", {function}},
          {"loads", {{{"node", "B"}, {"force", {0, P, 0}}, {"function", function["id"]}}}},
          {"damping", damping},
          {"stations", {{{"name", "tip"}, {"node", "B"}}}},
          {"analysis", {{"type", "dynamic"}, {"duration", duration}, {"dt", dt}, {"output_interval", dt},
                        {"fem", {{"newton_tolerance", 1e-10}}}}},
          {"discretization", {{"beam_theory", "euler_bernoulli"},
                              {"fem", {{"elements_per_member", n_el}, {"mass", mass}}}}}};
}

std::filesystem::path run_to(const nlohmann::json& doc, const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() / ("memdem_fem_dyn_" + tag);
  std::filesystem::remove_all(dir);
  const auto m = fem_test::build(doc);
  memdem::fem_ref::run(m, {dir});
  return dir / "fem";
}

/// Least-squares fit of u(t) = c0 - sum_n c_n cos(w_n t), w_n = w (beta_n/beta_1)^2 (three cantilever modes):
/// residual for a trial w (the coefficients are linear).
double fit_residual(const std::vector<double>& t, const std::vector<double>& u, double w) {
  const double r2 = std::pow(4.694091133 / kBeta1, 2), r3 = std::pow(7.854757438 / kBeta1, 2);
  Eigen::MatrixXd A(t.size(), 4);
  Eigen::VectorXd b(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    A.row(i) << 1, std::cos(w * t[i]), std::cos(r2 * w * t[i]), std::cos(r3 * w * t[i]);
    b[i] = u[i];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  return (A * c - b).squaredNorm();
}

// benchmarks.md section 3: "the period to 0.1 % and the peak to about 1 %".
constexpr double kPeriodTol = 1e-3;
constexpr double kPeakTol = 1e-2;
// Brief: undamped nonlinear free vibration energy within 0.5 % over 100 periods; Rayleigh decay within 2 %.
constexpr double kEnergyTol = 5e-3;
constexpr double kDecayTol = 2e-2;

}  // namespace

TEST(FemDynamics, SuddenlyLoadedCantileverMatchesModalSuperposition) {
  // Lumped mass (the consistent matrix is refused for dynamics, issue 13, 1.3) carries the slice's rotary
  // inertia (D2): against the Euler-Bernoulli table it lengthens T1 by ~ (beta1 r / L)^2, 0.35 % at r/L = 0.03.
  // r/L = 0.003 (I = 1e-7) makes that 4e-5; 64 elements keep the lumped mass error of T1 near 1e-4.
  constexpr double kSlenderI = 1e-7;
  const double T1 = 2 * M_PI / omega1(kSlenderI);
  // delta_st = P L^3 / (3 EI) = 1e-3 L: linear to ~1e-6, and the load far above the rounding of the axial
  // forces (EA eps, EA / EI = 1e5 here)
  const double P = 3 * kE * kSlenderI * 1e-3 / std::pow(kL, 3);
  const double delta = P * std::pow(kL, 3) / (3 * kE * kSlenderI);
  const nlohmann::json f = {{"id", "f"}, {"type", "step"}};
  const auto dir = run_to(cantilever(64, "lumped", f, P, 2.2 * T1, T1 / 200, {{"type", "none"}}, kSlenderI), "sudden");
  const auto t = column(dir / "history.csv", "time_s"), u = column(dir / "history.csv", "tip.uy_m");
  ASSERT_GT(t.size(), 400u);
  // peak of the first cycle (t/T1 in 0.3 .. 0.8)
  double peak = 0, t_peak = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 0.3 * T1 && t[i] < 0.8 * T1 && u[i] > peak) peak = u[i], t_peak = t[i];
  EXPECT_NEAR(peak / delta, 1.96581, kPeakTol * 1.96581) << "at t/T1 = " << t_peak / T1;
  // u/delta_st at t/T1 = 0.25, 0.5, 0.75, 1.0 (table), to 1 % of the peak
  const double table[4] = {1.02565, 1.95382, 1.00592, 0.03533};
  for (int k = 0; k < 4; ++k) {
    const std::size_t i = static_cast<std::size_t>(std::lround((k + 1) * 0.25 * 200));
    EXPECT_NEAR(u[i] / delta, table[k], kPeakTol * 1.96581) << "t/T1 = " << t[i] / T1;
  }
  // period from a three-mode least-squares fit (golden-section search on omega)
  double a = 0.97 * omega1(kSlenderI), b = 1.03 * omega1(kSlenderI);
  std::vector<double> un(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) un[i] = u[i] / delta;
  for (int it = 0; it < 80; ++it) {
    const double c = b - 0.618033988749895 * (b - a), d = a + 0.618033988749895 * (b - a);
    if (fit_residual(t, un, c) < fit_residual(t, un, d)) b = d; else a = c;
  }
  const double T_fit = 4 * M_PI / (a + b);
  EXPECT_NEAR(T_fit / T1, 1.0, kPeriodTol);
  std::printf("sudden load: peak %.5f at t/T1 %.4f, T_fit/T1 %.6f\n", peak / delta, t_peak / T1, T_fit / T1);
}

TEST(FemDynamics, UndampedNonlinearFreeVibrationConservesEnergy) {
  const double T1 = 2 * M_PI / omega1();
  const double P = 3 * kE * kI / (kL * kL) * 0.2;  // linear tip deflection 0.2 L: geometrically nonlinear
  const double t_release = 0.5 * T1;
  const nlohmann::json f = {{"id", "f"}, {"type", "step"}, {"t_end", t_release}};
  const auto dir = run_to(cantilever(6, "lumped", f, P, t_release + 100 * T1, T1 / 80), "energy");
  const auto t = column(dir / "energy.csv", "time_s"), k = column(dir / "energy.csv", "kinetic_J"),
             w = column(dir / "energy.csv", "strain_J");
  double e0 = -1, emin = INFINITY, emax = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t_release + 1e-12) continue;
    const double e = k[i] + w[i];
    if (e0 < 0) e0 = e;
    emin = std::min(emin, e);
    emax = std::max(emax, e);
  }
  ASSERT_GT(e0, 0);
  EXPECT_LT((emax - emin) / e0, kEnergyTol);
  std::printf("energy drift over 100 periods: %.3e\n", (emax - emin) / e0);
}

TEST(FemDynamics, RayleighDampingDecaysAtTheGivenRatioAtOmega0) {
  const double w1 = omega1(), T1 = 2 * M_PI / w1, xi = 0.02;
  const double P = 1e-3;
  // slow ramp to the static load, released at 3 T1: free decay dominated by mode 1
  const nlohmann::json f = {{"id", "f"}, {"type", "ramp"}, {"t_ramp", 2.0 * T1}, {"t_end", 3.0 * T1}};
  const nlohmann::json damping = {{"type", "rayleigh"}, {"xi", xi}, {"omega0", w1}};
  const auto dir = run_to(cantilever(8, "lumped", f, P, 12 * T1, T1 / 200, damping), "rayleigh");
  const auto t = column(dir / "history.csv", "time_s"), u = column(dir / "history.csv", "tip.uy_m");
  // positive peaks after the release
  std::vector<double> peaks;
  for (std::size_t i = 1; i + 1 < u.size(); ++i)
    if (t[i] > 4 * T1 && u[i] > u[i - 1] && u[i] >= u[i + 1] && u[i] > 0) peaks.push_back(u[i]);
  ASSERT_GE(peaks.size(), 6u);
  const int n = static_cast<int>(peaks.size()) - 1;
  const double dlog = std::log(peaks.front() / peaks.back()) / n;
  const double xi_measured = dlog / std::sqrt(4 * M_PI * M_PI + dlog * dlog);
  EXPECT_NEAR(xi_measured / xi, 1.0, kDecayTol) << "measured " << xi_measured;
  std::printf("Rayleigh decay: xi measured %.5f (given %.3f) over %d cycles\n", xi_measured, xi, n);
}

TEST(FemDynamics, HhtAlphaKeepsTheFirstModeAndDissipatesEnergy) {
  // HHT-alpha = -0.3 with dt = T1/200: the first mode's period and amplitude are kept (algorithmic damping
  // ~ |alpha| (omega dt)^2 / 2 ~ 1.5e-4), the higher modes lose energy (total energy decreases, never grows).
  const double T1 = 2 * M_PI / omega1();
  const double P = 1e-3, delta = P * std::pow(kL, 3) / (3 * kE * kI);
  const nlohmann::json f = {{"id", "f"}, {"type", "step"}, {"t_end", 0.5 * T1}};
  nlohmann::json doc = cantilever(8, "lumped", f, P, 10.5 * T1, T1 / 200);
  doc["analysis"]["fem"]["integrator"] = "hht";
  doc["analysis"]["fem"]["hht_alpha"] = -0.3;
  const auto dir = run_to(doc, "hht");
  const auto t = column(dir / "energy.csv", "time_s"), k = column(dir / "energy.csv", "kinetic_J"),
             w = column(dir / "energy.csv", "strain_J");
  double e_first = -1, e_last = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 0.5 * T1 + 1e-12) {
      if (e_first < 0) e_first = k[i] + w[i];
      e_last = k[i] + w[i];
    }
  EXPECT_LT(e_last, e_first);
  EXPECT_GT(e_last, 0.95 * e_first);  // mode 1 carries ~97 % of the energy and is barely damped
  const auto u = column(dir / "history.csv", "tip.uy_m");
  double peak = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 9.5 * T1) peak = std::max(peak, std::abs(u[i]));
  EXPECT_GT(peak / delta, 0.9);  // free vibration amplitude of ~ 2 delta sin-pulse response stays
  std::printf("HHT -0.3: energy ratio over 10 periods %.5f\n", e_last / e_first);
}
