/// Reading model files into the SI model: unit conversion, every block of the schema, overrides, file errors.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "model/reader.h"

namespace {

namespace fs = std::filesystem;
using memdem::InputError;
using memdem::model::Model;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
/// Unit conversion is one or two multiplications by exact-ish factors: a few ulps relative.
constexpr double kConversion = 1e-14;
/// Arc geometry from decimal node coordinates given to 16 digits.
constexpr double kGeometry = 1e-12;

/// The 45-degree bend as published (cm, N, kg): R = 100 cm, 1 cm x 1 cm, E = 1e7 N/cm^2, G = 5e6 N/cm^2,
/// density 2.54e-2 kg/cm^3, the literature's J = 1/6 cm^4; tip load 300 N along z.
json bend_doc() {
  return json::parse(R"js({
    "schema": "memdem-model/1",
    "name": "bend45",
    "description": "45-degree bend (Bathe & Bolourchi 1979)",
    "units": {"length": "cm", "force": "N", "mass": "kg", "time": "s"},
    "materials": [{"id": "mat", "E": 1.0e7, "G": 5.0e6, "density": 2.54e-2}],
    "sections": [{"id": "sq", "shape": "rectangle", "b": 1, "h": 1, "J": 0.16666666666666666}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]},
              {"id": 2, "xyz": [29.28932188134524, 70.71067811865476, 0]}],
    "members": [{"id": "arc", "type": "arc", "nodes": ["A", "2"], "center": [100, 0, 0],
                 "section": "sq", "material": "mat", "orientation": [0, 0, 1]}],
    "supports": [{"node": "A", "dofs": "fixed"}],
    "functions": [{"id": "impact", "type": "ramp", "t_ramp": 0.02, "t_end": 0.1}],
    "loads": [{"node": 2, "force": [0, 0, 300], "function": "impact"}],
    "damping": {"type": "rayleigh", "xi": 0.05, "omega0": 6.525},
    "analysis": {"type": "static", "load_factors": [1, 1.5, 2],
                 "dem": {"dt_safety": 0.5, "static_max_steps": 1000}, "fem": {"load_steps": 10}},
    "discretization": {"dem": {"particles_per_member": 11}, "fem": {"elements_per_member": 8}},
    "stations": [{"name": "tip", "node": 2}, {"name": "mid", "member": "arc", "s": 0.5}],
    "output": {"vtk_interval": 0.01}
  })js");
}

