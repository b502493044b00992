/// Validation of model documents: one test per rule of doc/model-schema.md. Each asserts that validation fails
/// and that a problem names the JSON path (and the offending value where there is one).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "model/reader.h"

namespace {

using memdem::Problem;
using nlohmann::json;

/// A valid SI model: a straight cantilever A-B and a quarter arc B-C about (1, 1, 0) in the x-y plane.
json valid_doc() {
  return json::parse(R"js({
    "schema": "memdem-model/1",
    "name": "check",
    "materials": [{"id": "steel", "E": 2.1e11, "nu": 0.3, "density": 7850}],
    "sections": [{"id": "r", "shape": "rectangle", "b": 0.1, "h": 0.2},
                 {"id": "t", "shape": "tube", "d": 0.13, "t": 0.005}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]}, {"id": "B", "xyz": [1, 0, 0]}, {"id": "C", "xyz": [2, 1, 0]}],
    "members": [{"id": "m1", "nodes": ["A", "B"], "section": "r", "material": "steel"},
                {"id": "m2", "type": "arc", "nodes": ["B", "C"], "center": [1, 1, 0], "section": "t",
                 "material": "steel", "orientation": [0, 0, 1]}],
    "supports": [{"node": "A", "dofs": "fixed"}],
    "masses": [{"node": "C", "mass": 10, "inertia": [1, 1, 1]}],
    "functions": [{"id": "f", "type": "table", "points": [[0, 0], [1, 1]]}],
    "loads": [{"node": "C", "force": [0, 0, -100], "function": "f"}],
    "damping": {"type": "rayleigh", "alpha": 0.1, "beta": 0.001},
    "analysis": {"type": "static", "load_factors": [0.5, 1]},
    "discretization": {"dem": {"particles_per_member": 11}, "fem": {"max_element_length": 0.1}},
    "stations": [{"name": "tip", "node": "C"}, {"name": "mid", "member": "m1", "s": 0.5}],
    "output": {"vtk_interval": 0}
  })js");
}

std::vector<Problem> validate(const json& doc) {
  return memdem::model::validate_model(doc, "check.json", std::filesystem::temp_directory_path());
}

/// Validation fails with a problem at exactly `path` whose message contains `needle` (the value, usually).
::testing::AssertionResult fails_at(const json& doc, const std::string& path, const std::string& needle = "") {
  const std::vector<Problem> problems = validate(doc);
  std::string all;
  for (const Problem& p : problems) {
    all += "\n  " + p.str();
    if (p.path == path && p.message.find(needle) != std::string::npos && p.file == "check.json")
      return ::testing::AssertionSuccess() << p.str();
  }
  return ::testing::AssertionFailure() << "no problem at `" << path << "` containing \"" << needle
                                       << "\"; got " << problems.size() << ":" << all;
}

TEST(ModelValidation, TheBaseDocumentIsValid) {
  const auto problems = validate(valid_doc());
  for (const Problem& p : problems) ADD_FAILURE() << p.str();
}

TEST(ModelValidation, BadSchemaString) {
  json d = valid_doc();
  d["schema"] = "memdem-model/2";
  EXPECT_TRUE(fails_at(d, "schema", "memdem-model/2"));
}

TEST(ModelValidation, UnknownTopLevelKey) {
  json d = valid_doc();
  d["colour"] = "red";
  EXPECT_TRUE(fails_at(d, "colour", "unknown key"));
}

TEST(ModelValidation, UnknownKeyInAMember) {
  json d = valid_doc();
  d["members"][1]["radius"] = 1;
  EXPECT_TRUE(fails_at(d, "members[1].radius", "unknown key"));
}

TEST(ModelValidation, MissingRequiredKey) {
  json d = valid_doc();
  d["materials"][0].erase("E");
  EXPECT_TRUE(fails_at(d, "materials[0].E", "missing"));
  d = valid_doc();
  d.erase("analysis");
  EXPECT_TRUE(fails_at(d, "analysis", "missing"));
}

TEST(ModelValidation, WrongType) {
  json d = valid_doc();
  d["nodes"][1]["xyz"] = "1 0 0";
  EXPECT_TRUE(fails_at(d, "nodes[1].xyz", "\"1 0 0\""));
  d = valid_doc();
  d["sections"][0]["b"] = "wide";
  EXPECT_TRUE(fails_at(d, "sections[0].b", "must be a number (value \"wide\""));
}

