// Comparison metrics C1-C10 (THEORY.md section 3).
#include "compare/metrics.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_real.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>

namespace memdem::compare {
namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

void check_gsl(int status, const char* call) {
  if (status != GSL_SUCCESS)
    throw std::runtime_error(std::string("GSL ") + call + " failed: " + gsl_strerror(status));
}

void check_same_size(std::size_t a, std::size_t b, const char* what) {
  if (a != b)
    throw std::invalid_argument(std::string(what) + ": signals of different lengths (" + std::to_string(a) +
                                " and " + std::to_string(b) + ")");
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

bool is_uniform(const std::vector<double>& t) {
  // Relative spread of the sample intervals below this counts as uniform (output instants carry round-off).
  constexpr double uniform_tolerance = 1e-6;
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i)
    if (std::abs((t[i] - t[i - 1]) - dt) > uniform_tolerance * dt) return false;
  return true;
}

constexpr double two_pi = 6.283185307179586;

/// v on the uniform grid of n = t.size() points spanning t (v itself if t is uniform); dt its step [s].
std::vector<double> uniform_samples(const std::vector<double>& t, const std::vector<double>& v, double& dt) {
  const std::size_t n = t.size();
  dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  if (is_uniform(t)) return v;
  std::vector<double> tu(n);
  for (std::size_t i = 0; i < n; ++i) tu[i] = t.front() + dt * static_cast<double>(i);
  tu.back() = t.back();
  return resample(t, v, tu);
}

/// |X_k|^2 for k = 0 .. n/2 of the real FFT of x (GSL mixed radix; half-complex layout x[0] = DC,
/// (x[2k-1], x[2k]) = (Re, Im) of bin k, x[n-1] = Nyquist for even n). Bin k is the frequency k / (n dt).
std::vector<double> fft_power(std::vector<double> x) {
  gsl_init();
  const std::size_t n = x.size();
  std::unique_ptr<gsl_fft_real_wavetable, decltype(&gsl_fft_real_wavetable_free)> wt(
      gsl_fft_real_wavetable_alloc(n), &gsl_fft_real_wavetable_free);
  std::unique_ptr<gsl_fft_real_workspace, decltype(&gsl_fft_real_workspace_free)> ws(
      gsl_fft_real_workspace_alloc(n), &gsl_fft_real_workspace_free);
  if (!wt || !ws) throw std::runtime_error("GSL gsl_fft_real_wavetable_alloc failed");
  check_gsl(gsl_fft_real_transform(x.data(), 1, n, wt.get(), ws.get()), "gsl_fft_real_transform");
  std::vector<double> power(n / 2 + 1, 0.0);
  power[0] = x[0] * x[0];
  for (std::size_t k = 1; k < power.size() && 2 * k - 1 < n; ++k) {
    const double re = x[2 * k - 1], im = 2 * k < n ? x[2 * k] : 0.0;
    power[k] = re * re + im * im;
  }
  return power;
}

/// Time of the extremum of s v at sample k (s = +1 for a maximum of v, -1 for a minimum), refined by the
/// vertex of the parabola through samples k - 1, k, k + 1 (the sample time at an end or a flat top).
double refined_extremum_time(const std::vector<double>& t, const std::vector<double>& v, std::size_t k, double s) {
  if (k == 0 || k + 1 >= v.size()) return t[k];
  const double x0 = t[k - 1], x1 = t[k], x2 = t[k + 1];
  const double y0 = s * v[k - 1], y1 = s * v[k], y2 = s * v[k + 1];
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
  const double a = (d12 - d01) / (x2 - x0);
  if (!(a < 0)) return t[k];
  const double b = d01 - a * (x0 + x1);
  return std::clamp(-b / (2 * a), x0, x2);
}

}  // namespace

void gsl_init() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

double static_coordinate_error(const Eigen::Vector3d& ref, const Eigen::Vector3d& dem, double floor) {
  double e = nan_value;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ref[i]) <= floor || ref[i] == 0) continue;
    const double ei = std::abs(ref[i] - dem[i]) / std::abs(ref[i]);  // (C1)
    e = std::isnan(e) ? ei : std::max(e, ei);
  }
  return e;
}

