#pragma once
/// Result writers shared by both solvers: CSV histories, VTK snapshot series (.vtp / .vtu + series.pvd) and
/// atomic JSON. None of them belongs on a hot path: call them at output intervals only. Every file a run has
/// written stays valid if the run stops with an error (rows are flushed, series and JSON files are replaced
/// atomically). I/O failures throw std::runtime_error; contract violations (wrong sizes) std::invalid_argument.

#include <Eigen/Core>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace memdem::model {

/// Writes `content` to `file` atomically: into a temporary file in the same folder, then renamed over `file`
/// (creates the parent folders). Throws std::runtime_error on failure.
void write_file_atomic(const std::filesystem::path& file, std::string_view content);

/// Pretty JSON (indent 2, numbers in shortest round-trip form, i.e. full double precision) written
/// atomically (write_file_atomic). Non-finite numbers become `null` (JSON has no NaN).
void write_json_atomic(const std::filesystem::path& file, const nlohmann::json& doc);

struct Model;
/// The summary's `ground_motion` block, one writer for every solver (null without a ground motion): the
/// formulation (relative for a uniform excitation, total for a multi-support one, D23 / F15) and per
/// component the record, scale, direction, time shift, supports moved, and its peak acceleration, peak
/// displacement and end velocity over [0, t_end] (a non-zero end velocity is the record's baseline drift).
nlohmann::json ground_motion_summary(const Model& m, double t_end);

/// Text of a double that reads back bitwise equal (shortest round-trip, std::to_chars); `nan`, `inf`, `-inf`
/// for non-finite values.
std::string format_double(double x);

/// The folder of one solver run (e.g. OUT/dem), owned by the run for the object's lifetime:
/// - locked (flock on `.lock` in the folder, which holds the owner's pid): a second run into the same folder is
///   refused with InputError (exit 2) instead of mixing its rows and summary with the first run's;
/// - the outputs of an earlier run (`outputs`: files or folders relative to the folder) are removed first, so
///   no stale summary, history or VTK series sits beside the new ones;
/// - summary.json is written at once with the caller's summary and status "running", and replaced by the
///   run's final summary (write_summary), so an interrupted or killed run never leaves an "ok" behind.
class RunFolder {
 public:
  /// The files a solver run writes: summary.json, history.csv, energy.csv, series.pvd, vtk/.
  static const std::vector<std::string>& default_outputs();

  RunFolder(std::filesystem::path dir, const nlohmann::json& summary,
            const std::vector<std::string>& outputs = default_outputs());
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  const std::filesystem::path& path() const { return dir_; }
  /// Writes summary.json atomically; on a full disk (no room for the temporary copy) it overwrites the file in
  /// place, so that the final status is recorded wherever possible. Throws std::runtime_error if neither works.
  void write_summary(const nlohmann::json& summary) const;

 private:
  std::filesystem::path dir_;
  int lock_fd_ = -1;
};

/// A CSV time history: one header row of column names (carrying units, e.g. `time_s,tip.ux_m`), then one row
/// per call of write_row in full double precision (shortest round-trip), flushed after every row. A row that
/// cannot be written whole (full disk) is cut off again: the file always ends with a complete row.
class HistoryWriter {
 public:
  /// Creates the parent folders and the file (truncating it) and writes the header row. Column names must be
  /// non-empty and free of commas, quotes and line breaks (std::invalid_argument). Throws std::runtime_error
  /// if the file cannot be created or written.
  HistoryWriter(const std::filesystem::path& file, std::vector<std::string> columns);
  ~HistoryWriter();
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;
  HistoryWriter(HistoryWriter&& other) noexcept;
  HistoryWriter& operator=(HistoryWriter&& other) noexcept;

  /// Appends one row of exactly n_columns() values and flushes it.
  void write_row(const double* values, std::size_t n);
  void write_row(const std::vector<double>& values) { write_row(values.data(), values.size()); }
  void write_row(const Eigen::Ref<const Eigen::VectorXd>& values) {
    write_row(values.data(), static_cast<std::size_t>(values.size()));
  }

