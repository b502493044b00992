// Metrics C1-C10 (compare/metrics.h) on synthetic signals with known answers, the GCI procedure on a
// published worked example (Celik et al. 2008, J. Fluids Eng. 130, 078001, Table 1), and the predicted
// time-integration error (C10) against the closed forms of the two integrators.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "compare/metrics.h"

namespace memdem::compare {
namespace {

constexpr double pi = 3.14159265358979323846;

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = a + (b - a) * i / (n - 1);
  return t;
}

template <class F>
std::vector<double> sample(const std::vector<double>& t, F f) {
  std::vector<double> v(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) v[i] = f(t[i]);
  return v;
}

TEST(CompareMetrics, StaticCoordinateErrorIsLargestRelativeComponent) {
  const Eigen::Vector3d ref(2.0, -4.0, 0.0), dem(2.2, -4.1, 0.3);
  // x: 0.1, y: 0.025, z skipped (zero reference component, where C1 blows up).
  constexpr double tol = 1e-15;  // round-off of 2.2 - 2.0
  EXPECT_NEAR(static_coordinate_error(ref, dem), 0.2 / 2.0, tol);
}

TEST(CompareMetrics, StaticVectorErrorIsRelativeToDisplacement) {
  const Eigen::Vector3d x0(1, 0, 0), ref(1, 0, 2), dem(1, 0.1, 2);
  EXPECT_DOUBLE_EQ(static_vector_error(ref, dem, x0), 0.1 / 2.0);
  EXPECT_TRUE(std::isnan(static_vector_error(x0, dem, x0)));
}

TEST(CompareMetrics, RelativeL2OfPhaseShiftedSineIsClosedForm) {
  // Over whole periods: int (sin(wt + phi) - sin wt)^2 / int sin^2 wt = 4 sin^2(phi/2), so C3 = 2 |sin(phi/2)|.
  const double w = 2 * pi * 3.0, phi = 0.2;
  const std::vector<double> t = linspace(0, 2.0, 4001);
  const auto r = sample(t, [&](double x) { return std::sin(w * x); });
  const auto d = sample(t, [&](double x) { return std::sin(w * x + phi); });
  // Trapezoidal rule on a periodic integrand over whole periods is spectrally accurate: round-off only.
  constexpr double tol = 1e-10;
  EXPECT_NEAR(relative_l2(t, d, r), 2 * std::abs(std::sin(phi / 2)), tol);
  EXPECT_NEAR(relative_l2(t, r, r), 0.0, tol);
}

TEST(CompareMetrics, ScaledCopyGivesPeakAndMaxErrors) {
  const std::vector<double> t = linspace(0, 1, 501);
  const auto r = sample(t, [](double x) { return std::sin(2 * pi * x) * std::exp(-x); });
  const auto d = sample(t, [](double x) { return 1.07 * std::sin(2 * pi * x) * std::exp(-x); });
  constexpr double tol = 1e-12;  // exact up to round-off: d = 1.07 r sample by sample
  EXPECT_NEAR(peak_error(d, r), 0.07, tol);
  EXPECT_NEAR(max_abs_error(d, r), 0.07, tol);
  EXPECT_NEAR(peak_error(r, d), 1 / 1.07 - 1, tol);
}

TEST(CompareMetrics, ShiftedPeakGivesItsTimeShift) {
  // A Gaussian pulse and the same pulse 7.3 ms later, sampled every 2 ms (the shift is not a whole sample).
  const std::vector<double> t = linspace(0, 1, 501);
  const double t0 = 0.4, shift = 7.3e-3, width = 0.05;
  const auto r = sample(t, [&](double x) { return -std::exp(-std::pow((x - t0) / width, 2)); });
  const auto d = sample(t, [&](double x) { return -std::exp(-std::pow((x - t0 - shift) / width, 2)); });
  // Parabolic refinement of a Gaussian peak sampled at 1/25 of its width: error well below 1 % of a sample.
  constexpr double tol = 2e-5;  // [s]
  EXPECT_NEAR(peak_time_shift(t, d, r), shift, tol);
  EXPECT_NEAR(peak_time(t, r), t0, tol);
}

TEST(CompareMetrics, DampedSinePeriodByZeroCrossingsAndFft) {
  const double f = 4.0, zeta = 0.02, w = 2 * pi * f, wd = w * std::sqrt(1 - zeta * zeta);
  const std::vector<double> t = linspace(0, 5.0, 5001);
  const auto v = sample(t, [&](double x) { return 0.3 + std::exp(-zeta * w * x) * std::sin(wd * x); });
  const double period = 2 * pi / wd;
  // Zero crossings of the mean: the decaying envelope moves the crossings by a small, slowly varying amount.
  constexpr double zero_crossing_rel_tol = 2e-3;
  EXPECT_NEAR(period_zero_crossings(t, v) / period - 1, 0.0, zero_crossing_rel_tol);
  // FFT: 20 periods, bin width 0.2 Hz; the Gaussian interpolation of the Hann peak finds it to a few 1e-3.
  constexpr double fft_rel_tol = 5e-3;
  EXPECT_NEAR(dominant_frequency_fft(t, v) * period - 1, 0.0, fft_rel_tol);
}

TEST(CompareMetrics, FftOnNonUniformSamplesResamplesFirst) {
  std::vector<double> t = linspace(0, 2.0, 2001);
  for (std::size_t i = 1; i + 1 < t.size(); i += 2) t[i] += 2e-4;  // jitter of a fifth of a sample
  const auto v = sample(t, [](double x) { return std::cos(2 * pi * 7.5 * x); });
  constexpr double fft_rel_tol = 5e-3;
  EXPECT_NEAR(dominant_frequency_fft(t, v) / 7.5 - 1, 0.0, fft_rel_tol);
}

TEST(CompareMetrics, SplineResamplingConvergesAtFourthOrder) {
  // A natural cubic spline of a smooth function: O(h^4) inside, degraded near the ends by the natural end
  // condition (second derivative forced to zero): sin(2 pi x) on [0, 1] has zero curvature at both ends, so
  // the interpolant is O(h^4) everywhere.
  const auto f = [](double x) { return std::sin(2 * pi * x); };
  const std::vector<double> tq = linspace(0, 1, 997);
  std::vector<double> h, e;
  for (int n : {11, 21, 41, 81}) {
    const std::vector<double> t = linspace(0, 1, n);
    const std::vector<double> vq = resample(t, sample(t, f), tq);
    double err = 0;
    for (std::size_t i = 0; i < tq.size(); ++i) err = std::max(err, std::abs(vq[i] - f(tq[i])));
    h.push_back(1.0 / (n - 1));
    e.push_back(err);
  }
  const OrderFit fit = fit_order(h, e);
  constexpr double order_tol = 0.15;  // the finest levels approach 4 from below
  EXPECT_NEAR(fit.p, 4.0, order_tol);
  EXPECT_LT(e.back(), 1e-6);
}

TEST(CompareMetrics, ResampleRejectsQueriesOutsideAndUnsortedTime) {
  const std::vector<double> t{0, 1, 2}, v{0, 1, 4};
  EXPECT_THROW(resample(t, v, {2.5}), std::invalid_argument);
  EXPECT_THROW(resample({0, 2, 1}, v, {0.5}), std::invalid_argument);
  EXPECT_NEAR(resample({0, 1}, {0, 2}, {0.25})[0], 0.5, 1e-15);  // two samples: linear
}

TEST(CompareMetrics, CommonGridIsReferenceInstantsInsideOverlap) {
  const std::vector<double> g = common_grid({0, 0.5, 1.0, 1.5, 2.0}, {0.2, 1.6});
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g.front(), 0.5);
  EXPECT_EQ(g.back(), 1.5);
}

