// CalculiX through ccx_ref against closed forms (doc/verification.md "Issue 15"): a cantilever's tip deflection
// (Timoshenko, CalculiX's own shear factor of a rectangle, nu = 0 so that the expanded brick's clamped end does
// not restrain a Poisson contraction) and its first two bending frequencies (Euler-Bernoulli, slender).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "ccx_ref/ccx.h"
#include "model/reader.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kE = 2.0e11, kL = 1.0, kB = 0.02, kH = 0.04, kP = 100.0, kRho = 7850;

json cantilever(const json& analysis, int elements) {
  json d = json::parse(R"js({"schema": "memdem-model/1", "name": "cantilever",
    "materials": [{"id": "s", "E": 2.0e11, "G": 1.0e11, "density": 7850}],
    "sections": [{"id": "r", "shape": "rectangle", "b": 0.02, "h": 0.04}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]}, {"id": "B", "xyz": [1, 0, 0]}],
    "members": [{"id": "m", "nodes": ["A", "B"], "material": "s", "section": "r", "orientation": [0, 1, 0]}],
    "supports": [{"node": "A", "dofs": "fixed"}],
    "loads": [{"node": "B", "force": [0, 0, -100]}],
    "stations": [{"name": "tip", "node": "B"}]})js");
  d["analysis"] = analysis;
  d["discretization"] = {{"dem", {{"particles_per_member", 3}}}, {"fem", {{"elements_per_member", elements}}}};
  return d;
}

fs::path scratch(const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("memdem_ccx_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST(CcxClosedForm, CantileverTipDeflectionIsTimoshenkos) {
  // the load along z bends about local y... the orientation (0, 1, 0) puts b along y and h along z: I = b h^3 / 12
  const double I = kB * kH * kH * kH / 12, A = kB * kH, G = kE / 2;
  const double w = kP * kL * kL * kL / (3 * kE * I) + kP * kL / (5.0 / 6.0 * G * A);
  for (int n : {4, 8}) {
    const fs::path dir = scratch("cant" + std::to_string(n));
    // a small load (w / L = 1.5e-3): NLGEOM's geometric stiffening is 1e-6 here
    const auto m = memdem::model::model_from_json(cantilever({{"type", "static"}, {"load_factors", {1.0}}}, n), "c.json", ".");
    const json s = memdem::ccx_ref::run(m, {dir});
    const double uz = s.at("static").at("levels").at(0).at("stations").at("tip").at("displacement").at(2).get<double>();
    EXPECT_NEAR(-uz, w, 5e-4 * w) << n << " elements";
    std::printf("ccx cantilever, %d B32R: tip w %.7e m, Timoshenko %.7e m, relative error %.2e\n", n, -uz, w,
                -uz / w - 1);
    fs::remove_all(dir);
  }
}

TEST(CcxClosedForm, CantileverFrequenciesAreEulerBernoullis) {
  // slender (L / h = 25): f_k = (beta_k L)^2 / (2 pi L^2) sqrt(EI / (rho A)); shear and rotary inertia lower
  // them by ~ (h / L)^2 terms: 1e-3 at mode 1, 6e-3 at mode 2
  const double A = kB * kH;
  const double beta[2] = {1.8751040687, 4.6940911330};
  const fs::path dir = scratch("modal");
  const auto m = memdem::model::model_from_json(cantilever({{"type", "modal"}, {"n_modes", 4}}, 16), "c.json", ".");
  const json s = memdem::ccx_ref::run(m, {dir});
  const auto& f = s.at("modal").at("frequencies_hz");
  ASSERT_GE(f.size(), 4u);
  // bending about z (I = h b^3 / 12, the softer) gives modes 1 and 3, about y modes 2 and 4
  const double Iz = kH * kB * kB * kB / 12, Iy = kB * kH * kH * kH / 12;
  const double f1 = beta[0] * beta[0] / (2 * M_PI * kL * kL) * std::sqrt(kE * Iz / (kRho * A));
  const double f2 = beta[0] * beta[0] / (2 * M_PI * kL * kL) * std::sqrt(kE * Iy / (kRho * A));
  const double f3 = beta[1] * beta[1] / (2 * M_PI * kL * kL) * std::sqrt(kE * Iz / (kRho * A));
  EXPECT_NEAR(f[0].get<double>(), f1, 2e-3 * f1);
  EXPECT_NEAR(f[1].get<double>(), f2, 3e-3 * f2);
  EXPECT_NEAR(f[2].get<double>(), f3, 4e-3 * f3);
  std::printf("ccx cantilever modes (16 B32R): %.6g / %.6g / %.6g Hz; Euler-Bernoulli %.6g / %.6g / %.6g Hz\n",
              f[0].get<double>(), f[1].get<double>(), f[2].get<double>(), f1, f2, f3);
  fs::remove_all(dir);
}
