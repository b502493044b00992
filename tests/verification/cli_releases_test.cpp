/// DEM vs FEM on the same models with member end releases (D19, D20 against F10: closed-form condensation of
/// the bond law against numerical condensation of the FEM's local stiffness): station displacements of the
/// pin-jointed Pratt truss, the propped cantilever and the hinged two-span beam. Both reproduce the linear
/// element exactly at the nodes (Euler-Bernoulli, nodal loads), so they must agree to their geometric
/// nonlinearity (different corotational forms, O(rotation x strain)) and solver tolerances: 1e-4 relative.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "dem/dem.h"
#include "fem_ref/fem.h"
#include "verification/release_models.h"
#include "verification/run_solvers.h"

namespace {

using release_test::json;

constexpr double kDemFemTolerance = 1e-4;

std::filesystem::path scratch(const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() / ("memdem_release_cli_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

/// Largest station displacement difference DEM - FEM relative to the largest FEM station displacement.
double dem_fem_difference(const json& doc, const std::vector<std::string>& stations, const std::string& tag) {
  const auto m = release_test::build(doc);
  const auto dir = scratch(tag);
  const auto [sd, sf] = memdem::testing::run_dem_and_fem(m, dir);
  std::filesystem::remove_all(dir);
  double dmax = 0, scale = 0;
  for (const auto& st : stations) {
    dmax = std::max(dmax, (release_test::displacement(sd, st) - release_test::displacement(sf, st)).norm());
    scale = std::max(scale, release_test::displacement(sf, st).norm());
  }
  return dmax / scale;
}

}  // namespace

TEST(DemVsFemReleases, PrattTrussAgrees) {
  const release_test::Truss t;
  for (const auto& [np, ne] : {std::pair{2, 1}, std::pair{4, 3}}) {
    const double d = dem_fem_difference(t.doc(np, ne), t.ids, "truss");
    EXPECT_LT(d, kDemFemTolerance);
    std::printf("DEM vs FEM, Pratt truss (%d particles, %d elements per member): max station difference / max "
                "displacement %.3e\n", np, ne, d);
  }
}

TEST(DemVsFemReleases, ProppedCantileverAndHingedBeamAgree) {
  const double dp = dem_fem_difference(release_test::Propped().doc(5, 4), {"C", "B"}, "propped");
  const double dh = dem_fem_difference(release_test::Hinged().doc(5, 4), {"H", "Q"}, "hinged");
  EXPECT_LT(dp, kDemFemTolerance);
  EXPECT_LT(dh, kDemFemTolerance);
  std::printf("DEM vs FEM (5 particles, 4 elements per member): propped cantilever %.3e, hinged two-span beam "
              "%.3e\n", dp, dh);
}

#include <Eigen/Eigenvalues>

#include "dem/bond_law.h"
#include "dem/discretize.h"
#include "model/generators.h"

namespace {

/// The DEM's linearised frequencies [Hz] (its own mass data, D1-D3, and the condensed bond stiffness, D20, at
/// the reference state), with the supports and the free joint rotations (D20) removed; dense, small models.
std::vector<double> dem_frequencies(const memdem::model::Model& m, int n_modes) {
  const auto d = memdem::dem::discretize(m);
  const auto& P = d.particles;
  const int np = static_cast<int>(P.n_particles()), n = 6 * np;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n), M = Eigen::MatrixXd::Zero(n, n);
  const std::vector<Eigen::Quaterniond> q(np, Eigen::Quaterniond::Identity());
  for (std::size_t b = 0; b < d.bonds.n_bonds(); ++b) {
    const Eigen::Matrix<double, 12, 12> Kb = memdem::dem::corotated_bond_stiffness(d.bonds, q, b);
    const int e[2] = {d.bonds.ends(0, b), d.bonds.ends(1, b)};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) K.block<6, 6>(6 * e[i], 6 * e[j]) += Kb.block<6, 6>(6 * i, 6 * j);
  }
  for (int p = 0; p < np; ++p) {
    M.block<3, 3>(6 * p, 6 * p) = P.mass(p) * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d R = P.q0(p).toRotationMatrix();
    M.block<3, 3>(6 * p + 3, 6 * p + 3) = R * P.inertia(p).asDiagonal() * R.transpose();
  }
  // Free DOFs: not fixed, and not a free joint rotation (all three free at a truss joint).
  std::vector<int> keep;
  for (int p = 0; p < np; ++p)
    for (int c = 0; c < 6; ++c) {
      const bool free_rot = c >= 3 && d.free_rotations[p].size() == 3;
      if (!P.fixed[p][c] && !free_rot) keep.push_back(6 * p + c);
    }
  const int nf = static_cast<int>(keep.size());
  Eigen::MatrixXd Kf(nf, nf), Mf(nf, nf);
  for (int i = 0; i < nf; ++i)
    for (int j = 0; j < nf; ++j) Kf(i, j) = K(keep[i], keep[j]), Mf(i, j) = M(keep[i], keep[j]);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kf, Mf);
  std::vector<double> f;
  for (int k = 0; k < n_modes; ++k) f.push_back(std::sqrt(std::max(es.eigenvalues()(k), 0.0)) / (2 * M_PI));
  return f;
}

/// A pin-jointed Kiewitt dome (`memdem generate k6-dome --joints pinned`): 3 rings, span 30 m, rise 5 m.
memdem::model::Model truss_dome(int particles, int elements) {
  memdem::model::K6DomeOptions o;
  o.rings = 3;
  o.span = 30;
  o.rise = 5;
  o.joints = "pinned";
  json doc = memdem::model::generate_k6_dome(o);
  doc["analysis"] = {{"type", "modal"}, {"n_modes", 6}};
  doc["discretization"] = {{"beam_theory", "euler_bernoulli"}, {"dem", {{"particles_per_member", particles}}},
                           {"fem", {{"elements_per_member", elements}}}};
  doc.erase("damping");
  doc.erase("ground_motion");
  doc.erase("loads");
  return release_test::build(doc);
}

}  // namespace

TEST(DemVsFemReleases, TrussDomeFrequenciesAgree) {
  // Both discretisations are the same linear system at the reference state (D1-D2 = F4's lumped mass, the
  // Euler-Bernoulli bond = the element, D19/D20 and F10 the same condensation by different means): the
  // frequencies must agree to round-off of the eigensolvers (1e-7 relative).
  for (const auto& [np, ne] : {std::pair{2, 1}, std::pair{3, 2}}) {
    const auto m = truss_dome(np, ne);
    for (const auto& mem : m.members) ASSERT_TRUE(mem.has_releases());
    const std::vector<double> fd = dem_frequencies(m, 6);
    const json fm = memdem::fem_ref::modal(m, 6, {});
    const auto ff = fm.at("modal").at("frequencies_hz").get<std::vector<double>>();
    ASSERT_EQ(ff.size(), 6u);
    double worst = 0;
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(fd[k], ff[k], 1e-7 * ff[k]) << "mode " << k + 1;
      worst = std::max(worst, std::abs(fd[k] / ff[k] - 1));
    }
    std::printf("truss dome (%d particles, %d elements per member): f1..f3 DEM %.6f %.6f %.6f Hz, FEM %.6f %.6f "
                "%.6f Hz, max relative difference of 6 modes %.3e\n",
                np, ne, fd[0], fd[1], fd[2], ff[0], ff[1], ff[2], worst);
  }
}
