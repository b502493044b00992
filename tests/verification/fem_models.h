#pragma once
/// Small model documents (schema memdem-model/1) the FEM verification tests build in code.
#include <nlohmann/json.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "model/reader.h"

namespace fem_test {

using json = nlohmann::json;

/// Column `name` of a CSV file with a header line (empty if there is no such column).
inline std::vector<double> column(const std::filesystem::path& file, const std::string& name) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  std::string h;
  int idx = -1, k = 0;
  while (std::getline(hs, h, ',')) {
    if (h == name) idx = k;
    ++k;
  }
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string v;
    for (int j = 0; std::getline(ls, v, ','); ++j)
      if (j == idx) out.push_back(std::stod(v));
  }
  return out;
}

inline memdem::model::Model build(const json& doc) {
  return memdem::model::model_from_json(doc, "test:" + doc.value("name", std::string("model")), ".");
}

/// The 45-degree bend (benchmarks.md section 1), published units taken as a consistent system: R = 100,
/// 1 x 1 section, E = 1e7, G = 5e6 (shear factor 1, GA = 5e6), J = 1/6, tip force along +z.
inline json bend45(int n_el, std::vector<double> load_factors, int load_steps) {
  return {{"schema", "memdem-model/1"},
          {"name", "bend45"},
          {"materials", {{{"id", "m"}, {"E", 1e7}, {"G", 5e6}, {"density", 1.0}}}},
          {"sections",
           {{{"id", "s"}, {"shape", "general"}, {"A", 1.0}, {"Iy", 1.0 / 12}, {"Iz", 1.0 / 12},
             {"J", 1.0 / 6}, {"shear_factor", 1.0}}}},
          {"nodes", {{{"id", "A"}, {"xyz", {0, 0, 0}}},
                     {{"id", "B"}, {"xyz", {100 - 100 / std::sqrt(2.0), 100 / std::sqrt(2.0), 0}}}}},
          {"members", {{{"id", "arc"}, {"type", "arc"}, {"nodes", {"A", "B"}}, {"center", {100, 0, 0}},
                        {"section", "s"}, {"material", "m"}, {"orientation", {0, 0, 1}}}}},
          {"supports", {{{"node", "A"}, {"dofs", "fixed"}}}},
          {"loads", {{{"node", "B"}, {"force", {0, 0, 1}}}}},
          {"stations", {{{"name", "tip"}, {"node", "B"}}}},
          {"analysis", {{"type", "static"}, {"load_factors", load_factors},
                        {"fem", {{"load_steps", load_steps}, {"newton_tolerance", 1e-10}}}}},
          {"discretization", {{"beam_theory", "timoshenko"}, {"fem", {{"elements_per_member", n_el}}}}}};
}

/// A straight cantilever along +x, clamped at the origin, with a tip moment about +z (roll-up,
/// benchmarks.md section 2): L = 10, EI = 1000 (E = 12000, I = 1/12), EA = GA large.
inline json rollup(int n_el, double k, int load_steps) {
  const double L = 10, EI = 1000;
  const double M = 2 * M_PI * EI / L;
  return {{"schema", "memdem-model/1"},
          {"name", "rollup"},
          {"materials", {{{"id", "m"}, {"E", 12000.0}, {"G", 6000.0}, {"density", 1.0}}}},
          {"sections",
           {{{"id", "s"}, {"shape", "general"}, {"A", 1000.0}, {"Iy", 1.0 / 12}, {"Iz", 1.0 / 12},
             {"J", 1.0 / 6}, {"shear_factor", 1.0}}}},
          {"nodes", {{{"id", "A"}, {"xyz", {0, 0, 0}}}, {{"id", "B"}, {"xyz", {L, 0, 0}}}}},
          {"members", {{{"id", "b"}, {"nodes", {"A", "B"}}, {"section", "s"}, {"material", "m"}}}},
          {"supports", {{{"node", "A"}, {"dofs", "fixed"}}}},
          {"loads", {{{"node", "B"}, {"moment", {0, 0, M}}}}},
          {"stations", {{{"name", "tip"}, {"node", "B"}}}},
          {"analysis", {{"type", "static"}, {"load_factors", {k}},
                        {"fem", {{"load_steps", load_steps}, {"newton_tolerance", 1e-9},
                                 {"max_iterations", 40}}}}},
          {"discretization", {{"beam_theory", "euler_bernoulli"}, {"fem", {{"elements_per_member", n_el}}}}}};
}

