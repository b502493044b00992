/// Issue 8: Rayleigh stiffness damping with damping.integration "implicit" (I1 of dem/implicit_damping.h)
/// against the explicit dashpots (D12) and against Rayleigh's xi(omega) = (alpha/omega + beta omega)/2.
/// Free vibration runs drive dem::System directly from exact discrete mode shapes (dense generalised
/// eigenproblem of the reference stiffness, which is the bond law's Jacobian); the earthquake and the dt
/// limits go through dem::run.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dem/bond_law.h"
#include "dem/discretize.h"
#include "dem/stable_step.h"
#include "dem/system.h"
#include "dem_verif_models.h"
#include "model/errors.h"
#include "model/reader.h"

namespace memdem::dem_verif {
namespace {

/// Issue 8: measured modal damping ratio vs Rayleigh's, relative.
constexpr double kDampingRatioTolerance = 0.02;
/// Issue 8: earthquake top-corner history, implicit vs explicit: C3 and peak.
constexpr double kEarthquakeC3 = 0.01;
constexpr double kEarthquakePeak = 0.005;
/// Modal amplitude relative to the member length: small enough for the linear theory (geometric effects
/// ~ amplitude^2 << 2 % of xi).
constexpr double kAmplitude = 1e-6;

struct Modes {
  std::vector<int> free;       ///< global DOF (6 p + c) of each free DOF
  Eigen::VectorXd omega;       ///< [rad/s], ascending
  Eigen::MatrixXd phi;         ///< M-normalised shapes on the free DOFs (columns)
  Eigen::MatrixXd M;           ///< mass matrix on the free DOFs
};

Modes discrete_modes(const dem::Discretization& d) {
  const auto& P = d.particles;
  Modes m;
  for (std::size_t p = 0; p < P.n_particles(); ++p)
    for (int c = 0; c < 6; ++c)
      if (!P.fixed[p][c]) m.free.push_back(static_cast<int>(6 * p + c));
  const auto nf = static_cast<Eigen::Index>(m.free.size());
  const auto n = static_cast<Eigen::Index>(6 * P.n_particles());
  Eigen::MatrixXd K(nf, nf);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), y(n);
  for (Eigen::Index j = 0; j < nf; ++j) {
    x(m.free[j]) = 1;
    dem::apply_reference_stiffness(d, x, y);
    x(m.free[j]) = 0;
    for (Eigen::Index i = 0; i < nf; ++i) K(i, j) = y(m.free[i]);
  }
  K = 0.5 * (K + K.transpose()).eval();
  Eigen::MatrixXd Mfull = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t p = 0; p < P.n_particles(); ++p) {
    const auto pi = static_cast<Eigen::Index>(p);
    const Eigen::Matrix3d R = P.q0(p).toRotationMatrix();
    Mfull.block<3, 3>(6 * pi, 6 * pi) = P.mass(pi) * Eigen::Matrix3d::Identity();
    Mfull.block<3, 3>(6 * pi + 3, 6 * pi + 3) = R * P.inertia(pi).asDiagonal() * R.transpose();
  }
  m.M.resize(nf, nf);
  for (Eigen::Index i = 0; i < nf; ++i)
    for (Eigen::Index j = 0; j < nf; ++j) m.M(i, j) = Mfull(m.free[i], m.free[j]);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, m.M);
  m.omega = es.eigenvalues().cwiseMax(0).cwiseSqrt();
  m.phi = es.eigenvectors();
  return m;
}

/// Decay rate sigma [1/s] of one mode's discrete response y (every dt). A pure mode of the linear
/// leapfrog (any of the two damping treatments) obeys a two-term recurrence y(n+1) = c1 y(n) + c2 y(n-1)
/// whose roots z have |z|^2 = -c2 = e^{-2 sigma dt}; the same holds for every `stride`-th sample (roots
/// z^stride). c1, c2 by least squares over the samples: exact for any window (no peak picking).
double decay_rate(const std::vector<double>& y, double dt, int stride) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  for (std::size_t n = 2 * static_cast<std::size_t>(stride); n < y.size(); ++n) {
    const Eigen::Vector2d x(y[n - stride], y[n - 2 * stride]);
    A += x * x.transpose();
    r += x * y[n];
  }
  const Eigen::Vector2d c = A.ldlt().solve(r);
  EXPECT_LT(c(1), 0) << "no oscillating pair of roots";
  return -std::log(-c(1)) / (2 * stride * dt);
}

