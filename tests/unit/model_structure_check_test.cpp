/// Whole-structure checks (model/structure_check.h) and the size guard (model/discretization_size.h): mechanisms,
/// floating parts and unused nodes named before any solver runs; massless dynamic members; the bond law chosen
/// for unsymmetric sections; too large discretisations refused with an estimate (issue 13, 2.4, 2.5, 3).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "model/discretization_size.h"
#include "model/reader.h"
#include "model/structure_check.h"

namespace {

using memdem::Problem;
using nlohmann::json;

/// A 1 m steel cantilever A-B along x, fixed at A, tip load at B (valid).
json cantilever() {
  return json::parse(R"js({
    "schema": "memdem-model/1", "name": "c",
    "materials": [{"id": "steel", "E": 2.1e11, "nu": 0.3, "density": 7850}],
    "sections": [{"id": "s", "shape": "circle", "d": 0.05}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]}, {"id": "B", "xyz": [1, 0, 0]}],
    "members": [{"id": "m1", "nodes": ["A", "B"], "section": "s", "material": "steel"}],
    "supports": [{"node": "A", "dofs": "fixed"}],
    "loads": [{"node": "B", "force": [0, 0, -100]}],
    "analysis": {"type": "static", "load_factors": [1]},
    "discretization": {"dem": {"particles_per_member": 11}, "fem": {"elements_per_member": 4}}
  })js");
}

std::vector<Problem> validate(const json& doc) {
  return memdem::model::validate_model(doc, "check.json", std::filesystem::temp_directory_path());
}

::testing::AssertionResult fails_at(const json& doc, const std::string& path, const std::string& needle) {
  const std::vector<Problem> problems = validate(doc);
  std::string all;
  for (const Problem& p : problems) {
    all += "\n  " + p.str();
    if (p.path == path && p.message.find(needle) != std::string::npos) return ::testing::AssertionSuccess() << p.str();
  }
  return ::testing::AssertionFailure() << "no problem at `" << path << "` containing \"" << needle << "\"; got "
                                       << problems.size() << ":" << all;
}

}  // namespace

TEST(StructureCheck, TheCantileverIsValid) { EXPECT_TRUE(validate(cantilever()).empty()); }

TEST(StructureCheck, ANodeOnNoMemberIsNamed) {
  // Red team D44-D46: validate passed, the FEM exited 1 "a vertex without DOFs", the DEM relaxed 2e6 steps.
  json d = cantilever();
  d["nodes"].push_back({{"id", "lonely"}, {"xyz", {2, 0, 0}}});
  EXPECT_TRUE(fails_at(d, "nodes[2]", "node \"lonely\" is on no member"));
  d["loads"].push_back({{"node", "lonely"}, {"force", {1, 0, 0}}});
  EXPECT_TRUE(fails_at(d, "nodes[2]", "lonely"));
}

TEST(StructureCheck, APinnedCantileverRotatesAboutItsSupport) {
  // Red team D23: DEM 2e6 steps then exit 3 "residual 8.3e-6", FEM "singular tangent?".
  json d = cantilever();
  d["supports"][0]["dofs"] = "pinned";
  EXPECT_TRUE(fails_at(d, "supports", "mechanism: the structure can move as a rigid body"));
  EXPECT_TRUE(fails_at(d, "supports", "rotation about any axis through (0, 0, 0) m (3 free rigid-body motions"));
}

TEST(StructureCheck, AFreeTorsionDofIsTheRotationAboutTheMemberAxis) {
  // Red team D24 / D25: DEM 0 (or 3 when loaded), FEM 3 "singular tangent?".
  json d = cantilever();
  d["supports"][0]["dofs"] = {"ux", "uy", "uz", "ry", "rz"};
  EXPECT_TRUE(fails_at(d, "supports", "rotation about the axis through (0, 0, 0) m along (1, 0, 0) (1 free"));
}

