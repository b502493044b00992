// Ground-motion components and multi-support excitation in the model (doc/model-schema.md `ground_motion`,
// doc/theory.md D23 / F15): the exact integrals of a record (against closed forms of constant and linear
// accelerations, with a time shift), the sum of components, the support groups turned into ground-driven
// prescribed DOFs, and every refusal with its JSON path.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "model/errors.h"
#include "model/reader.h"

namespace {

namespace fs = std::filesystem;
using memdem::model::Model;
using nlohmann::json;

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("memdem_multi_gm_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& f, const std::string& text) { std::ofstream(f) << text; }

/// A fixed-fixed two-member beam A - M - B along x with a roller R (uz free) hung off B; dynamic.
json beam_doc() {
  return json::parse(R"js({
    "schema": "memdem-model/1", "name": "beam",
    "materials": [{"id": "s", "E": 2.1e11, "G": 8.1e10, "density": 7850}],
    "sections": [{"id": "t", "shape": "tube", "d": 0.2, "t": 0.01}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]}, {"id": "M", "xyz": [2, 0, 0]}, {"id": "B", "xyz": [4, 0, 0]},
              {"id": "R", "xyz": [4, 0, -1]}],
    "members": [{"id": "m1", "nodes": ["A", "M"], "material": "s", "section": "t", "orientation": [0, 0, 1]},
                {"id": "m2", "nodes": ["M", "B"], "material": "s", "section": "t", "orientation": [0, 0, 1]},
                {"id": "m3", "nodes": ["B", "R"], "material": "s", "section": "t", "orientation": [1, 0, 0]}],
    "supports": [{"node": "A", "dofs": "fixed"}, {"node": "B", "dofs": "fixed"},
                 {"node": "R", "dofs": ["rx", "ry", "rz"]}],
    "analysis": {"type": "dynamic", "duration": 1.0, "dt": "auto"},
    "discretization": {"dem": {"particles_per_member": 3}, "fem": {"elements_per_member": 2}}
  })js");
}

Model build(const json& doc, const fs::path& dir) { return memdem::model::model_from_json(doc, "beam.json", dir); }

/// The problems of an invalid document.
std::vector<memdem::Problem> problems(const json& doc, const fs::path& dir) {
  try {
    build(doc, dir);
  } catch (const memdem::InputError& e) {
    return e.problems();
  }
  return {};
}

::testing::AssertionResult fails_at(const json& doc, const fs::path& dir, const std::string& path,
                                    const std::string& needle) {
  std::string all;
  for (const memdem::Problem& p : problems(doc, dir)) {
    all += "\n  " + p.path + ": " + p.message;
    if (p.path == path && p.message.find(needle) != std::string::npos) return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no problem at `" << path << "` containing \"" << needle << "\":" << all;
}

}  // namespace

TEST(ModelGroundMotion, IntegralsAreExactForPiecewiseLinearRecordsWithATimeShift) {
  const fs::path dir = scratch();
  // a = 2 m/s^2 on [0, 1] s, then the record ends; shifted by 0.5 s.
  write(dir / "const.txt", "0 2\n0.25 2\n0.5 2\n0.75 2\n1 2\n");
  // a = 3 t on [0, 2] s (linear).
  write(dir / "lin.txt", "0 0\n0.5 1.5\n1 3\n1.5 4.5\n2 6\n");
  json doc = beam_doc();
  doc["ground_motion"] = json::parse(R"js([
    {"file": "const.txt", "format": "time_value", "units": "m/s2", "direction": [1, 0, 0], "time_shift": 0.5},
    {"file": "lin.txt", "format": "time_value", "units": "m/s2", "direction": [0, 2, 0]}])js");
  const Model m = build(doc, dir);
  ASSERT_EQ(m.ground_motions.size(), 2u);
  EXPECT_FALSE(m.multi_support_excitation());
  const auto& c = m.ground_motions[0];
  const auto& l = m.ground_motions[1];
  EXPECT_EQ(c(0.49), 0.0);
  EXPECT_DOUBLE_EQ(c(0.5), 2.0);
  EXPECT_EQ(c.displacement(0.4), 0.0);
  for (double tau : {0.1, 0.37, 0.8, 1.0}) {
    EXPECT_NEAR(c.velocity(0.5 + tau), 2 * tau, 1e-14) << tau;
    EXPECT_NEAR(c.displacement(0.5 + tau), tau * tau, 1e-14) << tau;
  }
  // after the record: constant velocity (the drift is kept)
  EXPECT_NEAR(c.velocity(2.5), 2.0, 1e-14);
  EXPECT_NEAR(c.displacement(2.5), 1.0 + 2.0 * 1.0, 1e-13);
  for (double t : {0.2, 0.5, 0.9, 1.3, 2.0}) {
    EXPECT_NEAR(l.velocity(t), 1.5 * t * t, 1e-13) << t;
    EXPECT_NEAR(l.displacement(t), 0.5 * t * t * t, 1e-13) << t;
  }
  EXPECT_NEAR(l.peak_displacement(2.0), 4.0, 1e-12);
  // the uniform acceleration is the sum of the components along their unit directions
  const Eigen::Vector3d a = m.ground_acceleration(1.2);
  EXPECT_NEAR(a.x(), 2.0, 1e-14);
  EXPECT_NEAR(a.y(), 3.6, 1e-13);
  EXPECT_EQ(a.z(), 0.0);
  // uniform excitation: no support is driven
  for (const auto& s : m.supports) EXPECT_FALSE(s.ground_driven());
}

