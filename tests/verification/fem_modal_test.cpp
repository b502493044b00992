/// Verification of the FEM modal analysis (F5): beam frequencies against benchmarks.md section 4 and the
/// six-storey frame of Qi & Ye 2017 (benchmarks.md 0.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "fem_ref/fem.h"
#include "model/errors.h"
#include "model/reader.h"
#include "verification/fem_models.h"

namespace {

/// A slender planar beam of n members (one element each) along x: every node restrained in uz, rx, ry so
/// only in-plane bending and axial modes remain. r = sqrt(I/A) = 1e-3 m and L = 10 m make rotary inertia
/// negligible (relative effect ~ (beta r / L)^2 < 1e-6).
nlohmann::json planar_beam(int n, bool simply_supported, const char* mass) {
  const double L = 10;
  nlohmann::json nodes = nlohmann::json::array(), members = nlohmann::json::array(),
                 supports = nlohmann::json::array();
  for (int i = 0; i <= n; ++i) {
    nodes.push_back({{"id", i}, {"xyz", {L * i / n, 0, 0}}});
    if (i > 0) members.push_back({{"id", "m" + std::to_string(i)}, {"nodes", {i - 1, i}}, {"section", "s"},
                                  {"material", "steel"}});
    nlohmann::json dofs = {"uz", "rx", "ry"};
    if (simply_supported && (i == 0 || i == n)) dofs = {"ux", "uy", "uz", "rx", "ry"};
    if (!simply_supported && i == 0) dofs = "fixed";
    if (simply_supported && i == n) dofs = {"uy", "uz", "rx", "ry"};
    supports.push_back({{"node", i}, {"dofs", dofs}});
  }
  return {{"schema", "memdem-model/1"},
          {"name", "beam"},
          {"materials", {{{"id", "steel"}, {"E", 2e11}, {"nu", 0.3}, {"density", 7850}}}},
          {"sections", {{{"id", "s"}, {"shape", "general"}, {"A", 1e-4}, {"Iy", 1e-10}, {"Iz", 1e-10},
                         {"J", 2e-10}, {"shear_factor", 1.0}}}},
          {"nodes", nodes},
          {"members", members},
          {"supports", supports},
          {"analysis", {{"type", "modal"}, {"n_modes", 3}}},
          {"discretization", {{"beam_theory", "euler_bernoulli"},
                              {"fem", {{"elements_per_member", 1}, {"mass", mass}}}}}};
}

// The table ratios are printed to 5-6 digits; rotary inertia (absent from the table) is < 1e-6.
constexpr double kTableRelTol = 2e-5;
// Brief: the frame's first two frequencies within 0.2 %, torsion within 1 %.
constexpr double kFrameSwayTol = 2e-3;
constexpr double kFrameTorsionTol = 1e-2;

std::vector<double> freqs(const nlohmann::json& doc, int n_modes) {
  const auto m = fem_test::build(doc);
  return memdem::fem_ref::modal(m, n_modes, {})["modal"]["frequencies_hz"].get<std::vector<double>>();
}

}  // namespace

TEST(FemModal, BeamFrequenciesMatchTheDiscreteHermiteTables) {
  const double EI = 2e11 * 1e-10, rhoA = 7850 * 1e-4, L = 10;
  const double base = std::sqrt(EI / (rhoA * std::pow(L, 4))) / (2 * M_PI);
  const double cant_b2[3] = {3.516015, 22.034492, 61.697214};
  const double ss_b2[3] = {9.869604, 39.478418, 88.826440};
  struct Row { bool ss; const char* mass; double ratio[3]; };
  const Row rows[4] = {{false, "consistent", {1.000002, 1.000080, 1.000608}},
                       {false, "lumped", {0.99288, 0.97581, 0.96080}},
                       {true, "consistent", {1.000016, 1.000260, 1.001287}},
                       {true, "lumped", {0.99998, 0.99969, 0.99817}}};
  for (const Row& r : rows) {
    const std::vector<double> f = freqs(planar_beam(8, r.ss, r.mass), 3);
    for (int k = 0; k < 3; ++k) {
      const double expected = (r.ss ? ss_b2[k] : cant_b2[k]) * base * r.ratio[k];
      EXPECT_NEAR(f[k] / expected, 1.0, kTableRelTol) << (r.ss ? "SS " : "cantilever ") << r.mass << " mode " << k + 1;
    }
  }
}