double static_vector_error(const Eigen::Vector3d& ref, const Eigen::Vector3d& dem, const Eigen::Vector3d& x0) {
  const double scale = (ref - x0).norm();
  return scale > 0 ? (ref - dem).norm() / scale : nan_value;  // (C2)
}

std::vector<double> resample(const std::vector<double>& t, const std::vector<double>& v,
                             const std::vector<double>& tq) {
  gsl_init();
  check_same_size(t.size(), v.size(), "resample");
  if (t.empty()) throw std::invalid_argument("resample: empty signal");
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      throw std::invalid_argument("resample: time not strictly increasing at sample " + std::to_string(i) +
                                  " (t = " + std::to_string(t[i]) + " s)");
  // Query instants this close to the ends (relative to the span) are clamped: output times carry round-off.
  constexpr double end_slack = 1e-9;
  const double span = t.back() - t.front();
  const double lo = t.front(), hi = t.back(), slack = end_slack * std::max(span, 1.0);
  std::vector<double> out(tq.size());
  if (t.size() == 1) {
    for (std::size_t i = 0; i < tq.size(); ++i) {
      if (std::abs(tq[i] - lo) > slack) throw std::invalid_argument("resample: query outside a one-sample signal");
      out[i] = v[0];
    }
    return out;
  }
  const gsl_interp_type* type = t.size() >= 3 ? gsl_interp_cspline : gsl_interp_linear;
  std::unique_ptr<gsl_interp, decltype(&gsl_interp_free)> interp(gsl_interp_alloc(type, t.size()),
                                                                  &gsl_interp_free);
  std::unique_ptr<gsl_interp_accel, decltype(&gsl_interp_accel_free)> acc(gsl_interp_accel_alloc(),
                                                                          &gsl_interp_accel_free);
  if (!interp || !acc) throw std::runtime_error("GSL gsl_interp_alloc failed (out of memory)");
  check_gsl(gsl_interp_init(interp.get(), t.data(), v.data(), t.size()), "gsl_interp_init");
  for (std::size_t i = 0; i < tq.size(); ++i) {
    double x = tq[i];
    if (x < lo - slack || x > hi + slack)
      throw std::invalid_argument("resample: query time " + std::to_string(x) + " s outside [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "] s");
    x = std::clamp(x, lo, hi);
    check_gsl(gsl_interp_eval_e(interp.get(), t.data(), v.data(), x, acc.get(), &out[i]), "gsl_interp_eval_e");
  }
  return out;
}

std::vector<double> common_grid(const std::vector<double>& t_ref, const std::vector<double>& t_other) {
  std::vector<double> grid;
  if (t_ref.empty() || t_other.empty()) return grid;
  constexpr double end_slack = 1e-9;  // as in resample()
  const double slack = end_slack * std::max(t_other.back() - t_other.front(), 1.0);
  for (double x : t_ref)
    if (x >= t_other.front() - slack && x <= t_other.back() + slack) grid.push_back(x);
  return grid;
}

double relative_l2(const std::vector<double>& t, const std::vector<double>& d, const std::vector<double>& r) {
  check_same_size(t.size(), d.size(), "relative_l2");
  check_same_size(t.size(), r.size(), "relative_l2");
  if (t.size() < 2) return nan_value;
  double num = 0, den = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {  // trapezoidal rule (C3)
    const double h = 0.5 * (t[i] - t[i - 1]);
    const double e0 = d[i - 1] - r[i - 1], e1 = d[i] - r[i];
    num += h * (e0 * e0 + e1 * e1);
    den += h * (r[i - 1] * r[i - 1] + r[i] * r[i]);
  }
  return den > 0 ? std::sqrt(num / den) : nan_value;
}

double peak_error(const std::vector<double>& d, const std::vector<double>& r) {
  check_same_size(d.size(), r.size(), "peak_error");
  const double rm = max_abs(r);
  return rm > 0 ? (max_abs(d) - rm) / rm : nan_value;  // (C4)
}

double max_abs_error(const std::vector<double>& d, const std::vector<double>& r) {
  check_same_size(d.size(), r.size(), "max_abs_error");
  const double rm = max_abs(r);
  double m = 0;
  for (std::size_t i = 0; i < d.size(); ++i) m = std::max(m, std::abs(d[i] - r[i]));
  return rm > 0 ? m / rm : nan_value;  // (C5)
}

