#pragma once
/// The FEM reference's entry points (THEORY.md section 2, doc/theory.md F1-F5). No deal.II header here:
/// the DEM and the program include this without paying deal.II's compile time.

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/model.h"

namespace memdem::fem_ref {

/// MPI and deal.II start-up for the program's lifetime (deal.II 9.4 needs MPI_InitFinalize even in serial).
class Runtime {
 public:
  Runtime(int& argc, char**& argv);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Which generalized symmetric eigensolver the modal analysis (F5) uses.
enum class EigenSolver {
  automatic,  ///< dense LAPACK up to kDenseEigenLimit free DOFs, ARPACK shift-invert above
  lapack,     ///< dense LAPACK dsygv (all eigenpairs), any size up to memory
  arpack      ///< ARPACK shift-invert about 0 (Lanczos, dsaupd mode 3), UMFPACK for (K - sigma M)^{-1}
};
/// Free-DOF count above which the automatic choice is ARPACK (dense dsygv costs ~ 9 n^3 flops).
constexpr int kDenseEigenLimit = 2000;

/// Displacement control for statics (F3): the load factor becomes an unknown and the displacement
/// component `dof` (0..2: ux uy uz [m], 3..5: rotation about x y z [rad]) of model node `node` is
/// prescribed at each of `values`, reached in `steps` equal increments each (bordered Newton).
struct DisplacementControl {
  int node = -1;
  int dof = 0;
  std::vector<double> values;
  int steps = 1;
};

struct RunOptions {
  std::filesystem::path out_dir;  ///< outputs go to <out_dir>/fem/ (run) or <out_dir>/modal/ (modal)
  EigenSolver eigen_solver = EigenSolver::automatic;
  /// Static analyses: prescribe a displacement instead of load factors (the model's load_factors are then
  /// ignored; the summary's levels carry the prescribed value and the load factor found).
  std::optional<DisplacementControl> displacement_control;
  /// Per-phase wall times (assembly, factorisation, solves, ...) into the summary's "profile" block and the
  /// log (PhaseTimer).
  bool profile = true;
};

/// Most history rows and VTK snapshots a dynamic run writes (duration / interval + 1): a bound that turns a
/// tiny interval into bad input instead of a run that never ends.
constexpr double kMaxHistoryRows = 1e7;
constexpr double kMaxVtkSnapshots = 1e5;

/// The FEM's own checks of a valid model, for the analysis the model asks for; throws InputError (exit 2)
/// naming every problem: "consistent" mass in a dynamic analysis (a small-rotation form, F4), KINSOL with
/// arc-length path following, a history or VTK interval giving more than kMaxHistoryRows / kMaxVtkSnapshots
/// outputs. run() calls it before anything is written.
void check_input(const model::Model& model);

/// Runs the analysis the model asks for (static, dynamic or modal); writes <out_dir>/fem/summary.json,
/// history.csv and VTU output; returns the summary. Throws InputError (exit 2, nothing written) for what
/// check_input() refuses, NumericalError (exit 3) when Newton fails for good.
nlohmann::json run(const model::Model& model, const RunOptions& options);

/// Modal analysis at the undeformed state, whatever analysis the model asks for: the first n_modes
/// frequencies, periods, participation factors and effective masses (summary "modal" block); writes its own
/// <out_dir>/modal/summary.json when out_dir is not empty (never over a run's <out_dir>/fem/summary.json).
nlohmann::json modal(const model::Model& model, int n_modes, const RunOptions& options);

}  // namespace memdem::fem_ref