TEST(FemModal, SixStoreyFrameMatchesThePaper) {
  setenv("MEMDEM_DATA_PATH", MEMDEM_SHARED_DIR "/data/ground_motions", 1);
  memdem::model::Model m = memdem::model::load_model(std::string(MEMDEM_SOURCE_DIR) + "/data/models/frame6_elcentro.json");
  m.discretization.beam_theory = memdem::model::BeamTheory::euler_bernoulli;
  m.discretization.fem_mass = memdem::model::MassMatrix::consistent;
  m.discretization.fem_elements_per_member = 1;
  const nlohmann::json s = memdem::fem_ref::modal(m, 6, {});
  const auto f = s["modal"]["frequencies_hz"].get<std::vector<double>>();
  std::printf("frame6 consistent EB: %.5f %.5f %.5f Hz\n", f[0], f[1], f[2]);
  EXPECT_NEAR(f[0] / 1.0385, 1.0, kFrameSwayTol);
  EXPECT_NEAR(f[1] / 1.0903, 1.0, kFrameSwayTol);
  EXPECT_NEAR(f[2] / 1.2606, 1.0, kFrameTorsionTol);
  // mode 1 sways along x: its x effective mass dominates
  const auto& eff = s["modal"]["effective_mass"][0];
  EXPECT_GT(eff[0].get<double>(), 10 * eff[1].get<double>());
}

TEST(FemModal, MasslessFreeRotationIsRefusedWithAClearError) {
  // density 0 and translational nodal masses only: the free rotations have no inertia, M is singular
  nlohmann::json doc = planar_beam(4, false, "lumped");
  doc["materials"][0]["density"] = 0.0;
  doc["masses"] = nlohmann::json::array();
  for (int i = 1; i <= 4; ++i) doc["masses"].push_back({{"node", i}, {"mass", 10.0}});
  EXPECT_THROW(freqs(doc, 3), memdem::NumericalError);
}

TEST(FemModal, ModalWritesItsOwnSummaryBesideARun) {
  // Guards issue 13, 3 ("modal writes its own summary file"): on 475f249 `memdem modal MODEL -o OUT`
  // replaced OUT/fem/summary.json of a dynamic run in the same folder by a modal summary.
  nlohmann::json doc = fem_test::bend45(4, {1}, 1);
  doc["functions"] = {{{"id", "f"}, {"type", "step"}}};
  doc["loads"][0]["function"] = "f";
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 0.002}, {"dt", "auto"}, {"output_interval", 0.001}};
  const auto out = std::filesystem::temp_directory_path() / "memdem_fem_modal_beside_run";
  std::filesystem::remove_all(out);
  const auto m = fem_test::build(doc);
  memdem::fem_ref::run(m, {out});
  memdem::fem_ref::modal(m, 3, {out});
  auto read = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return in.good() ? nlohmann::json::parse(in) : nlohmann::json();
  };
  const nlohmann::json run_summary = read(out / "fem" / "summary.json"), modal = read(out / "modal" / "summary.json");
  EXPECT_EQ(run_summary.value("analysis", ""), "dynamic");  // the run's summary is untouched
  EXPECT_TRUE(run_summary.contains("dynamic"));
  EXPECT_EQ(modal.value("analysis", ""), "modal");
  ASSERT_TRUE(modal.contains("modal"));
  EXPECT_EQ(modal["modal"]["frequencies_hz"].size(), 3u);
  // a model whose analysis is modal still writes fem/summary.json through run()
  doc["analysis"] = {{"type", "modal"}, {"n_modes", 2}};
  const auto out2 = out / "modal_model";
  memdem::fem_ref::run(fem_test::build(doc), {out2});
  EXPECT_EQ(read(out2 / "fem" / "summary.json").value("analysis", ""), "modal");
  EXPECT_FALSE(std::filesystem::exists(out2 / "modal"));
}