double peak_time(const std::vector<double>& t, const std::vector<double>& v) {
  check_same_size(t.size(), v.size(), "peak_time");
  if (t.empty()) return nan_value;
  std::size_t k = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (std::abs(v[i]) > std::abs(v[k])) k = i;
  return refined_extremum_time(t, v, k, v[k] >= 0 ? 1.0 : -1.0);
}

double peak_time_shift(const std::vector<double>& t, const std::vector<double>& d, const std::vector<double>& r) {
  check_same_size(t.size(), d.size(), "peak_time_shift");
  check_same_size(t.size(), r.size(), "peak_time_shift");
  if (t.size() < 3) return nan_value;
  // Lags beyond half a dominant period would match another oscillation cycle.
  const double f = dominant_frequency_fft(t, r);
  const double max_lag = std::isfinite(f) && f > 0 ? 0.5 / f : 0.5 * (t.back() - t.front());
  return cross_correlation_lag(t, d, r, max_lag);  // (C6)
}

double cross_correlation_lag(const std::vector<double>& t, const std::vector<double>& d,
                             const std::vector<double>& r, double max_lag) {
  check_same_size(t.size(), d.size(), "cross_correlation_lag");
  check_same_size(t.size(), r.size(), "cross_correlation_lag");
  const std::size_t n = t.size();
  if (n < 3) return nan_value;
  double dt = 0;
  const std::vector<double> du = uniform_samples(t, d, dt), ru = uniform_samples(t, r, dt);
  // At most half the record: the overlap of larger lags is too short to be compared.
  const long max_k = std::min(static_cast<long>(n) / 2, static_cast<long>(std::floor(max_lag / dt)));
  if (max_k < 0) return nan_value;
  // rho(k) = sum_i d[i + k] r[i] / sqrt(sum d[i + k]^2 sum r[i]^2) over the overlap of the two.
  const auto rho = [&](long k) {
    double sdr = 0, sdd = 0, srr = 0;
    const long n_l = static_cast<long>(n);
    for (long i = std::max(0L, -k); i < std::min(n_l, n_l - k); ++i) {
      const double a = du[static_cast<std::size_t>(i + k)], b = ru[static_cast<std::size_t>(i)];
      sdr += a * b;
      sdd += a * a;
      srr += b * b;
    }
    return sdd > 0 && srr > 0 ? sdr / std::sqrt(sdd * srr) : nan_value;
  };
  std::vector<double> c(static_cast<std::size_t>(2 * max_k + 1));
  for (long k = -max_k; k <= max_k; ++k) c[static_cast<std::size_t>(k + max_k)] = rho(k);
  long best = 0;
  bool any = false;
  for (long k = -max_k; k <= max_k; ++k) {
    const double ck = c[static_cast<std::size_t>(k + max_k)];
    if (std::isfinite(ck) && (!any || ck > c[static_cast<std::size_t>(best + max_k)])) {
      best = k;
      any = true;
    }
  }
  if (!any) return nan_value;
  const double cb = c[static_cast<std::size_t>(best + max_k)];
  double delta = 0;
  if (best > -max_k && best < max_k) {
    const double cm = c[static_cast<std::size_t>(best - 1 + max_k)], cp = c[static_cast<std::size_t>(best + 1 + max_k)];
    const double den = cm - 2 * cb + cp;
    if (den < 0) delta = std::clamp(0.5 * (cm - cp) / den, -0.5, 0.5);
  }
  return (static_cast<double>(best) + delta) * dt;
}

double period_zero_crossings(const std::vector<double>& t, const std::vector<double>& v) {
  check_same_size(t.size(), v.size(), "period_zero_crossings");
  if (t.size() < 3) return nan_value;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double first = nan_value, last = nan_value;
  int n_up = 0;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double a = v[i - 1] - mean, b = v[i] - mean;
    if (a < 0 && b >= 0) {
      const double tc = t[i - 1] + (-a) * (t[i] - t[i - 1]) / (b - a);
      if (n_up == 0) first = tc;
      last = tc;
      ++n_up;
    }
  }
  return n_up >= 2 ? (last - first) / (n_up - 1) : nan_value;  // (C7)
}

