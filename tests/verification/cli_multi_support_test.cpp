/// Multi-component and multi-support ground motion in both solvers (doc/theory.md D23 / F15), against closed
/// forms and exact equivalences:
/// - a fixed-fixed beam whose end B is moved slowly by a differential settlement d(t) (quasi-static: its first
///   period is 1/150 of the motion's): the midspan follows d/2 exactly (antisymmetry) and the end reactions
///   the Timoshenko stiffness V = 12 EI d / (L^3 (1 + Phi)), M = 6 EI d / (L^2 (1 + Phi)) (d = 1 mm: the chord
///   stretching's tension N d / L adds 1.1e-5 to V; at 10 mm it added 1.3e-3);
/// - superposition: a 3D frame under an x and a y component at a small amplitude responds as the sum of its
///   responses to each alone;
/// - the total formulation with every support moved alike equals the relative formulation (uniform
///   excitation) plus the ground displacement, with mass-proportional damping (the dashpot relative to the
///   quasi-static velocity, D23 / F15: on the total velocity it would damp the rigid motion);
/// - a time shift delays the response.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "dem/dem.h"
#include "fem_ref/fem.h"
#include "model/reader.h"
#include "verification/dem_verif_models.h"

namespace {

namespace fs = std::filesystem;
namespace dem_verif = memdem::dem_verif;
using nlohmann::json;

fs::path scratch(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("memdem_multi_support_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs the solver ("dem" or "fem") on doc (records relative to dir) and returns its history.
dem_verif::History run(const json& doc, const fs::path& dir, const std::string& solver, const std::string& tag) {
  const memdem::model::Model m = memdem::model::model_from_json(doc, tag + ".json", dir);
  const fs::path out = dir / tag;
  if (solver == "dem") {
    memdem::dem::RunOptions o;
    o.out_dir = out;
    o.threads = 1;
    memdem::dem::run(m, o);
  } else {
    memdem::fem_ref::RunOptions o;
    o.out_dir = out;
    memdem::fem_ref::run(m, o);
  }
  return dem_verif::read_history(out / solver / "history.csv");
}

dem_verif::History reactions(const fs::path& dir, const std::string& solver, const std::string& tag) {
  return dem_verif::read_history(dir / tag / solver / "reactions_history.csv");
}

double peak(const std::vector<double>& x) {
  double p = 0;
  for (double v : x) p = std::max(p, std::abs(v));
  return p;
}

// ---- the settlement of a fixed-fixed beam ----

constexpr double kL = 4.0, kE = 2.1e11, kG = 8.1e10, kD = 0.2, kT = 0.01, kSettle = 0.001, kPulse = 2.0;

/// One full sine cycle of acceleration over kPulse: the ground steps by kSettle and ends at rest.
void write_settlement_record(const fs::path& f) {
  std::ofstream o(f);
  o.precision(17);
  const double A = kSettle * 2 * M_PI / (kPulse * kPulse);
  for (int k = 0; k <= 400; ++k) {
    const double t = k * kPulse / 400;
    o << t << " " << A * std::sin(2 * M_PI * t / kPulse) << "\n";
  }
  for (int k = 401; k <= 600; ++k) o << k * kPulse / 400 << " 0\n";  // then at rest, evenly sampled
}

json settlement_doc() {
  return json::parse(R"js({
    "schema": "memdem-model/1", "name": "fixed_beam_settlement",
    "materials": [{"id": "s", "E": 2.1e11, "G": 8.1e10, "density": 7850}],
    "sections": [{"id": "t", "shape": "tube", "d": 0.2, "t": 0.01}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]}, {"id": "M", "xyz": [2, 0, 0]}, {"id": "B", "xyz": [4, 0, 0]}],
    "members": [{"id": "m1", "nodes": ["A", "M"], "material": "s", "section": "t", "orientation": [0, 0, 1]},
                {"id": "m2", "nodes": ["M", "B"], "material": "s", "section": "t", "orientation": [0, 0, 1]}],
    "supports": [{"node": "A", "dofs": "fixed"}, {"node": "B", "dofs": "fixed"}],
    "ground_motion": [{"file": "settle.txt", "format": "time_value", "units": "m/s2", "direction": [0, 0, 1],
                       "supports": ["B"]}],
    "damping": {"type": "rayleigh", "xi": 0.05, "omega0": 200.0},
    "analysis": {"type": "dynamic", "duration": 2.5, "dt": "auto", "output_interval": 0.01},
    "discretization": {"dem": {"particles_per_member": 6}, "fem": {"elements_per_member": 5}},
    "stations": [{"name": "mid", "node": "M"}, {"name": "B", "node": "B"}]
  })js");
}