struct FreeVibrationCase {
  double alpha = 0, beta = 0;  ///< Rayleigh [1/s], [s]
  std::vector<int> modes;      ///< mode indices to excite and measure
  double duration = 0;         ///< [s]
  double length = 1;           ///< amplitude scale [m]
};

/// Excites the given modes (velocities), runs, and returns the measured damping ratio of each.
std::vector<double> measured_damping(const model::Model& model, const FreeVibrationCase& c, bool implicit,
                                     const Modes& m, const dem::Discretization& d) {
  const auto& P = d.particles;
  dem::System sys(model, d);
  sys.threads = 1;
  sys.mass_damping = c.alpha;
  sys.beta = c.beta;
  const dem::StableStep st = dem::stable_step(d, sys.mass_view(), c.alpha, c.beta);
  const double xa = c.alpha / (2 * st.omega_max);
  sys.dt = 0.8 * (implicit ? st.dt_undamped * (std::sqrt(1 + xa * xa) - xa) : st.dt);
  if (implicit) sys.enable_implicit_damping();
  // Initial velocity sum_k omega_k a phi_k (each mode's displacement amplitude a = kAmplitude L).
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(6 * P.n_particles()));
  for (int k : c.modes)
    for (std::size_t i = 0; i < m.free.size(); ++i)
      v0(m.free[i]) += m.omega(k) * kAmplitude * c.length * m.phi(static_cast<Eigen::Index>(i), k) /
                       m.phi.col(k).cwiseAbs().maxCoeff();
  for (std::size_t p = 0; p < P.n_particles(); ++p) {
    const auto pi = static_cast<Eigen::Index>(p);
    const Eigen::Matrix3d R = P.q0(p).toRotationMatrix();
    sys.v.col(pi) = v0.segment<3>(6 * pi);
    const Eigen::Vector3d w = v0.segment<3>(6 * pi + 3);
    sys.L.col(pi) = R * P.inertia(pi).asDiagonal() * R.transpose() * w;
  }
  const long n_steps = static_cast<long>(std::ceil(c.duration / sys.dt));
  std::vector<std::vector<double>> y(c.modes.size());
  Eigen::VectorXd uf(static_cast<Eigen::Index>(m.free.size()));
  Eigen::MatrixXd Mphi(m.M.rows(), static_cast<Eigen::Index>(c.modes.size()));
  for (std::size_t j = 0; j < c.modes.size(); ++j) Mphi.col(static_cast<Eigen::Index>(j)) = m.M * m.phi.col(c.modes[j]);
  for (long s = 0; s < n_steps; ++s) {
    sys.evaluate_bonds();
    sys.advance();
    for (std::size_t i = 0; i < m.free.size(); ++i) {
      const int g = m.free[i], p = g / 6, comp = g % 6;
      uf(static_cast<Eigen::Index>(i)) = comp < 3 ? sys.u(comp, p) : dem::rotation_vector(sys.q[p])(comp - 3);
    }
    for (std::size_t j = 0; j < c.modes.size(); ++j) y[j].push_back(Mphi.col(static_cast<Eigen::Index>(j)).dot(uf));
  }
  std::vector<double> xi;
  for (std::size_t j = 0; j < c.modes.size(); ++j) {
    const double w = m.omega(c.modes[j]);
    // About 30 samples per period: well-conditioned recurrence.
    const int stride = std::max(1, static_cast<int>(0.2 / (w * sys.dt)));
    xi.push_back(decay_rate(y[j], sys.dt, stride) / w);
  }
  return xi;
}

void check_rayleigh(const model::Model& model, const FreeVibrationCase& c) {
  const dem::Discretization d = dem::discretize(model);
  const Modes m = discrete_modes(d);
  for (bool implicit : {false, true}) {
    const std::vector<double> xi = measured_damping(model, c, implicit, m, d);
    for (std::size_t j = 0; j < c.modes.size(); ++j) {
      const double w = m.omega(c.modes[j]);
      const double expected = 0.5 * (c.alpha / w + c.beta * w);
      std::printf("%s mode %d: omega %.5g rad/s, xi measured %.5g, Rayleigh %.5g\n", implicit ? "implicit" : "explicit",
                  c.modes[j], w, xi[j], expected);
      EXPECT_NEAR(xi[j], expected, kDampingRatioTolerance * expected)
          << (implicit ? "implicit" : "explicit") << " mode " << c.modes[j] << " omega " << w << " rad/s";
    }
  }
}

