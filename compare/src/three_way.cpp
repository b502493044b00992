/// The three-way comparison DEM / FEM / CalculiX (compare/three_way.h, C13).

#include "compare/three_way.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "ccx_ref/ccx.h"
#include "model/errors.h"

namespace memdem::compare {

namespace {

using json = nlohmann::json;

json read_summary(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("compare: no " + file.string());
  return json::parse(in);
}

Eigen::Vector3d displacement(const json& level, const std::string& station) {
  const json& u = level.at("stations").at(station).at("displacement");
  return {u[0].get<double>(), u[1].get<double>(), u[2].get<double>()};
}

/// A row's C13 of the pairs dem-fem, dem-ccx, fem-ccx.
std::array<double, 3> pair_values(const json& row) {
  const json& c = row.at("C13");
  return {c.at("dem-fem").get<double>(), c.at("dem-ccx").get<double>(), c.at("fem-ccx").get<double>()};
}

/// A modal row's frequencies of dem, fem, ccx [Hz].
std::array<double, 3> frequencies(const json& row) {
  const json& f = row.at("frequencies_hz");
  return {f.at("dem").get<double>(), f.at("fem").get<double>(), f.at("ccx").get<double>()};
}

std::string sci(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", x);
  return b;
}

}  // namespace

json three_way(const model::Model& model, const model::Model& ccx_model, const std::filesystem::path& out_dir) {
  if (model.analysis.type == model::AnalysisType::dynamic)
    throw InputError(model.source_file, "analysis.type",
                     "--solvers with ccx compares static and modal analyses only so far (expected \"static\" or "
                     "\"modal\")");
  ccx_ref::RunOptions o;
  o.out_dir = out_dir;
  const json sc = ccx_ref::run(ccx_model, o);
  if (model.analysis.type == model::AnalysisType::modal) {
    // (C13, modal) the frequencies in ascending order, paired by rank: (f_a - f_b) / f_fem per mode
    const json fd = read_summary(out_dir / "dem" / "modal" / "summary.json").at("modal").at("frequencies_hz");
    const json ff = read_summary(out_dir / "fem" / "modal" / "summary.json").at("modal").at("frequencies_hz");
    const json& fc = sc.at("modal").at("frequencies_hz");
    json modes = json::array();
    for (std::size_t k = 0; k < std::min({fd.size(), ff.size(), fc.size()}); ++k) {
      const double d = fd[k].get<double>(), f = ff[k].get<double>(), c = fc[k].get<double>();
      modes.push_back({{"mode", k + 1},
                       {"frequencies_hz", {{"dem", d}, {"fem", f}, {"ccx", c}}},
                       {"C13", {{"dem-fem", (d - f) / f}, {"dem-ccx", (d - c) / f}, {"fem-ccx", (f - c) / f}}}});
    }
    return {{"solvers", {"dem", "fem", "ccx"}},
            {"metric", "C13 (modal): (f_a - f_b) / f_fem per mode, modes paired by rank (no MAC: CalculiX "
                       "prints translations only)"},
            {"ccx", sc.at("ccx")},
            {"modes", modes}};
  }
  const json sd = read_summary(out_dir / "dem" / "summary.json");
  const json sf = read_summary(out_dir / "fem" / "summary.json");
  const char* names[3] = {"dem", "fem", "ccx"};
  const json* s[3] = {&sd, &sf, &sc};
  json levels = json::array();
  for (std::size_t k = 0; k < model.analysis.load_factors.size(); ++k) {
    double scale = 0;
    for (const model::Station& st : model.stations)
      scale = std::max(scale, displacement(sf.at("static").at("levels").at(k), st.name).norm());
    json pairs = json::object(), stations = json::object();
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b) {
        double d = 0;
        for (const model::Station& st : model.stations)
          d = std::max(d, (displacement(s[a]->at("static").at("levels").at(k), st.name) -
                           displacement(s[b]->at("static").at("levels").at(k), st.name))
                              .norm());
        pairs[std::string(names[a]) + "-" + names[b]] = scale > 0 ? d / scale : 0.0;
      }
    for (const model::Station& st : model.stations) {
      json row = json::object();
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector3d u = displacement(s[a]->at("static").at("levels").at(k), st.name);
        row[names[a]] = {u.x(), u.y(), u.z()};
      }
      stations[st.name] = row;
    }
    levels.push_back({{"load_factor", model.analysis.load_factors[k]},
                      {"scale_m", scale},
                      {"C13", pairs},
                      {"stations", stations}});
  }
  return {{"solvers", {"dem", "fem", "ccx"}},
          {"metric", "C13: max over stations |u_a - u_b| / max over stations |u_fem| per load level"},
          {"ccx", sc.at("ccx")},
          {"levels", levels}};
}