// ---- a 3D one-storey frame ----

json frame_doc(const json& ground_motion) {
  json doc = json::parse(R"js({
    "schema": "memdem-model/1", "name": "frame",
    "materials": [{"id": "s", "E": 2.1e11, "G": 8.1e10, "density": 7850}],
    "sections": [{"id": "col", "shape": "tube", "d": 0.2, "t": 0.01}, {"id": "beam", "shape": "tube", "d": 0.25, "t": 0.01}],
    "nodes": [{"id": "b0", "xyz": [0, 0, 0]}, {"id": "b1", "xyz": [4, 0, 0]}, {"id": "b2", "xyz": [4, 3, 0]},
              {"id": "b3", "xyz": [0, 3, 0]}, {"id": "t0", "xyz": [0, 0, 3]}, {"id": "t1", "xyz": [4, 0, 3]},
              {"id": "t2", "xyz": [4, 3, 3]}, {"id": "t3", "xyz": [0, 3, 3]}],
    "members": [{"id": "c0", "nodes": ["b0", "t0"], "material": "s", "section": "col", "orientation": [1, 0, 0]},
                {"id": "c1", "nodes": ["b1", "t1"], "material": "s", "section": "col", "orientation": [1, 0, 0]},
                {"id": "c2", "nodes": ["b2", "t2"], "material": "s", "section": "col", "orientation": [1, 0, 0]},
                {"id": "c3", "nodes": ["b3", "t3"], "material": "s", "section": "col", "orientation": [1, 0, 0]},
                {"id": "g0", "nodes": ["t0", "t1"], "material": "s", "section": "beam", "orientation": [0, 0, 1]},
                {"id": "g1", "nodes": ["t1", "t2"], "material": "s", "section": "beam", "orientation": [0, 0, 1]},
                {"id": "g2", "nodes": ["t2", "t3"], "material": "s", "section": "beam", "orientation": [0, 0, 1]},
                {"id": "g3", "nodes": ["t3", "t0"], "material": "s", "section": "beam", "orientation": [0, 0, 1]}],
    "supports": [{"node": "b0", "dofs": "fixed"}, {"node": "b1", "dofs": "fixed"}, {"node": "b2", "dofs": "fixed"},
                 {"node": "b3", "dofs": "fixed"}],
    "masses": [{"node": "t0", "mass": 2000}, {"node": "t1", "mass": 2000}, {"node": "t2", "mass": 2000},
               {"node": "t3", "mass": 2000}],
    "damping": {"type": "rayleigh", "xi": 0.05, "omega0": 20.0},
    "analysis": {"type": "dynamic", "duration": 3.0, "dt": "auto", "output_interval": 0.01},
    "discretization": {"dem": {"particles_per_member": 4}, "fem": {"elements_per_member": 3}},
    "stations": [{"name": "top", "node": "t2"}, {"name": "base", "node": "b0"}]
  })js");
  doc["ground_motion"] = ground_motion;
  return doc;
}

/// El Centro N-S at 1 % (0.003 g peak, a linear response) along x.
json elcentro_x() {
  return {{"file", std::string(MEMDEM_SHARED_DIR) + "/data/ground_motions/elcentro_1940_NS_peknold.dat"},
          {"format", "values"}, {"dt", 0.02}, {"units", "g"}, {"scale", 0.01}, {"direction", {1, 0, 0}}};
}

/// A 1.7 Hz sine ramped in over 1 s, 0.05 m/s^2, along y.
json harmonic_y(const fs::path& dir) {
  std::ofstream o(dir / "harm.txt");
  o.precision(17);
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    o << t << " " << std::sin(2 * M_PI * 1.7 * t) * std::min(1.0, t) << "\n";
  }
  return {{"file", "harm.txt"}, {"format", "time_value"}, {"units", "m/s2"}, {"scale", 0.05}, {"direction", {0, 1, 0}}};
}