TEST(CompareMetrics, FieldErrorOverNodes) {
  Eigen::Matrix3Xd ur(3, 2), ud(3, 2);
  ur << 1, 0, 0, 2, 0, 0;
  ud << 1, 0, 0, 2, 0, 1;
  EXPECT_DOUBLE_EQ(field_error(ud, ur), std::sqrt(1.0 / 5.0));
}

TEST(CompareMetrics, ObservedOrderOfPowerLaw) {
  std::vector<double> h, e;
  for (double x : {0.4, 0.2, 0.1, 0.05}) {
    h.push_back(x);
    e.push_back(3.0 * x * x);
  }
  const OrderFit fit = fit_order(h, e);
  constexpr double tol = 1e-12;  // exact power law: the fit is exact up to round-off
  EXPECT_NEAR(fit.p, 2.0, tol);
  EXPECT_NEAR(fit.C, 3.0, 1e-11);
  EXPECT_NEAR(fit.r2, 1.0, tol);
  EXPECT_EQ(fit.n, 4u);
}

TEST(CompareMetrics, GciOfPowerLawRecoversExactValue) {
  // phi(h) = 1 + 0.5 h^2 on h = 0.1, 0.15, 0.25 (non-constant ratio): p = 2, phi_ext = 1 exactly.
  const auto phi = [](double h) { return 1 + 0.5 * h * h; };
  const Gci g = grid_convergence_index(0.1, 0.15, 0.25, phi(0.1), phi(0.15), phi(0.25));
  constexpr double tol = 1e-9;  // fixed-point iteration converged to 1e-12
  EXPECT_TRUE(g.converged);
  EXPECT_NEAR(g.p, 2.0, tol);
  EXPECT_NEAR(g.phi_ext, 1.0, tol);
  EXPECT_NEAR(g.e_ext21, std::abs((1 - phi(0.1)) / 1.0), tol);
}