TEST(ModelValidation, NegativeModulusNamesValueAndUnit) {
  json d = valid_doc();
  d["units"] = {{"length", "cm"}, {"force", "N"}, {"mass", "kg"}};
  d["materials"][0]["E"] = -1e7;
  EXPECT_TRUE(fails_at(d, "materials[0].E", "must be > 0 (value -1e7 N/cm^2; expected a stress in N/cm^2 > 0)"));
}

TEST(ModelValidation, NonFiniteNumber) {
  json d = valid_doc();
  d["materials"][0]["density"] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(fails_at(d, "materials[0].density", "finite"));
}

TEST(ModelValidation, PoissonRatioOutOfRange) {
  json d = valid_doc();
  d["materials"][0]["nu"] = 0.5;
  EXPECT_TRUE(fails_at(d, "materials[0].nu", "value 0.5; expected a number in (-1, 0.5)"));
}

TEST(ModelValidation, ExactlyOneOfGAndNu) {
  json d = valid_doc();
  d["materials"][0]["G"] = 8e10;
  EXPECT_TRUE(fails_at(d, "materials[0]", "both G and nu"));
  d["materials"][0].erase("G");
  d["materials"][0].erase("nu");
  EXPECT_TRUE(fails_at(d, "materials[0]", "missing G or nu"));
}

TEST(ModelValidation, UnknownUnit) {
  json d = valid_doc();
  d["units"] = {{"length", "yd"}};
  EXPECT_TRUE(fails_at(d, "units.length", "\"yd\""));
}

TEST(ModelValidation, DuplicateIds) {
  json d = valid_doc();
  d["nodes"][2]["id"] = "B";
  EXPECT_TRUE(fails_at(d, "nodes[2].id", "\"B\""));
  d = valid_doc();
  d["materials"].push_back(d["materials"][0]);
  EXPECT_TRUE(fails_at(d, "materials[1].id", "\"steel\""));
}

TEST(ModelValidation, IntegerAndStringIdsAreTheSameNode) {
  json d = valid_doc();
  d["nodes"][0]["id"] = 7;
  d["nodes"][1]["id"] = "7";
  EXPECT_TRUE(fails_at(d, "nodes[1].id", "duplicate"));
}

TEST(ModelValidation, UnknownNodeReference) {
  json d = valid_doc();
  d["members"][0]["nodes"][1] = "Z";
  EXPECT_TRUE(fails_at(d, "members[0].nodes[1]", "unknown node (value \"Z\""));
}

TEST(ModelValidation, UnknownSectionAndMaterial) {
  json d = valid_doc();
  d["members"][0]["section"] = "I300";
  d["members"][1]["material"] = "wood";
  EXPECT_TRUE(fails_at(d, "members[0].section", "\"I300\""));
  EXPECT_TRUE(fails_at(d, "members[1].material", "\"wood\""));
}

TEST(ModelValidation, UnknownFunctionInALoad) {
  json d = valid_doc();
  d["loads"][0]["function"] = "g";
  EXPECT_TRUE(fails_at(d, "loads[0].function", "unknown function (value \"g\""));
}

TEST(ModelValidation, MemberWithTheSameNodeTwice) {
  json d = valid_doc();
  d["members"][0]["nodes"] = {"A", "A"};
  EXPECT_TRUE(fails_at(d, "members[0].nodes", "same"));
}

TEST(ModelValidation, ZeroLengthMember) {
  json d = valid_doc();
  d["nodes"][1]["xyz"] = {0, 0, 1e-14};
  EXPECT_TRUE(fails_at(d, "members[0].nodes", "zero-length"));
}

TEST(ModelValidation, OrientationParallelToAStraightMember) {
  json d = valid_doc();
  d["members"][0]["orientation"] = {-2, 0, 0};
  EXPECT_TRUE(fails_at(d, "members[0].orientation", "[-2,0,0]"));
}

TEST(ModelValidation, OrientationParallelInsideAnArc) {
  // The quarter arc B (1,0,0) -> C (2,1,0) about (1,1,0): tangents (1,0,0) at B, (0,1,0) at C and (1,1,0)/sqrt2
  // half way, so (1,1,0) is parallel to the axis only in the interior.
  json d = valid_doc();
  d["members"][1]["orientation"] = {1, 1, 0};
  EXPECT_TRUE(fails_at(d, "members[1].orientation", "at a point of the arc"));
  d["members"][1]["orientation"] = {1, -1, 0};  // normal to the mid tangent, never parallel
  EXPECT_TRUE(validate(d).empty());
}