/// max_t |a - b| over the common rows.
double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

class MultiSupport : public ::testing::TestWithParam<const char*> {};

}  // namespace

TEST_P(MultiSupport, DifferentialSettlementOfAFixedBeamIsQuasiStatic) {
  const std::string solver = GetParam();
  const fs::path dir = scratch("settle_" + solver);
  write_settlement_record(dir / "settle.txt");
  const dem_verif::History h = run(settlement_doc(), dir, solver, "settle");
  const dem_verif::History r = reactions(dir, solver, "settle");
  const auto& w = h.col("mid.uz_m");
  const auto& d = h.col("B.uz_m");
  // the support follows the integrated record (a sine cycle: a step of kSettle to the record's interpolation)
  EXPECT_NEAR(d.back(), kSettle, 1e-4 * kSettle);
  double e = 0;
  for (std::size_t i = 0; i < w.size(); ++i) e = std::max(e, std::abs(w[i] - 0.5 * d[i]));
  EXPECT_LT(e, 1e-4 * kSettle) << solver;
  // Timoshenko fixed-fixed beam under an end displacement d (the section's shear factor alpha)
  const memdem::model::Model m = memdem::model::model_from_json(settlement_doc(), "s.json", dir);
  const auto& sec = m.sections[0];
  const double EI = kE * sec.Iy, phi = 12 * EI * sec.alpha_z() / (kG * sec.A * kL * kL);
  const double V = 12 * EI * d.back() / (kL * kL * kL * (1 + phi)), M = 6 * EI * d.back() / (kL * kL * (1 + phi));
  const double Va = -r.col("A.uz_N").back(), Ma = r.col("A.ry_Nm").back();
  EXPECT_NEAR(Va, V, 1e-4 * V) << solver;
  EXPECT_NEAR(Ma, M, 1e-4 * M) << solver;
  std::printf("%s: settlement %.6g m: max |w_mid - d/2| / d = %.2e; reaction %.6g N (closed form %.6g, %.1e), "
              "moment %.6g N m (%.6g, %.1e)\n",
              solver.c_str(), d.back(), e / kSettle, Va, V, Va / V - 1, Ma, M, Ma / M - 1);
  fs::remove_all(dir);
}

TEST_P(MultiSupport, TwoOrthogonalComponentsSuperpose) {
  const std::string solver = GetParam();
  const fs::path dir = scratch("super_" + solver);
  const json ex = elcentro_x(), ey = harmonic_y(dir);
  const auto hx = run(frame_doc({ex}), dir, solver, "x");
  const auto hy = run(frame_doc({ey}), dir, solver, "y");
  const auto hxy = run(frame_doc({ex, ey}), dir, solver, "xy");
  // the DEM steps at one dt in all three runs; the FEM's error-controlled steps differ between them (F6)
  const double tol = solver == std::string("dem") ? 1e-4 : 1e-3;
  for (const char* c : {"top.ux_m", "top.uy_m"}) {
    std::vector<double> sum = hx.col(c);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += hy.col(c)[i];
    const double p = peak(hxy.col(c)), e = max_difference(hxy.col(c), sum);
    EXPECT_GT(p, 1e-5) << c;
    EXPECT_LT(e, tol * p) << solver << " " << c;
    std::printf("%s: superposition of x and y, %s: peak %.4e m, max |u_xy - u_x - u_y| / peak = %.2e\n",
                solver.c_str(), c, p, e / p);
  }
  fs::remove_all(dir);
}