  /// Closes the file (also done by the destructor); further rows are a contract violation.
  void close();

  std::size_t n_columns() const { return columns_.size(); }
  std::size_t n_rows() const { return n_rows_; }
  const std::vector<std::string>& columns() const { return columns_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::string line_;  ///< reused row buffer
  std::size_t n_rows_ = 0;
  long committed_ = 0;  ///< file size after the last complete row [bytes]
};

/// A named field of a VTK snapshot: a non-owning view of n_tuples x n_components doubles, components
/// fastest (the memory layout of an Eigen matrix with one column per tuple). The viewed data must outlive the
/// VtkSeriesWriter::write call (temporaries in the call's argument list are fine).
struct VtkField {
  std::string name;  ///< with units, e.g. `displacement_m`, `axial_force_N`
  const double* data = nullptr;
  std::size_t n_tuples = 0;
  int n_components = 1;  ///< 1 (scalar), 3 (vector), 9 (tensor, row-major) or any other positive count

  VtkField(std::string field_name, const double* values, std::size_t tuples, int components)
      : name(std::move(field_name)), data(values), n_tuples(tuples), n_components(components) {}
  /// Scalar field: one value per point or cell.
  VtkField(std::string field_name, const std::vector<double>& values)
      : VtkField(std::move(field_name), values.data(), values.size(), 1) {}
  /// Scalar field from an Eigen vector.
  VtkField(std::string field_name, const Eigen::VectorXd& values)
      : VtkField(std::move(field_name), values.data(), static_cast<std::size_t>(values.size()), 1) {}
  /// One column per tuple, rows = components (Matrix3Xd: vectors; 9 rows: tensors).
  template <int Rows>
  VtkField(std::string field_name, const Eigen::Matrix<double, Rows, Eigen::Dynamic>& values)
      : VtkField(std::move(field_name), values.data(), static_cast<std::size_t>(values.cols()),
                 static_cast<int>(values.rows())) {}
};

/// A time series of snapshots of a line / point geometry, written with VTK 9 XML writers (binary appended,
/// Float64 points and fields) as `<dir>/vtk/<prefix>_<NNNNN>.vtp` (or `.vtu`), plus the ParaView collection
/// `<dir>/<series_name>` (default `series.pvd`) listing every snapshot with its time, rewritten atomically
/// after each snapshot so that the series on disk is valid at any moment.
class VtkSeriesWriter {
 public:
  enum class Format {
    polydata,     ///< vtkPolyData (.vtp) with line cells
    unstructured  ///< vtkUnstructuredGrid (.vtu) with VTK_LINE cells
  };

  /// Creates `<dir>/vtk/`. Nothing is written before the first snapshot. `prefix` must be a plain file-name
  /// stem (`[A-Za-z0-9_.-]+`, std::invalid_argument otherwise).
  explicit VtkSeriesWriter(std::filesystem::path dir, std::string prefix = "snapshot",
                           Format format = Format::polydata, std::string series_name = "series.pvd");
  ~VtkSeriesWriter();
  VtkSeriesWriter(const VtkSeriesWriter&) = delete;
  VtkSeriesWriter& operator=(const VtkSeriesWriter&) = delete;
  VtkSeriesWriter(VtkSeriesWriter&&) noexcept;
  VtkSeriesWriter& operator=(VtkSeriesWriter&&) noexcept;

  /// Writes one snapshot at time `time` [s]: `points` [m] (one column per point), `lines` (one column per line
  /// cell: two point indices), point fields with points.cols() tuples and cell fields with lines.cols() tuples.
  /// Returns the path of the file written. Sizes or indices out of range: std::invalid_argument; I/O failure:
  /// std::runtime_error (the .pvd then still lists only the snapshots written before).
  std::filesystem::path write(double time, const Eigen::Matrix3Xd& points, const Eigen::Matrix2Xi& lines,
                              const std::vector<VtkField>& point_fields = {},
                              const std::vector<VtkField>& cell_fields = {});

  std::size_t n_snapshots() const;
  /// `<dir>/<series_name>`.
  std::filesystem::path series_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace memdem::model