// Celik et al. (2008) Table 1, printed to the digits of the paper. Column 1: dimensionless reattachment length,
// N = 18000, 8000, 4500 cells (2-D: r21 = 1.5, r32 = 1.333); column 3: axial velocity at x/H = 8, y = 0.415,
// N = 18000, 4500, 980 (r21 = 2.0, r32 = 2.143), oscillatory convergence.
TEST(CompareMetrics, GciMatchesCelik2008WorkedExample) {
  {
    const double h1 = 1 / std::sqrt(18000.0), h2 = 1 / std::sqrt(8000.0), h3 = 1 / std::sqrt(4500.0);
    const Gci g = grid_convergence_index(h1, h2, h3, 6.063, 5.972, 5.863);
    EXPECT_NEAR(g.r21, 1.5, 0.5e-3);
    EXPECT_NEAR(g.r32, 1.333, 0.5e-3);
    EXPECT_NEAR(g.p, 1.53, 0.5e-2);
    EXPECT_NEAR(g.phi_ext, 6.1685, 0.5e-4);
    EXPECT_NEAR(100 * g.e_a21, 1.5, 0.05);
    EXPECT_NEAR(100 * g.e_ext21, 1.7, 0.05);
    EXPECT_NEAR(100 * g.gci_fine21, 2.2, 0.05);
    EXPECT_FALSE(g.oscillatory);
  }
  {
    const Gci g = grid_convergence_index(1.0, 2.0, 2.0 * 2.143, 6.0042, 5.9624, 6.0909);
    EXPECT_TRUE(g.oscillatory);
    EXPECT_NEAR(g.p, 1.51, 0.5e-2);
    EXPECT_NEAR(g.phi_ext, 6.0269, 0.5e-4);
    EXPECT_NEAR(100 * g.e_a21, 0.7, 0.05);
    EXPECT_NEAR(100 * g.e_ext21, 0.4, 0.05);
    EXPECT_NEAR(100 * g.gci_fine21, 0.5, 0.05);
  }
}

TEST(CompareMetrics, GciRejectsLevelsNotFineToCoarse) {
  EXPECT_THROW(grid_convergence_index(0.2, 0.1, 0.4, 1, 2, 3), std::invalid_argument);
}

// ---- C6: the time shift must not jump between nearly equal peaks (issue 13, 1.5; 475f249 took the
// difference of the global peak times) ----

/// Two Gaussian pulses of width 0.03 s at 0.3 s and 0.7 s with the given heights, delayed by `shift` [s].
std::vector<double> two_pulses(const std::vector<double>& t, double a1, double a2, double shift) {
  return sample(t, [&](double x) {
    return a1 * std::exp(-std::pow((x - 0.3 - shift) / 0.03, 2)) + a2 * std::exp(-std::pow((x - 0.7 - shift) / 0.03, 2));
  });
}

TEST(CompareMetrics, TimeShiftIgnoresWhichOfTwoNearlyEqualPeaksIsHigher) {
  // The reference's second pulse is 1e-3 higher, the DEM's first: the global peaks are 0.4 s apart, the
  // signals 2.3 ms (475f249: C6 = -0.3977 s).
  const std::vector<double> t = linspace(0, 1, 1001);
  constexpr double shift = 2.3e-3, higher = 1 + 1e-3;
  const auto r = two_pulses(t, 1.0, higher, 0.0);
  const auto d = two_pulses(t, higher, 1.0, shift);
  // Sub-sample parabola through the correlation of pulses 30 samples wide: a few % of the 1 ms sample.
  constexpr double tol = 1e-4;  // [s]
  EXPECT_NEAR(peak_time_shift(t, d, r), shift, tol);
}