/// A fresh folder for this test's files.
fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("memdem_reader_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

TEST(ModelReader, BendInCentimetresLoadsWithSiNumbers) {
  const fs::path dir = temp_dir("bend");
  const fs::path file = write(dir / "bend.json", bend_doc().dump(2));
  const Model m = memdem::model::load_model(file);
  EXPECT_EQ(m.name, "bend45");
  EXPECT_EQ(m.source_file, file.string());
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_NEAR(m.materials[0].E, 1e11, 1e11 * kConversion);
  EXPECT_NEAR(m.materials[0].G, 5e10, 5e10 * kConversion);
  EXPECT_NEAR(m.materials[0].density, 25400, 25400 * kConversion);
  ASSERT_EQ(m.sections.size(), 1u);
  EXPECT_NEAR(m.sections[0].A, 1e-4, 1e-4 * kConversion);
  EXPECT_NEAR(m.sections[0].Iy, 1e-8 / 12, 1e-8 / 12 * kConversion);
  EXPECT_NEAR(m.sections[0].J, 1e-8 / 6, 1e-8 / 6 * kConversion);  // the override, not 0.1406e-8
  EXPECT_DOUBLE_EQ(m.sections[0].shear_factor, 6.0 / 5.0);
  ASSERT_EQ(m.nodes.size(), 2u);
  EXPECT_EQ(m.node_ids[1], "2");  // integer id compared as its decimal string
  EXPECT_NEAR(m.nodes[1].y(), 0.7071067811865476, kGeometry);
  ASSERT_EQ(m.members.size(), 1u);
  const auto& mem = m.members[0];
  EXPECT_EQ(mem.type, memdem::model::MemberType::arc);
  EXPECT_NEAR(mem.arc_radius, 1.0, kGeometry);
  EXPECT_NEAR(mem.arc_angle, kPi / 4, kGeometry);
  EXPECT_NEAR(memdem::model::member_length(m, mem), kPi / 4, kGeometry);
  EXPECT_TRUE(mem.arc_center.isApprox(Eigen::Vector3d(1, 0, 0), kGeometry));
  ASSERT_EQ(m.supports.size(), 1u);
  for (bool f : m.supports[0].fixed) EXPECT_TRUE(f);
  ASSERT_EQ(m.loads.size(), 1u);
  EXPECT_EQ(m.loads[0].node, 1);
  EXPECT_EQ(m.loads[0].function, 0);
  EXPECT_DOUBLE_EQ(m.loads[0].force.z(), 300.0);  // N stays N
  EXPECT_NEAR(m.functions[0](0.01), 0.5, 1e-12);
  EXPECT_EQ(m.damping.type, memdem::model::DampingType::rayleigh);
  EXPECT_NEAR(m.damping.alpha, 0.05 * 6.525, 1e-15);  // eq. (25)
  EXPECT_NEAR(m.damping.beta, 0.05 / 6.525, 1e-15);
  EXPECT_EQ(m.analysis.type, memdem::model::AnalysisType::static_);
  EXPECT_EQ(m.analysis.load_factors.size(), 3u);
  EXPECT_DOUBLE_EQ(m.analysis.dem.dt_safety, 0.5);
  EXPECT_EQ(m.analysis.dem.static_max_steps, 1000);
  EXPECT_EQ(m.analysis.fem.load_steps, 10);
  EXPECT_EQ(m.discretization.dem_particles_per_member, 11);
  EXPECT_EQ(m.discretization.fem_elements_per_member, 8);
  ASSERT_EQ(m.stations.size(), 2u);
  EXPECT_EQ(m.stations[0].node, 1);
  EXPECT_EQ(m.stations[1].member, 0);
  EXPECT_DOUBLE_EQ(m.stations[1].s, 0.5);
  EXPECT_DOUBLE_EQ(m.output.vtk_interval, 0.01);
}

TEST(ModelReader, PoissonRatioGivesTheShearModulus) {
  json doc = bend_doc();
  doc["materials"][0].erase("G");
  doc["materials"][0]["nu"] = 0.25;
  const Model m = memdem::model::model_from_json(doc, "bend.json", ".");
  EXPECT_NEAR(m.materials[0].G, 1e11 / 2.5, 1e11 / 2.5 * kConversion);
}

TEST(ModelReader, DefaultOrientationIsGlobalZOrXForVerticalMembers) {
  json doc = bend_doc();
  doc.erase("units");
  doc["nodes"] = json::parse(R"js([{"id": "A", "xyz": [0, 0, 0]}, {"id": "B", "xyz": [0, 0, 3]},
                                  {"id": "C", "xyz": [4, 0, 3]}])js");
  doc["members"] = json::parse(R"js([{"id": "col", "nodes": ["A", "B"], "section": "sq", "material": "mat"},
                                    {"id": "beam", "nodes": ["B", "C"], "section": "sq", "material": "mat"}])js");
  doc["loads"][0]["node"] = "C";
  doc["stations"] = json::array();
  const Model m = memdem::model::model_from_json(doc, "frame.json", ".");
  EXPECT_TRUE(m.members[0].orientation.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(m.members[1].orientation.isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(ModelReader, DynamicAnalysisWithAutoDtAndDefaultOutputInterval) {
  json doc = bend_doc();
  doc["analysis"] = json::parse(R"js({"type": "dynamic", "duration": 0.3, "dt": "auto"})js");
  doc["damping"] = json::parse(R"js({"type": "rayleigh", "xi": 0.02, "omega0": "auto"})js");
  const Model m = memdem::model::model_from_json(doc, "bend.json", ".");
  EXPECT_EQ(m.analysis.type, memdem::model::AnalysisType::dynamic);
  EXPECT_FALSE(m.analysis.dt.has_value());
  EXPECT_NEAR(m.analysis.output_interval, 0.3 / 1000, 1e-18);
  EXPECT_TRUE(m.damping.omega0_auto);
  EXPECT_DOUBLE_EQ(m.damping.xi, 0.02);
}

TEST(ModelReader, GroundMotionIsConvertedScaledAndClipped) {
  const fs::path dir = temp_dir("gm");
  // 11 samples at 0.1 s, in g; the peak is -0.5 g at sample 3.
  write(dir / "rec.dat", "# test record\n0 0.1 0.2 -0.5\n0.25 0 0 0\n0.1 0.1 0.1\n");
  json doc = bend_doc();
  doc["ground_motion"] = json::parse(R"js({"file": "rec.dat", "format": "values", "dt": 0.1, "units": "g",
                                         "target_peak": 1.5, "direction": [2, 0, 0], "duration": 0.45})js");
  const Model m = memdem::model::model_from_json(doc, "bend.json", dir);
  ASSERT_EQ(m.ground_motions.size(), 1u);
  const auto& g = m.ground_motions[0];
  EXPECT_DOUBLE_EQ(g.dt, 0.1);
  EXPECT_NEAR(g.scale, 3.0, 1e-15);  // 1.5 g / 0.5 g
  EXPECT_TRUE(g.direction.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(g.duration, 0.45, 1e-15);
  ASSERT_EQ(g.acc.size(), 6u);  // samples up to the first one at or after 0.45 s
  EXPECT_NEAR(g.acc[3], -1.5 * 9.80665, 1e-12);
  EXPECT_NEAR(g(0.35), 0.5 * (-1.5 + 0.75) * 9.80665, 1e-12);  // linear between samples
  EXPECT_EQ(g(0.5), 0.0);  // after `duration`
}

TEST(ModelReader, GroundMotionFallsBackToMemdemDataPath) {
  const fs::path dir = temp_dir("gm_path"), data = temp_dir("gm_data");
  write(data / "r2.txt", "0 0.0\n0.01 1.0\n0.02 -2.0\n");
  json doc = bend_doc();
  doc["ground_motion"] = json::parse(R"js({"file": "r2.txt", "format": "time_value", "units": "m/s2",
                                         "scale": 2, "direction": [0, 1, 0]})js");
  setenv("MEMDEM_DATA_PATH", data.c_str(), 1);
  const Model m = memdem::model::model_from_json(doc, "bend.json", dir);
  unsetenv("MEMDEM_DATA_PATH");
  ASSERT_EQ(m.ground_motions.size(), 1u);
  EXPECT_NEAR(m.ground_motions[0].acc[2], -4.0, 1e-15);
  EXPECT_NEAR(m.ground_motions[0].duration, 0.02, 1e-15);
}

TEST(ModelReader, MassesMomentsAndFunctionsConvertFromFileUnits) {
  json doc = bend_doc();  // cm, N, kg
  doc["masses"] = json::parse(R"js([{"node": "A", "mass": 2, "inertia": [1, 2, 3]}])js");
  doc["loads"][0]["moment"] = {0, 100, 0};
  doc["functions"].push_back(json::parse(R"js({"id": "tab", "type": "table", "after": "zero",
                                               "points": [[0, 0], [1, 2], [1, 5], [2, 5]]})js"));
  doc["functions"].push_back(json::parse(R"js({"id": "st", "type": "step", "t_start": 0.5, "t_end": 1})js"));
  const Model m = memdem::model::model_from_json(doc, "bend.json", ".");
  EXPECT_DOUBLE_EQ(m.masses[0].mass, 2.0);
  EXPECT_NEAR(m.masses[0].inertia.y(), 2e-4, 2e-4 * kConversion);  // kg cm^2 -> kg m^2
  EXPECT_NEAR(m.loads[0].moment.y(), 1.0, kConversion);             // N cm -> N m
  ASSERT_EQ(m.functions.size(), 3u);
  EXPECT_EQ(m.functions[1].type, memdem::model::FunctionType::table);
  EXPECT_FALSE(m.functions[1].hold_after);
  EXPECT_DOUBLE_EQ(m.functions[1](0.5), 1.0);
  EXPECT_DOUBLE_EQ(m.functions[1](1.0), 5.0);  // the jump: the later value
  EXPECT_DOUBLE_EQ(m.functions[1](3.0), 0.0);  // after: zero
  EXPECT_EQ(m.functions[2].type, memdem::model::FunctionType::step);
  EXPECT_DOUBLE_EQ(m.functions[2](0.75), 1.0);
  EXPECT_DOUBLE_EQ(m.functions[2](1.0), 0.0);
}

TEST(ModelReader, RecordUnitsAreIndependentOfTheModelLengthUnit) {
  const fs::path dir = temp_dir("gm_units");
  write(dir / "rec.dat", "1 2 3\n");
  json doc = bend_doc();  // lengths in cm, but the record says m/s2
  doc["ground_motion"] = json::parse(R"js({"file": "rec.dat", "format": "values", "dt": 0.5, "units": "m/s2",
                                           "direction": [0, 0, 1]})js");
  const Model m = memdem::model::model_from_json(doc, "bend.json", dir);
  ASSERT_EQ(m.ground_motions.size(), 1u);
  EXPECT_DOUBLE_EQ(m.ground_motions[0].acc[2], 3.0);
  EXPECT_DOUBLE_EQ(m.ground_motions[0].scale, 1.0);
  EXPECT_DOUBLE_EQ(m.ground_motions[0].duration, 1.0);
}