model::Model load_frame(double max_spacing, double duration) {
  model::Model m = model::load_model(std::filesystem::path(MEMDEM_SOURCE_DIR) / "data/models/frame6_elcentro.json",
                                     {{"discretization.dem.max_spacing", std::to_string(max_spacing)},
                                      {"analysis.duration", std::to_string(duration)}});
  return m;
}

TEST(DemDamping, CantileverModalDampingRatiosFollowRayleighWithBothTreatments) {
  CantileverSpec spec;
  spec.particles = 11;
  model::Model model = make_cantilever(spec, "damped_cantilever");
  FreeVibrationCase c;
  c.alpha = 10;      // xi = 1 % at the first mode
  c.beta = 1e-5;     // xi = 1.6 % at the second, ~5 % at the third bending mode
  c.modes = {0, 2, 4};
  c.duration = 0.02;  // ~1.7 periods of the first mode
  c.length = spec.L;
  check_rayleigh(model, c);
}

TEST(DemDamping, FrameModalDampingRatiosFollowRayleighWithBothTreatments) {
  // The six-storey frame with 2 bonds per member (issue 8 table, first row) and the paper's alpha, beta,
  // free vibration (no ground motion): the first three modes.
  model::Model model = load_frame(3.0, 1.0);
  model.ground_motions.clear();
  FreeVibrationCase c;
  c.alpha = model.damping.alpha;
  c.beta = model.damping.beta;
  c.modes = {0, 1, 2};
  c.duration = 0.4;  // ~0.4 periods of the first mode: the recurrence fit needs no full cycle
  c.length = 4.0;
  check_rayleigh(model, c);
}

/// C3 of THEORY (relative L2 of d against r on the common grid) and the relative peak difference.
std::pair<double, double> c3_and_peak(const std::vector<double>& d, const std::vector<double>& r) {
  double num = 0, den = 0, pd = 0, pr = 0;
  const std::size_t n = std::min(d.size(), r.size());
  for (std::size_t i = 0; i < n; ++i) {
    num += (d[i] - r[i]) * (d[i] - r[i]);
    den += r[i] * r[i];
    pd = std::max(pd, std::abs(d[i]));
    pr = std::max(pr, std::abs(r[i]));
  }
  return {std::sqrt(num / den), std::abs(pd - pr) / pr};
}

TEST(DemDamping, FrameEarthquakeImplicitAtUndampedStepMatchesExplicit) {
  // CI size: the frame with 2 bonds per member (189 particles) and the first 1 s of El Centro at 1.5 g
  // (the 549-particle 3 s comparison is in doc/performance.md; explicit beta needs a 45x smaller step).
  model::Model model = load_frame(3.0, 1.0);
  model.damping.integration = model::DampingIntegration::explicit_;
  model::Model implicit = model;
  implicit.damping.integration = model::DampingIntegration::implicit_;
  const auto dir = scratch_dir("damping_eq");
  const nlohmann::json se = run_dem(model, dir / "explicit");
  const nlohmann::json si = run_dem(implicit, dir / "implicit");
  ASSERT_EQ(si.value("damping_integration", ""), "implicit");
  // The implicit step is the undamped one (x dt_safety), at least 20x the explicit step here.
  EXPECT_GT(si["dt"].get<double>(), 20 * se["dt"].get<double>());
  EXPECT_NEAR(si["dt_stable"].get<double>(), si["dt_stable_undamped"].get<double>(),
              1e-3 * si["dt_stable_undamped"].get<double>());
  const History he = read_history(dir / "explicit" / "dem" / "history.csv");
  const History hi = read_history(dir / "implicit" / "dem" / "history.csv");
  ASSERT_EQ(he.n_rows(), hi.n_rows());
  const auto [c3, peak] = c3_and_peak(hi.col("top_corner.ux_m"), he.col("top_corner.ux_m"));
  std::printf("frame earthquake 1 s, 189 particles: C3 %.3e, peak difference %.3e (dt %.3e vs %.3e s)\n", c3, peak,
              si["dt"].get<double>(), se["dt"].get<double>());
  EXPECT_LT(c3, kEarthquakeC3);
  EXPECT_LT(peak, kEarthquakePeak);
  std::filesystem::remove_all(dir);
}

