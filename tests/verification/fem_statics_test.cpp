/// Verification of the FEM statics (F3) against published values and closed forms (benchmarks.md 1, 2).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "fem_ref/fem.h"
#include "verification/fem_models.h"

using Eigen::Vector3d;

namespace {

Vector3d tip_position(const nlohmann::json& summary, std::size_t level) {
  const auto& p = summary["static"]["levels"][level]["stations"]["tip"]["position"];
  return Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
}

nlohmann::json run(const nlohmann::json& doc) {
  const memdem::model::Model m = fem_test::build(doc);
  return memdem::fem_ref::run(m, {});
}

// benchmarks.md section 1: "about 0.5 % with 8-16 elements"; the brief asks for 0.3 % (of the tip
// position's distance from the clamp) against both the continuum solution and Simo & Vu-Quoc.
constexpr double kBendRelTol = 3e-3;
// Tip positions agree whatever the number of load steps to a multiple of the Newton tolerance (1e-11
// relative residual) times the structure's flexibility: 1e-7 of the length is far above that and far below
// the 8.1e-3 L error of a wrong moment parametrisation (benchmarks.md section 2).
constexpr double kStepIndependenceTol = 1e-7;

}  // namespace

TEST(FemStatics, Bend45MatchesContinuumAndSimoVuQuocAndConverges) {
  const Vector3d cont[3] = {{22.245, 58.779, 40.192}, {18.508, 52.239, 48.503}, {15.685, 47.150, 53.475}};
  const Vector3d svq300(22.33, 58.84, 40.08), svq600(15.79, 47.23, 53.37);
  double err_prev = INFINITY;
  for (int n : {8, 16}) {
    const nlohmann::json s = run(fem_test::bend45(n, {300, 450, 600}, 3));
    ASSERT_EQ(s["status"], "ok");
    double err_max = 0;
    for (int l = 0; l < 3; ++l) {
      const Vector3d x = tip_position(s, l);
      const double err = (x - cont[l]).norm() / cont[l].norm();
      EXPECT_LT(err, kBendRelTol) << n << " elements, level " << l << ": " << x.transpose();
      err_max = std::max(err_max, err);
    }
    EXPECT_LT((tip_position(s, 0) - svq300).norm() / svq300.norm(), kBendRelTol);
    EXPECT_LT((tip_position(s, 2) - svq600).norm() / svq600.norm(), kBendRelTol);
    EXPECT_LT(err_max, err_prev) << "no convergence towards the continuum with " << n << " elements";
    err_prev = err_max;
    std::printf("bend45 %2d elements: tip at P=600 (%.4f, %.4f, %.4f), Newton iterations %d\n", n,
                tip_position(s, 2).x(), tip_position(s, 2).y(), tip_position(s, 2).z(),
                s["newton"]["iterations_total"].get<int>());
  }
}

namespace {
/// Exact tip of the discrete roll-up: a polygon of n chords h = L/n turning by alpha = 2 pi k/n at each
/// vertex, the first chord at alpha/2 from the clamp axis (a pure moment leaves no axial force).
Vector3d polygon_tip(double L, int n, double k) {
  const double h = L / n, alpha = 2 * M_PI * k / n;
  Vector3d x = Vector3d::Zero();
  for (int j = 0; j < n; ++j) x += h * Vector3d(std::cos((j + 0.5) * alpha), std::sin((j + 0.5) * alpha), 0);
  return x;
}
}  // namespace