std::string three_way_markdown(const json& b) {
  std::ostringstream md;
  if (b.contains("modes")) {
    md << "\n## Three-way: DEM, FEM, CalculiX (C13, modal)\n\nCalculiX " << b.at("ccx").value("elements", 0)
       << " B32R elements. Modes paired by rank; C13 = (f_a - f_b) / f_fem.\n\n| mode | f_dem [Hz] | f_fem [Hz] | "
          "f_ccx [Hz] | dem-fem | dem-ccx | fem-ccx |\n|---|---|---|---|---|---|---|\n";
    for (const json& r : b.at("modes")) {
      const auto f = frequencies(r);
      const auto c = pair_values(r);
      char buf[200];
      std::snprintf(buf, sizeof buf, "| %d | %.7g | %.7g | %.7g | %s | %s | %s |\n", r.at("mode").get<int>(), f[0],
                    f[1], f[2], sci(c[0]).c_str(), sci(c[1]).c_str(), sci(c[2]).c_str());
      md << buf;
    }
    return md.str();
  }
  md << "\n## Three-way: DEM, FEM, CalculiX (C13)\n\nCalculiX " << b.at("ccx").value("version", "") << ", "
     << b.at("ccx").value("element", "") << ", " << b.at("ccx").value("elements", 0)
     << " elements (the FEM's mesh of this comparison; its own section properties and kinematics). C13 = max over "
        "stations |u_a - u_b| / max over stations |u_fem|.\n\n| load factor | dem-fem | dem-ccx | fem-ccx |\n"
        "|---|---|---|---|\n";
  for (const json& l : b.at("levels")) {
    const auto c = pair_values(l);
    md << "| " << l.at("load_factor").get<double>() << " | " << sci(c[0]) << " | " << sci(c[1]) << " | " << sci(c[2])
       << " |\n";
  }
  const json& last = b.at("levels").back();
  md << "\nStations at load factor " << last.at("load_factor").get<double>()
     << " [m]:\n\n| station | DEM | FEM | CalculiX |\n|---|---|---|---|\n";
  for (const auto& [name, row] : last.at("stations").items()) {
    md << "| " << name;
    for (const char* sname : {"dem", "fem", "ccx"}) {
      const json& u = row.at(sname);
      char buf[96];
      std::snprintf(buf, sizeof buf, " | (%.6g, %.6g, %.6g)", u[0].get<double>(), u[1].get<double>(),
                    u[2].get<double>());
      md << buf;
    }
    md << " |\n";
  }
  return md.str();
}

void print_three_way(const json& b, std::ostream& os) {
  if (b.contains("modes")) {
    os << "three-way modal (C13 = (f_a - f_b) / f_fem), CalculiX " << b.at("ccx").value("elements", 0)
       << " B32R elements:\n  mode    f_dem [Hz]    f_fem [Hz]    f_ccx [Hz]   dem-fem     dem-ccx     fem-ccx\n";
    for (const json& r : b.at("modes")) {
      const auto f = frequencies(r);
      const auto c = pair_values(r);
      char buf[200];
      std::snprintf(buf, sizeof buf, "  %4d  %12.7g  %12.7g  %12.7g  %10.3e  %10.3e  %10.3e\n", r.at("mode").get<int>(),
                    f[0], f[1], f[2], c[0], c[1], c[2]);
      os << buf;
    }
    return;
  }
  os << "three-way (C13 = max station |u_a - u_b| / max |u_fem|), CalculiX " << b.at("ccx").value("elements", 0)
     << " B32R elements:\n  load factor   dem-fem     dem-ccx     fem-ccx\n";
  for (const json& l : b.at("levels")) {
    const auto c = pair_values(l);
    char buf[128];
    std::snprintf(buf, sizeof buf, "  %11g   %.3e   %.3e   %.3e\n", l.at("load_factor").get<double>(), c[0], c[1],
                  c[2]);
    os << buf;
  }
}

}  // namespace memdem::compare