TEST(DemDamping, ImplicitFrameEarthquakeDoesNotAmplifyRoundOffSizedInputChanges) {
  // A damped, nearly linear response must move by about as much as its input: the first implicit scheme
  // (inflation 0.02, refactorisation after 0.05 rad) was marginally unstable between refactorisations once
  // the joints had rotated ~0.02 rad (a rotated bond is stiffer than K_f in K_f's shear direction by
  // (K_n/K_s) theta^2), and a 1e-10 change of the record's scale moved the 549-particle frame's peak by 0.3 %.
  // The paper's 549 particles (K_n/K_s = 11 for the 1 m bonds), the first 4 s of El Centro at 1.5 g (~4 s).
  const auto load = [](const std::string& peak) {
    return model::load_model(std::filesystem::path(MEMDEM_SOURCE_DIR) / "data/models/frame6_elcentro.json",
                             {{"analysis.duration", "4.0"},
                              {"ground_motion.target_peak", peak}});
  };
  const auto dir = scratch_dir("damping_roundoff");
  const nlohmann::json sa = run_dem(load("1.5"), dir / "a");
  const nlohmann::json sb = run_dem(load("1.5000000001"), dir / "b");
  ASSERT_EQ(sa.value("damping_integration", ""), "implicit");
  const History ha = read_history(dir / "a" / "dem" / "history.csv");
  const History hb = read_history(dir / "b" / "dem" / "history.csv");
  const auto [c3, peak] = c3_and_peak(hb.col("top_corner.ux_m"), ha.col("top_corner.ux_m"));
  const double balance = sa["energy"]["balance_error"].get<double>();
  std::printf("frame 4 s, input scaled by 1 + 1e-10: C3 %.3e, peak difference %.3e, energy balance %.3e, %d "
              "factorisations\n", c3, peak, balance, sa["implicit_factorizations"].get<int>());
  // A response linear in its input changes by ~1e-10 (measured 6.7e-11); 1e-7 leaves room for the
  // nonlinearity and round-off and is far below the 3e-3 (C3) the unstable scheme gave on this run.
  constexpr double kRoundOffGrowth = 1e-7;
  EXPECT_LT(c3, kRoundOffGrowth);
  EXPECT_LT(peak, kRoundOffGrowth);
  // Energy balance: 1.0e-4 here (6.7e-6 over the full 12 s); the unstable scheme left 4.8e-3 in these 4 s.
  constexpr double kBalance = 1e-3;
  EXPECT_LT(balance, kBalance);
  std::filesystem::remove_all(dir);
}

TEST(DemDamping, ImplicitLimitIsTheUndampedBoundRefusedAboveStableBelow) {
  model::Model model = load_frame(3.0, 0.3);
  model.damping.integration = model::DampingIntegration::implicit_;
  const auto dir = scratch_dir("damping_limit");
  const nlohmann::json probe = run_dem(model, dir / "probe");
  const double limit = probe["dt_stable"].get<double>();
  model::Model above = model, below = model;
  above.analysis.dt = 1.1 * limit;
  below.analysis.dt = 0.9 * limit;
  EXPECT_THROW(run_dem(above, dir / "above"), NumericalError);
  const nlohmann::json sb = run_dem(below, dir / "below");
  EXPECT_EQ(sb.value("status", ""), "ok");
  // Stable: the energy stays bounded by the work put in (no runaway).
  EXPECT_LT(sb["energy"]["kinetic"].get<double>(), 10 * std::abs(sb["energy"]["external_work"].get<double>()));
  std::filesystem::remove_all(dir);
}

