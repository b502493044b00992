/// DEM discretisation (THEORY 1.1), masses and inertias (D1)-(D3).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <Eigen/Eigenvalues>

#include "dem/discretize.h"
#include "model/generators.h"
#include "model/reader.h"

namespace {

using memdem::dem::Discretization;
using memdem::model::Model;

/// Round-off of sums of a few hundred masses.
constexpr double kMassTolerance = 1e-12;
/// Round-off of a 3x3 symmetric eigen-decomposition.
constexpr double kInertiaTolerance = 1e-10;

Model from_doc(const nlohmann::json& doc) {
  return memdem::model::model_from_json(doc, "generated", std::filesystem::current_path());
}

Model frame_model(double spacing) {
  memdem::model::FrameOptions o;
  o.common.discretization.dem_max_spacing = spacing;
  o.common.discretization.fem_elements_per_member = 1;
  return from_doc(memdem::model::generate_frame(o));
}

TEST(DemDiscretization, SixStoreyFrameHas549Particles) {
  const Discretization d = memdem::dem::discretize(frame_model(1.0));
  EXPECT_EQ(d.particles.n_particles(), 549u);
  // 54 columns x 4 + 36 x-beams x 6 + 36 y-beams x 5 bonds.
  EXPECT_EQ(d.bonds.n_bonds(), 54u * 4 + 36u * 6 + 36u * 5);
}

TEST(DemDiscretization, BondCountFollowsMaxSpacing) {
  Model m = frame_model(1.0);
  EXPECT_EQ(memdem::dem::n_member_bonds(m, 4.0), 4);  // exactly 4 spacings: no extra bond
  EXPECT_EQ(memdem::dem::n_member_bonds(m, 4.0 + 1e-7), 5);
  EXPECT_EQ(memdem::dem::n_member_bonds(m, 0.3), 1);
  m.discretization.dem_max_spacing = 0;
  m.discretization.dem_particles_per_member = 11;
  EXPECT_EQ(memdem::dem::n_member_bonds(m, 123.0), 10);
}

TEST(DemDiscretization, TotalMassIsRhoALPlusNodalMasses) {
  Model m = frame_model(1.0);
  memdem::model::NodalMass nm;
  nm.node = 5;
  nm.mass = 1234.5;
  m.masses.push_back(nm);
  const Discretization d = memdem::dem::discretize(m);
  double expected = nm.mass;
  for (const auto& mem : m.members)
    expected += m.materials[mem.material].density * m.sections[mem.section].A * memdem::model::member_length(m, mem);
  double total = 0;
  for (std::size_t p = 0; p < d.particles.n_particles(); ++p) total += d.particles.mass(static_cast<Eigen::Index>(p));
  EXPECT_NEAR(total, expected, kMassTolerance * expected);
}

TEST(DemDiscretization, InteriorParticlesOfAStraightMemberShareOneKindAndBondsOneType) {
  // Mass data and bond constants are tabulated (issue 7): the interior particles of a member are identical,
  // and so are its bonds; joints have their own kinds.
  const Model m = frame_model(0.25);
  const Discretization d = memdem::dem::discretize(m);
  const auto& chain = d.member_particles[0];
  ASSERT_GT(chain.size(), 3u);
  for (std::size_t k = 2; k + 1 < chain.size(); ++k)
    EXPECT_EQ(d.particles.kind[static_cast<std::size_t>(chain[k])], d.particles.kind[static_cast<std::size_t>(chain[1])]);
  EXPECT_NE(d.particles.kind[static_cast<std::size_t>(chain[0])], d.particles.kind[static_cast<std::size_t>(chain[1])]);
  for (std::size_t b = 1; b < d.bonds.n_bonds(); ++b)
    if (d.bonds.member[b] == 0) EXPECT_EQ(d.bonds.type[b], d.bonds.type[0]);
  EXPECT_LT(d.particles.kinds.size(), d.particles.n_particles() / 2);
  EXPECT_LT(d.bonds.types.size(), d.bonds.n_bonds() / 2);
}

TEST(DemDiscretization, InteriorParticleOfStraightMemberHasBondInertia) {
  const Model m = frame_model(1.0);
  const Discretization d = memdem::dem::discretize(m);
  // The first interior particle of member 0 (a column, L0 = 1 m): two bond halves, rho A L0 in total.
  const int p = d.member_particles[0][1];
  const auto& mem = m.members[0];
  const auto& s = m.sections[mem.section];
  const double rho = m.materials[mem.material].density, L0 = 1.0;
  EXPECT_NEAR(d.particles.mass(p), rho * s.A * L0, kMassTolerance * rho * s.A);
  std::vector<double> expected{rho * L0 * (s.Iy + s.Iz), rho * L0 * s.Iy, rho * L0 * s.Iz};
  std::vector<double> got{d.particles.inertia(p)(0), d.particles.inertia(p)(1), d.particles.inertia(p)(2)};
  std::sort(expected.begin(), expected.end());
  std::sort(got.begin(), got.end());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], expected[k], kInertiaTolerance * expected[2]);
  // The principal frame reproduces the global tensor: axis of the polar inertia along the column (z).
  const Eigen::Matrix3d R = d.particles.q0(p).toRotationMatrix();
  const Eigen::Matrix3d Jg = R * d.particles.inertia(p).asDiagonal() * R.transpose();
  EXPECT_NEAR(Jg(2, 2), rho * L0 * (s.Iy + s.Iz), kInertiaTolerance * expected[2]);
}