TEST(StructureCheck, APinnedRightAngleFrameRotatesAboutTheLineOfItsSupports) {
  // Columns A-B and beam B-C, pinned at A and C: the line AC is a hinge axis for the whole frame.
  json d = cantilever();
  d["nodes"] = {{{"id", "A"}, {"xyz", {0, 0, 0}}}, {{"id", "B"}, {"xyz", {0, 0, 3}}}, {{"id", "C"}, {"xyz", {4, 0, 3}}}};
  d["members"] = {{{"id", "col"}, {"nodes", {"A", "B"}}, {"section", "s"}, {"material", "steel"}},
                  {{"id", "beam"}, {"nodes", {"B", "C"}}, {"section", "s"}, {"material", "steel"}}};
  d["supports"] = {{{"node", "A"}, {"dofs", "pinned"}}, {{"node", "C"}, {"dofs", "pinned"}}};
  d["loads"] = {{{"node", "B"}, {"force", {0, 1000, 0}}}};
  const std::vector<Problem> p = validate(d);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].message.find("(1 free rigid-body motion)"), std::string::npos) << p[0].str();
  EXPECT_NE(p[0].message.find("along (0.8, 0, 0.6)"), std::string::npos) << p[0].str();  // (C - A)/5
  d["supports"][1]["dofs"] = "fixed";
  EXPECT_TRUE(validate(d).empty());
}

TEST(StructureCheck, AFloatingMemberIsNamedAsAPart) {
  // Red team D19 / D20: an unsupported member beside the cantilever.
  json d = cantilever();
  d["nodes"].push_back({{"id", "C"}, {"xyz", {0, 1, 0}}});
  d["nodes"].push_back({{"id", "D"}, {"xyz", {1, 1, 0}}});
  d["members"].push_back({{"id", "float"}, {"nodes", {"C", "D"}}, {"section", "s"}, {"material", "steel"}});
  EXPECT_TRUE(fails_at(d, "supports", "part 2 of 2 (members float) can move as a rigid body"));
  EXPECT_TRUE(fails_at(d, "supports", "it has no support"));
}

TEST(StructureCheck, RigidBodyMotionIsAllowedInDynamicsAndModal) {
  json d = cantilever();
  d["supports"] = json::array();
  d["analysis"] = {{"type", "dynamic"}, {"duration", 0.01}, {"dt", "auto"}};
  EXPECT_TRUE(validate(d).empty());
  d["analysis"] = {{"type", "modal"}, {"n_modes", 6}};
  EXPECT_TRUE(validate(d).empty());
}

TEST(StructureCheck, AMasslessMemberIsRefusedInDynamics) {
  // Red team B06: validate 0, DEM 2, FEM 3 "singular tangent?".
  json d = cantilever();
  d["materials"][0]["density"] = 0;
  EXPECT_TRUE(validate(d).empty());  // statics need no mass
  d["analysis"] = {{"type", "dynamic"}, {"duration", 0.01}, {"dt", "auto"}};
  EXPECT_TRUE(fails_at(d, "materials[0].density", "has no mass"));
}

TEST(StructureCheck, FreeMotionsOfAFixedPartAreNone) {
  const memdem::model::Model m = memdem::model::model_from_json(cantilever(), "c", ".");
  const auto parts = memdem::model::structure_parts(m);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_TRUE(memdem::model::free_rigid_motions(m, parts[0]).empty());
}

TEST(BondLawChoice, AnUnsymmetricSectionGetsTheTotalLawUnlessTheLawIsGiven) {
  // Red team C07 / newcomer friction 1: every non-square rectangle validated, then the default law refused it.
  json d = cantilever();
  d["sections"][0] = {{"id", "s"}, {"shape", "rectangle"}, {"b", 0.3}, {"h", 0.6}};
  const memdem::model::Model m = memdem::model::model_from_json(d, "c", ".");
  EXPECT_EQ(m.discretization.bond_law, memdem::model::BondLaw::total);
  EXPECT_TRUE(m.discretization.bond_law_auto);
  d["discretization"]["dem"]["bond_law"] = "incremental";
  EXPECT_TRUE(fails_at(d, "discretization.dem.bond_law", "needs Iy = Iz"));
  d["sections"][0]["h"] = 0.3;
  EXPECT_TRUE(validate(d).empty());
  d["discretization"]["dem"].erase("bond_law");
  EXPECT_EQ(memdem::model::model_from_json(d, "c", ".").discretization.bond_law, memdem::model::BondLaw::incremental);
}