TEST(ModelValidation, ZeroOrientation) {
  json d = valid_doc();
  d["members"][0]["orientation"] = {0, 0, 0};
  EXPECT_TRUE(fails_at(d, "members[0].orientation", "non-zero"));
}

TEST(ModelValidation, ArcNeedsExactlyOneOfThroughAndCenter) {
  json d = valid_doc();
  d["members"][1]["through"] = {1.5, 0.2, 0};
  EXPECT_TRUE(fails_at(d, "members[1]", "both `through` and `center`"));
  d["members"][1].erase("through");
  d["members"][1].erase("center");
  EXPECT_TRUE(fails_at(d, "members[1]", "missing `through` or `center`"));
}

TEST(ModelValidation, ThroughOrCenterOnAStraightMember) {
  json d = valid_doc();
  d["members"][0]["through"] = {0.5, 0.1, 0};
  EXPECT_TRUE(fails_at(d, "members[0].through", "only for arcs"));
}

TEST(ModelValidation, CollinearArcPoints) {
  json d = valid_doc();
  d["members"][1].erase("center");
  d["members"][1]["through"] = {1.5, 0.5, 0};  // on the chord B-C
  EXPECT_TRUE(fails_at(d, "members[1].through", "collinear"));
}

TEST(ModelValidation, ArcCenterNotEquidistant) {
  json d = valid_doc();
  d["members"][1]["center"] = {1, 1.1, 0};
  EXPECT_TRUE(fails_at(d, "members[1].center", "[1,1.1,0]"));
}

TEST(ModelValidation, ArcCenterDiametricallyBetweenTheEnds) {
  json d = valid_doc();
  d["members"][1]["center"] = {1.5, 0.5, 0};
  EXPECT_TRUE(fails_at(d, "members[1].center", "diametrically"));
}

TEST(ModelValidation, TubeWallTooThick) {
  json d = valid_doc();
  d["sections"][1]["t"] = 0.07;
  EXPECT_TRUE(fails_at(d, "sections[1].t", "0.07 m"));
}

TEST(ModelValidation, GeneralSectionNeedsItsProperties) {
  json d = valid_doc();
  d["sections"][0] = {{"id", "r"}, {"shape", "general"}, {"A", 0.01}, {"Iy", 1e-5}, {"Iz", 1e-5}};
  EXPECT_TRUE(fails_at(d, "sections[0].J", "missing"));
  EXPECT_TRUE(fails_at(d, "sections[0].shear_factor", "missing"));
}

TEST(ModelValidation, UnknownSectionShape) {
  json d = valid_doc();
  d["sections"][0]["shape"] = "hexagon";
  EXPECT_TRUE(fails_at(d, "sections[0].shape", "\"hexagon\""));
}

TEST(ModelValidation, StaticAnalysisWithoutSupports) {
  json d = valid_doc();
  d.erase("supports");
  EXPECT_TRUE(fails_at(d, "supports", "static analysis"));
  d["supports"] = json::array();
  EXPECT_TRUE(fails_at(d, "supports", "static analysis"));
}

TEST(ModelValidation, SupportRules) {
  json d = valid_doc();
  d["supports"].push_back({{"node", "A"}, {"dofs", "pinned"}});
  EXPECT_TRUE(fails_at(d, "supports[1].node", "already has a support"));
  d = valid_doc();
  d["supports"][0]["dofs"] = {"ux", "uw"};
  EXPECT_TRUE(fails_at(d, "supports[0].dofs[1]", "\"uw\""));
  d["supports"][0]["dofs"] = {"ux", "ux"};
  EXPECT_TRUE(fails_at(d, "supports[0].dofs[1]", "repeated"));
  d["supports"][0]["dofs"] = "clamped";
  EXPECT_TRUE(fails_at(d, "supports[0].dofs", "\"clamped\""));
}

TEST(ModelValidation, LoadNeedsForceOrMoment) {
  json d = valid_doc();
  d["loads"][0].erase("force");
  EXPECT_TRUE(fails_at(d, "loads[0]", "neither force nor moment"));
}

TEST(ModelValidation, NegativeMassAndInertia) {
  json d = valid_doc();
  d["masses"][0]["mass"] = -1;
  d["masses"][0]["inertia"] = {1, -2, 1};
  EXPECT_TRUE(fails_at(d, "masses[0].mass", "value -1 kg"));
  EXPECT_TRUE(fails_at(d, "masses[0].inertia[1]", "value -2 kg m^2"));
}