/// A shallow two-bar arch (von Mises truss, benchmarks-free closed form): bars from (-1, 0) and (1, 0) to the
/// apex C at (0, 0.1), one element each, EI/(EA h^2) = 1e-6, apex held against sway; load -y at C under load
/// control. The truss law P(w) = 2 EA (L0 - l)/L0 (h - w)/l, l = sqrt(a^2 + (h - w)^2) holds exactly for the
/// local element's axial force.
inline json shallow_arch_load_control(double load_factor, int load_steps, int max_iterations) {
  return {{"schema", "memdem-model/1"},
          {"name", "arch"},
          {"materials", {{{"id", "m"}, {"E", 1.0}, {"G", 0.5}, {"density", 1.0}}}},
          {"sections", {{{"id", "s"}, {"shape", "general"}, {"A", 1.0}, {"Iy", 1e-8}, {"Iz", 1e-8},
                         {"J", 2e-8}, {"shear_factor", 1.0}}}},
          {"nodes", {{{"id", "L"}, {"xyz", {-1, 0, 0}}}, {{"id", "C"}, {"xyz", {0, 0.1, 0}}},
                     {{"id", "R"}, {"xyz", {1, 0, 0}}}}},
          {"members", {{{"id", "a"}, {"nodes", {"L", "C"}}, {"section", "s"}, {"material", "m"}},
                       {{"id", "b"}, {"nodes", {"C", "R"}}, {"section", "s"}, {"material", "m"}}}},
          {"supports", {{{"node", "L"}, {"dofs", {"ux", "uy", "uz", "rx", "ry"}}},
                        {{"node", "R"}, {"dofs", {"ux", "uy", "uz", "rx", "ry"}}},
                        {{"node", "C"}, {"dofs", {"ux", "uz", "rx", "ry"}}}}},
          {"loads", {{{"node", "C"}, {"force", {0, -1, 0}}}}},
          {"stations", {{{"name", "apex"}, {"node", "C"}}}},
          {"analysis", {{"type", "static"}, {"load_factors", {load_factor}},
                        {"fem", {{"load_steps", load_steps}, {"max_iterations", max_iterations},
                                 {"newton_tolerance", 1e-10}}}}},
          {"discretization", {{"beam_theory", "euler_bernoulli"}, {"fem", {{"elements_per_member", 1}}}}}};
}
/// The stiff-axial cantilever of issue 13, 2.1: L = 1 m, general section with EI = 1 N m^2 and EA = 1e6 N
/// (E = 1e6 Pa, A = 1 m^2, I = 1e-6 m^4), ten Euler-Bernoulli elements, a dead tip load of 3 N in -z (tip
/// rotation ~ 1 rad), 20 load steps of either path following.
inline json stiff_axial_cantilever(const char* path_following) {
  return {{"schema", "memdem-model/1"},
          {"name", "stiff_axial"},
          {"materials", {{{"id", "m"}, {"E", 1e6}, {"G", 5e5}, {"density", 1.0}}}},
          {"sections", {{{"id", "s"}, {"shape", "general"}, {"A", 1.0}, {"Iy", 1e-6}, {"Iz", 1e-6}, {"J", 2e-6},
                         {"shear_factor", 1.2}}}},
          {"nodes", {{{"id", "A"}, {"xyz", {0, 0, 0}}}, {{"id", "B"}, {"xyz", {1, 0, 0}}}}},
          {"members", {{{"id", "b"}, {"nodes", {"A", "B"}}, {"section", "s"}, {"material", "m"}}}},
          {"supports", {{{"node", "A"}, {"dofs", "fixed"}}}},
          {"loads", {{{"node", "B"}, {"force", {0, 0, -3}}}}},
          {"stations", {{{"name", "tip"}, {"node", "B"}}}},
          {"analysis", {{"type", "static"}, {"load_factors", {1.0}},
                        {"fem", {{"path_following", path_following}, {"load_steps", 20}}}}},
          {"discretization", {{"beam_theory", "euler_bernoulli"}, {"fem", {{"elements_per_member", 10}}}}}};
}

inline double shallow_arch_load(double w) {
  const double a = 1, h = 0.1, L0 = std::hypot(a, h), l = std::hypot(a, h - w);
  return 2 * (L0 - l) / L0 * (h - w) / l;
}

}  // namespace fem_test
