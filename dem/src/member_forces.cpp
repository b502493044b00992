/// Member end forces, reactions and the equilibrium check of the DEM (D17). See dem/member_forces.h.

#include "dem/member_forces.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

#include "dem/bond_law.h"

namespace memdem::dem {

Eigen::Matrix3d bond_section_frame(const System& s, Eigen::Index b) {
  const BondSet& B = s.disc().bonds;
  const auto pa = static_cast<std::size_t>(B.ends(0, b)), pb = static_cast<std::size_t>(B.ends(1, b));
  const Eigen::Matrix3d E = s.q[pa].slerp(0.5, s.q[pb]).toRotationMatrix() * B.frame0(b);
  const Eigen::Vector3d x = s.bond_state.d_old.col(b).normalized();
  const Eigen::Vector3d y = (E.col(1) - E.col(1).dot(x) * x).normalized();
  Eigen::Matrix3d F;
  F.col(0) = x;
  F.col(1) = y;
  F.col(2) = x.cross(y);
  return F;
}

model::Vector6d bond_section_force(const System& s, Eigen::Index b, double w) {
  const Eigen::Vector3d f = s.bond_loads.force(b), m = s.bond_loads.couple(b);
  const Eigen::Vector3d d = s.bond_state.d_old.col(b);
  // (D17) x_C - x = (1/2 - w) d
  const Eigen::Vector3d M = -m - ((0.5 - w) * d).cross(f);
  const Eigen::Matrix3d F = bond_section_frame(s, b);
  model::Vector6d out;
  out << F.transpose() * (-f), F.transpose() * M;
  return out;
}

std::vector<std::vector<int>> member_bonds(const Discretization& d, std::size_t n_members) {
  std::vector<std::vector<int>> out(n_members);
  for (std::size_t b = 0; b < d.bonds.n_bonds(); ++b) out.at(static_cast<std::size_t>(d.bonds.member[b])).push_back(static_cast<int>(b));
  // chain order: bond k joins member_particles[k] and [k + 1] (discretize() builds them so; checked here)
  for (std::size_t mi = 0; mi < n_members; ++mi) {
    const auto& chain = d.member_particles[mi];
    auto& bl = out[mi];
    std::vector<int> ordered(bl.size(), -1);
    for (int b : bl)
      for (std::size_t k = 0; k + 1 < chain.size(); ++k)
        if (d.bonds.ends(0, b) == chain[k] && d.bonds.ends(1, b) == chain[k + 1]) ordered.at(k) = b;
    bl = ordered;
  }
  return out;
}

std::vector<model::SectionForce> member_end_forces(const System& s, const std::vector<std::vector<int>>& bonds,
                                                   const std::vector<int>& members) {
  std::vector<model::SectionForce> out;
  for (int mi : members) {
    const auto& bl = bonds.at(static_cast<std::size_t>(mi));
    out.push_back({mi, "a", 0.0, bond_section_force(s, bl.front(), 0.0)});
    out.push_back({mi, "b", 1.0, bond_section_force(s, bl.back(), 1.0)});
  }
  return out;
}

std::vector<model::SectionForce> member_forces(const System& s, const model::Model& m,
                                               const std::vector<std::vector<int>>& bonds) {
  std::vector<int> all(m.n_members());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<model::SectionForce> out = member_end_forces(s, bonds, all);
  for (const auto& st : m.stations) {
    if (st.member < 0) continue;
    const auto& bl = bonds.at(static_cast<std::size_t>(st.member));
    const int nb = static_cast<int>(bl.size());
    // the same rule as the station map of discretize(): bond k = floor(s nb) (the last bond at s = 1)
    const double u = std::clamp(st.s, 0.0, 1.0) * nb;
    const int k = std::min(static_cast<int>(std::floor(u)), nb - 1);
    out.push_back({st.member, st.name, st.s, bond_section_force(s, bl[static_cast<std::size_t>(k)], u - k)});
  }
  return out;
}

std::vector<model::Reaction> support_reactions(const System& s, const model::Model& m) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> g;
  s.gather_bond_loads(g);
  const auto& P = s.disc().particles;
  std::vector<model::Reaction> out;
  for (const auto& sup : m.supports) {
    const int p = sup.node;  // particle i < n_nodes is model node i
    model::Vector6d load = g.col(p);
    const int slot = s.load_slot(p);
    if (slot >= 0) load << load.head<3>() + s.f_ext.col(slot), load.tail<3>() + s.t_ext.col(slot);
    load.head<3>() -= P.mass(p) * s.ground_acc;
    for (int c = 0; c < 6; ++c)
      if (P.fixed[static_cast<std::size_t>(p)][static_cast<std::size_t>(c)]) out.push_back({p, c, -load(c)});
    if (!sup.has_springs()) continue;
    // (D17 with D21) a sprung DOF's reaction is the spring's load on the particle (already inside the gathered
    // load, which is why it is not taken from `load`).
    Eigen::Vector3d fs, ms;
    s.support_spring_loads(p, fs, ms);
    for (int c = 0; c < 6; ++c)
      if (sup.springs[static_cast<std::size_t>(c)] != 0) out.push_back({p, c, c < 3 ? fs(c) : ms(c - 3)});
  }
  return out;
}

model::Equilibrium static_equilibrium(const System& s, const std::vector<model::Reaction>& reactions) {
  const Eigen::Matrix3Xd x = s.positions();
  std::vector<model::PointLoad> loads = model::reaction_loads(reactions, x);
  for (Eigen::Index p = 0; p < x.cols(); ++p) {
    const int slot = s.load_slot(p);
    if (slot >= 0) loads.push_back({x.col(p), s.f_ext.col(slot), s.t_ext.col(slot)});
  }
  return model::equilibrium_check(loads);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> bond_centre_forces(const System& s) {
  const auto nb = static_cast<Eigen::Index>(s.disc().bonds.n_bonds());
  Eigen::Matrix<double, 6, Eigen::Dynamic> out(6, nb);
  for (Eigen::Index b = 0; b < nb; ++b) out.col(b) = bond_section_force(s, b, 0.5);
  return out;
}

MemberForceOutputs::MemberForceOutputs(const model::Model& m, const Discretization& d,
                                       const std::filesystem::path& dir, bool dynamic)
    : m_(m), bonds_(member_bonds(d, m.n_members())) {
  if (!dynamic) {
    tables_.emplace(m, dir);
    return;
  }
  histories_ = std::make_unique<model::DynamicForceHistories>(m, dir, model::reaction_dofs(m));
}

nlohmann::json MemberForceOutputs::static_level(double load_factor, const System& s) {
  const std::vector<model::Reaction> r = support_reactions(s, m_);
  const model::Equilibrium e = static_equilibrium(s, r);
  tables_->add_level(load_factor, member_forces(s, m_, bonds_), r);
  spdlog::info("dem static: load factor {} equilibrium check (D17): |sum F| / sum |F_i| = {:.3e}, "
               "|sum M_O| / sum (|x||F| + |M|) = {:.3e}", load_factor, e.force_error, e.moment_error);
  return {{"reactions", model::reactions_json(m_, r)}, {"equilibrium", e.json()}};
}

void MemberForceOutputs::dynamic_row(double t, const System& s) {
  histories_->write(t, member_end_forces(s, bonds_, m_.output.member_force_members), support_reactions(s, m_));
}

}  // namespace memdem::dem
