#pragma once
/// Comparison metrics C1-C10 of THEORY.md section 3 (doc/theory.md), as pure functions over plain arrays.
/// Signals are (t, v) samples with strictly increasing t [s]; values in any unit (the metrics are relative or
/// carry the unit of t). GSL does the splines (resampling), the FFT and the least-squares fits; its error
/// handler is switched off once (gsl_init()) and every status is checked: a failure throws std::runtime_error
/// describing the call (the caller turns it into a NumericalError or a report entry).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace memdem::compare {

/// Switches GSL's abort-on-error handler off (idempotent, thread-safe). Every function below calls it.
void gsl_init();

// ---- static (C1, C2) ----

/// (C1) Coordinate error of the paper's Table 1: max over the components i with |ref_i| > floor of
/// |ref_i - dem_i| / |ref_i| (dimensionless). NaN when no component exceeds the floor [same unit as ref].
double static_coordinate_error(const Eigen::Vector3d& ref, const Eigen::Vector3d& dem, double floor = 0);
/// (C2) Vector error |ref - dem| / |ref - x0| (dimensionless), x0 the undeformed position. NaN when ref = x0.
double static_vector_error(const Eigen::Vector3d& ref, const Eigen::Vector3d& dem, const Eigen::Vector3d& x0);

// ---- resampling ----

/// Values at tq of the natural cubic spline (GSL, gsl_interp_cspline; linear for 2 samples, the only sample
/// for 1) through (t, v); t strictly increasing; tq within [t.front(), t.back()] (up to 1e-9 of the span:
/// clamped). Throws std::invalid_argument for unequal sizes, a non-increasing t or tq outside.
std::vector<double> resample(const std::vector<double>& t, const std::vector<double>& v,
                             const std::vector<double>& tq);
/// The instants of `t` inside the overlap [max(t0, s0), min(t1, s1)] of two time ranges (the common grid: the
/// reference's instants where both signals exist).
std::vector<double> common_grid(const std::vector<double>& t_ref, const std::vector<double>& t_other);

// ---- time histories (C3-C7), on one grid t ----

/// (C3) sqrt( int (d - r)^2 dt / int r^2 dt ) by the trapezoidal rule on t (dimensionless); NaN if r == 0.
double relative_l2(const std::vector<double>& t, const std::vector<double>& d, const std::vector<double>& r);
/// (C4) (max|d| - max|r|) / max|r| (dimensionless).
double peak_error(const std::vector<double>& d, const std::vector<double>& r);
/// (C5) max|d - r| / max|r| (dimensionless).
double max_abs_error(const std::vector<double>& d, const std::vector<double>& r);
/// Time of the largest |v| [s], refined by the parabola through the peak sample and its neighbours.
double peak_time(const std::vector<double>& t, const std::vector<double>& v);
/// (C6) Time shift [s] of d against r: the lag of their largest normalised cross-correlation
/// (cross_correlation_lag) within half a dominant period T of r (T = 1 / dominant_frequency_fft(t, r), half
/// the record if undefined). Positive: d lags r. Unlike the difference of the global peak times, it cannot jump
/// to another oscillation cycle when two peaks are nearly equal: |C6| <= T/2. NaN for fewer than 3 samples.
double peak_time_shift(const std::vector<double>& t, const std::vector<double>& d, const std::vector<double>& r);
/// Lag tau [s] maximising the normalised cross-correlation sum d(t_i + tau) r(t_i) / sqrt(sum d^2 sum r^2)
/// over the overlap, for |tau| <= max_lag [s] (signals resampled onto a uniform grid of t.size() points when
/// t is not uniform), refined by the parabola through the best lag and its neighbours. Positive: d lags r.
/// NaN for fewer than 3 samples or a zero signal.
double cross_correlation_lag(const std::vector<double>& t, const std::vector<double>& d,
                             const std::vector<double>& r, double max_lag);
/// (C7, zero crossings) Mean period [s] between successive upward crossings of the signal's mean (linear
/// interpolation between samples); NaN with fewer than two upward crossings.
double period_zero_crossings(const std::vector<double>& t, const std::vector<double>& v);
/// (C7, FFT) Dominant frequency [Hz]: the signal minus its mean, resampled (cubic spline) onto a uniform grid
/// of n = t.size() points if t is not uniform, Hann-windowed, real FFT (GSL mixed radix), the largest
/// non-zero bin refined by the parabola through log magnitudes. NaN for fewer than 8 samples or a zero signal.
double dominant_frequency_fft(const std::vector<double>& t, const std::vector<double>& v);