TEST(FemStatics, RollUpToACircleAndTwoTurnsIndependentOfLoadSteps) {
  const double L = 10;
  for (const double k : {0.5, 1.0, 2.0}) {
    for (const int n : {10, 20}) {
      Vector3d tips[2];
      int i = 0;
      for (const int steps : {2, 8}) {
        const nlohmann::json s = run(fem_test::rollup(n, k, steps));
        ASSERT_EQ(s["status"], "ok") << "k " << k << " n " << n << " steps " << steps;
        tips[i++] = tip_position(s, 0);
      }
      // discrete exact answer, and the continuum (x, y) = L (sin t / t, (1 - cos t) / t), t = 2 pi k
      const Vector3d poly = polygon_tip(L, n, k);
      const double t = 2 * M_PI * k;
      const Vector3d cont(L * std::sin(t) / t, L * (1 - std::cos(t)) / t, 0);
      const double chord_error = (poly - cont).norm() + 1e-12;
      EXPECT_LT((tips[0] - tips[1]).norm(), kStepIndependenceTol * L) << "k " << k << " n " << n;
      EXPECT_LT((tips[1] - poly).norm(), kStepIndependenceTol * L) << "k " << k << " n " << n;
      EXPECT_LE((tips[1] - cont).norm(), 1.01 * chord_error + kStepIndependenceTol * L);
    }
  }
}

namespace {
/// A shallow two-bar arch (von Mises truss) of one beam element per bar, pinned supports at (+-a, 0), apex
/// at (0, h) held against sway (ux) and out-of-plane motion. EI/(EA h^2) = 1e-6 makes bending negligible,
/// and the local element's axial force N = EA (l - L0)/L0 is exactly the truss law, so
/// P(w) = 2 EA (L0 - l)/L0 (h - w)/l, l = sqrt(a^2 + (h - w)^2), with a limit point (snap-through).
nlohmann::json shallow_arch(double load_factor, double arc_length) {
  nlohmann::json doc = fem_test::shallow_arch_load_control(load_factor, 1, 30);
  doc["analysis"]["fem"] = {{"path_following", "arc_length"}, {"arc_length", arc_length},
                            {"newton_tolerance", 1e-10}};
  return doc;
}

double arch_load(double w) {
  const double a = 1, h = 0.1, L0 = std::hypot(a, h), l = std::hypot(a, h - w);
  return 2 * (L0 - l) / L0 * (h - w) / l;
}
// The limit load is a smooth maximum: sampling it with steps of 1/40 of the rise misses it by < 1e-3
// relative; bending adds ~ EI/(EA h^2) = 1e-6.
constexpr double kLimitLoadTol = 2e-3;
// On the far branch the bars are rotated ~0.3 rad against the apex (held at zero rotation by symmetry):
// bending adds ~ 3 EI 0.3 / (L^2 P) ~ 1e-5 of the load.
constexpr double kFarBranchTol = 1e-4;
}  // namespace

TEST(FemStatics, ArcLengthFollowsTheSnapThroughOfAShallowArch) {
  double p_max = 0, w_at_max = 0;
  for (double w = 0; w < 0.1; w += 1e-6)
    if (arch_load(w) > p_max) p_max = arch_load(w), w_at_max = w;
  const double target = 2.0 * p_max;  // on the far, stable branch beyond the inverted position
  const nlohmann::json s = run(shallow_arch(target, 0.1 / 40));
  ASSERT_EQ(s["status"], "ok");
  double lam_max = 0, lam_min = INFINITY;
  bool passed_inverted = false;
  for (const auto& p : s["static_path"]) {
    const double lam = p["load_factor"].get<double>();
    const double w = -p["stations"]["apex"]["displacement"][1].get<double>();
    if (w < 0.1) lam_max = std::max(lam_max, lam);  // the limit point of the first branch
    if (w > 0.1) lam_min = std::min(lam_min, lam), passed_inverted = true;
  }
  EXPECT_NEAR(lam_max / p_max, 1.0, kLimitLoadTol);
  EXPECT_TRUE(passed_inverted);
  EXPECT_LT(lam_min, -0.5 * p_max);  // went through the unstable branch with negative load factors
  const double w_end = -s["static"]["levels"][0]["stations"]["apex"]["displacement"][1].get<double>();
  EXPECT_NEAR(arch_load(w_end) / target, 1.0, kFarBranchTol) << "w_end " << w_end;
  EXPECT_GT(w_end, 0.2);
  std::printf("arch: limit load %.6g (closed form %.6g at w = %.4f), end w = %.5f, steps %d\n", lam_max, p_max,
              w_at_max, w_end, s["newton"]["steps"].get<int>());
}

