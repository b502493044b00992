// Result writers (model/writers.h): CSV histories to full precision, VTK snapshot series read back with VTK's
// own readers, the .pvd collection, atomic JSON.

#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "model/writers.h"
#include "test_files.h"

namespace fs = std::filesystem;
using memdem::model::HistoryWriter;
using memdem::model::VtkField;
using memdem::model::VtkSeriesWriter;

namespace {

using memdem::testing::read_text;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Doubles that a short decimal format would not reproduce.
std::vector<double> tricky_doubles() {
  return {0.1,
          1.0 / 3.0,
          -2.0 / 3.0,
          3.141592653589793,
          std::nextafter(1.0, 2.0),
          1e-300,
          -2.5e300,
          std::numeric_limits<double>::denorm_min(),
          std::numeric_limits<double>::max(),
          -0.0,
          123456789.12345679};
}

class WriterFiles : public memdem::testing::TempDirTest {};

}  // namespace

TEST_F(WriterFiles, HistoryCsvRoundTripsEveryDoubleBitwise) {
  const fs::path file = dir_ / "a" / "b" / "history.csv";  // parent folders do not exist yet
  const std::vector<double> values = tricky_doubles();
  std::vector<std::string> columns{"time_s"};
  for (std::size_t i = 1; i < values.size(); ++i) columns.push_back("tip.c" + std::to_string(i) + "_m");
  {
    HistoryWriter w(file, columns);
    w.write_row(values);
    std::vector<double> reversed(values.rbegin(), values.rend());
    w.write_row(reversed);
    EXPECT_EQ(w.n_rows(), 2u);
  }
  const std::vector<std::string> lines = split(read_text(file), '\n');
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(split(lines[0], ','), columns);
  const std::vector<std::string> row = split(lines[1], ',');
  ASSERT_EQ(row.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    double x = 0;
    const auto r = std::from_chars(row[i].data(), row[i].data() + row[i].size(), x);
    ASSERT_EQ(r.ptr, row[i].data() + row[i].size()) << row[i];
    EXPECT_TRUE(same_bits(x, values[i])) << row[i] << " vs " << values[i];
  }
}

TEST_F(WriterFiles, HistoryRowsAreOnDiskBeforeTheWriterCloses) {
  const fs::path file = dir_ / "h.csv";
  HistoryWriter w(file, {"time_s", "ux_m"});
  EXPECT_EQ(read_text(file), "time_s,ux_m\n");
  const Eigen::Vector2d row(0.5, -1.25);
  w.write_row(row);
  EXPECT_EQ(read_text(file), "time_s,ux_m\n0.5,-1.25\n");  // a run stopped here leaves a valid file
}

TEST_F(WriterFiles, HistoryNonFiniteValuesAreWrittenAsNanAndInf) {
  const fs::path file = dir_ / "h.csv";
  {
    HistoryWriter w(file, {"a", "b", "c"});
    w.write_row({std::nan(""), std::numeric_limits<double>::infinity(),
                 -std::numeric_limits<double>::infinity()});
  }
  EXPECT_EQ(split(read_text(file), '\n').at(1), "nan,inf,-inf");
}

TEST_F(WriterFiles, HistoryRejectsWrongRowLengthAndBadColumnNames) {
  HistoryWriter w(dir_ / "h.csv", {"time_s", "ux_m"});
  EXPECT_THROW(w.write_row({1.0}), std::invalid_argument);
  EXPECT_THROW(w.write_row({1.0, 2.0, 3.0}), std::invalid_argument);
  EXPECT_THROW(HistoryWriter(dir_ / "x.csv", {"a,b"}), std::invalid_argument);
  EXPECT_THROW(HistoryWriter(dir_ / "y.csv", std::vector<std::string>{}), std::invalid_argument);
}

TEST_F(WriterFiles, HistoryUnwritablePathThrowsRuntimeError) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "plain_file") << "x";
  // A folder cannot be created below a regular file.
  EXPECT_THROW(HistoryWriter(dir_ / "plain_file" / "sub" / "h.csv", {"time_s"}), std::runtime_error);
}