/// Two collinear 1 m steel members of equal area, a solid circle (d = 0.1 m) and a tube (d = 0.2 m, wall t
/// chosen for the same area): equal particle masses, inertia tensors proportional but of different size.
nlohmann::json equal_area_pair(bool tube_first) {
  const double t = 0.013397459621556126;  // pi (0.2^2 - (0.2 - 2t)^2)/4 = pi 0.1^2/4
  nlohmann::json circle = {{"id", "circle"}, {"shape", "circle"}, {"d", 0.1}};
  nlohmann::json tube = {{"id", "tube"}, {"shape", "tube"}, {"d", 0.2}, {"t", t}};
  const std::string first = tube_first ? "tube" : "circle", second = tube_first ? "circle" : "tube";
  return {{"schema", "memdem-model/1"},
          {"name", "equal_area_pair"},
          {"materials", {{{"id", "steel"}, {"E", 210e9}, {"nu", 0.3}, {"density", 7850.0}}}},
          {"sections", {circle, tube}},
          {"nodes", {{{"id", "a"}, {"xyz", {0, 0, 0}}}, {{"id", "b"}, {"xyz", {1, 0, 0}}}, {{"id", "c"}, {"xyz", {2, 0, 0}}}}},
          {"members",
           {{{"id", "m1"}, {"nodes", {"a", "b"}}, {"section", first}, {"material", "steel"}},
            {{"id", "m2"}, {"nodes", {"b", "c"}}, {"section", second}, {"material", "steel"}}}},
          {"supports", {{{"node", "a"}, {"dofs", "fixed"}}}},
          {"loads", {{{"node", "c"}, {"moment", {1000.0, 0, 0}}}}},
          {"analysis", {{"type", "static"}, {"load_factors", {1.0}}}},
          {"discretization", {{"dem", {{"particles_per_member", 11}}}, {"fem", {{"elements_per_member", 10}}}}},
          {"stations", {{{"name", "tip"}, {"node", "c"}}}}};
}

TEST(DemDiscretization, ParticlesOfEqualMassButDifferentInertiaKeepTheirOwnKinds) {
  // Issue 13 (1.1): the kind key once scaled the tensor by its largest entry, so the tube's particles took
  // the circle's inertia (or the reverse, by member order) and compare's torsion C3 was 1.2-1.7.
  for (bool tube_first : {false, true}) {
    const Model m = from_doc(equal_area_pair(tube_first));
    const Discretization d = memdem::dem::discretize(m);
    for (std::size_t mi = 0; mi < m.n_members(); ++mi) {
      const auto& sec = m.sections[m.members[mi].section];
      const double rho = 7850.0, L0 = 0.1, polar = rho * L0 * (sec.Iy + sec.Iz);
      const auto& chain = d.member_particles[mi];
      for (std::size_t k = 1; k + 1 < chain.size(); ++k) {
        const int p = chain[k];
        EXPECT_NEAR(d.particles.mass(p), rho * sec.A * L0, kMassTolerance * rho * sec.A * L0);
        const Eigen::Matrix3d R = d.particles.q0(p).toRotationMatrix();
        const Eigen::Matrix3d Jg = R * d.particles.inertia(p).asDiagonal() * R.transpose();
        EXPECT_NEAR(Jg(0, 0), polar, kInertiaTolerance * polar) << "member " << sec.id << ", particle " << p;
      }
    }
  }
}