TEST(ModelValidation, FunctionRules) {
  json d = valid_doc();
  d["functions"][0]["points"] = {{0, 0}, {1, 1}, {0.5, 2}};
  EXPECT_TRUE(fails_at(d, "functions[0].points[2][0]", "time decreases (value 0.5 s"));
  d["functions"][0] = {{"id", "f"}, {"type", "ramp"}, {"t_start", 0.1}, {"t_ramp", 0.05}};
  EXPECT_TRUE(fails_at(d, "functions[0].t_ramp", "value 0.05 s"));
  d["functions"][0] = {{"id", "f"}, {"type", "step"}, {"t_ramp", 0.05}};
  EXPECT_TRUE(fails_at(d, "functions[0].t_ramp", "unknown key"));
}

TEST(ModelValidation, LoadFactorsMustBeNonZeroAndNonDecreasing) {
  json d = valid_doc();
  d["analysis"]["load_factors"] = {1, 0, 0.5};
  EXPECT_TRUE(fails_at(d, "analysis.load_factors[1]", "non-zero"));
  EXPECT_TRUE(fails_at(d, "analysis.load_factors[2]", "value 0.5"));
}

TEST(ModelValidation, AnalysisKeysDependOnTheType) {
  json d = valid_doc();
  d["analysis"] = {{"type", "dynamic"}, {"duration", 1.0}, {"dt", "fast"}, {"n_modes", 3}};
  EXPECT_TRUE(fails_at(d, "analysis.n_modes", "unknown key"));
  EXPECT_TRUE(fails_at(d, "analysis.dt", "\"fast\""));
  d["analysis"] = {{"type", "modal"}, {"n_modes", 0}};
  EXPECT_TRUE(fails_at(d, "analysis.n_modes", "value 0"));
}

TEST(ModelValidation, SolverSettingBlocksAreClosed) {
  json d = valid_doc();
  d["analysis"]["dem"] = {{"dt_safety", 1.5}, {"speed", "max"}};
  d["analysis"]["fem"] = {{"hht_alpha", 0.1}};
  EXPECT_TRUE(fails_at(d, "analysis.dem.dt_safety", "value 1.5; expected a number in (0, 1]"));
  EXPECT_TRUE(fails_at(d, "analysis.dem.speed", "unknown key"));
  EXPECT_TRUE(fails_at(d, "analysis.fem.hht_alpha", "value 0.1"));
}

TEST(ModelValidation, DiscretizationExactlyOneOfCountAndSpacing) {
  json d = valid_doc();
  d["discretization"]["dem"]["max_spacing"] = 0.1;
  EXPECT_TRUE(fails_at(d, "discretization.dem", "both particles_per_member and max_spacing"));
  d = valid_doc();
  d["discretization"]["fem"] = json::object();
  EXPECT_TRUE(fails_at(d, "discretization.fem", "missing elements_per_member or max_element_length"));
  d = valid_doc();
  d["discretization"]["dem"]["particles_per_member"] = 1;
  EXPECT_TRUE(fails_at(d, "discretization.dem.particles_per_member", "value 1"));
  d["discretization"]["dem"]["particles_per_member"] = 2.5;
  EXPECT_TRUE(fails_at(d, "discretization.dem.particles_per_member", "integer"));
}

TEST(ModelValidation, DampingPairs) {
  json d = valid_doc();
  d["damping"]["xi"] = 0.05;
  EXPECT_TRUE(fails_at(d, "damping", "both (xi, omega0) and (alpha, beta)"));
  d["damping"] = {{"type", "rayleigh"}, {"xi", 0.05}, {"omega0", -3}};
  EXPECT_TRUE(fails_at(d, "damping.omega0", "value -3 1/s"));
  d["damping"] = {{"type", "none"}, {"xi", 0.05}};
  EXPECT_TRUE(fails_at(d, "damping.xi", "unknown key"));
}

TEST(ModelValidation, StationsReferToExistingNodesAndMembers) {
  json d = valid_doc();
  d["stations"][0]["node"] = "Q";
  d["stations"][1]["member"] = "m9";
  EXPECT_TRUE(fails_at(d, "stations[0].node", "\"Q\""));
  EXPECT_TRUE(fails_at(d, "stations[1].member", "\"m9\""));
}

TEST(ModelValidation, StationFractionOutOfRange) {
  json d = valid_doc();
  d["stations"][1]["s"] = 1.2;
  EXPECT_TRUE(fails_at(d, "stations[1].s", "value 1.2; expected a number in [0, 1]"));
}