TEST(FemStatics, KinsolGivesTheSameBendAsNewton) {
  nlohmann::json doc = fem_test::bend45(8, {300, 600}, 3);
  const nlohmann::json a = run(doc);
  doc["analysis"]["fem"]["nonlinear_solver"] = "kinsol";
  const nlohmann::json b = run(doc);
  ASSERT_EQ(b["status"], "ok");
  for (int l = 0; l < 2; ++l)
    EXPECT_LT((tip_position(a, l) - tip_position(b, l)).norm(), kStepIndependenceTol * 100)
        << tip_position(b, l).transpose();
  std::printf("kinsol: tip at P=600 (%.6f, %.6f, %.6f), Jacobian setups %d (Newton: %d iterations)\n",
              tip_position(b, 1).x(), tip_position(b, 1).y(), tip_position(b, 1).z(),
              b["newton"]["iterations_total"].get<int>(), a["newton"]["iterations_total"].get<int>());
}

TEST(FemStatics, ArcLengthConvergesOnAStiffAxialCantileverAsLoadControlDoes) {
  // Guards issue 13, 2.1: with EA / EI = 1e6 the corotational forces carry EA eps ~ 1e-10 of rounding, at
  // the default newton_tolerance 1e-9 relative to a 3 N load. arc_length() lacked load control's round-off
  // floor: on 475f249 the residual stalled, every step was halved 12 times and the run failed with an empty
  // message. Now both path followings reach the same tip.
  const nlohmann::json arc = run(fem_test::stiff_axial_cantilever("arc_length"));
  const nlohmann::json load = run(fem_test::stiff_axial_cantilever("load"));
  ASSERT_EQ(arc["status"], "ok") << arc["message"];
  ASSERT_EQ(load["status"], "ok") << load["message"];
  const Vector3d xa = tip_position(arc, 0), xl = tip_position(load, 0);
  // both solve the same equilibrium to the Newton tolerance (1e-9 relative), the tip moves ~0.4 m
  constexpr double kSameEquilibriumTol = 1e-7;
  EXPECT_LT((xa - xl).norm(), kSameEquilibriumTol) << xa.transpose() << " vs " << xl.transpose();
  EXPECT_LT(xl.z(), -0.5);  // a large deflection (the linear one would be 1 m)
  EXPECT_GT(arc["static_path"].size(), 3u);
  std::printf("stiff-axial cantilever: arc-length tip (%.9f, %.9f, %.9f) in %d steps, load control %.3e away\n",
              xa.x(), xa.y(), xa.z(), arc["newton"]["steps"].get<int>(), (xa - xl).norm());
}

TEST(FemStatics, LoadControlGrowsTheIncrementBackAfterACut) {
  // Guards issue 13, 2.3 (statics): rolling a cantilever up twice in one load step with 4 Newton iterations
  // allowed needs the increment cut to 1/512 at first. 475f249 kept the smallest increment for the rest of
  // the level (512 steps, 2084 iterations, measured); it now doubles back after easy steps.
  nlohmann::json doc = fem_test::rollup(20, 2.0, 1);
  doc["analysis"]["fem"]["max_iterations"] = 4;
  const nlohmann::json s = run(doc);
  ASSERT_EQ(s["status"], "ok") << s["message"];
  const int steps = s["newton"]["steps"].get<int>();
  EXPECT_GT(s["newton"]["cuts"].get<int>(), 0);  // the case does need cuts
  EXPECT_LT(steps, 512 / 2) << "steps " << steps;
  // two full turns: the tip is back at the clamp (20-sided polygon closes exactly)
  EXPECT_LT(tip_position(s, 0).norm(), kStepIndependenceTol * 10);
  std::printf("roll-up in one load step: %d steps, %d cuts, %d iterations\n", steps, s["newton"]["cuts"].get<int>(),
              s["newton"]["iterations_total"].get<int>());
}
