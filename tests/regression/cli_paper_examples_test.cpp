// Regression of the paper examples (Qi & Ye 2017 section 4, issue 6) through the memdem program: the key numbers
// of doc/verification.md as golden values, on runs cheap enough for CI (the full runs belong to
// scripts/reproduce.sh).
//
// How to regenerate the golden values: run `scripts/reproduce.sh` (or the parts bend45, dome, frame), which
// writes results/reproduce/golden.txt with every number below (same model files, same --set overrides), and
// copy the changed values here; explain in the commit message why they moved. The shortened-run values (the
// frame's DEM over kFrameDemShortDuration, the dome at two load levels) are the first rows of the
// corresponding reproduce runs, printed by this test on failure; the frame's short FEM run is a run of its own
// (its automatic step depends on the duration, see there).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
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

json read_json(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return json::parse(in);
}

/// Runs `memdem SOLVER MODEL ARGS -o DIR` in a scratch folder and returns its summary.json.
json run_summary(const std::string& name, const std::string& solver, const std::string& model, const std::string& args) {
  const fs::path dir = scratch_dir("paper_" + name);
  const ProgramResult r = run_memdem("-q " + solver + " '" + (kModels / model).string() + "' -o out " + args, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return read_json(dir / "out" / solver / "summary.json");  // modal writes out/modal/
}

/// Column `column` of history.csv of a finished run.
std::vector<double> history_column(const std::string& name, const std::string& solver, const std::string& column) {
  std::ifstream in(fs::temp_directory_path() / "memdem_tests" / ("paper_" + name) / "out" / solver / "history.csv");
  std::string line;
  std::vector<double> values;
  int index = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (index < 0) {
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == column) index = static_cast<int>(i);
      EXPECT_GE(index, 0) << "no column " << column;
      if (index < 0) return values;
      continue;
    }
    values.push_back(std::stod(cells.at(static_cast<std::size_t>(index))));
  }
  return values;
}

double peak_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// Tip position [cm] of load level `i` of a static summary (the summary is in SI).
std::array<double, 3> tip_cm(const json& s, std::size_t i, const std::string& station = "tip") {
  const auto& p = s.at("static").at("levels").at(i).at("stations").at(station).at("position");
  return {100.0 * p[0].get<double>(), 100.0 * p[1].get<double>(), 100.0 * p[2].get<double>()};
}


// ---- 45-degree bend, static (paper Table 1; doc/verification.md section 1) --------------------------------
// Golden tip positions [cm] at P = 300, 450, 600 N (load factors 1, 1.5, 2), from results/reproduce/golden.txt.
// DEM: the incremental law (the model's default) is path dependent (doc/theory.md R6), and the golden is the
// equilibrium of its slow-loading path, which the preconditioned static solver follows (issue 13, item 2.2).
// 475f249's dynamic relaxation reached {22.262482, 58.793384, 40.194385} ... on its dynamic path, 0.012 cm
// away (the other explicit relaxations, on theirs, 0.004-0.012 cm; the total law's tip 0.009 cm): all within
// the paper's 1 % of the continuum, about half the 11 -> 21 particle change of the tip.
constexpr double kBendDem11[3][3] = {{22.274469, 58.790098, 40.195474}, {18.545315, 52.248134, 48.521229}, {15.724172, 47.157534, 53.504408}};
constexpr double kBendFem8[3][3] = {{22.271270, 58.806254, 40.198334}, {18.538794, 52.267019, 48.533659}, {15.715369, 47.176540, 53.524613}};
// The DEM static solution stops at a force residual of 1e-6 (relative); the tip then sits within ~1e-4 cm of
// the fixed point (halving the load increments' angle moves it 7e-5 cm). 2e-3 cm is 20 x that and still
// 10 x below the 11 -> 21 particle change of the tip (~0.02 cm), so a change of the DEM's discretisation or
// bond law fails the test.
constexpr double kBendDemTolCm = 2e-3;
// Newton converges the FEM to residuals ~1e-11; 1e-5 cm leaves room for summation-order round-off only.
constexpr double kBendFemTolCm = 1e-5;

TEST(PaperExamples, Bend45Dem11ParticlesTipMatchesGolden) {
  const json s = run_summary("bend_dem", "dem", "bend45_static.json", "--threads 1");
  ASSERT_EQ(s.at("n_particles").get<int>(), 11);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto p = tip_cm(s, i);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], kBendDem11[i][c], kBendDemTolCm) << "level " << i << " comp " << c;
  }
}

TEST(PaperExamples, Bend45Fem8ElementsTipMatchesGolden) {
  const json s = run_summary("bend_fem", "fem", "bend45_static.json", "");
  ASSERT_EQ(s.at("n_elements").get<int>(), 8);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto p = tip_cm(s, i);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], kBendFem8[i][c], kBendFemTolCm) << "level " << i << " comp " << c;
  }
}

// ---- six-storey frame: natural frequencies (FEM, 1 element per member, consistent mass) -------------------
constexpr double kFrameFreqHz[3] = {1.03338965, 1.08388316, 1.24445401};
// Eigenvalues are solved to ~1e-10; 1e-6 relative admits LAPACK/ARPACK differences only.
constexpr double kFrameFreqRelTol = 1e-6;
// The paper's ANSYS values (data/references/frame6_frequencies.csv); the sway modes agree within 1 % (shear
// deformation and mass discretisation of one element per member), the torsion mode within 2 %.
constexpr double kPaperFreqHz[3] = {1.0385, 1.0903, 1.2606};
constexpr double kPaperSwayRelTol = 0.01;
constexpr double kPaperTorsionRelTol = 0.02;