TEST(ModelReader, OverridesChangeValuesByDottedPath) {
  const fs::path dir = temp_dir("override");
  const fs::path file = write(dir / "bend.json", bend_doc().dump());
  const std::vector<memdem::model::Override> overrides = {
      memdem::model::parse_override("discretization.dem.particles_per_member=21"),
      memdem::model::parse_override("loads[0].force[2]=-450"),
      memdem::model::parse_override("description=a plain string, not JSON"),
  };
  const Model m = memdem::model::load_model(file, overrides);
  EXPECT_EQ(m.discretization.dem_particles_per_member, 21);
  EXPECT_DOUBLE_EQ(m.loads[0].force.z(), -450.0);
  EXPECT_EQ(m.description, "a plain string, not JSON");
}

TEST(ModelReader, OverrideWithANewLastKeyIsJudgedByValidation) {
  const fs::path dir = temp_dir("override_new");
  const fs::path file = write(dir / "bend.json", bend_doc().dump());
  const json doc = memdem::model::read_model_json(file, {memdem::model::parse_override("analysis.dem.colour=1")});
  EXPECT_EQ(doc["analysis"]["dem"]["colour"], 1);
  const auto problems = memdem::model::validate_model(doc, "bend.json", dir);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "analysis.dem.colour");
}