TEST(DemDamping, SpinningFreeBeamImplicitAgreesWithExplicitAndDoesNotDampTheSpin) {
  // Large rotation: a free beam (no supports) spinning about z at 2 revolutions per 0.1 s with a bending
  // vibration superposed; beta damps the vibration only (alpha = 0). Implicit (refactored as it turns) and
  // explicit must agree on the tip motion and both keep the angular momentum of the spin.
  CantileverSpec spec;
  spec.particles = 11;
  model::Model model = make_cantilever(spec, "spinning_beam");
  model.supports.clear();
  const dem::Discretization d = dem::discretize(model);
  const auto& P = d.particles;
  constexpr double kSpin = 4 * kPi / 0.1;  // [rad/s]
  constexpr double kBeta = 1e-5;           // [s]
  constexpr double kDuration = 0.1;        // [s]
  /// Implicit vs explicit tip position difference relative to the tip's vibration displacement: the runs
  /// use steps 2x apart, so the leapfrog phase error of the excited higher bending modes differs (measured
  /// 5 %; without the spin-carried velocities of (I1) it was 60x the displacement).
  constexpr double kTipAgreement = 0.1;
  /// Spin angular momentum drift (the dashpots are objective: a rigid spin is not damped; measured 2.8e-6
  /// implicit, from the step-lagged spin predictor; 7e-3 without it).
  constexpr double kSpinDrift = 1e-5;
  const Eigen::Vector3d centre(0.5 * spec.L, 0, 0);
  auto run = [&](bool implicit, double& Lz_end, double& Lz0) {
    dem::System sys(model, d);
    sys.threads = 1;
    sys.beta = kBeta;
    const dem::StableStep st = dem::stable_step(d, sys.mass_view(), 0, kBeta);
    sys.dt = 0.8 * (implicit ? st.dt_undamped : st.dt);
    if (implicit) sys.enable_implicit_damping();
    for (std::size_t p = 0; p < P.n_particles(); ++p) {
      const auto pi = static_cast<Eigen::Index>(p);
      const Eigen::Vector3d r = P.x0.col(pi) - centre;
      const Eigen::Vector3d w(0, 0, kSpin);
      // Spin plus a bending velocity (y) of the free-free shape ~ the tips moving against the middle.
      const double s = r.x() / (0.5 * spec.L);
      sys.v.col(pi) = w.cross(r) + Eigen::Vector3d(0, 0.5 * (s * s - 1.0 / 3), 0);
      const Eigen::Matrix3d R = P.q0(p).toRotationMatrix();
      sys.L.col(pi) = R * P.inertia(pi).asDiagonal() * R.transpose() * w;
    }
    auto Lz = [&]() {
      double l = 0;
      for (std::size_t p = 0; p < P.n_particles(); ++p) {
        const auto pi = static_cast<Eigen::Index>(p);
        const Eigen::Vector3d r = P.x0.col(pi) + sys.u.col(pi) - centre;
        l += (sys.mass(pi) * r.cross(sys.v.col(pi)) + sys.L.col(pi)).z();
      }
      return l;
    };
    Lz0 = Lz();
    const long n = static_cast<long>(std::ceil(kDuration / sys.dt));
    sys.dt = kDuration / static_cast<double>(n);
    for (long k = 0; k < n; ++k) {
      sys.evaluate_bonds();
      sys.advance();
    }
    Lz_end = Lz();
    if (implicit) {
      EXPECT_GT(sys.implicit->factorizations(), 100);  // rotated 12.6 rad: refactored
    }
    return Eigen::Vector3d(sys.u.col(1));  // the tip B
  };
  double lz_e = 0, lz0_e = 0, lz_i = 0, lz0_i = 0;
  const Eigen::Vector3d ue = run(false, lz_e, lz0_e), ui = run(true, lz_i, lz0_i);
  // Rigid part of the tip motion after 2 revolutions is zero (back at the start): what remains is the
  // vibration, of amplitude ~ 0.5 m/s / omega_1.
  const double amp = std::max(ue.norm(), 1e-12);
  EXPECT_LT((ui - ue).norm(), kTipAgreement * amp + 1e-9) << "explicit tip " << ue.transpose() << " implicit "
                                                           << ui.transpose();
  EXPECT_NEAR(lz_e, lz0_e, kSpinDrift * std::abs(lz0_e));
  EXPECT_NEAR(lz_i, lz0_i, kSpinDrift * std::abs(lz0_i));
}

}  // namespace
}  // namespace memdem::dem_verif
