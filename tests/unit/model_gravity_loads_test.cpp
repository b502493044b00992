// The reader's `gravity`, `member_loads` and `permanent` keys (doc/model-schema.md; issue 14 item 1) and the
// load interpretation of model/member_loads.h (THEORY 1.7a).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "model/member_loads.h"
#include "model/reader.h"

namespace {

using namespace memdem::model;
using memdem::Problem;
using json = nlohmann::json;

json doc() {
  return {{"schema", "memdem-model/1"},
          {"name", "loads"},
          {"units", {{"length", "cm"}, {"force", "kN"}}},
          {"materials", {{{"id", "m"}, {"E", 2.1e4}, {"G", 8e3}, {"density", 7.85e-3}}}},
          {"sections", {{{"id", "s"}, {"shape", "rectangle"}, {"b", 10}, {"h", 10}}}},
          {"nodes", {{{"id", "A"}, {"xyz", {0, 0, 0}}}, {{"id", "B"}, {"xyz", {300, 0, 400}}}}},
          {"members", {{{"id", "m1"}, {"nodes", {"A", "B"}}, {"section", "s"}, {"material", "m"},
                        {"orientation", {0, 1, 0}}}}},
          {"supports", {{{"node", "A"}, {"dofs", "fixed"}}}},
          {"functions", {{{"id", "f"}, {"type", "constant"}, {"value", 2}}}},
          {"analysis", {{"type", "static"}, {"load_factors", {1}}}},
          {"discretization", {{"dem", {{"particles_per_member", 5}}}, {"fem", {{"elements_per_member", 2}}}}}};
}

std::vector<Problem> problems(const json& d) { return validate_model(d, "check.json", "."); }

void expect_problem(const json& d, const std::string& path, const std::string& words) {
  const auto ps = problems(d);
  bool found = false;
  for (const auto& p : ps)
    if (p.path == path && p.message.find(words) != std::string::npos) found = true;
  std::string all;
  for (const auto& p : ps) all += "\n  " + p.str();
  EXPECT_TRUE(found) << "expected a problem at " << path << " with \"" << words << "\"; got" << all;
}

}  // namespace

TEST(ModelGravityLoads, ReadsGravityMemberLoadsAndPermanentFlagsInSI) {
  json d = doc();
  d["gravity"] = {0, 0, -981};  // cm/s^2
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, -0.02}}, {"length", "projected"}, {"permanent", true}},
                       {{"member", "m1"}, {"q", {0, 0.01, 0}}, {"axes", "local"}, {"function", "f"}}};
  d["loads"] = {{{"node", "B"}, {"force", {1, 0, 0}}, {"permanent", true}}};
  const Model m = model_from_json(d, "check.json", ".");
  EXPECT_NEAR(m.gravity.z(), -9.81, 1e-12);
  ASSERT_EQ(m.member_loads.size(), 2u);
  EXPECT_NEAR(m.member_loads[0].q.z(), -2000.0, 1e-9);  // 0.02 kN/cm = 2000 N/m
  EXPECT_EQ(m.member_loads[0].length, LoadLength::projected);
  EXPECT_TRUE(m.member_loads[0].permanent);
  EXPECT_EQ(m.member_loads[1].axes, LoadAxes::local);
  EXPECT_EQ(m.member_loads[1].function, 0);
  EXPECT_FALSE(m.member_loads[1].permanent);
  EXPECT_TRUE(m.loads[0].permanent);
  EXPECT_TRUE(has_permanent_loads(m));
  EXPECT_TRUE(has_variable_loads(m));
  // Interpretation: the member rises 4 in 5 (sin 0.8, cos 0.6); projected vertical q: q cos(a) per true length.
  const Eigen::Vector3d t(0.6, 0, 0.8);
  EXPECT_NEAR(member_load_per_length(m, m.member_loads[0], t, 0.5).z(), -2000.0 * 0.6, 1e-9);
  // Local axes: x = t, y = global y, z = x cross y = (-0.8, 0, 0.6); q = 1000 N/m along local y.
  const Eigen::Vector3d ql = member_load_per_length(m, m.member_loads[1], t, 0.5);
  EXPECT_NEAR((ql - Eigen::Vector3d(0, 1000, 0)).norm(), 0.0, 1e-9);
}

TEST(ModelGravityLoads, WithoutLoadsThereIsNothingPermanent) {
  const Model m = model_from_json(doc(), "check.json", ".");
  EXPECT_FALSE(has_permanent_loads(m));
  EXPECT_FALSE(has_variable_loads(m));
  EXPECT_EQ(m.gravity, Eigen::Vector3d::Zero());
}

TEST(ModelGravityLoads, BadValuesNameTheirPath) {
  json d = doc();
  d["gravity"] = {0, 0};
  expect_problem(d, "gravity", "3");
  d = doc();
  d["member_loads"] = {{{"member", "nope"}, {"q", {0, 0, -1}}}};
  expect_problem(d, "member_loads[0].member", "unknown member");
  d = doc();
  d["member_loads"] = {{{"member", "m1"}}};
  expect_problem(d, "member_loads[0].q", "missing");
  d = doc();
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, -1}}, {"axes", "local"}, {"length", "projected"}}};
  expect_problem(d, "member_loads[0].length", "needs axes \"global\"");
  d = doc();
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, 0}}, {"length", "projected"}}};
  expect_problem(d, "member_loads[0].q", "non-zero");
  d = doc();
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, -1}}, {"axes", "member"}}};
  expect_problem(d, "member_loads[0].axes", "");
  d = doc();
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, -1}}, {"function", "f"}, {"permanent", true}}};
  expect_problem(d, "member_loads[0].function", "permanent");
  d = doc();
  d["loads"] = {{{"node", "B"}, {"force", {1, 0, 0}}, {"function", "f"}, {"permanent", true}}};
  expect_problem(d, "loads[0].function", "permanent");
  d = doc();
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, -1}}, {"extra", 1}}};
  expect_problem(d, "member_loads[0].extra", "");
}

TEST(ModelGravityLoads, LocalAxesAreRefusedOnArcs) {
  json d = doc();
  d["members"][0]["type"] = "arc";
  d["members"][0]["through"] = {200, 0, 300};
  d["member_loads"] = {{{"member", "m1"}, {"q", {0, 0, -1}}, {"axes", "local"}}};
  expect_problem(d, "member_loads[0].axes", "arc");
}

TEST(ModelGravityLoads, TheFrameGravityVariantIsThePapersFrameWithGravity) {
  setenv("MEMDEM_DATA_PATH", MEMDEM_SHARED_DIR "/data/ground_motions", 1);
  const std::filesystem::path dir = std::filesystem::path(MEMDEM_SOURCE_DIR) / "data" / "models";
  const Model a = load_model(dir / "frame6_elcentro.json"), b = load_model(dir / "frame6_elcentro_gravity.json");
  EXPECT_EQ(a.gravity, Eigen::Vector3d::Zero());  // the paper's "mass only" setting
  EXPECT_EQ(b.gravity, Eigen::Vector3d(0, 0, -9.81));
  EXPECT_EQ(a.nodes, b.nodes);
  ASSERT_EQ(a.members.size(), b.members.size());
  EXPECT_EQ(a.supports.size(), b.supports.size());
  EXPECT_EQ(a.ground_motions[0].acc, b.ground_motions[0].acc);
  EXPECT_EQ(a.damping.alpha, b.damping.alpha);
  EXPECT_EQ(a.damping.beta, b.damping.beta);
  EXPECT_EQ(a.analysis.duration, b.analysis.duration);
}