TEST(ModelReader, OverrideThroughAMissingIntermediateNamesTheOverride) {
  const fs::path dir = temp_dir("override_bad");
  const fs::path file = write(dir / "bend.json", bend_doc().dump());
  for (const std::string arg : {"analysis.nothing.here=1", "loads[7].force[2]=1", "loads.force=1"}) {
    try {
      memdem::model::read_model_json(file, {memdem::model::parse_override(arg)});
      ADD_FAILURE() << "no error for " << arg;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(arg), std::string::npos) << e.what();
    }
  }
}

TEST(ModelReader, OverrideCreatesAnOptionalBlockTheFileLeftOut) {
  const fs::path dir = temp_dir("override_block");
  json d = bend_doc();
  d.erase("output");
  const fs::path file = write(dir / "bend.json", d.dump());
  const json doc =
      memdem::model::read_model_json(file, {memdem::model::parse_override("output.vtk_interval=0.01")});
  EXPECT_EQ(doc["output"]["vtk_interval"], 0.01);
  EXPECT_TRUE(memdem::model::validate_model(doc, "bend.json", dir).empty());
}

TEST(ModelReader, MalformedOverrideArgumentsAreRejected) {
  EXPECT_THROW(memdem::model::parse_override("no_equals_sign"), InputError);
  EXPECT_THROW(memdem::model::parse_override("=5"), InputError);
  EXPECT_THROW(memdem::model::parse_override("a..b=5"), InputError);
  EXPECT_THROW(memdem::model::parse_override("a[x]=5"), InputError);
  const auto o = memdem::model::parse_override("analysis.dt=auto");
  EXPECT_EQ(o.path, "analysis.dt");
  EXPECT_EQ(o.value, "auto");
}

TEST(ModelReader, MissingFileIsAnInputErrorNamingIt) {
  const fs::path missing = temp_dir("missing") / "nope.json";
  try {
    memdem::model::read_model_json(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.json"), std::string::npos);
  }
}

TEST(ModelReader, JsonSyntaxErrorReportsLineAndColumn) {
  const fs::path file = write(temp_dir("syntax") / "bad.json", "{\n  \"schema\": \"memdem-model/1\",\n  \"name\": }\n");
  try {
    memdem::model::read_model_json(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "line 3, column 11") << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

TEST(ModelReader, NumberBeyondDoubleRangeIsAnInputErrorWithItsLine) {
  const fs::path file = write(temp_dir("overflow") / "big.json", "{\n  \"schema\": \"memdem-model/1\",\n  \"x\": 1e400}\n");
  try {
    memdem::model::read_model_json(file);
    FAIL() << "no error";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "line 3, column 8") << e.what();
    EXPECT_NE(e.problems()[0].message.find("1e400"), std::string::npos) << e.what();
  }
}

TEST(ModelReader, ModelFromJsonThrowsEveryProblem) {
  json doc = bend_doc();
  doc["materials"][0]["E"] = -1;
  doc["sections"][0]["b"] = 0;
  doc["stations"][1]["s"] = 2;
  try {
    memdem::model::model_from_json(doc, "bend.json", ".");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems().size(), 3u) << e.what();
  }
}

}  // namespace
