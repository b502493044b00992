/// The CalculiX deck of a memdem model (doc/theory.md X1-X3): the mesh, the refusals, the keyword cards.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ccx_ref/ccx.h"
#include "model/errors.h"
#include "model/member_loads.h"

namespace memdem::ccx_ref {

namespace {

std::string at(const std::string& p, std::size_t i) { return p + "[" + std::to_string(i) + "]"; }

/// Numbers for the deck: CalculiX reads a field of at most 20 characters, so 14 significant digits (sign,
/// 14 digits, point and a two-digit exponent fill 20; |x| < 1e-99 is written as 0). 1e-14 relative is far below
/// what the comparison resolves.
std::string num(double x) {
  if (std::abs(x) < 1e-99) return "0";
  char b[32];
  std::snprintf(b, sizeof b, "%.14g", x);
  return b;
}

void refuse(const model::Model& m, const std::string& path, const std::string& what) {
  throw InputError(m.source_file.empty() ? "<model>" : m.source_file, path,
                   what + " (not mapped to CalculiX: doc/theory.md X1-X3; run it with memdem dem / fem)");
}

}  // namespace

int elements_per_member(const model::Model& m, const model::Member& mem) {
  if (m.discretization.fem_elements_per_member > 0) return m.discretization.fem_elements_per_member;
  const double h = m.discretization.fem_max_element_length;
  if (!(h > 0))
    throw InputError(m.source_file, "discretization.fem", "needs elements_per_member or max_element_length");
  return std::max(1, static_cast<int>(std::ceil(model::member_length(m, mem) / h - 1e-9)));
}

void check_supported(const model::Model& m) {
  using model::AnalysisType;
  if (m.analysis.type == AnalysisType::dynamic)
    refuse(m, "analysis.type", "a dynamic analysis (value \"dynamic\"; expected \"static\" or \"modal\")");
  for (std::size_t i = 0; i < m.sections.size(); ++i) {
    const auto s = m.sections[i].shape;
    if (s != model::SectionShape::rectangle && s != model::SectionShape::circle && s != model::SectionShape::tube)
      refuse(m, at("sections", i) + ".shape",
             "section shape of \"" + m.sections[i].id +
                 "\" (expected \"rectangle\", \"circle\" or \"tube\": CalculiX computes its own properties from "
                 "the shape, so a \"general\" section or a steel shape has no *BEAM SECTION here yet)");
  }
  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    const auto& mat = m.materials[i];
    const double nu = mat.E / (2 * mat.G) - 1;
    if (!(nu > -1 && nu < 0.5))
      refuse(m, at("materials", i) + ".G",
             "E / (2 G) - 1 = " + num(nu) + " is no isotropic Poisson ratio (expected G in (E/3, E/2))");
  }
  for (std::size_t i = 0; i < m.members.size(); ++i)
    for (const auto& end : m.members[i].released)
      for (bool r : end)
        if (r) refuse(m, at("members", i) + ".releases", "member end releases");
  for (std::size_t i = 0; i < m.supports.size(); ++i) {
    if (m.supports[i].has_springs()) refuse(m, at("supports", i) + ".springs", "support springs");
    if (m.supports[i].has_prescribed()) refuse(m, at("supports", i) + ".prescribed", "prescribed support DOFs");
  }
  for (std::size_t i = 0; i < m.masses.size(); ++i)
    if (m.masses[i].inertia.squaredNorm() > 0) refuse(m, at("masses", i) + ".inertia", "nodal rotary inertia");
  if (m.gravity.squaredNorm() > 0) refuse(m, "gravity", "gravity");
  if (!m.member_loads.empty()) refuse(m, "member_loads", "member loads");
  if (model::has_permanent_loads(m)) refuse(m, "loads", "permanent loads");
  if (m.analysis.fem.displacement_control)
    refuse(m, "analysis.fem.displacement_control", "displacement control");
}

CcxMesh mesh(const model::Model& m) {
  CcxMesh out;
  out.model_node.resize(m.n_nodes());
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    out.nodes.push_back(m.nodes[i]);
    out.model_node[i] = static_cast<int>(i) + 1;
  }
  for (std::size_t im = 0; im < m.n_members(); ++im) {
    const model::Member& mem = m.members[im];
    const int n = elements_per_member(m, mem);
    std::vector<int> ids(static_cast<std::size_t>(2 * n + 1));
    ids.front() = out.model_node[static_cast<std::size_t>(mem.node_a)];
    ids.back() = out.model_node[static_cast<std::size_t>(mem.node_b)];
    for (int k = 1; k < 2 * n; ++k) {
      out.nodes.push_back(model::member_point(m, mem, static_cast<double>(k) / (2 * n)));
      ids[static_cast<std::size_t>(k)] = static_cast<int>(out.nodes.size());
    }
    for (int e = 0; e < n; ++e) {
      out.elements.push_back({ids[static_cast<std::size_t>(2 * e)], ids[static_cast<std::size_t>(2 * e + 1)],
                              ids[static_cast<std::size_t>(2 * e + 2)]});
      out.element_member.push_back(static_cast<int>(im));
      // (X1) the section's 1-direction is the member's local y (the orientation's part normal to the axis)
      out.element_normal.push_back(model::member_frame(m, mem, (e + 0.5) / n).col(1));
    }
    out.member_nodes.push_back(ids);
  }
  return out;
}

