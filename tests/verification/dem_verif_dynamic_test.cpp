/// Dynamic verification of the DEM (issue 3, items 4-6), black box through memdem::dem::run, against this
/// suite's own eigen-analysis of the linear discrete model (dem_verif_reference.h):
/// 4. undamped free vibration of a cantilever: period, convergence to Euler-Bernoulli, energy balance;
/// 5. damped free vibration (Rayleigh mass-only and stiffness-only): logarithmic decrement;
/// 6. portal frame under harmonic base acceleration: steady-state amplitude against the single-mode value.
///
/// Free vibrations start from a quasi-static mode-shaped load f = c M phi1 (every particle a model node),
/// ramped up over two periods and released: the linear discrete model then vibrates in mode 1 alone, so the
/// measured period and decrement are not polluted by higher modes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dem_verif_models.h"
#include "dem_verif_reference.h"

namespace memdem::dem_verif {
namespace {

/// (ux, uy, rz): the x-y bending problem of a cantilever along x, decoupled in the linear model.
constexpr std::array<bool, 6> kXYPlane{{true, true, false, false, false, true}};
/// (ux, uz, ry): the in-plane problem of the portal frame in the x-z plane.
constexpr std::array<bool, 6> kXZPlane{{true, false, true, false, true, false}};
/// Tip amplitude / L of the free vibrations: linear regime.
constexpr double kAmplitude = 1e-4;
/// Euler-Bernoulli (beta1 L)^2 of a cantilever (benchmarks.md section 4).
constexpr double kBeta1LSquared = 1.875104069 * 1.875104069;

/// A chain cantilever with its x-y mode 1 loaded quasi-statically over [0, 2 T1] and released, run for
/// `cycles` more periods. Returns the DEM summary and history; `omega1` is the reference value.
struct FreeVibration {
  nlohmann::json summary;
  History history;
  double omega1 = 0;  ///< reference [rad/s]
  double t_release = 0;
};

FreeVibration run_free_vibration(const CantileverSpec& c, const model::Damping& damping, double cycles,
                                 const std::string& tag, double min_steps = 0) {
  model::Model m = make_chain_cantilever(c, "free_vibration");
  const DiscreteModel d = restrict_dofs(assemble_discrete(m), kXYPlane);
  const Modes md = solve_modes(d);
  FreeVibration fv;
  fv.omega1 = md.omega(0);
  const double T1 = 2 * kPi / fv.omega1;
  const int tip_uy = d.free_index(6 * (c.particles - 1) + 1);
  const Eigen::VectorXd phi = md.phi.col(0);
  // Static response to scale * M phi is scale * phi / omega^2 (unit modal mass): tip uy = kAmplitude L.
  const double scale = kAmplitude * c.L * fv.omega1 * fv.omega1 / phi(tip_uy);
  fv.t_release = 2 * T1;  // a linear ramp over a whole number of periods leaves no mode-1 vibration
  const int f = add_ramp_release(m, fv.t_release, fv.t_release);
  add_mode_shaped_loads(m, d, phi, scale, f);
  m.damping = damping;
  double duration = fv.t_release + cycles * T1;
  set_dynamic(m, duration, T1 / 400);
  std::filesystem::path out = scratch_dir(tag);
  fv.summary = run_dem(m, out);
  const long steps = fv.summary.value("steps", 0L);
  if (min_steps > 0 && steps > 0 && steps < min_steps) {  // lengthen the run to reach min_steps
    duration *= 1.02 * min_steps / static_cast<double>(steps);
    set_dynamic(m, duration, T1 / 400);
    fv.summary = run_dem(m, out);
  }
  fv.history = read_history(out / "dem" / "history.csv");
  return fv;
}

// ---- 4. Undamped free vibration --------------------------------------------------------------------------

/// DEM period against the discrete model's first eigenvalue (the brief's 0.5 %; central differences add
/// (omega dt)^2 / 24 ~ 1e-6 and the zero-crossing interpolation ~1e-5).
constexpr double kPeriodVsDiscrete = 0.005;
/// Energy balance error allowed over >= 1e4 steps (relative, as the DEM reports it).
constexpr double kEnergyBalance = 1e-3;
constexpr double kMinSteps = 1e4;
/// Observed order of the discrete frequency towards Euler-Bernoulli: 2 for lumped masses (benchmarks.md 4);
/// the rotary inertia of a L/h = 50 section adds a ~1e-4 offset, hence the band.
constexpr double kOrderLow = 1.7, kOrderHigh = 2.3;

TEST(DemVerifFreeVibration, PeriodMatchesDiscreteEigenvalueAndConvergesToEulerBernoulli) {
  CantileverSpec c;
  c.L = 1.0;
  c.props = BeamProps::square(0.02);  // L/h = 50
  c.theory = model::BeamTheory::euler_bernoulli;
  const double omega_eb =
      kBeta1LSquared * std::sqrt(c.props.E * c.props.Iz / (c.props.density * c.props.A * std::pow(c.L, 4)));

  // Reference alone: discrete omega1 -> Euler-Bernoulli at order ~2.
  {
    std::vector<double> h, e;
    for (int n : {6, 11, 21, 41}) {
      CantileverSpec cc = c;
      cc.particles = n;
      const Modes md = solve_modes(restrict_dofs(assemble_discrete(make_chain_cantilever(cc, "r")), kXYPlane));
      h.push_back(c.L / (n - 1));
      e.push_back(std::abs(md.omega(0) / omega_eb - 1));
      std::printf("[free vib] reference n %2d: omega1 %.6f rad/s, omega_EB %.6f, rel. diff %.3e\n", n,
                  md.omega(0), omega_eb, e.back());
    }
    const double p = observed_order(h, e);
    std::printf("[free vib] reference observed order %.3f\n", p);
    EXPECT_GT(p, kOrderLow);
    EXPECT_LT(p, kOrderHigh);
  }

  std::vector<double> dem_err;
  for (int n : {6, 11, 21}) {
    c.particles = n;
    const FreeVibration fv = run_free_vibration(c, model::Damping{}, 6, "freevib", n == 11 ? kMinSteps : 0);
    ASSERT_EQ(fv.summary.value("status", ""), "ok");
    const double T1 = 2 * kPi / fv.omega1;
    const std::vector<double> up = up_crossings(fv.history.col("time_s"), fv.history.col("tip.uy_m"), 0.0,
                                                fv.t_release + 0.25 * T1);
    const double T = mean_period(up);
    const double err_discrete = T / T1 - 1;
    const double err_eb = (2 * kPi / T) / omega_eb - 1;
    dem_err.push_back(std::abs(err_eb));
    const nlohmann::json& en = fv.summary.at("energy");
    std::printf("[free vib] DEM n %2d: T %.8f s, discrete T1 %.8f s (rel. %.3e), vs EB %.3e, %zu crossings, "
                "steps %ld, dt %.3e, dt_stable %.3e, energy balance %.3e\n",
                n, T, T1, err_discrete, err_eb, up.size(), fv.summary.value("steps", 0L),
                fv.summary.value("dt", 0.0), fv.summary.value("dt_stable", 0.0), en.value("balance_error", -1.0));
    EXPECT_LT(std::abs(err_discrete), kPeriodVsDiscrete) << "n = " << n;
    if (n == 11) {
      EXPECT_GE(fv.summary.value("steps", 0L), static_cast<long>(kMinSteps));
      EXPECT_LT(std::abs(en.value("balance_error", 1.0)), kEnergyBalance);
    }
  }
  EXPECT_LT(dem_err[1], dem_err[0]);
  EXPECT_LT(dem_err[2], dem_err[1]);
  const double p_dem = observed_order({0.2, 0.1, 0.05}, dem_err);
  std::printf("[free vib] DEM observed order towards Euler-Bernoulli %.3f\n", p_dem);
  EXPECT_GT(p_dem, kOrderLow);
  EXPECT_LT(p_dem, kOrderHigh);
}

/// Period from a tip load released (the brief's form of item 4) on a single 11-particle member: the higher
/// modes the release excites (2.5 % of the tip motion in mode 2) shift single zero crossings by up to 0.4 % of
/// T1, averaged over 8 periods; the brief's 0.5 % holds.
TEST(DemVerifFreeVibration, TipLoadReleasedOnOneMemberGivesTheDiscretePeriod) {
  CantileverSpec c;
  c.L = 1.0;
  c.props = BeamProps::square(0.02);
  c.theory = model::BeamTheory::euler_bernoulli;
  c.particles = 11;
  model::Model m = make_cantilever(c, "tip_release");
  const double omega1 = solve_modes(restrict_dofs(assemble_discrete(m), kXYPlane)).omega(0);
  const double T1 = 2 * kPi / omega1;
  const double P = 3 * c.props.E * c.props.Iz * kAmplitude / (c.L * c.L);
  const double t_release = 2 * T1;
  add_load(m, 1, {0, P, 0}, {0, 0, 0}, add_ramp_release(m, t_release, t_release));
  set_dynamic(m, t_release + 8.1 * T1, T1 / 400);
  const std::filesystem::path out = scratch_dir("tip_release");
  const nlohmann::json s = run_dem(m, out);
  ASSERT_EQ(s.value("status", ""), "ok");
  const History h = read_history(out / "dem" / "history.csv");
  const std::vector<double> up = up_crossings(h.col("time_s"), h.col("tip.uy_m"), 0.0, t_release + 0.25 * T1);
  const double T = mean_period(up);
  std::printf("[free vib] tip release, one member, n 11: T %.8f s, discrete %.8f s (rel. %.3e), %zu crossings\n", T,
              T1, T / T1 - 1, up.size());
  EXPECT_NEAR(T / T1, 1.0, kPeriodVsDiscrete);
}

// ---- 5. Damped free vibration ----------------------------------------------------------------------------

/// Requested damping ratio of mode 1.
constexpr double kXi = 0.02;
/// Measured xi against the requested xi(omega1) (the brief's 2 %).
constexpr double kXiRelative = 0.02;

/// The reported stable steps against the closed form (D13) evaluated from the reported omega_max (round-off).
constexpr double kD13Formula = 1e-9;

enum class RayleighPart { mass, stiffness };

class DemVerifDampedVibration : public ::testing::TestWithParam<RayleighPart> {};

TEST_P(DemVerifDampedVibration, LogarithmicDecrementMatchesRequestedDampingRatio) {
  CantileverSpec c;
  c.L = 1.0;
  c.props = BeamProps::square(0.1);  // stubby: stiffness damping costs little stable step
  c.theory = model::BeamTheory::timoshenko;
  c.particles = 6;
  const double omega1 =
      solve_modes(restrict_dofs(assemble_discrete(make_chain_cantilever(c, "r")), kXYPlane)).omega(0);
  model::Damping damp;
  damp.type = model::DampingType::rayleigh;
  // xi(omega) = alpha / (2 omega) + beta omega / 2 (THEORY 1.6); one part set to give kXi at omega1.
  if (GetParam() == RayleighPart::mass) damp.alpha = 2 * kXi * omega1;
  else damp.beta = 2 * kXi / omega1;
  const FreeVibration fv = run_free_vibration(c, damp, 10, "damped");
  ASSERT_EQ(fv.summary.value("status", ""), "ok");
  const double T1 = 2 * kPi / omega1;
  const std::vector<Peak> pk =
      positive_peaks(fv.history.col("time_s"), fv.history.col("tip.uy_m"), fv.t_release + 0.25 * T1);
  ASSERT_GE(pk.size(), 5u);
  // delta = -slope of ln(peak) against the peak index (least squares).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(pk.size());
  for (std::size_t i = 0; i < pk.size(); ++i) {
    const double y = std::log(pk[i].y);
    sx += i;
    sy += y;
    sxx += static_cast<double>(i * i);
    sxy += i * y;
  }
  const double delta = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double xi = delta / std::sqrt(4 * kPi * kPi + delta * delta);
  const double Td = (pk.back().t - pk.front().t) / (n - 1);
  std::printf("[damped] %s: alpha %.4e beta %.4e, %zu peaks, delta %.5f, xi %.6f (requested %.6f, rel. %.3e), "
              "Td %.6f (T1 %.6f), dt %.3e dt_stable %.3e dt_stable_undamped %.3e steps %ld\n",
              GetParam() == RayleighPart::mass ? "mass" : "stiffness", damp.alpha, damp.beta, pk.size(), delta, xi,
              kXi, xi / kXi - 1, Td, T1, fv.summary.value("dt", 0.0), fv.summary.value("dt_stable", 0.0),
              fv.summary.value("dt_stable_undamped", 0.0), fv.summary.value("steps", 0L));
  EXPECT_NEAR(xi / kXi, 1.0, kXiRelative);
  // (D13): the reported limit with stiffness damping, from the reported undamped omega_max.
  const double omega_max = fv.summary.value("omega_max", 0.0);
  const double xi_max = damp.beta * omega_max / 2 + damp.alpha / (2 * omega_max);
  const double dt_d13 = 2 / omega_max * (std::sqrt(1 + xi_max * xi_max) - xi_max);
  EXPECT_NEAR(fv.summary.value("dt_stable", 0.0) / dt_d13, 1.0, kD13Formula);
  EXPECT_NEAR(fv.summary.value("dt_stable_undamped", 0.0) * omega_max / 2, 1.0, kD13Formula);
}

INSTANTIATE_TEST_SUITE_P(RayleighParts, DemVerifDampedVibration,
                         ::testing::Values(RayleighPart::mass, RayleighPart::stiffness),
                         [](const ::testing::TestParamInfo<RayleighPart>& i) {
                           return std::string(i.param == RayleighPart::mass ? "MassOnly" : "StiffnessOnly");
                         });

// ---- 6. Portal frame under harmonic base acceleration -----------------------------------------------------

/// Ground acceleration amplitude [m/s^2]: top drift ~1 mm on 3 m, linear regime.
constexpr double kGroundAcc = 1.0;
/// Excitation at half the first sway frequency: away from resonance, the response still 4/3 of static.
constexpr double kFrequencyRatio = 0.5;
/// Damping ratio of the sway mode (mass-proportional Rayleigh: no cut of the stable step); high enough that
/// the start-up transient is below 0.3 % after 8 periods.
constexpr double kXiFrame = 0.1;
/// Steady-state amplitude against the single-mode value (the brief's 2 %).
constexpr double kSteadyState = 0.02;
/// The single-mode value must itself be close to the full steady state of the discrete model, or the
/// comparison above would measure the approximation instead of the DEM.
constexpr double kSingleModeValidity = 0.005;

TEST(DemVerifBaseExcitation, PortalSteadyStateAmplitudeMatchesSingleMode) {
  PortalSpec ps;
  model::Model m = make_portal(ps, "portal_harmonic");
  const DiscreteModel d = restrict_dofs(assemble_discrete(m), kXZPlane);
  const Modes md = solve_modes(d);
  const Eigen::VectorXd r = influence(d, {1, 0, 0});
  // The first in-plane mode is the sway mode.
  const Eigen::VectorXd phi = md.phi.col(0);
  const double omega1 = md.omega(0);
  const int top_ux = d.free_index(6 * d.node_particle[2] + 0);
  const double gamma_top = phi(top_ux) * phi.dot(d.Mf * r);  // unit modal mass
  const double w = kFrequencyRatio * omega1;
  const double alpha = 2 * kXiFrame * omega1;
  const std::complex<double> den(omega1 * omega1 - w * w, 2 * kXiFrame * omega1 * w);
  const double single = std::abs(gamma_top * kGroundAcc / den);
  const double full = std::abs(harmonic_steady_state(d, r, kGroundAcc, w, alpha, 0.0)(top_ux));
  double mass_total = r.dot(d.Mf * r), mass_eff = std::pow(phi.dot(d.Mf * r), 2);
  std::printf("[portal] omega1 %.5f rad/s (omega2 %.5f), effective mass %.1f of %.1f kg, w %.5f, single-mode "
              "%.6e m, full %.6e m\n",
              omega1, md.omega(1), mass_eff, mass_total, w, single, full);
  ASSERT_NEAR(single / full, 1.0, kSingleModeValidity);

  model::Damping damp;
  damp.type = model::DampingType::rayleigh;
  damp.alpha = alpha;
  m.damping = damp;
  const double T1 = 2 * kPi / omega1, Tw = 2 * kPi / w;
  const double duration = 8 * T1 + 2 * Tw;  // transient ~ exp(-xi omega1 8 T1) = 0.7 %, then two cycles
  model::GroundMotion gm;
  gm.dt = Tw / 400;
  gm.direction = {1, 0, 0};
  gm.duration = duration;
  const int ns = static_cast<int>(std::ceil(duration / gm.dt)) + 2;
  for (int k = 0; k < ns; ++k) gm.acc.push_back(kGroundAcc * std::sin(w * k * gm.dt));
  gm.integrate();
  m.ground_motions = {gm};
  set_dynamic(m, duration, T1 / 200);
  const std::filesystem::path out = scratch_dir("portal");
  const nlohmann::json s = run_dem(m, out);
  ASSERT_EQ(s.value("status", ""), "ok");
  const History h = read_history(out / "dem" / "history.csv");
  const double amp = harmonic_amplitude(h.col("time_s"), h.col("top.ux_m"), w, duration - 2 * Tw, duration);
  std::printf("[portal] DEM steady amplitude %.6e m: vs single-mode %.3e, vs full %.3e; steps %ld dt %.3e\n", amp,
              amp / single - 1, amp / full - 1, s.value("steps", 0L), s.value("dt", 0.0));
  EXPECT_NEAR(amp / single, 1.0, kSteadyState);
}

}  // namespace
}  // namespace memdem::dem_verif