TEST(PaperExamples, FrameModalFrequenciesMatchGoldenAndPaper) {
  const json s = run_summary("frame_modal", "modal", "frame6_elcentro.json",
                             "-n 3 --set discretization.fem.mass=consistent");
  const auto& f = s.at("modal").at("frequencies_hz");
  ASSERT_GE(f.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(f[i].get<double>(), kFrameFreqHz[i], kFrameFreqRelTol * kFrameFreqHz[i]) << "mode " << i + 1;
    EXPECT_NEAR(f[i].get<double>(), kPaperFreqHz[i], (i < 2 ? kPaperSwayRelTol : kPaperTorsionRelTol) * kPaperFreqHz[i])
        << "mode " << i + 1;
  }
}

// ---- six-storey frame: shortened El Centro run (FEM 1 element per member) ------------------------------------
// Peak |ux| of the top corner of a run of kFrameShortDuration s (history every 0.01 s; Rayleigh stiffness
// damping with the tangent, the model file's analysis.fem.damping_matrix). The automatic FEM step bounds the
// error summed over the run (doc/theory.md F6), so it depends on the duration: the value is that of the short
// run itself, `memdem fem data/models/frame6_elcentro.json --set analysis.duration=0.5` (200 steps of 2.5 ms),
// not the first 0.5 s of results/reproduce/frame6/fem_e1 (0.01352046 m; a fixed step of 0.625 ms gives
// 0.01352060 m). It was 0.0135103503 m while the step was the output interval (0.01 s).
constexpr double kFrameShortDuration = 0.5;
constexpr double kFrameFemShortPeakM = 0.01352001159;
// Implicit Newmark with Newton to ~1e-10: 1e-6 relative covers round-off and the Newton stopping point.
constexpr double kFrameShortRelTol = 1e-6;

TEST(PaperExamples, FrameShortElCentroFemPeakMatchesGolden) {
  run_summary("frame_fem_short", "fem", "frame6_elcentro.json",
              "--set analysis.duration=" + std::to_string(kFrameShortDuration));
  const double peak = peak_abs(history_column("frame_fem_short", "fem", "top_corner.ux_m"));
  EXPECT_NEAR(peak, kFrameFemShortPeakM, kFrameShortRelTol * kFrameFemShortPeakM);
}

// ---- six-storey frame: the explicit DEM over its first output intervals (549 particles) ---------------------
// ux of the top corner at the history sample nearest t = 0.02 s, from results/reproduce/frame6/dem_explicit
// (history.csv row 3; the explicit run is deterministic for a given dt, and dt depends only on the model).
// The model file now asks for implicit stiffness damping (issue 8): the test pins the explicit treatment.
// 0.02 s is 11 000 explicit steps: the cheapest run that leaves the round-off floor (the ground motion starts
// at rest). The full 12 s run belongs to scripts/reproduce.sh.
constexpr double kFrameDemShortDuration = 0.021;
constexpr double kFrameDemSampleTime = 0.02;
constexpr double kFrameDemSampleTimeTol = 1e-4;  // output instants are step-aligned: within one dt of 0.02 s
constexpr double kFrameDemUxAtSampleM = -4.9849593130297884e-05;
// Summation order (thread count) moves the explicit state by round-off only; 1e-5 relative is 1e5 x that.
constexpr double kFrameDemRelTol = 1e-5;

TEST(PaperExamples, FrameShortElCentroDemMatchesGolden) {
  const json s = run_summary("frame_dem_short", "dem", "frame6_elcentro.json",
                             "--threads 1 --set damping.integration=explicit --set analysis.duration=" +
                                 std::to_string(kFrameDemShortDuration));
  ASSERT_EQ(s.at("n_particles").get<int>(), 549);
  const auto t = history_column("frame_dem_short", "dem", "time_s");
  const auto ux = history_column("frame_dem_short", "dem", "top_corner.ux_m");
  ASSERT_EQ(t.size(), ux.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (std::abs(t[i] - kFrameDemSampleTime) < std::abs(t[k] - kFrameDemSampleTime)) k = i;
  ASSERT_LT(std::abs(t.at(k) - kFrameDemSampleTime), kFrameDemSampleTimeTol);
  EXPECT_NEAR(ux[k], kFrameDemUxAtSampleM, kFrameDemRelTol * std::abs(kFrameDemUxAtSampleM));
}

// ---- K6 dome Table 3 at two load levels (FEM 3 elements per member) -----------------------------------------
// Apex displacement [mm] downward at P = 6 and 30 kN, golden from results/reproduce/golden.txt.
constexpr double kDomeFemMm[2] = {0.97674723, 4.95034493};
constexpr double kDomeFemRelTol = 1e-6;  // linear-range Newton to 1e-9 residual: round-off only
// The paper's ANSYS (Table 3): 0.975 and 4.943 mm; the toolkit is within 0.5 % (same 3 elements per member,
// Timoshenko vs Beam4, tributary masses play no role in a static analysis without gravity).
constexpr double kDomeAnsysMm[2] = {0.975, 4.943};
constexpr double kDomeAnsysRelTol = 0.005;

TEST(PaperExamples, DomeTable3FemMatchesGoldenAndAnsys) {
  const json s = run_summary("dome_fem", "fem", "k6_dome_static.json", "--set analysis.load_factors=[6,30]");
  const auto& lv = s.at("static").at("levels");
  ASSERT_EQ(lv.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const double d = -1000.0 * lv[i].at("stations").at("apex").at("displacement")[2].get<double>();
    EXPECT_NEAR(d, kDomeFemMm[i], kDomeFemRelTol * kDomeFemMm[i]) << "level " << i;
    EXPECT_NEAR(d, kDomeAnsysMm[i], kDomeAnsysRelTol * kDomeAnsysMm[i]) << "level " << i;
  }
}


}  // namespace
}  // namespace memdem::testing
