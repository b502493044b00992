/// Running CalculiX on a memdem model and reading its results (doc/theory.md X4).

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "ccx_ref/ccx.h"
#include "model/errors.h"
#include "model/writers.h"

namespace memdem::ccx_ref {

namespace fs = std::filesystem;

DatResults read_dat(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw NumericalError("ccx: no results file " + file.string() + " (did ccx run?)");
  DatResults r;
  std::string line;
  bool in_eigen = false;
  while (std::getline(in, line)) {
    if (line.find("displacements (vx,vy,vz) for set") != std::string::npos) {
      in_eigen = false;
      DatResults::Block b;
      const auto p = line.find("time");
      b.time = p == std::string::npos ? 0.0 : std::stod(line.substr(p + 4));
      std::getline(in, line);  // blank
      while (std::getline(in, line)) {
        std::istringstream ss(line);
        int id;
        double x, y, z;
        if (!(ss >> id >> x >> y >> z)) break;
        b.values.push_back({id, Eigen::Vector3d(x, y, z)});
      }
      r.displacements.push_back(std::move(b));
      continue;
    }
    if (line.find("E I G E N V A L U E   O U T P U T") != std::string::npos) {
      in_eigen = true;
      continue;
    }
    if (in_eigen) {
      // MODE NO, EIGENVALUE, OMEGA (RAD/TIME), CYCLES/TIME, IMAGINARY PART
      std::istringstream ss(line);
      int mode;
      double eig, omega;
      if (ss >> mode >> eig >> omega) {
        r.omega.push_back(omega);
      } else if (!r.omega.empty() && line.find_first_not_of(" \t\r") != std::string::npos) {
        in_eigen = false;
      }
    }
  }
  return r;
}

namespace {

/// The station's displacement from a printed block: a node's value, or along a member the linear
/// interpolation between the two mesh nodes around s (X4).
Eigen::Vector3d station_value(const model::Model& m, const CcxMesh& mesh, const model::Station& s,
                              const DatResults::Block& b) {
  auto value = [&](int id) -> Eigen::Vector3d {
    for (const auto& [n, u] : b.values)
      if (n == id) return u;
    throw NumericalError("ccx: node " + std::to_string(id) + " missing from the printed displacements");
  };
  if (s.node >= 0) return value(mesh.model_node[static_cast<std::size_t>(s.node)]);
  const auto& ids = mesh.member_nodes[static_cast<std::size_t>(s.member)];
  const double x = s.s * static_cast<double>(ids.size() - 1);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(std::floor(x)), ids.size() - 2);
  const double w = x - static_cast<double>(k);
  (void)m;
  return (1 - w) * value(ids[k]) + w * value(ids[k + 1]);
}

/// The first *ERROR line of the ccx log, or "".
std::string first_error(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.find("*ERROR") != std::string::npos) return line.substr(line.find("*ERROR"));
  return "";
}

}  // namespace

nlohmann::json run(const model::Model& m, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  check_supported(m);
  const CcxMesh mh = mesh(m);
  const fs::path dir = options.out_dir / "ccx";
  fs::create_directories(dir);
  {
    std::ofstream deck(dir / "model.inp");
    deck << write_deck(m, mh);
    if (!deck) throw std::runtime_error("ccx: cannot write " + (dir / "model.inp").string());
  }
  fs::remove(dir / "model.dat");
  const std::string cmd = "cd '" + dir.string() + "' && OMP_NUM_THREADS=1 '" + options.ccx + "' -i model > ccx.log 2>&1";
  spdlog::info("ccx: {} nodes, {} B32R elements; running {}", mh.nodes.size(), mh.elements.size(), options.ccx);
  const int raw = std::system(cmd.c_str());
  const int rc = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  if (rc == 127) throw std::runtime_error("ccx: '" + options.ccx + "' not found (install calculix-ccx: scripts/setup.sh)");
  const std::string err = first_error(dir / "ccx.log");
  nlohmann::json summary{{"solver", "ccx"},
                         {"model", m.name},
                         {"model_file", m.source_file},
                         {"status", "ok"},
                         {"ccx", {{"version", "2.20 (Debian calculix-ccx)"},
                                  {"element", "B32R (quadratic beam expanded to C3D20R)"},
                                  {"elements", mh.elements.size()},
                                  {"nodes", mh.nodes.size()},
                                  {"deck", (dir / "model.inp").string()},
                                  {"exit_status", rc}}}};
  if (rc != 0 || !err.empty()) {
    summary["status"] = "failed";
    summary["message"] = err.empty() ? "ccx exited with status " + std::to_string(rc) : err;
    model::write_json_atomic(dir / "summary.json", summary);
    throw NumericalError("ccx: " + summary["message"].get<std::string>() + " (log: " + (dir / "ccx.log").string() + ")");
  }
  const DatResults r = read_dat(dir / "model.dat");
  if (m.analysis.type == model::AnalysisType::modal) {
    summary["analysis"] = "modal";
    nlohmann::json f = nlohmann::json::array(), w = nlohmann::json::array();
    for (double om : r.omega) {
      w.push_back(om);
      f.push_back(om / (2 * M_PI));
    }
    summary["modal"] = {{"omega_rad_s", w}, {"frequencies_hz", f}};
  } else {
    summary["analysis"] = "static";
    nlohmann::json levels = nlohmann::json::array();
    for (std::size_t k = 0; k < m.analysis.load_factors.size(); ++k) {
      // the last block printed in step k + 1 (total time k + 1: each step has time 1)
      const DatResults::Block* b = nullptr;
      for (const auto& blk : r.displacements)
        if (std::abs(blk.time - static_cast<double>(k + 1)) < 1e-6) b = &blk;
      if (!b)
        throw NumericalError("ccx: no converged result for load level " + std::to_string(k) +
                             " (load factor " + std::to_string(m.analysis.load_factors[k]) + ") in model.dat");
      nlohmann::json st = nlohmann::json::object();
      for (const model::Station& s : m.stations) {
        const Eigen::Vector3d u = station_value(m, mh, s, *b);
        st[s.name] = {{"displacement", {u.x(), u.y(), u.z()}}};
      }
      levels.push_back({{"load_factor", m.analysis.load_factors[k]}, {"stations", st}});
    }
    summary["static"] = {{"levels", levels}};
  }
  summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  model::write_json_atomic(dir / "summary.json", summary);
  return summary;
}

}  // namespace memdem::ccx_ref
