#pragma once
/// Published or computed reference tables (data/references/*.csv, format in data/README.md) and how a
/// comparison or a study reads one: which columns hold the load and which the station's coordinates.
///
/// Spec (JSON object; the `reference` of a study, the `--reference` file of `memdem compare`, or one element
/// of the `references` list of a `<model name>.references.json` beside the tables; every key with its type,
/// unit, range and examples in doc/reference-spec.md):
/// `{"file": "bend45_continuum.csv", "label": "continuum", "station": "tip", "quantity": "position",
///   "load": "P_N", "load_per_factor": 300, "x": "x_cm", "y": "y_cm", "z": "z_cm", "scale": 1,
///   "where": {"source": "simo_vu_quoc_1986"}}`
/// - `file`: relative to the spec's folder. `quantity`: "position" (default) or "displacement".
/// - `load`: the column of the load; load factor = value (SI, by the column's unit suffix) / `load_per_factor`
///   (SI, default 1). `x`, `y`, `z`: the columns of the components (at least one); unit suffix `_m`, `_cm`,
///   `_mm` converts to metres, `_N`/`_kN` to newtons; no suffix: dimensionless. `scale` (default 1)
///   multiplies the components after conversion (e.g. -1 for a downward displacement, L for x/L).
/// - `where`: keep only the rows whose named columns hold these strings.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace memdem::compare {

struct ReferencePoint {
  double load_factor = 0;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  ///< [m], components not given are 0
};

struct ReferenceTable {
  std::string label;     ///< e.g. "continuum", "simo_vu_quoc_1986"
  std::string source;    ///< the CSV's `# source:` line
  std::filesystem::path file;
  std::string station;
  bool position = true;  ///< position (else displacement)
  std::array<bool, 3> given{{false, false, false}};
  std::vector<ReferencePoint> points;
  /// The point at this load factor (relative 1e-6), if any.
  std::optional<ReferencePoint> at(double load_factor) const;
};

/// Parses a spec and reads its CSV. Bad spec or table: InputError naming `spec_file`, the JSON path
/// (`json_path`) and the value.
ReferenceTable load_reference(const nlohmann::json& spec, const std::filesystem::path& spec_file,
                              const std::string& json_path);

/// Reads a spec file: one spec object, or {"references": [spec, ...]}.
std::vector<ReferenceTable> load_reference_file(const std::filesystem::path& spec_file);

/// The reference tables a model names: the specs in `<folder of MODEL>/../references/<model name>.references.json`
/// if that file exists (data/models/X.json -> data/references/X.references.json), else none.
std::vector<ReferenceTable> references_for_model(const std::filesystem::path& model_file, const std::string& name);

/// SI factor of a column name's unit suffix (_m 1, _cm 0.01, _mm 1e-3, _N 1, _kN 1e3), 1 without one.
double column_unit_factor(const std::string& column);

}  // namespace memdem::compare