namespace {

/// A bent line of n points with n - 1 segments, displaced by `shift` in x.
Eigen::Matrix3Xd polyline(int n, double shift) {
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = Eigen::Vector3d(0.1 * i + shift, std::sin(0.3 * i), 1.0 / 3.0);
  return x;
}

Eigen::Matrix2Xi segments(int n) {
  Eigen::Matrix2Xi c(2, n - 1);
  for (int i = 0; i + 1 < n; ++i) c.col(i) = Eigen::Vector2i(i, i + 1);
  return c;
}

/// The (timestep, file) pairs of a .pvd collection, in order.
std::vector<std::pair<double, std::string>> pvd_entries(const fs::path& pvd) {
  const std::string text = read_text(pvd);
  const std::regex dataset(R"re(<DataSet\s+timestep="([^"]+)"[^>]*file="([^"]+)")re");
  std::vector<std::pair<double, std::string>> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), dataset); it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stod((*it)[1].str()), (*it)[2].str());
  return out;
}

}  // namespace

TEST_F(WriterFiles, VtpSeriesReadsBackWithItsPointsFieldsAndPvd) {
  constexpr int kPoints = 7;
  VtkSeriesWriter w(dir_, "beam");
  const std::vector<double> times{0.0, 0.125};
  std::vector<fs::path> written;
  for (std::size_t s = 0; s < times.size(); ++s) {
    const Eigen::Matrix3Xd x = polyline(kPoints, 0.01 * s);
    Eigen::Matrix3Xd u = x - polyline(kPoints, 0.0);
    u.row(2).setConstant(1e-17 * (s + 1));  // a value Float32 would not keep relative to the others
    std::vector<double> axial(kPoints - 1);
    for (int c = 0; c + 1 < kPoints; ++c) axial[c] = (c + 1) / 3.0 + static_cast<double>(s);
    Eigen::Matrix<double, 9, Eigen::Dynamic> stress = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, kPoints - 1);
    stress.row(4).setConstant(2.0 / 7.0);
    written.push_back(w.write(times[s], x, segments(kPoints), {VtkField("displacement_m", u)},
                              {VtkField("axial_force_N", axial), VtkField("stress_Pa", stress)}));
    EXPECT_EQ(w.n_snapshots(), s + 1);
    // The collection is complete after every snapshot.
    EXPECT_EQ(pvd_entries(w.series_path()).size(), s + 1);
  }
  EXPECT_EQ(written[0], dir_ / "vtk" / "beam_00000.vtp");
  EXPECT_EQ(written[1], dir_ / "vtk" / "beam_00001.vtp");
  EXPECT_EQ(w.series_path(), dir_ / "series.pvd");

  const auto entries = pvd_entries(dir_ / "series.pvd");
  ASSERT_EQ(entries.size(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(entries[s].first, times[s]);
    EXPECT_EQ(dir_ / entries[s].second, written[s]);
  }

  for (std::size_t s = 0; s < 2; ++s) {
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(written[s].c_str());
    reader->Update();
    vtkPolyData* pd = reader->GetOutput();
    ASSERT_EQ(pd->GetNumberOfPoints(), kPoints);
    ASSERT_EQ(pd->GetNumberOfLines(), kPoints - 1);
    EXPECT_EQ(pd->GetPoints()->GetDataType(), VTK_DOUBLE);
    const Eigen::Matrix3Xd x = polyline(kPoints, 0.01 * s);
    for (int i = 0; i < kPoints; ++i) {
      double p[3];
      pd->GetPoint(i, p);
      for (int d = 0; d < 3; ++d) EXPECT_EQ(p[d], x(d, i));
    }
    vtkDataArray* u = pd->GetPointData()->GetArray("displacement_m");
    ASSERT_NE(u, nullptr);
    EXPECT_EQ(u->GetDataType(), VTK_DOUBLE);
    EXPECT_EQ(u->GetNumberOfComponents(), 3);
    EXPECT_EQ(u->GetComponent(3, 0), x(0, 3) - polyline(kPoints, 0.0)(0, 3));
    EXPECT_EQ(u->GetComponent(5, 2), 1e-17 * (s + 1));
    vtkDataArray* n = pd->GetCellData()->GetArray("axial_force_N");
    ASSERT_NE(n, nullptr);
    ASSERT_EQ(n->GetNumberOfTuples(), kPoints - 1);
    for (int c = 0; c + 1 < kPoints; ++c) EXPECT_EQ(n->GetComponent(c, 0), (c + 1) / 3.0 + s);
    vtkDataArray* sig = pd->GetCellData()->GetArray("stress_Pa");
    ASSERT_NE(sig, nullptr);
    EXPECT_EQ(sig->GetNumberOfComponents(), 9);
    EXPECT_EQ(sig->GetComponent(2, 4), 2.0 / 7.0);
    EXPECT_EQ(sig->GetComponent(2, 0), 0.0);
    vtkIdType npts = 0;
    const vtkIdType* ids = nullptr;
    pd->GetLines()->GetCellAtId(2, npts, ids);
    ASSERT_EQ(npts, 2);
    EXPECT_EQ(ids[0], 2);
    EXPECT_EQ(ids[1], 3);
  }
  // No temporary files are left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(WriterFiles, VtuVariantHasLineCells) {
  VtkSeriesWriter w(dir_, "grid", VtkSeriesWriter::Format::unstructured);
  const Eigen::Matrix3Xd x = polyline(4, 0.0);
  const Eigen::VectorXd id = Eigen::VectorXd::LinSpaced(4, 0.0, 3.0);
  const fs::path f = w.write(1.5, x, segments(4), {VtkField("particle_id", id)});
  EXPECT_EQ(f, dir_ / "vtk" / "grid_00000.vtu");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(f.c_str());
  reader->Update();
  vtkUnstructuredGrid* ug = reader->GetOutput();
  ASSERT_EQ(ug->GetNumberOfPoints(), 4);
  ASSERT_EQ(ug->GetNumberOfCells(), 3);
  for (vtkIdType c = 0; c < 3; ++c) EXPECT_EQ(ug->GetCellType(c), VTK_LINE);
  vtkDataArray* a = ug->GetPointData()->GetArray("particle_id");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->GetComponent(3, 0), 3.0);
  const auto entries = pvd_entries(dir_ / "series.pvd");
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].first, 1.5);
  EXPECT_EQ(entries[0].second, "vtk/grid_00000.vtu");
}

