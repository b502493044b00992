// The CalculiX deck writer (ccx_ref/src/deck.cpp, doc/theory.md X1-X3) against a deck written by hand for a
// two-element cantilever, and the refusals of what the mapping cannot express.

#include <gtest/gtest.h>

#include "ccx_ref/ccx.h"
#include "model/errors.h"
#include "model/reader.h"

namespace {

using nlohmann::json;

json tiny() {
  return json::parse(R"js({"schema": "memdem-model/1", "name": "tiny",
    "materials": [{"id": "s", "E": 2.0e11, "G": 8.0e10, "density": 7850}],
    "sections": [{"id": "r", "shape": "rectangle", "b": 0.02, "h": 0.04}],
    "nodes": [{"id": "A", "xyz": [0, 0, 0]}, {"id": "B", "xyz": [2, 0, 0]}],
    "members": [{"id": "m", "nodes": ["A", "B"], "material": "s", "section": "r", "orientation": [0, 0, 1]}],
    "supports": [{"node": "A", "dofs": "fixed"}],
    "masses": [{"node": "B", "mass": 5}],
    "loads": [{"node": "B", "force": [0, 0, -100], "moment": [0, 10, 0]}],
    "analysis": {"type": "static", "load_factors": [0.5, 1]},
    "discretization": {"dem": {"particles_per_member": 3}, "fem": {"elements_per_member": 2}},
    "stations": [{"name": "tip", "node": "B"}, {"name": "q", "member": "m", "s": 0.3}]})js");
}

memdem::model::Model build(const json& doc) { return memdem::model::model_from_json(doc, "tiny.json", "."); }

/// The path of the InputError the model raises in check_supported, or "".
std::string refused_at(const json& doc) {
  try {
    memdem::ccx_ref::check_supported(build(doc));
  } catch (const memdem::InputError& e) {
    return e.problems().at(0).path;
  }
  return "";
}

}  // namespace

TEST(CcxDeck, TwoElementCantileverEqualsTheHandWrittenDeck) {
  // By hand: model nodes first (A = 1, B = 2), then the member's inner nodes at L/4, L/2, 3L/4; B32R elements
  // (end, middle, end); nu = E / (2 G) - 1 = 0.25; RECT b (along the 1-direction = local y = the orientation
  // (0, 0, 1)), h; the mass element after the beams; the six fixed DOFs of A; the stations' nodes (B, and the
  // two nodes around s = 0.3: 0.5 m and 1 m); one NLGEOM step per load factor with the loads x factor.
  const std::string expected = R"(** memdem model 'tiny' for CalculiX 2.20 (doc/theory.md X1-X3), SI units
*HEADING
tiny
*NODE, NSET=NALL
1, 0, 0, 0
2, 2, 0, 0
3, 0.5, 0, 0
4, 1, 0, 0
5, 1.5, 0, 0
*ELEMENT, TYPE=B32R, ELSET=E1
1, 1, 3, 4
*ELEMENT, TYPE=B32R, ELSET=E2
2, 4, 5, 2
*MATERIAL, NAME=M1
*ELASTIC
200000000000, 0.25
*DENSITY
7850
*BEAM SECTION, ELSET=E1, MATERIAL=M1, SECTION=RECT
0.02, 0.04
0, 0, 1
*BEAM SECTION, ELSET=E2, MATERIAL=M1, SECTION=RECT
0.02, 0.04
0, 0, 1
*ELEMENT, TYPE=MASS, ELSET=EM1
3, 2
*MASS, ELSET=EM1
5
*BOUNDARY
1, 1, 1
1, 2, 2
1, 3, 3
1, 4, 4
1, 5, 5
1, 6, 6
*NSET, NSET=NSTATIONS
2
3
4
*STEP, NLGEOM, INC=1000
*STATIC
0.1, 1.0, 1e-6, 1.0
*CLOAD, OP=NEW
2, 5, 5
2, 3, -50
*NODE PRINT, NSET=NSTATIONS
U
*END STEP
*STEP, NLGEOM, INC=1000
*STATIC
0.1, 1.0, 1e-6, 1.0
*CLOAD, OP=NEW
2, 5, 10
2, 3, -100
*NODE PRINT, NSET=NSTATIONS
U
*END STEP
)";
  const auto m = build(tiny());
  EXPECT_EQ(memdem::ccx_ref::write_deck(m, memdem::ccx_ref::mesh(m)), expected);
}

TEST(CcxDeck, ModalDeckAsksForTheModelsModes) {
  json doc = tiny();
  doc["analysis"] = json::parse(R"js({"type": "modal", "n_modes": 4})js");
  doc.erase("loads");
  const auto m = build(doc);
  const std::string d = memdem::ccx_ref::write_deck(m, memdem::ccx_ref::mesh(m));
  EXPECT_NE(d.find("*STEP\n*FREQUENCY\n4\n"), std::string::npos) << d;
  EXPECT_EQ(d.find("NLGEOM"), std::string::npos);
}

TEST(CcxDeck, UnmappedFeaturesAreRefusedWithTheirPath) {
  EXPECT_EQ(refused_at(tiny()), "");
  json d = tiny();
  d["analysis"] = json::parse(R"js({"type": "dynamic", "duration": 1, "dt": "auto"})js");
  EXPECT_EQ(refused_at(d), "analysis.type");
  d = tiny();
  d["sections"][0] = json::parse(R"js({"id": "r", "shape": "general", "A": 1e-3, "Iy": 1e-6, "Iz": 1e-6, "J": 2e-6,
                                          "shear_factor": 1.2})js");
  EXPECT_EQ(refused_at(d), "sections[0].shape");
  d = tiny();
  d["members"][0]["releases"] = json::parse(R"js({"b": ["my", "mz"]})js");  // a propped cantilever
  d["supports"].push_back(json::parse(R"js({"node": "B", "dofs": ["ux", "uy", "uz"]})js"));
  d["loads"][0]["moment"] = {0, 0, 0};
  EXPECT_EQ(refused_at(d), "members[0].releases");
  d = tiny();
  d["gravity"] = {0, 0, -9.81};
  EXPECT_EQ(refused_at(d), "gravity");
  d = tiny();
  d["masses"][0]["inertia"] = {1, 1, 1};
  EXPECT_EQ(refused_at(d), "masses[0].inertia");
}