TEST(ModelValidation, StationNamesAndExactlyOneTarget) {
  json d = valid_doc();
  d["stations"][1]["name"] = "tip";
  EXPECT_TRUE(fails_at(d, "stations[1].name", "duplicate"));
  d = valid_doc();
  d["stations"][0]["name"] = "tip point";
  EXPECT_TRUE(fails_at(d, "stations[0].name", "\"tip point\""));
  d = valid_doc();
  d["stations"][0]["member"] = "m1";
  EXPECT_TRUE(fails_at(d, "stations[0]", "both node and member"));
}

TEST(ModelValidation, InvalidModelName) {
  json d = valid_doc();
  d["name"] = "my model/1";
  EXPECT_TRUE(fails_at(d, "name", "\"my model/1\""));
}

TEST(ModelValidation, MissingGroundMotionFile) {
  json d = valid_doc();
  d["ground_motion"] = {{"file", "no_such_record.at2"}, {"format", "peer_at2"}, {"units", "g"},
                        {"direction", {1, 0, 0}}};
  EXPECT_TRUE(fails_at(d, "ground_motion.file", "no_such_record.at2"));
}

TEST(ModelValidation, MalformedGroundMotionFileNamesItsLine) {
  const auto dir = std::filesystem::temp_directory_path() / "memdem_validation_gm";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.dat") << "0.1 0.2\n0.3 oops\n";
  json d = valid_doc();
  d["ground_motion"] = {{"file", "bad.dat"}, {"format", "values"}, {"dt", 0.01}, {"units", "g"},
                        {"direction", {1, 0, 0}}};
  const auto problems = memdem::model::validate_model(d, "check.json", dir);
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0].path, "ground_motion.file");
  EXPECT_NE(problems[0].message.find("line 2"), std::string::npos) << problems[0].str();
}

TEST(ModelValidation, GroundMotionRules) {
  json d = valid_doc();
  d["ground_motion"] = {{"file", "x.dat"}, {"format", "values"}, {"units", "ft/s2"}, {"scale", 2},
                        {"target_peak", 1.5}, {"direction", {0, 0, 0}}};
  EXPECT_TRUE(fails_at(d, "ground_motion.dt", "missing"));
  EXPECT_TRUE(fails_at(d, "ground_motion.units", "\"ft/s2\""));
  EXPECT_TRUE(fails_at(d, "ground_motion", "both scale and target_peak"));
  EXPECT_TRUE(fails_at(d, "ground_motion.direction", "non-zero"));
}

TEST(ModelValidation, EveryProblemIsReportedNotJustTheFirst) {
  json d = valid_doc();
  d["schema"] = "x";
  d["materials"][0]["E"] = 0;
  d["members"][0]["section"] = "none";
  d["stations"][1]["s"] = -1;
  d["output"]["vtk_interval"] = -1;
  const auto problems = validate(d);
  EXPECT_EQ(problems.size(), 5u);
  for (const Problem& p : problems) EXPECT_EQ(p.str().rfind("check.json: ", 0), 0u) << p.str();
}

TEST(ModelValidation, ModelFromJsonThrowsInputError) {
  json d = valid_doc();
  d["nodes"][0]["xyz"] = {0, 0};
  EXPECT_THROW(memdem::model::model_from_json(d, "check.json", "."), memdem::InputError);
}

}  // namespace

TEST(ModelValidation, ABadNodeIsReportedOnceNotAgainAsAnUnknownReference) {
  // Red team D01/D02/D32: a node with a bad position, or a too short node list, was reported, and then every
  // member, support and load naming it again as an "unknown node" (of "one of the 0 nodes").
  json d = valid_doc();
  d["nodes"][1]["xyz"] = {1, 0};
  std::vector<Problem> problems = validate(d);
  ASSERT_EQ(problems.size(), 1u) << problems.front().str();
  EXPECT_EQ(problems.front().path, "nodes[1].xyz");
  d = valid_doc();
  d["nodes"] = json::array({{{"id", "A"}, {"xyz", {0, 0, 0}}}});
  problems = validate(d);
  EXPECT_TRUE(fails_at(d, "nodes", "at least 2"));
  for (const Problem& p : problems) EXPECT_EQ(p.message.find("one of the 0 nodes"), std::string::npos) << p.str();
  EXPECT_TRUE(fails_at(d, "members[0].nodes[1]", "\"B\""));  // B really is missing
}