TEST_F(WriterFiles, VtkRejectsMismatchedFieldsAndBadIndices) {
  VtkSeriesWriter w(dir_);
  const Eigen::Matrix3Xd x = polyline(3, 0.0);
  const std::vector<double> too_short(2, 0.0);
  EXPECT_THROW(w.write(0.0, x, segments(3), {VtkField("a", too_short)}), std::invalid_argument);
  Eigen::Matrix2Xi bad = segments(3);
  bad(1, 1) = 3;
  EXPECT_THROW(w.write(0.0, x, bad), std::invalid_argument);
  EXPECT_EQ(w.n_snapshots(), 0u);
  EXPECT_FALSE(fs::exists(w.series_path()));
  EXPECT_THROW(VtkSeriesWriter(dir_, "a/b"), std::invalid_argument);
}

TEST_F(WriterFiles, JsonAtomicWritesPrettyFullPrecisionJson) {
  nlohmann::json doc;
  doc["solver"] = "dem";
  doc["values"] = tricky_doubles();
  doc["nested"]["dt_s"] = 1.0 / 3.0;
  const fs::path file = dir_ / "out" / "summary.json";
  memdem::model::write_json_atomic(file, doc);
  const std::string text = read_text(file);
  EXPECT_NE(text.find("\n  \"nested\": {\n    \"dt_s\""), std::string::npos) << text;  // indent 2
  const nlohmann::json back = nlohmann::json::parse(text);
  const std::vector<double> values = back["values"].get<std::vector<double>>();
  const std::vector<double> expected = tricky_doubles();
  ASSERT_EQ(values.size(), expected.size());
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_TRUE(same_bits(values[i], expected[i])) << i;
  // Replacing an existing file leaves no temporary behind.
  doc["solver"] = "fem";
  memdem::model::write_json_atomic(file, doc);
  EXPECT_EQ(nlohmann::json::parse(read_text(file))["solver"], "fem");
  int n_files = 0;
  for (const auto& e : fs::directory_iterator(file.parent_path())) {
    (void)e;
    ++n_files;
  }
  EXPECT_EQ(n_files, 1);
}

TEST_F(WriterFiles, VtpWithoutLineCellsKeepsThePoints) {
  VtkSeriesWriter w(dir_, "cloud");
  const Eigen::Matrix3Xd x = polyline(5, 0.0);
  const fs::path f = w.write(0.0, x, Eigen::Matrix2Xi(2, 0), {VtkField("position_m", x)});
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(f.c_str());
  reader->Update();
  ASSERT_EQ(reader->GetOutput()->GetNumberOfPoints(), 5);
  EXPECT_EQ(reader->GetOutput()->GetNumberOfLines(), 0);
  EXPECT_EQ(reader->GetOutput()->GetPointData()->GetArray("position_m")->GetComponent(4, 1), x(1, 4));
}
