/// Three-way agreement on the 45-degree bend (issue 15): the DEM, the FEM reference and CalculiX (B32R, its
/// own section properties and kinematics) on data/models/bend45_static.json, each against the continuum
/// solution (Reissner rod, GJ with the published polar J = 1/6, shared/reference/benchmarks.md) and every pair
/// against each other, at P = 300, 450, 600 N.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "ccx_ref/ccx.h"
#include "dem/dem.h"
#include "fem_ref/fem.h"
#include "model/reader.h"
#include "unit/cli_test_util.h"
#include "verification/run_solvers.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Continuum tip positions [cm] (benchmarks.md, "Reissner, GA = 5e6, GJ = 8.3333e5 (main)").
const Eigen::Vector3d kContinuum[3] = {{22.2448, 58.7791, 40.1919}, {18.5082, 52.2386, 48.5029},
                                       {15.6848, 47.1504, 53.4749}};
const Eigen::Vector3d kTip0(29.289321881345245, 70.71067811865474, 0.0);  // [cm]

Eigen::Vector3d tip(const json& summary, std::size_t level) {
  const json& u = summary.at("static").at("levels").at(level).at("stations").at("tip").at("displacement");
  return 100.0 * Eigen::Vector3d(u[0].get<double>(), u[1].get<double>(), u[2].get<double>());  // [cm]
}

}  // namespace

TEST(ThreeWay, BendAgreesBetweenDemFemAndCalculix) {
  const fs::path dir = fs::temp_directory_path() / ("memdem_three_way_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto m = memdem::model::load_model(fs::path(MEMDEM_SOURCE_DIR) / "data/models/bend45_static.json");
  const auto [sd, sf] = memdem::testing::run_dem_and_fem(m, dir);
  const json sc = memdem::ccx_ref::run(m, {dir});
  const char* names[3] = {"dem", "fem", "ccx"};
  for (std::size_t k = 0; k < 3; ++k) {
    const Eigen::Vector3d u[3] = {tip(sd, k), tip(sf, k), tip(sc, k)};
    const double scale = (kContinuum[k] - kTip0).norm();  // the tip's displacement [cm]
    std::printf("P = %.0f N: tip displacement %.3f cm; error against the continuum (relative):", 300 * (1 + 0.5 * k),
                scale);
    for (int s = 0; s < 3; ++s) {
      const double e = (kTip0 + u[s] - kContinuum[k]).norm() / scale;
      std::printf(" %s %.2e", names[s], e);
      // benchmarks.md's suggested tolerance for 8-16 elements; the DEM's 11 particles, the FEM's 8 linear and
      // CalculiX's 8 quadratic elements are all well inside it
      EXPECT_LT(e, 5e-3) << names[s] << " at level " << k;
    }
    std::printf("; pairs:");
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b) {
        const double e = (u[a] - u[b]).norm() / scale;
        std::printf(" %s-%s %.2e", names[a], names[b], e);
        EXPECT_LT(e, 2e-3) << names[a] << " vs " << names[b] << " at level " << k;
      }
    std::printf("\n");
  }
  fs::remove_all(dir);
}

