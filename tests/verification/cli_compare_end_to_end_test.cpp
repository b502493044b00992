// End to end: `memdem compare` on the small cantilever (matched and converged modes, closed-form reference,
// plots and their data), `memdem converge` on a 3-level particle study (observed DEM order asserted), and the
// same study on 2 MPI ranks giving the serial tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "unit/cli_test_util.h"

namespace memdem::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kModels = fs::path(MEMDEM_SOURCE_DIR) / "data" / "models";
const fs::path kStudies = fs::path(MEMDEM_SOURCE_DIR) / "data" / "studies";

json read_json(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return json::parse(in);
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// A PNG file of real content: the 8-byte signature and more than a blank canvas' worth of bytes.
void expect_png(const fs::path& p) {
  ASSERT_TRUE(fs::exists(p)) << p;
  std::ifstream in(p, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG") << p;
  constexpr std::uintmax_t min_png_bytes = 10000;  // a 150-dpi figure with curves; an empty axes is ~ 5 kB
  EXPECT_GT(fs::file_size(p), min_png_bytes) << p;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0 ||
         std::system("python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
}

// Cantilever of data/models/cantilever.json: L = 1 m, 0.02 x 0.02 m, E = 210 GPa, nu = 0.3, tip force 8.4 N
// along -z; Timoshenko closed form w = P L^3 / (3 E I) + alpha_s P L / (G A), alpha_s = 6/5 (rectangle).
double cantilever_tip_deflection() {
  const double P = 8.4, L = 1.0, E = 210e9, G = E / (2 * 1.3), b = 0.02, A = b * b, I = b * b * b * b / 12;
  return P * L * L * L / (3 * E * I) + 1.2 * P * L / (G * A);
}

TEST(CompareCli, MatchedStaticCantileverAgreesAndReportsClosedForm) {
  const fs::path dir = scratch_dir("compare_static");
  {
    std::ofstream csv(dir / "cantilever_closed_form.csv");
    csv << "# source: Timoshenko closed form of the tip deflection\nP_N,uz_m\n8.4," << std::setprecision(17)
        << -cantilever_tip_deflection() << "\n";
    std::ofstream spec(dir / "spec.json");
    spec << R"({"file": "cantilever_closed_form.csv", "label": "closed_form", "station": "tip",
                "quantity": "displacement", "load": "P_N", "load_per_factor": 8.4, "z": "uz_m"})";
  }
  const ProgramResult r = run_memdem("compare " + quoted(kModels / "cantilever.json") +
                                         " --set discretization.dem.particles_per_member=6 -o out --reference spec.json",
                                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json report = read_json(dir / "out" / "compare" / "report.json");
  EXPECT_EQ(report["mode"], "matched");
  EXPECT_EQ(report["verdict"], "within") << report["flags"].dump();
  EXPECT_TRUE(report["agreement_ok"].get<bool>()) << report["flags"].dump();
  EXPECT_EQ(report["runs"]["fem"]["n_elements"], 5);  // one element per bond
  const json& tip = report["static"]["levels"][0]["stations"]["tip"];
  // The DEM relaxes to a residual of 1e-6 of the load; its displacements are then within ~1e-6 relative.
  constexpr double matched_linear_tol = 1e-5;
  EXPECT_LT(tip["C2"].get<double>(), matched_linear_tol);
  EXPECT_LE(tip["C2"].get<double>(), report["expected_agreement"]["static_C2"].get<double>());
  EXPECT_LT(report["static"]["levels"][0]["C8"].get<double>(), matched_linear_tol);
  EXPECT_EQ(report["static"]["levels"][0]["C8_nodes"], 6);
  // Both against the closed form: one Timoshenko element per bond is exact at the nodes for a tip load; what
  // remains is the relaxation tolerance (DEM) and the geometric nonlinearity (w/L)^2 ~ 1e-6 of both.
  ASSERT_EQ(report["published"].size(), 1u);
  const json& pub = report["published"][0];
  EXPECT_EQ(pub["label"], "closed_form");
  constexpr double closed_form_tol = 1e-4;
  EXPECT_LT(pub["dem_C2"].get<double>(), closed_form_tol);
  EXPECT_LT(pub["fem_C2"].get<double>(), closed_form_tol);
  EXPECT_NE(r.out.find("closed_form"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "compare" / "report.md"));
  EXPECT_NE(read_text(dir / "out" / "compare" / "report.md").find("| 1 | tip |"), std::string::npos);

  // The plot data hold the reported numbers.
  const auto rows = read_csv(dir / "out" / "compare" / "static_curve.csv");
  bool found = false;
  for (const auto& row : rows)
    if (row.size() >= 9 && row[0] == "dem" && row[1] == "tip") {
      EXPECT_EQ(std::stod(row[8]), tip["dem"]["displacement"][2].get<double>());  // round-trip digits
      found = true;
    }
  EXPECT_TRUE(found);
  if (have_matplotlib()) {
    expect_png(dir / "out" / "compare" / "static_tip.png");
    expect_png(dir / "out" / "compare" / "deformed.png");
    EXPECT_TRUE(fs::exists(dir / "out" / "compare" / "static_tip.svg"));
    expect_png(dir / "out" / "compare" / "member_diagram.png");  // C11: N and M along the member line
  } else {
    GTEST_LOG_(WARNING) << "matplotlib missing: plot files not checked";
  }
}

/// The dynamic cantilever of the tests: a sudden tip force, undamped, two fundamental periods (0.12 s), output
/// every 0.25 ms, 9 particles; `fem_dt` the FEM reference's step ("" for the model's auto step).
std::string dynamic_cantilever(const std::string& fem_dt) {
  return "compare " + quoted(kModels / "cantilever.json") +
         " --set discretization.dem.particles_per_member=9"
         " --set 'analysis={\"type\": \"dynamic\", \"duration\": 0.12, \"dt\": \"auto\", \"output_interval\": "
         "2.5e-4" + (fem_dt.empty() ? std::string() : ", \"fem\": {\"dt\": " + fem_dt + "}") + "}'";
}

TEST(CompareCli, MatchedDynamicCantileverWithinStatedTolerance) {
  // The reference must be accurate to a quarter of the DEM's tolerance (C10): at the output interval (the
  // FEM's auto step at 475f249) its own predicted C3 of the tip rotation is 0.028, at 1/16 of it 8e-4.
  const fs::path dir = scratch_dir("compare_dynamic");
  const ProgramResult r = run_memdem(dynamic_cantilever("1.5625e-5") + " -o out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json report = read_json(dir / "out" / "compare" / "report.json");
  EXPECT_EQ(report["verdict"], "within") << report["flags"].dump();
  EXPECT_TRUE(report["agreement_ok"].get<bool>()) << report["flags"].dump();
  EXPECT_EQ(report["runs"]["fem"]["dt_s"], 1.5625e-5);
  const json& uz = report["dynamic"]["stations"]["tip"]["uz_m"];
  ASSERT_TRUE(uz["compared"].get<bool>());
  EXPECT_LE(uz["C3"].get<double>(), report["expected_agreement"]["dynamic_C3"].get<double>());
  EXPECT_LE(uz["C3"].get<double>(), uz["expected_C3"].get<double>());
  EXPECT_LE(uz["reference_predicted_C3"].get<double>(), 0.25 * uz["expected_C3"].get<double>());
  // The fundamental period of this cantilever is about 60 ms; over two periods the zero-crossing estimates of
  // both solvers agree to the integrators' period errors (~1e-3) plus the sampling of the crossings.
  constexpr double period_tol = 0.01;
  EXPECT_NEAR(uz["C7"]["period_error"].get<double>(), 0.0, period_tol);
  EXPECT_FALSE(report["dynamic"]["fields"].empty());
  const auto rows = read_csv(dir / "out" / "compare" / "history_overlay.csv");
  ASSERT_GT(rows.size(), 100u);
  EXPECT_NE(std::find(rows[0].begin(), rows[0].end(), "tip.uz_m.dem"), rows[0].end());
  if (have_matplotlib()) expect_png(dir / "out" / "compare" / "history_tip.png");
}

// The FEM at its step 2.5e-4 s is too coarse to judge the DEM (its own predicted C3 of the tip rotation, 0.028,
// is five times the DEM's tolerance): exit 4, verdict "reference_too_coarse", every output written.
// 475f249 accepted it (exit 0, "within the expectation": the FEM's phase error loosened the tolerance).
TEST(CompareCli, CoarseReferenceIsRefusedWithExitFourAndOutputsWritten) {
  const fs::path dir = scratch_dir("compare_coarse_reference");
  const ProgramResult r = run_memdem(dynamic_cantilever("2.5e-4") + " -o out", dir);
  EXPECT_EQ(r.status, 4) << r.err;
  const json report = read_json(dir / "out" / "compare" / "report.json");
  EXPECT_EQ(report["verdict"], "reference_too_coarse");
  EXPECT_FALSE(report["agreement_ok"].get<bool>());
  ASSERT_FALSE(report["reference_check"].empty());
  const json& c = report["reference_check"][0];
  EXPECT_GT(c["reference_predicted_C3"].get<double>(), c["limit"].get<double>());
  EXPECT_NE(r.out.find("REFERENCE TOO COARSE"), std::string::npos) << r.out;
  for (const char* f : {"compare/report.md", "compare/history_overlay.csv", "compare/deformed.csv",
                        "dem/summary.json", "dem/history.csv", "fem/summary.json", "fem/history.csv"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
}

// A DEM relaxed only to 1e-2 of the load (static_tolerance) misses the matched FEM by more than the stated
// C2 <= 1e-3: exit 4, verdict "outside", the failing metric named, every output written. 475f249: exit 0.
TEST(CompareCli, AgreementOutsideExpectationExitsFourAndWritesEverything) {
  const fs::path dir = scratch_dir("compare_outside");
  const ProgramResult r = run_memdem("compare " + quoted(kModels / "cantilever.json") +
                                         " --set discretization.dem.particles_per_member=6"
                                         " --set analysis.dem.static_tolerance=0.05 -o out",
                                     dir);
  EXPECT_EQ(r.status, 4) << r.err;
  const json report = read_json(dir / "out" / "compare" / "report.json");
  EXPECT_EQ(report["verdict"], "outside");
  ASSERT_FALSE(report["failing"].empty());
  EXPECT_EQ(report["failing"][0]["metric"], "C2");
  EXPECT_EQ(report["failing"][0]["station"], "tip");
  EXPECT_GT(report["failing"][0]["value"].get<double>(), report["failing"][0]["expected"].get<double>());
  EXPECT_NE(r.out.find("OUTSIDE the expectation"), std::string::npos) << r.out;
  for (const char* f : {"compare/report.md", "compare/static_curve.csv", "compare/deformed.csv",
                        "dem/summary.json", "fem/summary.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_NE(read_text(dir / "out" / "compare" / "report.md").find("**outside**"), std::string::npos);
}

// The solvers' history.csv keep the model's stations only; --field-histories keeps every particle's columns.
// 475f249 wrote every particle's 9 columns for both solvers (128 MB each for 0.02 s of the dome).
TEST(CompareCli, FieldHistoriesAreDroppedUnlessAsked) {
  const auto header = [](const fs::path& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    return line;
  };
  const std::string run = dynamic_cantilever("") + " --set analysis.duration=0.01 --no-plots -o out";
  const fs::path d1 = scratch_dir("compare_fields_dropped");
  const ProgramResult r1 = run_memdem(run, d1);
  ASSERT_TRUE(r1.status == 0 || r1.status == 4) << r1.err;
  for (const char* s : {"dem", "fem"}) {
    const std::string h = header(d1 / "out" / s / "history.csv");
    EXPECT_EQ(h.find("fs_"), std::string::npos) << s << ": " << h;
    EXPECT_NE(h.find("tip.uz_m"), std::string::npos) << s << ": " << h;
  }
  const json report = read_json(d1 / "out" / "compare" / "report.json");
  EXPECT_FALSE(report["dynamic"]["fields"].empty());  // C8 was still formed from them
  const fs::path d2 = scratch_dir("compare_fields_kept");
  const ProgramResult r2 = run_memdem(run + " --field-histories", d2);
  ASSERT_TRUE(r2.status == 0 || r2.status == 4) << r2.err;
  for (const char* s : {"dem", "fem"})
    EXPECT_NE(header(d2 / "out" / s / "history.csv").find("fs_m0_1.uz_m"), std::string::npos) << s;
}

TEST(CompareCli, ConvergedModeRefinesFemUntilChangeBelowTolerance) {
  const fs::path dir = scratch_dir("compare_converged");
  const ProgramResult r = run_memdem("compare " + quoted(kModels / "cantilever.json") +
                                         " --set discretization.dem.particles_per_member=3 --mode converged"
                                         " --tolerance 1e-6 --no-plots -o out",
                                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json report = read_json(dir / "out" / "compare" / "report.json");
  EXPECT_EQ(report["mode"], "converged");
  const json& ref = report["runs"]["fem"]["refinement"];
  ASSERT_GE(ref.size(), 2u);
  EXPECT_EQ(ref[0]["n_elements"], 2);
  EXPECT_EQ(ref[1]["n_elements"], 4);
  EXPECT_LT(ref.back()["change"].get<double>(), 1e-6);
  EXPECT_EQ(report["verdict"], "not_assessed");
}

// Converged mode, dynamic: every doubling of the FEM elements also halves the FEM time step (475f249 kept the
// step of the output interval at every level, so the reference never converged in time). A reference that
// does not converge within --max-refinements is too coarse: exit 4.
TEST(CompareCli, ConvergedModeHalvesTheFemStepPerLevel) {
  const std::string run = "compare " + quoted(kModels / "cantilever.json") +
                          " --set discretization.dem.particles_per_member=3"
                          " --set 'analysis={\"type\": \"dynamic\", \"duration\": 0.03, \"dt\": \"auto\", "
                          "\"output_interval\": 5e-4}' --mode converged --max-refinements 2 --no-plots -o out";
  const fs::path dir = scratch_dir("compare_converged_dynamic");
  const ProgramResult strict = run_memdem(run + " --tolerance 1e-12", dir);
  EXPECT_EQ(strict.status, 4) << strict.err;
  const json report = read_json(dir / "out" / "compare" / "report.json");
  EXPECT_EQ(report["verdict"], "reference_too_coarse");
  const json& ref = report["runs"]["fem"]["refinement"];
  ASSERT_EQ(ref.size(), 3u);
  const double dt0 = ref[0]["dt_s"].get<double>();  // the model's FEM step (auto) on the matched mesh
  EXPECT_GT(dt0, 0.0);
  // dt_s is the largest step used: a step landing on the end of the run may be longer by round-off.
  EXPECT_NEAR(ref[1]["dt_s"].get<double>(), dt0 / 2, 1e-9 * dt0);
  EXPECT_NEAR(ref[2]["dt_s"].get<double>(), dt0 / 4, 1e-9 * dt0);
  EXPECT_EQ(ref[2]["n_elements"], 8);
  EXPECT_NEAR(report["runs"]["fem"]["dt_s"].get<double>(), dt0 / 4, 1e-9 * dt0);
  const ProgramResult loose = run_memdem(run + " --tolerance 0.5", scratch_dir("compare_converged_dynamic_loose"));
  EXPECT_EQ(loose.status, 0) << loose.err;
}

// A modal analysis is compared by C12 in matched mode (tests/verification/cli_modal_test.cpp); converged mode
// has no refinement rule for modes and is bad input.
TEST(CompareCli, ModalAnalysisInConvergedModeIsBadInput) {
  const ProgramResult r = run_memdem("compare " + quoted(kModels / "cantilever.json") +
                                         " --set 'analysis={\"type\": \"modal\", \"n_modes\": 2}' --mode converged -o out",
                                     scratch_dir("compare_modal"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("matched mode only"), std::string::npos) << r.err;
}

/// Runs the cantilever particle study (data/studies): levels 5, 9, 17 and the finest, 33, as the reference.
json run_study(const fs::path& dir) {
  const ProgramResult r =
      run_memdem("converge " + quoted(kStudies / "cantilever_dynamic_particles.json") + " -o out", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return read_json(dir / "out" / "converge" / "convergence.json");
}

TEST(ConvergeCli, CantileverParticleStudyHasSecondOrderDem) {
  const fs::path dir = scratch_dir("converge_serial");
  const json c = run_study(dir);
  const json& dem = c["solvers"]["dem"];
  ASSERT_EQ(dem["fit"]["n"], 3u);
  // Lumped mass with exact beam stiffness per bond: frequencies, hence the phase, converge at second order.
  constexpr double order = 2.0, order_tol = 0.3;
  EXPECT_NEAR(dem["fit"]["p"].get<double>(), order, order_tol);
  EXPECT_TRUE(dem.contains("gci"));
  EXPECT_TRUE(dem["levels"][3]["is_reference"].get<bool>());
  EXPECT_TRUE(fs::exists(dir / "out" / "converge" / "convergence.csv"));
  if (have_matplotlib()) {
    expect_png(dir / "out" / "converge" / "convergence.png");
    expect_png(dir / "out" / "converge" / "work_precision.png");
  }
}

TEST(ConvergeCli, TwoMpiRanksGiveTheSerialTables) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not found";
  const fs::path d1 = scratch_dir("converge_mpi_serial"), d2 = scratch_dir("converge_mpi_2");
  const json serial = run_study(d1);
  const std::string cmd = "cd '" + d2.string() +
                          "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --allow-run-as-root "
                          "--oversubscribe -np 2 '" MEMDEM_EXE "' converge " +
                          quoted(kStudies / "cantilever_dynamic_particles.json") +
                          " --no-plots -o mpi > mpi_out.txt 2> mpi_err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_text(d2 / "mpi_err.txt");
  const json par = read_json(d2 / "mpi" / "converge" / "convergence.json");
  EXPECT_EQ(par["ranks"], 2);
  for (const char* solver : {"dem", "fem"}) {
    const json& a = serial["solvers"][solver]["levels"];
    const json& b = par["solvers"][solver]["levels"];
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i]["error"], b[i]["error"]) << solver << " level " << i;  // same runs, bitwise
      EXPECT_EQ(a[i]["h"], b[i]["h"]);
    }
    EXPECT_EQ(serial["solvers"][solver]["fit"]["p"], par["solvers"][solver]["fit"]["p"]);
  }
}

TEST(ConvergeCli, UnknownStudyKeyIsBadInput) {
  const fs::path dir = scratch_dir("converge_bad");
  {
    std::ofstream s(dir / "study.json");
    s << R"({"schema": "memdem-study/1", "name": "x", "model": ")" << (kModels / "cantilever.json").string()
      << R"(", "parameter": "dem_particles_per_member", "levels": [3, 5], "station": "tip", "colour": "red"})";
  }
  const ProgramResult r = run_memdem("converge study.json", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("colour"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace memdem::testing
