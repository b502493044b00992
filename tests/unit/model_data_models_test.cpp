// Every model file in data/models/ loads through load_model and describes the case data/README.md says.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "model/model.h"
#include "model/reader.h"

namespace {

using namespace memdem::model;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
/// Values written by the generators in full double precision and converted to SI once: 1e-9 relative
/// covers the conversion and the trigonometry of the arc and dome geometry.
constexpr double kRel = 1e-9;

const fs::path kModels = fs::path(MEMDEM_SOURCE_DIR) / "data" / "models";

class DataModels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The frame's record is named by file only and found through MEMDEM_DATA_PATH (data/README.md).
    setenv("MEMDEM_DATA_PATH", MEMDEM_SHARED_DIR "/data/ground_motions", 1);
  }
  static Model load(const std::string& name) { return load_model(kModels / (name + ".json")); }
  static const Station& station(const Model& m, const std::string& name) {
    for (const Station& s : m.stations)
      if (s.name == name) return s;
    throw std::runtime_error("no station " + name);
  }
  static long dem_particles(const Model& m, double spacing) {
    long bonds = 0;
    for (const Member& mem : m.members) bonds += static_cast<long>(std::ceil(member_length(m, mem) / spacing - 1e-9));
    return static_cast<long>(m.n_nodes()) + bonds - static_cast<long>(m.n_members());
  }
};

TEST_F(DataModels, EveryFileLoadsAndIsNamedAfterItsFile) {
  std::set<std::string> found;
  for (const auto& entry : fs::directory_iterator(kModels)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const Model m = load_model(entry.path());
    EXPECT_EQ(m.name, entry.path().stem().string());
    found.insert(m.name);
  }
  for (const char* name : {"bend45_static", "bend45_dynamic", "frame6_elcentro", "k6_dome_static", "k6_dome_impact",
                           "cantilever", "rollup"})
    EXPECT_TRUE(found.count(name)) << name;
}

TEST_F(DataModels, Bend45StaticIsThePublishedBend) {
  const Model m = load("bend45_static");
  ASSERT_EQ(m.n_members(), 1u);
  EXPECT_NEAR(member_length(m, m.members[0]), 0.25 * kPi, kRel);  // 25 pi cm
  const Eigen::Vector3d tip = m.nodes[station(m, "tip").node];
  EXPECT_NEAR(tip.x(), 1.0 - std::sqrt(0.5), kRel);
  EXPECT_NEAR(tip.y(), std::sqrt(0.5), kRel);
  EXPECT_EQ(m.analysis.type, AnalysisType::static_);
  EXPECT_EQ(m.analysis.load_factors, (std::vector<double>{1.0, 1.5, 2.0}));
  ASSERT_EQ(m.loads.size(), 1u);
  EXPECT_NEAR(m.loads[0].force.z(), 300.0, 300.0 * kRel);
  EXPECT_NEAR(m.sections[0].J * m.materials[0].G, 8.333333333e5 * 1e-4, 1e-3);  // GJ = 8.333e5 N cm^2
  EXPECT_NEAR(m.materials[0].density, 25400.0, 25400.0 * kRel);
  EXPECT_EQ(m.discretization.dem_particles_per_member, 11);
  EXPECT_EQ(m.discretization.fem_elements_per_member, 8);
}

TEST_F(DataModels, Bend45DynamicIsAnUndampedStepLoad) {
  const Model m = load("bend45_dynamic");
  EXPECT_EQ(m.analysis.type, AnalysisType::dynamic);
  EXPECT_NEAR(m.analysis.duration, 0.3, 0.3 * kRel);
  EXPECT_FALSE(m.analysis.dt.has_value());  // "auto"
  EXPECT_NEAR(m.analysis.output_interval, 1e-3, 1e-3 * kRel);
  EXPECT_EQ(m.damping.type, DampingType::none);
  ASSERT_EQ(m.loads.size(), 1u);
  ASSERT_GE(m.loads[0].function, 0);
  const TimeFunction& f = m.functions[m.loads[0].function];
  EXPECT_EQ(f(0.0), 1.0);
  EXPECT_EQ(f(0.3), 1.0);
}