TEST(DemDiscretization, Bend45HasElevenParticlesOnTheArc) {
  const Model m = from_doc(memdem::model::generate_arc(memdem::model::bend45_options()));
  const Discretization d = memdem::dem::discretize(m);
  ASSERT_EQ(d.particles.n_particles(), 11u);
  const auto& mem = m.members[0];
  for (int k = 0; k <= 10; ++k) {
    const int p = d.member_particles[0][k];
    EXPECT_NEAR((d.particles.x0.col(p) - mem.arc_center).norm(), mem.arc_radius, 1e-12 * mem.arc_radius);
  }
  // Bond length = chord, not arc length.
  const double chord = 2 * mem.arc_radius * std::sin(mem.arc_angle / 20);
  for (Eigen::Index b = 0; b < 10; ++b) EXPECT_NEAR(d.bonds.L0(b), chord, 1e-12 * chord);
}

TEST(DemDiscretization, MemberStationInterpolatesBetweenParticles) {
  Model m = frame_model(1.0);
  memdem::model::Station st;
  st.name = "mid";
  st.member = 0;
  st.s = 0.3;  // 4 bonds: between particles 1 and 2 of the chain, weight 0.2
  m.stations = {st};
  const Discretization d = memdem::dem::discretize(m);
  ASSERT_EQ(d.stations.size(), 1u);
  EXPECT_EQ(d.stations[0].p0, d.member_particles[0][1]);
  EXPECT_EQ(d.stations[0].p1, d.member_particles[0][2]);
  EXPECT_NEAR(d.stations[0].w, 0.2, 1e-12);
}

TEST(DemDiscretization, GatherListsEveryBondEndOnce) {
  const Discretization d = memdem::dem::discretize(frame_model(1.0));
  const auto& P = d.particles;
  EXPECT_EQ(P.adj_start.back(), static_cast<int>(2 * d.bonds.n_bonds()));
  for (std::size_t p = 0; p < P.n_particles(); ++p)
    for (int k = P.adj_start[p]; k < P.adj_start[p + 1]; ++k)
      EXPECT_EQ(d.bonds.ends(P.adj_side[k], P.adj_bond[k]), static_cast<int>(p));
}

}  // namespace

namespace {

TEST(DemDiscretization, DataModelsHaveThePublishedParticleCounts) {
  const std::filesystem::path dir = std::filesystem::path(MEMDEM_SOURCE_DIR) / "data" / "models";
  if (!std::filesystem::exists(dir / "frame6_elcentro.json")) GTEST_SKIP() << "data/models not present";
  setenv("MEMDEM_DATA_PATH", (std::string(MEMDEM_SHARED_DIR) + "/data/ground_motions").c_str(), 0);
  const Discretization frame = memdem::dem::discretize(memdem::model::load_model(dir / "frame6_elcentro.json"));
  EXPECT_EQ(frame.particles.n_particles(), 549u);
  if (std::filesystem::exists(dir / "k6_dome_static.json")) {
    const Discretization dome = memdem::dem::discretize(memdem::model::load_model(dir / "k6_dome_static.json"));
    // Paper: 3355 particles, 3648 bonds (its own spacing rule); the data model's max_spacing is chosen close.
    std::printf("[k6 dome] %zu particles, %zu bonds\n", dome.particles.n_particles(), dome.bonds.n_bonds());
    EXPECT_NEAR(static_cast<double>(dome.particles.n_particles()), 3355.0, 0.05 * 3355.0);
  }
}

}  // namespace