TEST(CompareMetrics, TimeShiftOfAPureShiftIsTheShift) {
  // A decaying two-mode response and the same 3.7 ms later (3.7 samples), and 2.1 ms earlier.
  const std::vector<double> t = linspace(0, 2, 2001);
  const auto f = [](double x) { return std::exp(-0.5 * x) * (std::sin(2 * pi * 3 * x) + 0.3 * std::sin(2 * pi * 11 * x)); };
  const auto r = sample(t, f);
  constexpr double tol = 1e-4;  // [s]: parabolic refinement of a smooth correlation peak, 1 ms samples
  for (double shift : {3.7e-3, -2.1e-3}) {
    std::vector<double> d(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) d[i] = t[i] >= shift ? f(t[i] - shift) : 0.0;
    EXPECT_NEAR(peak_time_shift(t, d, r), shift, tol) << shift;
    EXPECT_NEAR(cross_correlation_lag(t, d, r, 0.1), shift, tol) << shift;
  }
}

TEST(CompareMetrics, TimeShiftOfNoisyEqualAmplitudeOscillationsStaysWithinHalfAPeriod) {
  // A steady 5 Hz oscillation (every peak equal) with independent 10 % noise on both signals, shifted by
  // 4 ms: any peak of one may be the highest; 475f249 returned differences of whole periods.
  const std::vector<double> t = linspace(0, 2, 4001);
  constexpr double shift = 4e-3, noise = 0.1;
  std::mt19937 gen(12345);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> r(t.size()), d(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    r[i] = std::sin(2 * pi * 5 * t[i]) + noise * n01(gen);
    d[i] = std::sin(2 * pi * 5 * (t[i] - shift)) + noise * n01(gen);
  }
  // White noise of 10 % over 20 periods moves the correlation peak by ~ noise / (omega sqrt(N)): ~5e-5 s.
  constexpr double tol = 5e-4;  // [s]
  EXPECT_NEAR(peak_time_shift(t, d, r), shift, tol);
}

// ---- C10: predicted time-integration error against the closed forms ----

TEST(CompareMetrics, NumericalFrequencyIsThatOfEachIntegratorsRecurrence) {
  // u'' = -w^2 u: the central difference gives u_{n+1} + u_{n-1} = (2 - (w h)^2) u_n, Newmark's average
  // acceleration (1 + (w h)^2 / 4) (u_{n+1} + u_{n-1}) = 2 (1 - (w h)^2 / 4) u_n: both 2 cos(Omega h) u_n.
  // Integrate each step by step and read Omega off the recurrence.
  const double w = 2 * pi * 7.0;
  for (double wh : {0.05, 0.3, 1.2}) {
    const double h = wh / w;
    // Central difference (leapfrog): v_{1/2} = v_0 + h/2 a_0, u_1 = u_0 + h v_{1/2}, ...
    double u = 1, v = 0, a = -w * w * u;
    std::vector<double> uc{u};
    v += 0.5 * h * a;
    for (int n = 0; n < 3; ++n) {
      u += h * v;
      a = -w * w * u;
      v += h * a;
      uc.push_back(u);
    }
    // Newmark beta = 1/4, gamma = 1/2.
    u = 1, v = 0, a = -w * w * u;
    std::vector<double> un{u};
    for (int n = 0; n < 3; ++n) {
      const double u_next = (u + h * v + 0.25 * h * h * a) / (1 + 0.25 * h * h * w * w);
      const double a_next = -w * w * u_next;
      v += 0.5 * h * (a + a_next);
      u = u_next;
      a = a_next;
      un.push_back(u);
    }
    constexpr double tol = 1e-12;  // the recurrences hold to round-off
    const double cos_c = std::cos(numerical_frequency(TimeIntegrator::central_difference, w, h) * h);
    const double cos_n = std::cos(numerical_frequency(TimeIntegrator::newmark_average_acceleration, w, h) * h);
    EXPECT_NEAR((uc[3] + uc[1]) / (2 * uc[2]), cos_c, tol) << wh;
    EXPECT_NEAR((un[3] + un[1]) / (2 * un[2]), cos_n, tol) << wh;
  }
  // Leading order: the central difference shortens the period by (w h)^2 / 24, Newmark lengthens it by /12.
  const double h = 0.01 / w;
  constexpr double leading_order_tol = 1e-8;  // the next terms are O((w h)^4) = 1e-8
  EXPECT_NEAR(w / numerical_frequency(TimeIntegrator::central_difference, w, h) - 1, -1e-4 / 24, leading_order_tol);
  EXPECT_NEAR(w / numerical_frequency(TimeIntegrator::newmark_average_acceleration, w, h) - 1, 1e-4 / 12,
              leading_order_tol);
  EXPECT_EQ(numerical_frequency(TimeIntegrator::central_difference, w, 0.0), w);
  EXPECT_TRUE(std::isinf(numerical_frequency(TimeIntegrator::central_difference, w, 2.5 / w)));
}