double dominant_frequency_fft(const std::vector<double>& t, const std::vector<double>& v) {
  gsl_init();
  check_same_size(t.size(), v.size(), "dominant_frequency_fft");
  const std::size_t n = t.size();
  constexpr std::size_t min_samples = 8;
  if (n < min_samples) return nan_value;
  double dt = 0;
  std::vector<double> x = uniform_samples(t, v, dt);
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i)  // Hann window against leakage from the finite record
    x[i] = (x[i] - mean) * 0.5 * (1 - std::cos(two_pi * static_cast<double>(i) / static_cast<double>(n - 1)));
  if (max_abs(x) == 0) return nan_value;
  const std::vector<double> power = fft_power(std::move(x));
  const std::size_t n_bins = power.size();
  std::vector<double> mag(n_bins, 0);
  for (std::size_t k = 1; k < n_bins; ++k) mag[k] = std::sqrt(power[k]);
  std::size_t k = 1;
  for (std::size_t i = 2; i < n_bins; ++i)
    if (mag[i] > mag[k]) k = i;
  double delta = 0;
  if (k >= 1 && k + 1 < n_bins && mag[k - 1] > 0 && mag[k + 1] > 0) {
    const double a = std::log(mag[k - 1]), b = std::log(mag[k]), c = std::log(mag[k + 1]);
    const double den = a - 2 * b + c;
    if (den < 0) delta = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  const double T = dt * static_cast<double>(n);  // the DFT's period
  return (static_cast<double>(k) + delta) / T;   // (C7)
}

double field_error(const Eigen::Matrix3Xd& u_dem, const Eigen::Matrix3Xd& u_ref) {
  if (u_dem.cols() != u_ref.cols())
    throw std::invalid_argument("field_error: " + std::to_string(u_dem.cols()) + " DEM nodes against " +
                                std::to_string(u_ref.cols()) + " reference nodes");
  const double den = u_ref.squaredNorm();
  return den > 0 ? std::sqrt((u_dem - u_ref).squaredNorm() / den) : nan_value;  // (C8)
}

double numerical_frequency(TimeIntegrator integrator, double omega, double h) {
  if (!(h > 0)) return omega;
  const double x = 0.5 * omega * h;
  switch (integrator) {
    case TimeIntegrator::central_difference:  // cos(Omega h) = 1 - (omega h)^2 / 2 (C10)
      return x < 1 ? 2 * std::asin(x) / h : std::numeric_limits<double>::infinity();
    case TimeIntegrator::newmark_average_acceleration:  // cos(Omega h) = (1 - x^2) / (1 + x^2) (C10)
      return 2 * std::atan(x) / h;
  }
  return nan_value;
}

double predicted_harmonic_c3(TimeIntegrator integrator, double frequency_hz, double h, double duration) {
  const double omega = two_pi * frequency_hz;
  const double Omega = numerical_frequency(integrator, omega, h);
  if (!std::isfinite(Omega)) return std::sqrt(2.0);  // unstable: no correlation left
  const double phi = std::abs(Omega - omega) * duration;
  // 2 - 2 sin(phi)/phi loses its digits to cancellation for small phi: the series phi^2/3 - phi^4/60 there.
  constexpr double series_below = 1e-3;
  const double c2 = phi < series_below ? phi * phi / 3 - std::pow(phi, 4) / 60 : 2 - 2 * std::sin(phi) / phi;
  return std::sqrt(std::max(0.0, c2));  // (C10)
}

double predicted_spectral_c3(TimeIntegrator integrator, const std::vector<double>& t, const std::vector<double>& r,
                             double h) {
  check_same_size(t.size(), r.size(), "predicted_spectral_c3");
  const std::size_t n = t.size();
  constexpr std::size_t min_samples = 8;
  if (n < min_samples) return nan_value;
  double dt = 0;
  std::vector<double> x = uniform_samples(t, r, dt);
  // Leakage of an unwindowed record (its periodic extension jumps from the last value to the first) spreads
  // a 1/f^2 power tail into the high bins, whose phase error saturates: it would dominate the prediction.
  // Taking out the line through the end values and a Hann window leave the resolved harmonics.
  const double first = x.front(), last = x.back(), scale = max_abs(x);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(n - 1);
    x[i] = (x[i] - first - (last - first) * s) * 0.5 * (1 - std::cos(two_pi * s));
  }
  constexpr double round_off = 1e-12;  // what is left of a linear r after taking out its line
  if (!(max_abs(x) > round_off * scale)) return nan_value;
  const std::vector<double> power = fft_power(std::move(x));
  const double D = t.back() - t.front();
  double num_sq = 0, den_sq = 0;
  for (std::size_t k = 1; k < power.size(); ++k) {
    const double f = static_cast<double>(k) / (dt * static_cast<double>(n));
    const double c = predicted_harmonic_c3(integrator, f, h, D);
    num_sq += power[k] * c * c;
    den_sq += power[k];
  }
  return den_sq > 0 ? std::sqrt(num_sq / den_sq) : nan_value;  // (C10)
}