std::string write_deck(const model::Model& m, const CcxMesh& mesh) {
  std::ostringstream d;
  d << "** memdem model '" << m.name << "' for CalculiX 2.20 (doc/theory.md X1-X3), SI units\n*HEADING\n" << m.name
    << "\n*NODE, NSET=NALL\n";
  for (std::size_t k = 0; k < mesh.nodes.size(); ++k)
    d << k + 1 << ", " << num(mesh.nodes[k].x()) << ", " << num(mesh.nodes[k].y()) << ", " << num(mesh.nodes[k].z())
      << "\n";
  // one element set per member (its own section and orientation card per element: the normal turns on arcs)
  for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
    const auto& el = mesh.elements[e];
    d << "*ELEMENT, TYPE=B32R, ELSET=E" << e + 1 << "\n" << e + 1 << ", " << el[0] << ", " << el[1] << ", " << el[2]
      << "\n";
  }
  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    const auto& mat = m.materials[i];
    d << "*MATERIAL, NAME=M" << i + 1 << "\n*ELASTIC\n" << num(mat.E) << ", " << num(mat.E / (2 * mat.G) - 1) << "\n";
    if (mat.density > 0) d << "*DENSITY\n" << num(mat.density) << "\n";
  }
  for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
    const model::Member& mem = m.members[static_cast<std::size_t>(mesh.element_member[e])];
    const model::Section& s = m.sections[static_cast<std::size_t>(mem.section)];
    const Eigen::Vector3d& n1 = mesh.element_normal[e];
    d << "*BEAM SECTION, ELSET=E" << e + 1 << ", MATERIAL=M" << mem.material + 1 << ", SECTION=";
    // (X1) RECT: thickness along the 1-direction (local y: b), then along the 2-direction (local z: h);
    // CIRC: radius; PIPE: outer radius, wall thickness.
    if (s.shape == model::SectionShape::rectangle)
      d << "RECT\n" << num(s.dims[0]) << ", " << num(s.dims[1]) << "\n";
    else if (s.shape == model::SectionShape::circle)
      d << "CIRC\n" << num(0.5 * s.dims[0]) << ", " << num(0.5 * s.dims[0]) << "\n";
    else
      d << "PIPE\n" << num(0.5 * s.dims[0]) << ", " << num(s.dims[1]) << "\n";
    d << num(n1.x()) << ", " << num(n1.y()) << ", " << num(n1.z()) << "\n";
  }
  // nodal masses (MASS elements), numbered after the beams
  for (std::size_t i = 0; i < m.masses.size(); ++i) {
    if (!(m.masses[i].mass > 0)) continue;
    const std::size_t id = mesh.elements.size() + i + 1;
    d << "*ELEMENT, TYPE=MASS, ELSET=EM" << i + 1 << "\n"
      << id << ", " << mesh.model_node[static_cast<std::size_t>(m.masses[i].node)] << "\n*MASS, ELSET=EM" << i + 1
      << "\n" << num(m.masses[i].mass) << "\n";
  }
  d << "*BOUNDARY\n";
  for (const model::Support& s : m.supports)
    for (int c = 0; c < 6; ++c)
      if (s.fixed[static_cast<std::size_t>(c)])
        d << mesh.model_node[static_cast<std::size_t>(s.node)] << ", " << c + 1 << ", " << c + 1 << "\n";
  // the nodes the stations read
  std::vector<int> st;
  for (const model::Station& s : m.stations) {
    if (s.node >= 0) {
      st.push_back(mesh.model_node[static_cast<std::size_t>(s.node)]);
    } else {
      const auto& ids = mesh.member_nodes[static_cast<std::size_t>(s.member)];
      const double x = s.s * static_cast<double>(ids.size() - 1);
      const auto k = std::min<std::size_t>(static_cast<std::size_t>(std::floor(x)), ids.size() - 2);
      st.push_back(ids[k]);
      st.push_back(ids[k + 1]);
    }
  }
  std::sort(st.begin(), st.end());
  st.erase(std::unique(st.begin(), st.end()), st.end());
  if (!st.empty()) {
    d << "*NSET, NSET=NSTATIONS\n";
    for (int id : st) d << id << "\n";
  }
  const std::string print = st.empty() ? "" : "*NODE PRINT, NSET=NSTATIONS\nU\n";
  if (m.analysis.type == model::AnalysisType::modal) {
    d << "*STEP\n*FREQUENCY\n" << m.analysis.n_modes << "\n" << print << "*END STEP\n";
    return d.str();
  }
  // (X2) statics: one geometrically nonlinear step per load level, the loads at factor x reference (OP=NEW:
  // each level's total, not an increment), automatic incrementation from a tenth of the step
  for (double f : m.analysis.load_factors) {
    d << "*STEP, NLGEOM, INC=1000\n*STATIC\n0.1, 1.0, 1e-6, 1.0\n*CLOAD, OP=NEW\n";
    for (const model::NodalLoad& l : m.loads) {
      const int id = mesh.model_node[static_cast<std::size_t>(l.node)];
      for (int c = 0; c < 3; ++c) {
        if (l.force[c] != 0) d << id << ", " << c + 1 << ", " << num(f * l.force[c]) << "\n";
        if (l.moment[c] != 0) d << id << ", " << c + 4 << ", " << num(f * l.moment[c]) << "\n";
      }
    }
    d << print << "*END STEP\n";
  }
  return d.str();
}

}  // namespace memdem::ccx_ref