TEST_F(DataModels, FrameUnderElCentroIsThePaperFrame) {
  const Model m = load("frame6_elcentro");
  EXPECT_EQ(m.n_nodes(), 63u);
  EXPECT_EQ(m.n_members(), 126u);
  EXPECT_EQ(m.supports.size(), 9u);
  EXPECT_EQ(dem_particles(m, m.discretization.dem_max_spacing), 549);
  EXPECT_EQ(m.discretization.fem_elements_per_member, 1);
  const Eigen::Vector3d corner = m.nodes[station(m, "top_corner").node];
  EXPECT_NEAR((corner - Eigen::Vector3d(12, 10, 24)).norm(), 0.0, kRel);
  EXPECT_EQ(m.damping.type, DampingType::rayleigh);
  EXPECT_NEAR(m.damping.alpha, 0.32625, 0.32625 * kRel);
  EXPECT_NEAR(m.damping.beta, 7.663e-3, 7.663e-3 * kRel);
  ASSERT_EQ(m.ground_motions.size(), 1u);
  double peak = 0;
  for (double a : m.ground_motions[0].acc) peak = std::max(peak, std::abs(a));
  EXPECT_NEAR(peak, 1.5 * 9.80665, 1e-9);  // the record scaled to 1.5 g
  EXPECT_NEAR(m.ground_motions[0].duration, 12.0, 1e-9);
  EXPECT_NEAR(m.analysis.duration, 12.0, 1e-9);
  EXPECT_NEAR(m.analysis.output_interval, 0.01, 1e-12);
}

TEST_F(DataModels, DomeStaticIsTable3) {
  const Model m = load("k6_dome_static");
  EXPECT_EQ(m.n_nodes(), 169u);
  EXPECT_EQ(m.n_members(), 462u);
  EXPECT_EQ(m.supports.size(), 42u);
  EXPECT_EQ(dem_particles(m, m.discretization.dem_max_spacing), 3355);
  EXPECT_EQ(m.analysis.load_factors, (std::vector<double>{6, 10, 15, 20, 30}));
  ASSERT_EQ(m.loads.size(), 1u);
  EXPECT_EQ(m.loads[0].node, station(m, "apex").node);
  EXPECT_NEAR(m.loads[0].force.z(), -1000.0, 1e-9);
  // Roof 1500 N/m^2 as mass over the faceted surface: between the plan area pi 15^2 and 2 pi 15^2.
  double mass = 0;
  for (const NodalMass& nm : m.masses) mass += nm.mass;
  EXPECT_GT(mass, 1500.0 / 9.80665 * kPi * 225.0);
  EXPECT_LT(mass, 1500.0 / 9.80665 * 2 * kPi * 225.0);
}

TEST_F(DataModels, DomeImpactIsEquation30AtNodeB) {
  const Model m = load("k6_dome_impact");
  EXPECT_EQ(m.n_nodes(), 169u);
  EXPECT_EQ(m.n_members(), 462u);
  ASSERT_EQ(m.loads.size(), 1u);
  EXPECT_EQ(m.loads[0].node, station(m, "B").node);
  EXPECT_EQ(m.node_ids[m.loads[0].node], "r4_2");
  EXPECT_NEAR(m.loads[0].force.z(), -5e6, 1e-6);
  const TimeFunction& f = m.functions.at(m.loads[0].function);
  EXPECT_NEAR(f(0.01), 0.5, 1e-12);  // P0 t / 0.02
  EXPECT_NEAR(f(0.05), 1.0, 1e-12);
  EXPECT_TRUE(m.damping.omega0_auto);
  EXPECT_NEAR(m.damping.xi, 0.02, 1e-15);
  EXPECT_NEAR(m.analysis.duration, 0.1, 1e-12);
  EXPECT_FALSE(m.masses.empty());
}

TEST_F(DataModels, CantileverIsALinearCheck) {
  const Model m = load("cantilever");
  ASSERT_EQ(m.loads.size(), 1u);
  const double L = member_length(m, m.members[0]);
  const double EI = m.materials[0].E * m.sections[0].Iz;  // force along global z = section y: bending about z
  const double delta = std::abs(m.loads[0].force.z()) * L * L * L / (3 * EI);
  EXPECT_NEAR(delta, 1e-3, 1e-12);  // data/README.md quotes PL^3/(3EI) = 1.000 mm
  EXPECT_LE(delta / L, 1e-3);       // small enough for the linear formula
}

TEST_F(DataModels, RollupMomentClosesTheCircleAtFullLoad) {
  const Model m = load("rollup");
  ASSERT_EQ(m.loads.size(), 1u);
  const double L = member_length(m, m.members[0]);
  const double EI = m.materials[0].E * m.sections[0].Iy;  // moment about global z = section y axis
  EXPECT_NEAR(m.loads[0].moment.z() * L / EI, 2 * kPi, 1e-12);
  EXPECT_EQ(m.analysis.load_factors, (std::vector<double>{0.25, 0.5, 1.0}));
}

}  // namespace