OrderFit fit_order(const std::vector<double>& h, const std::vector<double>& e) {
  gsl_init();
  check_same_size(h.size(), e.size(), "fit_order");
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] > 0 && e[i] > 0 && std::isfinite(h[i]) && std::isfinite(e[i])) {
      lx.push_back(std::log(h[i]));
      ly.push_back(std::log(e[i]));
    }
  OrderFit fit;
  fit.n = lx.size();
  if (fit.n < 2) {
    fit.p = fit.C = fit.r2 = nan_value;
    return fit;
  }
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, sumsq = 0;
  check_gsl(gsl_fit_linear(lx.data(), 1, ly.data(), 1, lx.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq),
            "gsl_fit_linear");
  fit.p = c1;  // (C9)
  fit.C = std::exp(c0);
  const double mean = std::accumulate(ly.begin(), ly.end(), 0.0) / static_cast<double>(ly.size());
  double sst = 0;
  for (double y : ly) sst += (y - mean) * (y - mean);
  fit.r2 = sst > 0 ? 1 - sumsq / sst : 1.0;
  return fit;
}

Gci grid_convergence_index(double h1, double h2, double h3, double phi1, double phi2, double phi3,
                           double safety_factor) {
  if (!(h1 > 0 && h1 < h2 && h2 < h3))
    throw std::invalid_argument("grid_convergence_index: need 0 < h1 < h2 < h3 (fine to coarse), got " +
                                std::to_string(h1) + ", " + std::to_string(h2) + ", " + std::to_string(h3));
  Gci g;
  g.r21 = h2 / h1;
  g.r32 = h3 / h2;
  const double e21 = phi2 - phi1, e32 = phi3 - phi2;
  if (e21 == 0 || e32 == 0) {
    g.p = g.phi_ext = g.e_ext21 = g.gci_fine21 = nan_value;
    g.e_a21 = phi1 != 0 ? std::abs(e21 / phi1) : nan_value;
    return g;
  }
  const double s = (e32 / e21) >= 0 ? 1.0 : -1.0;
  g.oscillatory = s < 0;
  // Celik et al. eq. (5): p = |ln|e32/e21| + q(p)| / ln r21, q(p) = ln((r21^p - s) / (r32^p - s)).
  constexpr int max_iterations = 500;
  constexpr double p_tolerance = 1e-12;
  double p = std::abs(std::log(std::abs(e32 / e21))) / std::log(g.r21);
  for (int it = 0; it < max_iterations; ++it) {
    const double q = std::log((std::pow(g.r21, p) - s) / (std::pow(g.r32, p) - s));
    const double next = std::abs(std::log(std::abs(e32 / e21)) + q) / std::log(g.r21);
    if (!std::isfinite(next)) break;
    const bool done = std::abs(next - p) < p_tolerance * std::max(1.0, std::abs(p));
    p = next;
    if (done) {
      g.converged = true;
      break;
    }
  }
  g.p = p;
  const double rp = std::pow(g.r21, p);
  g.phi_ext = (rp * phi1 - phi2) / (rp - 1);                                   // eq. (6a)
  g.e_a21 = std::abs((phi1 - phi2) / phi1);                                    // eq. (7a)
  g.e_ext21 = std::abs((g.phi_ext - phi1) / g.phi_ext);                        // eq. (7b)
  g.gci_fine21 = safety_factor * g.e_a21 / (rp - 1);                           // eq. (7c), (C9)
  return g;
}

}  // namespace memdem::compare