TEST(ModelGroundMotion, SupportGroupsBecomeGroundDrivenPrescribedTranslations) {
  const fs::path dir = scratch();
  write(dir / "lin.txt", "0 0\n1 3\n2 6\n");
  json doc = beam_doc();
  doc["ground_motion"] = json::parse(R"js([
    {"file": "lin.txt", "format": "time_value", "units": "m/s2", "direction": [0, 0, 1], "supports": ["B"]},
    {"file": "lin.txt", "format": "time_value", "units": "m/s2", "direction": [1, 0, 0], "scale": 2,
     "time_shift": 0.5}])js");
  const Model m = build(doc, dir);
  ASSERT_TRUE(m.multi_support_excitation());
  const auto& A = m.supports[0];
  const auto& B = m.supports[1];
  const auto& R = m.supports[2];
  // A: moved by the second component only (no support list: every support); B by both
  EXPECT_TRUE(A.ground_driven());
  EXPECT_TRUE(B.ground_driven());
  EXPECT_FALSE(R.ground_driven());  // no fixed translation: the ground moves fixed translations only
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(B.prescribed[c]);
    EXPECT_EQ(B.prescribed_function[c], memdem::model::kGroundMotionFunction);
    EXPECT_EQ(B.prescribed_static(c, 1.0), 0.0);  // statics (a permanent level): the ground at rest
    EXPECT_FALSE(B.prescribed[3 + c]);
  }
  const double t = 1.7, d1 = 0.5 * t * t * t, d2 = 2 * 0.5 * std::pow(t - 0.5, 3);
  EXPECT_NEAR(B.prescribed_at(m, 2, t), d1, 1e-13);
  EXPECT_NEAR(B.prescribed_at(m, 0, t), d2, 1e-13);
  EXPECT_NEAR(A.prescribed_at(m, 0, t), d2, 1e-13);
  EXPECT_EQ(A.prescribed_at(m, 2, t), 0.0);
  EXPECT_NEAR(m.ground_velocity_at(B.node, t).z(), 1.5 * t * t, 1e-13);
  EXPECT_NEAR(m.ground_acceleration_at(B.node, t).x(), 2 * 3 * (t - 0.5), 1e-13);
  // a static analysis keeps the supports fixed (no ground motion in statics)
  doc["analysis"] = json::parse(R"js({"type": "static", "load_factors": [1]})js");
  doc["loads"] = json::parse(R"js([{"node": "M", "force": [0, 0, -1]}])js");
  const Model s = build(doc, dir);
  for (const auto& sp : s.supports) EXPECT_FALSE(sp.ground_driven());
}

TEST(ModelGroundMotion, RefusalsNameThePath) {
  const fs::path dir = scratch();
  write(dir / "lin.txt", "0 0\n1 3\n2 6\n");
  const json comp = json::parse(R"js({"file": "lin.txt", "format": "time_value", "units": "m/s2",
                                      "direction": [0, 0, 1]})js");
  json doc = beam_doc();
  doc["ground_motion"] = {comp, comp};
  ASSERT_TRUE(problems(doc, dir).empty()) << problems(doc, dir)[0].message;  // the base is valid
  doc["ground_motion"] = json::array();
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion", "empty array"));
  doc["ground_motion"] = comp;
  doc["ground_motion"]["supports"] = {"B"};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion.supports", "needs the array form"));
  json c = comp;
  c["supports"] = {"Q"};
  doc["ground_motion"] = {c};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion[0].supports[0]", "unknown node"));
  c["supports"] = {"M"};
  doc["ground_motion"] = {c};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion[0].supports[0]", "no fixed translation"));
  c["supports"] = {"R"};
  doc["ground_motion"] = {c};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion[0].supports[0]", "no fixed translation"));
  c["supports"] = {"B", "B"};
  doc["ground_motion"] = {c};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion[0].supports[1]", "twice"));
  c["supports"] = json::array();
  doc["ground_motion"] = {c};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion[0].supports", "non-empty array"));
  c = comp;
  c["time_shift"] = -0.1;
  doc["ground_motion"] = {c};
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion[0].time_shift", "-0.1"));
  // multi-support with implicit stiffness damping, and with springs on a moved support
  c = comp;
  c["supports"] = {"B"};
  doc["ground_motion"] = {c};
  doc["damping"] = json::parse(R"js({"type": "rayleigh", "alpha": 0, "beta": 1e-4, "integration": "implicit"})js");
  EXPECT_TRUE(fails_at(doc, dir, "damping.integration", "multi-support"));
  doc.erase("damping");
  doc["supports"][1] = json::parse(R"js({"node": "B", "dofs": ["ux", "uy", "uz", "rx", "ry"],
                                         "springs": [0, 0, 0, 0, 0, 1e6]})js");
  EXPECT_TRUE(fails_at(doc, dir, "ground_motion", "support springs under a moving ground"));
  // prescribed displacements with a ground motion stay refused
  doc = beam_doc();
  doc["ground_motion"] = {comp};
  doc["supports"][1] = json::parse(R"js({"node": "B", "dofs": ["ux", "uy", "rx", "ry", "rz"],
                                         "prescribed": {"uz": {"value": 0}}})js");
  EXPECT_TRUE(fails_at(doc, dir, "supports", "prescribed support displacements with a ground_motion"));
}