TEST(DiscretizationSize, AbsurdParticleCountsAreRefusedWithAnEstimate) {
  // Red team F23 / F24 / F25: std::bad_alloc after 22 s, or 12 GB of RSS before being killed.
  json d = cantilever();
  d["discretization"]["dem"]["particles_per_member"] = 300000000;
  EXPECT_TRUE(fails_at(d, "discretization.dem", "too large for this machine: 3e+08 DEM particles need about"));
  d["discretization"]["dem"] = {{"max_spacing", 1e-12}};
  EXPECT_TRUE(fails_at(d, "discretization.dem", "the solvers' index range"));
  d = cantilever();
  d["discretization"]["fem"]["elements_per_member"] = 100000000;
  EXPECT_TRUE(fails_at(d, "discretization.fem", "FEM elements need about"));
}

TEST(DiscretizationSize, CountsFollowTheSolversRules) {
  json d = cantilever();
  d["discretization"] = {{"dem", {{"max_spacing", 0.25}}}, {"fem", {{"max_element_length", 0.3}}}};
  const auto s = memdem::model::discretization_size(memdem::model::model_from_json(d, "c", "."));
  EXPECT_EQ(s.dem_bonds, 4);
  EXPECT_EQ(s.dem_particles, 5);
  EXPECT_EQ(s.fem_elements, 4);
  EXPECT_EQ(s.fem_vertices, 5);
}

TEST(ModelReading, DeepNestingIsBadInputNotACrash) {
  // Red team A18: SIGSEGV in the message's value printer on 100000 nested arrays.
  const auto file = std::filesystem::temp_directory_path() / ("memdem_deep_" + std::to_string(::getpid()) + ".json");
  {
    std::ofstream out(file);
    out << std::string(100000, '[') << std::string(100000, ']');
  }
  try {
    memdem::model::read_model_json(file);
    ADD_FAILURE() << "accepted";
  } catch (const memdem::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(ModelReading, AnOverrideBeyondDoubleRangeIsBadInput) {
  // Red team J06: exit 1 with the raw "[json.exception.out_of_range.406]".
  const auto file = std::filesystem::temp_directory_path() / ("memdem_over_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << cantilever().dump();
  try {
    memdem::model::read_model_json(file, {memdem::model::parse_override("materials[0].E=1e400")});
    ADD_FAILURE() << "accepted";
  } catch (const memdem::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("number out of range (value 1e400"), std::string::npos) << e.what();
    EXPECT_NE(e.problems().at(0).path.find("--set materials[0].E=1e400"), std::string::npos);
  }
  std::filesystem::remove(file);
}

TEST(StructureCheck, TheSameStraightMemberTwiceIsRefused) {
  // Red team D41 / D42: accepted, doubled stiffness, no warning.
  json d = cantilever();
  d["members"].push_back({{"id", "again"}, {"nodes", {"B", "A"}}, {"section", "s"}, {"material", "steel"}});
  EXPECT_TRUE(fails_at(d, "members[1].nodes", "joins the same nodes as member \"m1\""));
}

TEST(ModelValidation, NamesThatLeaveTheResultsFolderAreRefused) {
  // Red team E08, E09, E16: ".." wrote to ./dem, a 300-character name failed with "File name too long".
  for (const std::string& name : std::vector<std::string>{"..", ".", std::string(300, 'a')}) {
    json d = cantilever();
    d["name"] = name;
    EXPECT_TRUE(fails_at(d, "name", "invalid name")) << name;
  }
}