TEST(CompareMetrics, PredictedHarmonicC3MatchesTheSimulatedOscillator) {
  // Integrate u'' = -w^2 u over 40 periods with each integrator and measure C3 against cos(w t): the
  // prediction is the record mean of a linearly growing phase error, exact up to the O(1 / (w D)) of
  // averaging sin^2 over a whole number of periods.
  const double f = 2.0, w = 2 * pi * f, D = 20.0;
  for (auto integrator : {TimeIntegrator::central_difference, TimeIntegrator::newmark_average_acceleration}) {
    for (double wh : {0.02, 0.05}) {
      const double h = wh / w;
      const int n = static_cast<int>(std::lround(D / h));
      std::vector<double> t(n + 1), num(n + 1), exact(n + 1);
      double u = 1, v = 0, a = -w * w;
      if (integrator == TimeIntegrator::central_difference) v += 0.5 * h * a;
      for (int i = 0; i <= n; ++i) {
        t[i] = i * h;
        num[i] = u;
        exact[i] = std::cos(w * t[i]);
        if (integrator == TimeIntegrator::central_difference) {
          u += h * v;
          v += h * (-w * w * u);
        } else {
          const double u_next = (u + h * v + 0.25 * h * h * a) / (1 + 0.25 * h * h * w * w);
          const double a_next = -w * w * u_next;
          v += 0.5 * h * (a + a_next);
          u = u_next;
          a = a_next;
        }
      }
      const double measured = relative_l2(t, num, exact);
      const double predicted = predicted_harmonic_c3(integrator, f, h, t.back());
      constexpr double rel_tol = 0.02;  // averaging over 40 periods
      EXPECT_NEAR(predicted / measured, 1.0, rel_tol) << wh;
    }
  }
  // Small phase errors: C3 = phi_D / sqrt(3); an unstable step: sqrt(2).
  const double h = 1e-4 / w;
  const double phi = (w - numerical_frequency(TimeIntegrator::central_difference, w, h)) * D;
  EXPECT_NEAR(predicted_harmonic_c3(TimeIntegrator::central_difference, f, h, D), std::abs(phi) / std::sqrt(3.0),
              1e-6 * std::abs(phi));
  EXPECT_DOUBLE_EQ(predicted_harmonic_c3(TimeIntegrator::central_difference, f, 3.0 / w, D), std::sqrt(2.0));
}

TEST(CompareMetrics, PredictedSpectralC3OfOneHarmonicIsItsHarmonicPrediction) {
  // A 50-period sine sampled 40 times a period: the windowed spectrum holds the harmonic in its bin and the
  // two neighbours (Hann), whose predictions differ by ~6 %, weighted 1/16 each.
  const double f = 5.0, D = 10.0;
  const std::vector<double> t = linspace(0, D, 2001);
  const auto r = sample(t, [&](double x) { return 0.2 + std::sin(2 * pi * f * x); });
  for (auto integrator : {TimeIntegrator::central_difference, TimeIntegrator::newmark_average_acceleration}) {
    const double h = 0.04 / (2 * pi * f);
    const double single = predicted_harmonic_c3(integrator, f, h, D);
    constexpr double rel_tol = 0.02;
    EXPECT_NEAR(predicted_spectral_c3(integrator, t, r, h) / single, 1.0, rel_tol);
  }
  // A coarser step predicts more (second order), and a linear signal nothing.
  EXPECT_GT(predicted_spectral_c3(TimeIntegrator::newmark_average_acceleration, t, r, 2e-3),
            3.9 * predicted_spectral_c3(TimeIntegrator::newmark_average_acceleration, t, r, 1e-3));
  EXPECT_TRUE(std::isnan(predicted_spectral_c3(TimeIntegrator::newmark_average_acceleration, t, t, 1e-3)));
}

}  // namespace
}  // namespace memdem::compare