// ---- fields (C8) ----

/// (C8) sqrt( sum |u_d - u_r|^2 / sum |u_r|^2 ) over matched nodes (columns; dimensionless); NaN if u_r == 0.
double field_error(const Eigen::Matrix3Xd& u_dem, const Eigen::Matrix3Xd& u_ref);

// ---- predicted time-integration error (C10) ----

/// The explicit and implicit integrators of the two solvers.
enum class TimeIntegrator {
  central_difference,            ///< the DEM (D1-D2, leapfrog): period shortened
  newmark_average_acceleration,  ///< the FEM (F4, beta = 1/4, gamma = 1/2): period lengthened
};

/// (C10) Circular frequency Omega [rad/s] of the discrete solution of u'' = -omega^2 u integrated with step h
/// [s]: central difference Omega h = 2 asin(omega h / 2) (infinite for omega h >= 2: unstable), Newmark
/// average acceleration Omega h = 2 atan(omega h / 2). omega itself for h = 0.
double numerical_frequency(TimeIntegrator integrator, double omega, double h);

/// (C10) C3 of one harmonic integrated with step h over a record of length D [s]: its phase error grows as
/// phi(t) = (Omega - omega) t, and the record mean of |e^(i phi) - 1|^2 gives C3 = sqrt(2 - 2 sin(phi_D) /
/// phi_D), phi_D = |Omega - omega| D (~ phi_D / sqrt(3) when small; sqrt(2) for an unstable step).
double predicted_harmonic_c3(TimeIntegrator integrator, double frequency_hz, double h, double duration);

/// (C10) Predicted C3 of a response r(t) integrated with step h: the harmonics of r's spectrum each drift as in
/// predicted_harmonic_c3 over the record, C3 = sqrt(sum a_k^2 c_k^2 / sum a_k^2). The spectrum: r resampled
/// onto a uniform grid of n = t.size() points, minus the line through its end values, Hann-windowed (against
/// the leakage of a finite record into high bins), real FFT (GSL), power a_k^2 at f_k = k / (n dt). Only the
/// harmonics the samples resolve (below their Nyquist frequency) are counted. NaN for fewer than 8 samples or
/// a linear r.
double predicted_spectral_c3(TimeIntegrator integrator, const std::vector<double>& t, const std::vector<double>& r,
                             double h);

// ---- convergence (C9) ----

/// Least-squares fit log e = log C + p log h (GSL gsl_fit_linear) over the pairs with e > 0 and h > 0.
struct OrderFit {
  double p = 0;         ///< observed order (slope)
  double C = 0;         ///< e ~ C h^p
  double r2 = 0;        ///< coefficient of determination of the log-log fit
  std::size_t n = 0;    ///< points used
};
/// (C9) Observed order from (h, e) pairs; NaN members when fewer than two usable points.
OrderFit fit_order(const std::vector<double>& h, const std::vector<double>& e);

/// Three-level observed order, Richardson extrapolation and GCI (Celik et al. 2008, J. Fluids Eng. 130,
/// 078001, eqs. (3)-(7); Roache's GCI = Fs |e_a21| / (r21^p - 1), Fs = 1.25).
struct Gci {
  double r21 = 0, r32 = 0;  ///< refinement ratios h2/h1, h3/h2
  double p = 0;             ///< apparent order (fixed-point iteration of eq. (5))
  bool oscillatory = false; ///< s = sign(e32/e21) < 0
  double phi_ext = 0;       ///< Richardson extrapolation phi_ext^21 (eq. 6)
  double e_a21 = 0;         ///< |(phi1 - phi2)/phi1| (eq. 7a)
  double e_ext21 = 0;       ///< |(phi_ext - phi1)/phi_ext| (eq. 7b)
  double gci_fine21 = 0;    ///< 1.25 e_a21 / (r21^p - 1) (eq. 7c)
  bool converged = false;   ///< the iteration converged to 1e-12
};
/// (C9) From h1 < h2 < h3 (fine to coarse) and the solutions phi1 (finest), phi2, phi3. Throws
/// std::invalid_argument unless h1 < h2 < h3; NaN members when phi2 == phi1 or phi3 == phi2.
Gci grid_convergence_index(double h1, double h2, double h3, double phi1, double phi2, double phi3,
                           double safety_factor = 1.25);

}  // namespace memdem::compare