TEST(ThreeWay, CompareWithSolversDemFemCcxWritesTheThreeWayTable) {
  const fs::path dir = memdem::testing::scratch_dir("three_way_cli");
  const std::string model = std::string(MEMDEM_SOURCE_DIR) + "/data/models/bend45_static.json";
  const auto r = memdem::testing::run_memdem("compare '" + model + "' --solvers dem,fem,ccx --no-plots -o out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("three-way (C13"), std::string::npos) << r.out;
  const std::string md = memdem::testing::read_text(dir / "out" / "compare" / "report.md");
  EXPECT_NE(md.find("## Three-way: DEM, FEM, CalculiX (C13)"), std::string::npos);
  const json rep = json::parse(memdem::testing::read_text(dir / "out" / "compare" / "report.json"));
  for (const json& l : rep.at("three_way").at("levels"))
    for (const char* p : {"dem-fem", "dem-ccx", "fem-ccx"}) EXPECT_LT(l.at("C13").at(p).get<double>(), 2e-3) << p;
  EXPECT_TRUE(fs::exists(dir / "out" / "ccx" / "model.inp"));  // the deck is kept for the user
  // a dynamic model cannot go to CalculiX yet: exit 2 naming analysis.type, before anything runs
  const std::string dyn = std::string(MEMDEM_SOURCE_DIR) + "/data/models/bend45_dynamic.json";
  const auto d = memdem::testing::run_memdem("compare '" + dyn + "' --solvers dem,fem,ccx --no-plots -o dyn", dir);
  EXPECT_EQ(d.status, 2) << d.err;
  EXPECT_NE(d.err.find("analysis.type"), std::string::npos) << d.err;
  EXPECT_FALSE(fs::exists(dir / "dyn" / "dem"));
}

TEST(ThreeWay, FrameBendingFrequenciesAgreeWithCalculixAtNuZero) {
  // The six-storey frame (data/models/frame6_elcentro.json) as a modal analysis, 4 elements per member (FEM:
  // consistent mass, converged to 1e-4 here), nu = 0 (G = E/2). The sway modes 1, 2, 4, 5 are bending: they agree
  // to 1e-3. The torsional modes 3 and 6 differ by 1.2 %: CalculiX's expanded square section is stiffer in
  // torsion than the Saint-Venant J = 0.1406 b^4 both other solvers use; given the polar J = b^4 / 6 the FEM
  // matches CalculiX in every mode to 1e-3 (doc/verification.md "Issue 15"). With the model's nu = 0.2 the
  // bending modes differ by 1.4 % (the expanded bricks' Poisson coupling at the joints).
  const fs::path dir = fs::temp_directory_path() / ("memdem_three_way_frame_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  json doc = memdem::model::read_model_json(fs::path(MEMDEM_SOURCE_DIR) / "data/models/frame6_elcentro.json");
  doc["analysis"] = {{"type", "modal"}, {"n_modes", 6}};
  doc["materials"][0] = {{"id", "mat"}, {"E", 4e10}, {"G", 2e10}, {"density", 2500}};
  doc["discretization"]["fem"] = {{"elements_per_member", 4}, {"mass", "consistent"}};
  const auto m = memdem::model::model_from_json(doc, "frame6_modal.json", fs::path(MEMDEM_SOURCE_DIR) / "data/models");
  const json sf = memdem::fem_ref::modal(m, 6, memdem::fem_ref::RunOptions{});
  const json sc = memdem::ccx_ref::run(m, {dir});
  const auto& ff = sf.at("modal").at("frequencies_hz");
  const auto& fc = sc.at("modal").at("frequencies_hz");
  ASSERT_EQ(fc.size(), 6u);
  std::printf("frame modes, FEM (consistent, 4 el.) vs CalculiX (4 B32R), nu = 0:");
  for (std::size_t k = 0; k < 6; ++k) {
    const double f = ff[k].get<double>(), c = fc[k].get<double>(), e = (c - f) / f;
    std::printf(" %zu: %.6g / %.6g Hz (%+.2e)", k + 1, f, c, e);
    if (k == 2 || k == 5)
      EXPECT_NEAR(e, 0.012, 0.004) << "torsional mode " << k + 1;
    else
      EXPECT_LT(std::abs(e), 1e-3) << "bending mode " << k + 1;
  }
  std::printf("\n");
  // the FEM with the polar J of the square 0.3 m sections
  for (auto& sec : doc["sections"]) sec["J"] = std::pow(0.3, 4) / 6;
  const auto mp = memdem::model::model_from_json(doc, "frame6_modal.json", fs::path(MEMDEM_SOURCE_DIR) / "data/models");
  const json sp = memdem::fem_ref::modal(mp, 6, memdem::fem_ref::RunOptions{});
  std::printf("the same, FEM with the polar J:");
  for (std::size_t k = 0; k < 6; ++k) {
    const double f = sp.at("modal").at("frequencies_hz")[k].get<double>(), c = fc[k].get<double>();
    std::printf(" %+.2e", (c - f) / f);
    EXPECT_LT(std::abs((c - f) / f), 1e-3) << "mode " << k + 1 << " with the polar J";
  }
  std::printf("\n");
  fs::remove_all(dir);
}