TEST_P(MultiSupport, EverySupportMovedAlikeEqualsTheUniformExcitation) {
  const std::string solver = GetParam();
  const fs::path dir = scratch("alike_" + solver);
  json ex = elcentro_x(), ey = harmonic_y(dir);
  const auto rel = run(frame_doc({ex, ey}), dir, solver, "uniform");
  const json all = {"b0", "b1", "b2", "b3"};
  ex["supports"] = all;
  ey["supports"] = all;
  const auto tot = run(frame_doc({ex, ey}), dir, solver, "total");
  const double tol = solver == std::string("dem") ? 1e-5 : 2e-4;
  for (const char* c : {"ux_m", "uy_m"}) {
    const auto& a = rel.col(std::string("top.") + c);
    const auto& b = tot.col(std::string("top.") + c);
    const auto& g = tot.col(std::string("base.") + c);
    EXPECT_EQ(peak(rel.col(std::string("base.") + c)), 0.0);  // relative: the support does not move
    EXPECT_GT(peak(g), 10 * peak(a));                           // total: the ground moves far more than the drift
    double e = 0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) e = std::max(e, std::abs(b[i] - g[i] - a[i]));
    EXPECT_LT(e, tol * peak(a)) << solver << " " << c;
    std::printf("%s: every support moved alike (total) minus the ground vs uniform (relative), %s: peak %.4e m, "
                "max difference / peak = %.2e (peak ground displacement %.3e m)\n",
                solver.c_str(), c, peak(a), e / peak(a), peak(g));
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, MultiSupport, ::testing::Values("dem", "fem"));

TEST(MultiSupportDem, ATimeShiftDelaysTheResponse) {
  const fs::path dir = scratch("shift");
  json ey = harmonic_y(dir);
  const auto h0 = run(frame_doc({ey}), dir, "dem", "unshifted");
  ey["time_shift"] = 0.5;
  const auto h1 = run(frame_doc({ey}), dir, "dem", "shifted");
  const auto& t = h1.col("time_s");
  const auto& u0 = h0.col("top.uy_m");
  const auto& u1 = h1.col("top.uy_m");
  double before = 0, e = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 0.5 - 1e-9) {
      before = std::max(before, std::abs(u1[i]));
      continue;
    }
    const double ts = t[i] - 0.5;  // compare with the unshifted run at ts (linear between its rows)
    const auto& t0 = h0.col("time_s");
    const auto k = static_cast<std::size_t>(std::upper_bound(t0.begin(), t0.end(), ts) - t0.begin());
    if (k == 0 || k >= t0.size()) continue;
    const double s = (ts - t0[k - 1]) / (t0[k] - t0[k - 1]);
    e = std::max(e, std::abs(u1[i] - ((1 - s) * u0[k - 1] + s * u0[k])));
  }
  EXPECT_EQ(before, 0.0);
  EXPECT_LT(e, 1e-2 * peak(u0));
  std::printf("dem: time shift 0.5 s: response before it %.1e m; max difference to the unshifted run delayed / peak "
              "%.2e\n", before, e / peak(u0));
  fs::remove_all(dir);
}

TEST(MultiSupportDemVsFem, WavePassageAcrossTheFrameAgrees) {
  // El Centro along x reaches the supports at x = 0 (b0, b3) first and those at x = 4 m (b1, b2) 0.05 s later
  // (an apparent wave speed of 80 m/s): the differential motion strains the columns and the girders x-wise;
  // 5 % Rayleigh damping with its mass part relative to the quasi-static motion. uz is second order (1e-3 of
  // ux), hence its looser bound.
  const fs::path dir = scratch("wave");
  json a = elcentro_x(), b = elcentro_x();
  a["scale"] = b["scale"] = 0.1;
  a["supports"] = {"b0", "b3"};
  b["supports"] = {"b1", "b2"};
  b["time_shift"] = 0.05;
  const json doc = frame_doc({a, b});
  const auto hd = run(doc, dir, "dem", "wave");
  const auto hf = run(doc, dir, "fem", "wave");
  for (const char* c : {"ux_m", "uz_m"}) {
    // the top's motion relative to the first support group's ground (b0)
    std::vector<double> d = hd.col(std::string("top.") + c), f = hf.col(std::string("top.") + c);
    for (std::size_t i = 0; i < d.size(); ++i) d[i] -= hd.col(std::string("base.") + c)[i];
    for (std::size_t i = 0; i < f.size(); ++i) f[i] -= hf.col(std::string("base.") + c)[i];
    const double p = peak(f), e = max_difference(d, f);
    EXPECT_GT(p, 0.0) << c;
    EXPECT_LT(e, (c == std::string("ux_m") ? 1e-3 : 2e-2) * p) << c;
    std::printf("wave passage, top %s relative to b0: FEM peak %.4e m, max |DEM - FEM| / peak = %.2e\n", c, p, e / p);
  }
  fs::remove_all(dir);
}
