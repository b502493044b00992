/// Validation and construction of the SI model from a document (doc/model-schema.md). One pass does both:
/// validate_model() runs it and returns the problems, model_from_json() runs it and throws them. Every
/// problem is collected (reading goes on past an error, skipping only what depends on the broken value).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "json_checker.h"
#include "model/ground_motion_io.h"
#include "model/reader.h"
#include "reader_steel_sections.h"
#include "model/sections.h"
#include "model/discretization_size.h"
#include "model/structure_check.h"
#include "reader_releases.h"
#include "model/units.h"

namespace memdem::model {

namespace {

using detail::at;
using detail::format_json;
using detail::format_number;
using detail::JsonChecker;
using detail::Range;
using nlohmann::json;

constexpr const char* kSchema = "memdem-model/1";
constexpr double kPi = 3.14159265358979323846;
/// Standard gravity [m/s^2] (ground-motion records in g).
constexpr double kStandardGravity = 9.80665;
/// Members shorter than this fraction of the model size are zero-length (doc/model-schema.md).
constexpr double kZeroLength = 1e-12;
/// Longest model name (it names the output folder; file systems take 255 bytes per name).
constexpr std::size_t kMaxNameLength = 100;
/// Relative difference of Iy and Iz above which a section is unsymmetric for the incremental bond law (the
/// same bound as dem/src/discretize.cpp).
constexpr double kSymmetricSection = 1e-9;
/// Angle [rad] within which a direction counts as parallel to the member axis (orientation rules).
constexpr double kParallelAngle = 1e-6;

Range open_interval(double lo, double hi) { return {lo, hi, true, true}; }
Range closed_interval(double lo, double hi) { return {lo, hi, false, false}; }
Range left_open(double lo, double hi) { return {lo, hi, true, false}; }

/// Largest |o . t(phi)| / |o| over the member's tangents t (the cosine of the smallest angle between the
/// orientation and the axis). Arcs: t(phi) = -sin(phi) e1 + cos(phi) e2, phi in [0, angle]; o . t is
/// |o_p| cos(phi - phi0), so its extremes are at the ends or at phi0, phi0 + pi when inside the arc.
double max_alignment(const Model& m, const Member& mem, const Eigen::Vector3d& o) {
  const double on = o.norm();
  if (mem.type == MemberType::straight) return std::abs(o.dot(member_tangent(m, mem, 0))) / on;
  const Eigen::Vector3d e1 = (m.nodes[mem.node_a] - mem.arc_center).normalized();
  const Eigen::Vector3d e2 = mem.arc_normal.cross(e1);
  auto dot_at = [&](double phi) { return std::abs(o.dot(-std::sin(phi) * e1 + std::cos(phi) * e2)) / on; };
  double best = std::max(dot_at(0), dot_at(mem.arc_angle));
  const double phi0 = std::atan2(-o.dot(e1), o.dot(e2));  // o . t(phi) = |o_p| cos(phi - phi0)
  for (double phi : {phi0, phi0 + kPi, phi0 - kPi, phi0 + 2 * kPi}) {
    double p = std::fmod(phi, 2 * kPi);
    if (p < 0) p += 2 * kPi;
    if (p <= mem.arc_angle) best = std::max(best, dot_at(p));
  }
  return best;
}

class Builder {
 public:
  Builder(const json& doc, const std::string& file, const std::filesystem::path& base_dir)
      : doc_(doc), c_(file), base_dir_(base_dir) {}

  std::vector<Problem> run(Model& m) {
    m = Model{};
    if (!c_.object(doc_, "",
                   {"schema", "name", "description", "units", "materials", "sections", "nodes", "members",
                    "supports", "masses", "functions", "loads", "ground_motion", "damping", "analysis",
                    "discretization", "stations", "output", "gravity", "member_loads"}))
      return c_.problems();
    top(m);
    units();
    materials(m);
    sections(m);
    nodes(m);
    members(m);
    supports(m);
    masses(m);
    functions(m);
    loads(m);
    gravity_and_member_loads(m);  // issue 14: reader_loads.inc
    ground_motion(m);
    damping(m);
    analysis(m);
    support_extras(m);
    ground_supports(m);
    discretization(m);
    stations(m);
    output(m);
    // Whole-structure checks only on an otherwise valid model (a broken member list would cascade).
    if (c_.problems().empty()) {
      for (const Problem& pr : check_discretization_size(m, c_.file())) c_.fail(pr.path, pr.message);
      for (const Problem& pr : check_structure(m, c_.file())) c_.fail(pr.path, pr.message);
    }
    return c_.problems();
  }

 private:
  const json& doc_;
  JsonChecker c_;
  std::filesystem::path base_dir_;
  std::unordered_map<std::string, int> node_index_, material_index_, section_index_, function_index_,
      member_index_;
  std::unordered_set<std::string> unusable_nodes_;  ///< ids of nodes whose position is invalid (reported there)

  /// Index of `id` (the value at obj[key]) in `index`, reporting an unknown reference.
  std::optional<int> reference(const json& obj, const std::string& path, const char* key, bool required,
                               const std::unordered_map<std::string, int>& index, const char* what) {
    const auto id = c_.id(obj, path, key, required);
    if (!id) return std::nullopt;
    return lookup(*id, at(path, key), index, what);
  }
  std::optional<int> lookup(const std::string& id, const std::string& path,
                            const std::unordered_map<std::string, int>& index, const char* what) {
    const auto it = index.find(id);
    if (it == index.end()) {
      if (&index == &node_index_ && unusable_nodes_.count(id)) return std::nullopt;  // its own error says why
      c_.fail(path, std::string("unknown ") + what + " (value \"" + id + "\"; expected the id of one of the " +
                        std::to_string(index.size()) + " " + what + "s)");
      return std::nullopt;
    }
    return it->second;
  }
  /// Registers an id, reporting a duplicate.
  void register_id(const std::optional<std::string>& id, const std::string& path,
                   std::unordered_map<std::string, int>& index, int i) {
    if (!id) return;
    if (!index.emplace(*id, i).second)
      c_.fail(path, "duplicate id (value \"" + *id + "\"; expected ids unique within the list)");
  }
  /// The array doc[key] (its elements are visited by the callers), or an empty one.
  const json& list(const char* key, bool required, std::size_t min_size) {
    static const json empty = json::array();
    const json* j = c_.array(doc_, "", key, required, min_size);
    return j ? *j : empty;
  }

  void top(Model& m) {
    if (const auto s = c_.string(doc_, "", "schema", true); s && *s != kSchema)
      c_.fail("schema", "unsupported schema (value \"" + *s + "\"; expected \"" + kSchema + "\")");
    if (const auto n = c_.string(doc_, "", "name", true)) {
      // The name is the default output folder results/<name>: it must be a plain folder name (not "." or
      // "..", which leave results/) of a length every file system takes.
      static const std::regex name_re("[A-Za-z0-9_][A-Za-z0-9_.-]*");
      if (!std::regex_match(*n, name_re) || n->size() > kMaxNameLength)
        c_.fail("name", "invalid name (value \"" + (n->size() > 80 ? n->substr(0, 77) + "..." : *n) +
                            "\"; expected letters, digits, _ . - only, starting with a letter, digit or _, at most " +
                            std::to_string(kMaxNameLength) + " characters)");
      m.name = *n;
    }
    if (const auto d = c_.string(doc_, "", "description", false)) m.description = *d;
  }

  void units() {
    const json* u = c_.field(doc_, "", "units", false);
    if (!u || !c_.object(*u, "units", {"length", "force", "mass", "time"})) return;
    const auto l = c_.choice(*u, "units", "length", {"m", "cm", "mm", "in", "ft"}, false);
    const auto f = c_.choice(*u, "units", "force", {"N", "kN", "lbf"}, false);
    const auto ms = c_.choice(*u, "units", "mass", {"kg", "t"}, false);
    c_.choice(*u, "units", "time", {"s"}, false);
    const char* lengths[] = {"m", "cm", "mm", "in", "ft"};
    const char* forces[] = {"N", "kN", "lbf"};
    const char* masses[] = {"kg", "t"};
    c_.set_units(Units(lengths[l.value_or(0)], forces[f.value_or(0)], masses[ms.value_or(0)], "s"));
  }

  void materials(Model& m) {
    const json& arr = list("materials", true, 1);
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("materials", i);
      const json& o = arr[i];
      if (!c_.object(o, p, {"id", "E", "G", "nu", "density"})) continue;
      Material mat;
      const auto id = c_.id(o, p, "id", true);
      register_id(id, at(p, "id"), material_index_, static_cast<int>(i));
      mat.id = id.value_or("");
      const auto E = c_.number(o, p, "E", Quantity::stress, Range::positive(), true);
      const bool has_g = o.contains("G"), has_nu = o.contains("nu");
      if (has_g == has_nu)
        c_.fail(p, has_g ? "both G and nu given (expected exactly one of G > 0 or nu in (-1, 0.5))"
                         : "missing G or nu (expected exactly one of G > 0 or nu in (-1, 0.5))");
      const auto G = c_.number(o, p, "G", Quantity::stress, Range::positive(), false);
      const auto nu = c_.number(o, p, "nu", Quantity::dimensionless, open_interval(-1, 0.5), false);
      const auto rho = c_.number(o, p, "density", Quantity::density, Range::non_negative(), true);
      mat.E = E.value_or(0);
      mat.G = G ? *G : (nu && E ? *E / (2 * (1 + *nu)) : 0);
      mat.density = rho.value_or(0);
      m.materials.push_back(mat);
    }
  }

  void sections(Model& m) {
    const json& arr = list("sections", true, 1);
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("sections", i);
      const json& o = arr[i];
      if (!o.is_object()) {
        c_.object(o, p, {});
        continue;
      }
      const auto id = c_.id(o, p, "id", true);
      register_id(id, at(p, "id"), section_index_, static_cast<int>(i));
      const auto shape = c_.choice(o, p, "shape", {"rectangle", "circle", "tube", "general", "i_shape", "box",
                                                   "channel", "angle"}, true);
      Section s;
      const Range pos = Range::positive();
      if (!shape) {
        c_.object(o, p, {"id", "shape", "b", "h", "d", "t", "A", "Iy", "Iz", "J", "shear_factor", "shear_factor_y",
                         "shear_factor_z", "tw", "tf", "b_top", "tf_top", "b_bottom", "tf_bottom", "r", "r_outer",
                         "r_inner", "r_toe"});
      } else if (*shape == 0) {
        c_.object(o, p, {"id", "shape", "b", "h", "J", "shear_factor", "shear_factor_y", "shear_factor_z"});
        const auto b = c_.number(o, p, "b", Quantity::length, pos, true);
        const auto h = c_.number(o, p, "h", Quantity::length, pos, true);
        if (b && h) s = rectangle_section("", *b, *h);
      } else if (*shape == 1) {
        c_.object(o, p, {"id", "shape", "d", "J", "shear_factor", "shear_factor_y", "shear_factor_z"});
        if (const auto d = c_.number(o, p, "d", Quantity::length, pos, true)) s = circle_section("", *d);
      } else if (*shape == 2) {
        c_.object(o, p, {"id", "shape", "d", "t", "J", "shear_factor", "shear_factor_y", "shear_factor_z"});
        const auto d = c_.number(o, p, "d", Quantity::length, pos, true);
        const auto t = c_.number(o, p, "t", Quantity::length, pos, true);
        if (d && t) {
          if (*t >= *d / 2)
            c_.fail(at(p, "t"), "wall too thick (value " +
                                    c_.value_with_unit(c_.units().from_si(*t, Quantity::length), Quantity::length) +
                                    "; expected 0 < t < d/2 = " +
                                    c_.value_with_unit(c_.units().from_si(*d / 2, Quantity::length),
                                                       Quantity::length) + ")");
          else
            s = tube_section("", *d, *t);
        }
      } else if (*shape >= static_cast<int>(SectionShape::i_shape)) {
        if (auto st = detail::read_steel_section(c_, o, p, static_cast<SectionShape>(*shape))) s = *st;
      } else {
        c_.object(o, p, {"id", "shape", "A", "Iy", "Iz", "J", "shear_factor", "shear_factor_y", "shear_factor_z"});
        const auto A = c_.number(o, p, "A", Quantity::area, pos, true);
        const auto Iy = c_.number(o, p, "Iy", Quantity::second_moment, pos, true);
        const auto Iz = c_.number(o, p, "Iz", Quantity::second_moment, pos, true);
        c_.field(o, p, "J", true, c_.expected(Quantity::second_moment, pos));
        // (P3) shear_factor, or both per-axis factors.
        const bool per_axis = o.contains("shear_factor_y") && o.contains("shear_factor_z");
        c_.field(o, p, "shear_factor", !per_axis,
                 c_.expected(Quantity::dimensionless, pos) + ", or both shear_factor_y and shear_factor_z");
        s = general_section("", A.value_or(0), Iy.value_or(0), Iz.value_or(0), 0, 0);
      }
      if (const auto J = c_.number(o, p, "J", Quantity::second_moment, pos, false)) s.J = *J;
      if (const auto k = c_.number(o, p, "shear_factor", Quantity::dimensionless, pos, false)) {
        s.shear_factor = *k;  // both axes (P3)
        s.shear_factor_y.reset();
        s.shear_factor_z.reset();
      }
      if (o.contains("shear_factor") && (o.contains("shear_factor_y") || o.contains("shear_factor_z")))
        c_.fail(p, "both shear_factor and shear_factor_y / shear_factor_z given (expected shear_factor for both "
                   "axes or the per-axis keys)");
      if (const auto k = c_.number(o, p, "shear_factor_y", Quantity::dimensionless, pos, false)) s.shear_factor_y = *k;
      if (const auto k = c_.number(o, p, "shear_factor_z", Quantity::dimensionless, pos, false)) s.shear_factor_z = *k;
      // A per-axis factor alone leaves the other axis at the shape's (or shear_factor's) value.
      if (s.shear_factor_y && !s.shear_factor_z) s.shear_factor_z = s.shear_factor;
      if (s.shear_factor_z && !s.shear_factor_y) s.shear_factor_y = s.shear_factor;
      if (s.shear_factor_y && !(s.shear_factor > 0)) s.shear_factor = std::max(*s.shear_factor_y, *s.shear_factor_z);
      s.id = id.value_or("");
      m.sections.push_back(s);
    }
  }

  void nodes(Model& m) {
    const json& arr = list("nodes", true, 2);
    // A too short list is reported as such; its entries are still read so that references to them resolve.
    const json& entries = arr.empty() && doc_.contains("nodes") && doc_["nodes"].is_array() ? doc_["nodes"] : arr;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const std::string p = at("nodes", i);
      const json& o = entries[i];
      if (!c_.object(o, p, {"id", "xyz"})) continue;
      const auto id = c_.id(o, p, "id", true);
      const auto x = c_.vector3(o, p, "xyz", Quantity::length, true);
      if (id && !x) unusable_nodes_.insert(*id);  // reported at its xyz: references to it are not "unknown"
      if (!id || !x) continue;  // a node without id or position cannot be referred to usefully
      const int k = static_cast<int>(m.nodes.size());
      if (!node_index_.emplace(*id, k).second) {
        c_.fail(at(p, "id"), "duplicate id (value \"" + *id + "\"; expected ids unique within the list)");
        continue;
      }
      m.node_ids.push_back(*id);
      m.nodes.push_back(*x);
    }
  }

  double model_size(const Model& m) const {
    if (m.nodes.empty()) return 0;
    Eigen::Vector3d lo = m.nodes[0], hi = m.nodes[0];
    for (const auto& x : m.nodes) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    return (hi - lo).norm();
  }

  void members(Model& m) {
    const json& arr = list("members", true, 1);
    const double size = model_size(m);
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("members", i);
      const json& o = arr[i];
      if (!c_.object(o, p, {"id", "nodes", "section", "material", "type", "orientation", "through", "center",
                                 "releases"}))
        continue;
      Member mem;
      const auto id = c_.id(o, p, "id", true);
      register_id(id, at(p, "id"), member_index_, static_cast<int>(i));
      mem.id = id.value_or("");
      const auto type = c_.choice(o, p, "type", {"straight", "arc"}, false);
      const bool arc = type && *type == 1;
      read_member_releases(c_, o, p, arc, mem);  // (D19, F10) model/src/reader_releases.cpp
      const auto sec = reference(o, p, "section", true, section_index_, "section");
      const auto mat = reference(o, p, "material", true, material_index_, "material");
      mem.section = sec.value_or(-1);
      mem.material = mat.value_or(-1);
      const std::size_t before = c_.n_problems();  // the geometry below needs only what follows
      // nodes: two distinct existing nodes
      if (const json* nj = c_.field(o, p, "nodes", true, "an array of 2 node ids")) {
        const std::string np = at(p, "nodes");
        if (!nj->is_array() || nj->size() != 2) {
          c_.fail(np, "must be an array of 2 node ids (value " + format_json(*nj) + ")");
        } else {
          const auto a = c_.id_value((*nj)[0], at(np, 0));
          const auto b = c_.id_value((*nj)[1], at(np, 1));
          const int ia = a ? lookup(*a, at(np, 0), node_index_, "node").value_or(-1) : -1;
          const int ib = b ? lookup(*b, at(np, 1), node_index_, "node").value_or(-1) : -1;
          if (ia >= 0 && ia == ib)
            c_.fail(np, "the two nodes are the same (value " + format_json(*nj) + "; expected two distinct nodes)");
          mem.node_a = ia;
          mem.node_b = ib;
        }
      }
      const auto orientation = c_.vector3(o, p, "orientation", Quantity::dimensionless, false);
      if (orientation && orientation->norm() == 0)
        c_.fail(at(p, "orientation"), "must be non-zero (value [0, 0, 0]; expected a direction)");
      // arc definition: exactly one of through / center
      std::optional<Eigen::Vector3d> third;
      bool is_center = false;
      if (arc) {
        const bool has_t = o.contains("through"), has_c = o.contains("center");
        if (has_t == has_c)
          c_.fail(p, std::string(has_t ? "both `through` and `center` given" : "missing `through` or `center`") +
                         " (expected exactly one of them for an arc)");
        const auto t = c_.vector3(o, p, "through", Quantity::length, false);
        const auto cc = c_.vector3(o, p, "center", Quantity::length, false);
        if (has_t != has_c) {
          third = has_t ? t : cc;
          is_center = has_c;
        }
      } else {
        for (const char* k : {"through", "center"})
          if (o.contains(k))
            c_.fail(at(p, k), std::string("only for arcs (value ") + format_json(o[k]) +
                                  "; expected no `" + k + "` for a straight member, or \"type\": \"arc\")");
      }
      if (mem.node_a < 0 || mem.node_b < 0 || mem.node_a == mem.node_b || c_.n_problems() != before) {
        m.members.push_back(mem);
        continue;
      }
      // geometry
      const Eigen::Vector3d& xa = m.nodes[mem.node_a];
      const Eigen::Vector3d& xb = m.nodes[mem.node_b];
      if ((xb - xa).norm() <= kZeroLength * size || size == 0) {
        c_.fail(at(p, "nodes"), "zero-length member (value length " +
                                    format_number(c_.units().from_si((xb - xa).norm(), Quantity::length)) +
                                    " " + c_.units().name(Quantity::length) + " between nodes \"" +
                                    m.node_ids[mem.node_a] + "\" and \"" + m.node_ids[mem.node_b] +
                                    "\"; expected > 1e-12 of the model size)");
        m.members.push_back(mem);
        continue;
      }
      if (arc) {
        if (!third) {
          m.members.push_back(mem);
          continue;
        }
        try {
          set_arc_geometry(m, mem, *third, is_center);
        } catch (const std::invalid_argument& e) {
          c_.fail(at(p, is_center ? "center" : "through"),
                  std::string(e.what()) + " (value " + format_json(o[is_center ? "center" : "through"]) +
                      "; expected " + (is_center ? "the centre of a minor arc through both end nodes"
                                                 : "a point on the arc, not in line with the end nodes") + ")");
          m.members.push_back(mem);
          continue;
        }
      }
      // orientation: given, or global Z (global X when the member is within 1e-6 rad of Z somewhere)
      const double cos_parallel = std::cos(kParallelAngle);
      if (orientation) {
        mem.orientation = *orientation;
        if (max_alignment(m, mem, mem.orientation) >= cos_parallel)
          c_.fail(at(p, "orientation"),
                  "parallel to the member axis" + std::string(arc ? " at a point of the arc" : "") +
                      " (value " + format_json(o["orientation"]) +
                      "; expected a direction not parallel to the axis anywhere along the member)");
      } else {
        mem.orientation = Eigen::Vector3d::UnitZ();
        if (max_alignment(m, mem, mem.orientation) >= cos_parallel) mem.orientation = Eigen::Vector3d::UnitX();
        if (max_alignment(m, mem, mem.orientation) >= cos_parallel)
          c_.fail(at(p, "orientation"), "missing, and the defaults global Z and X are both parallel to the "
                                        "member axis somewhere (expected an explicit orientation)");
      }
      m.members.push_back(mem);
    }
  }

  void supports(Model& m) {
    const json& arr = list("supports", false, 0);
    std::set<int> seen;
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("supports", i);
      const json& o = arr[i];
      if (!c_.object(o, p, {"node", "dofs", "springs", "prescribed"})) continue;
      Support s;
      const auto node = reference(o, p, "node", true, node_index_, "node");
      if (node && !seen.insert(*node).second)
        c_.fail(at(p, "node"), "node \"" + m.node_ids[*node] + "\" already has a support (expected one support "
                               "per node)");
      s.node = node.value_or(-1);
      // dofs may be left out when springs or prescribed DOFs make the support (support_extras()).
      const json* d = c_.field(o, p, "dofs", !o.contains("springs") && !o.contains("prescribed"),
                               "\"fixed\", \"pinned\" or an array of dof names");
      const std::string dp = at(p, "dofs");
      static const char* names[] = {"ux", "uy", "uz", "rx", "ry", "rz"};
      if (d && d->is_string() && d->get<std::string>() == "fixed") {
        s.fixed.fill(true);
      } else if (d && d->is_string() && d->get<std::string>() == "pinned") {
        s.fixed = {true, true, true, false, false, false};
      } else if (d && d->is_array() && !d->empty()) {
        for (std::size_t k = 0; k < d->size(); ++k) {
          const json& v = (*d)[k];
          int which = -1;
          for (int q = 0; q < 6; ++q)
            if (v.is_string() && v.get<std::string>() == names[q]) which = q;
          if (which < 0)
            c_.fail(at(dp, k), "unknown dof (value " + format_json(v) + "; expected one of ux uy uz rx ry rz)");
          else if (s.fixed[which])
            c_.fail(at(dp, k), "repeated dof (value " + format_json(v) + "; expected distinct names)");
          else
            s.fixed[which] = true;
        }
      } else if (d) {
        c_.fail(dp, "invalid dofs (value " + format_json(*d) +
                        "; expected \"fixed\", \"pinned\" or a non-empty array of ux uy uz rx ry rz)");
      }
      m.supports.push_back(s);
    }
  }

  void masses(Model& m) {
    const json& arr = list("masses", false, 0);
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("masses", i);
      const json& o = arr[i];
      if (!c_.object(o, p, {"node", "mass", "inertia"})) continue;
      NodalMass nm;
      nm.node = reference(o, p, "node", true, node_index_, "node").value_or(-1);
      nm.mass = c_.number(o, p, "mass", Quantity::mass, Range::non_negative(), true).value_or(0);
      nm.inertia = c_.vector3(o, p, "inertia", Quantity::rotational_inertia, false, Range::non_negative())
                       .value_or(Eigen::Vector3d::Zero());
      m.masses.push_back(nm);
    }
  }

  void functions(Model& m) {
    const json& arr = list("functions", false, 0);
    const Range any = Range::any();
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("functions", i);
      const json& o = arr[i];
      if (!o.is_object()) {
        c_.object(o, p, {});
        continue;
      }
      TimeFunction f;
      const auto id = c_.id(o, p, "id", true);
      register_id(id, at(p, "id"), function_index_, static_cast<int>(i));
      f.id = id.value_or("");
      const auto type = c_.choice(o, p, "type", {"constant", "ramp", "step", "table"}, true);
      if (!type) {
        c_.object(o, p, {"id", "type", "value", "t_start", "t_ramp", "t_end", "points", "after"});
      } else if (*type == 0) {
        f.type = FunctionType::constant;
        c_.object(o, p, {"id", "type", "value"});
        f.value = c_.number(o, p, "value", Quantity::dimensionless, any, true).value_or(0);
      } else if (*type == 1 || *type == 2) {
        const bool ramp = *type == 1;
        f.type = ramp ? FunctionType::ramp : FunctionType::step;
        if (ramp)
          c_.object(o, p, {"id", "type", "t_start", "t_ramp", "t_end", "value"});
        else
          c_.object(o, p, {"id", "type", "t_start", "t_end", "value"});
        f.value = c_.number(o, p, "value", Quantity::dimensionless, any, false).value_or(1);
        f.t_start = c_.number(o, p, "t_start", Quantity::time, any, false).value_or(0);
        const Range after_start{c_.units().from_si(f.t_start, Quantity::time), HUGE_VAL, true, false};
        double last = f.t_start;
        if (ramp) {
          const auto tr = c_.number(o, p, "t_ramp", Quantity::time, after_start, true);
          f.t_ramp = tr.value_or(f.t_start);
          last = f.t_ramp;
        }
        const Range after_last{c_.units().from_si(last, Quantity::time), HUGE_VAL, !ramp, false};
        if (const auto te = c_.number(o, p, "t_end", Quantity::time, after_last, false)) f.t_end = *te;
      } else {
        f.type = FunctionType::table;
        c_.object(o, p, {"id", "type", "points", "after"});
        if (const json* pts = c_.array(o, p, "points", true, 2)) {
          const std::string pp = at(p, "points");
          for (std::size_t k = 0; k < pts->size(); ++k) {
            const json& pt = (*pts)[k];
            if (!pt.is_array() || pt.size() != 2) {
              c_.fail(at(pp, k), "must be a pair [t, value] (value " + format_json(pt) + ")");
              continue;
            }
            const auto t = c_.number_value(pt[0], at(at(pp, k), 0), Quantity::time, any);
            const auto v = c_.number_value(pt[1], at(at(pp, k), 1), Quantity::dimensionless, any);
            if (!t || !v) continue;
            if (!f.points.empty() && *t < f.points.back()[0])
              c_.fail(at(at(pp, k), 0), "time decreases (value " +
                                            c_.value_with_unit(c_.units().from_si(*t, Quantity::time), Quantity::time) +
                                            "; expected >= the previous time " +
                                            c_.value_with_unit(c_.units().from_si(f.points.back()[0], Quantity::time),
                                                               Quantity::time) + ")");
            f.points.push_back({*t, *v});
          }
        }
        if (const auto after = c_.choice(o, p, "after", {"hold", "zero"}, false)) f.hold_after = *after == 0;
      }
      m.functions.push_back(f);
    }
  }

  void loads(Model& m) {
    const json& arr = list("loads", false, 0);
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("loads", i);
      const json& o = arr[i];
      if (!c_.object(o, p, {"node", "force", "moment", "function", "permanent"})) continue;
      NodalLoad l;
      l.node = reference(o, p, "node", true, node_index_, "node").value_or(-1);
      if (!o.contains("force") && !o.contains("moment"))
        c_.fail(p, "neither force nor moment given (expected at least one of them)");
      l.force = c_.vector3(o, p, "force", Quantity::force, false).value_or(Eigen::Vector3d::Zero());
      l.moment = c_.vector3(o, p, "moment", Quantity::moment, false).value_or(Eigen::Vector3d::Zero());
      l.function = reference(o, p, "function", false, function_index_, "function").value_or(-1);
      l.permanent = permanent_flag(o, p, l.function);
      m.loads.push_back(l);
    }
  }

#include "reader_loads.inc"

  /// `ground_motion`: one component (an object) or an array of components (D23 / F15).
  void ground_motion(Model& m) {
    const json* g = c_.field(doc_, "", "ground_motion", false);
    if (!g) return;
    if (g->is_array()) {
      if (g->empty()) c_.fail("ground_motion", "empty array (expected one or more ground-motion components)");
      for (std::size_t k = 0; k < g->size(); ++k) ground_component(m, (*g)[k], at("ground_motion", k), true);
    } else {
      ground_component(m, *g, "ground_motion", false);
    }
  }

  void ground_component(Model& m, const json& g, const std::string& p, bool in_array) {
    if (!c_.object(g, p, {"file", "format", "dt", "units", "scale", "target_peak", "direction", "duration", "time_shift",
                          "supports"}))
      return;
    const std::size_t before = c_.n_problems();
    const auto file = c_.string(g, p, "file", true);
    const auto format = c_.choice(g, p, "format", {"peer_at2", "time_value", "values"}, true);
    const auto unit = c_.choice(g, p, "units", {"g", "m/s2"}, true);
    std::optional<double> dt;
    if (format && *format == 2) {
      dt = c_.number(g, p, "dt", Quantity::time, Range::positive(), true);
    } else if (g.contains("dt")) {
      c_.fail(at(p, "dt"), "only for format \"values\" (value " + format_json(g["dt"]) +
                               "; expected no dt: the file gives it)");
    }
    if (g.contains("scale") && g.contains("target_peak"))
      c_.fail(p, "both scale and target_peak given (expected at most one of them)");
    const auto scale = c_.number(g, p, "scale", Quantity::dimensionless, Range::any(), false);
    const auto peak = c_.number(g, p, "target_peak", Quantity::dimensionless, Range::positive(), false);
    const auto dir = c_.vector3(g, p, "direction", Quantity::dimensionless, true);
    if (dir && dir->norm() == 0)
      c_.fail(at(p, "direction"), "must be non-zero (value [0, 0, 0]; expected a direction)");
    const auto duration = c_.number(g, p, "duration", Quantity::time, Range::positive(), false);
    const auto shift = c_.number(g, p, "time_shift", Quantity::time, Range::non_negative(), false);
    std::vector<int> supports;
    if (g.contains("supports")) {
      const json& s = g["supports"];
      const std::string sp = at(p, "supports");
      if (!in_array) {
        c_.fail(sp, "a support group needs the array form (value " + format_json(s) +
                        "; expected \"ground_motion\": [ {..., \"supports\": [...]}, ... ], one component per group)");
      } else if (!s.is_array() || s.empty()) {
        c_.fail(sp, "invalid support group (value " + format_json(s) + "; expected a non-empty array of node ids)");
      } else {
        for (std::size_t j = 0; j < s.size(); ++j) {
          const auto it = s[j].is_string() ? node_index_.find(s[j].get<std::string>()) : node_index_.end();
          if (it == node_index_.end()) {
            c_.fail(at(sp, j), "unknown node (value " + format_json(s[j]) + "; expected the id of a supported node)");
            continue;
          }
          if (std::find(supports.begin(), supports.end(), it->second) != supports.end())
            c_.fail(at(sp, j), "node listed twice (value " + format_json(s[j]) + ")");
          supports.push_back(it->second);
        }
      }
    }
    if (c_.n_problems() != before) return;

    GroundMotionRecord rec;
    std::string resolved;
    try {
      const std::filesystem::path path = resolve_data_file(*file, base_dir_);
      if (*format == 0)
        rec = read_peer_at2(path);
      else if (*format == 1)
        rec = read_time_value(path);
      else
        rec = read_values(path, *dt);
      resolved = path.string();
    } catch (const InputError& e) {
      for (const Problem& q : e.problems())
        c_.fail(at(p, "file"), (q.file.empty() ? "" : q.file + ": ") + (q.path.empty() ? "" : q.path + ": ") +
                                   q.message);
      return;
    }
    if (rec.values.empty() || !(rec.dt > 0)) {
      c_.fail(at(p, "file"), "empty record (value \"" + *file + "\"; expected at least one sample)");
      return;
    }
    double max_abs = 0;
    for (double v : rec.values) max_abs = std::max(max_abs, std::abs(v));
    double factor = 1;
    if (peak) {
      if (max_abs == 0) {
        c_.fail(at(p, "target_peak"), "the record is all zeros (value " + format_number(*peak) +
                                          "; expected a record with a non-zero peak to scale)");
        return;
      }
      factor = *peak / max_abs;
    } else if (scale) {
      factor = *scale;
    }
    GroundMotion gm;
    gm.file = resolved;
    const double unit_si = *unit == 0 ? kStandardGravity : 1.0;
    gm.dt = rec.dt;
    gm.scale = factor;
    gm.direction = dir->normalized();
    gm.time_shift = shift.value_or(0.0);
    gm.supports = supports;
    const double record_length = static_cast<double>(rec.values.size() - 1) * rec.dt;
    gm.duration = duration ? std::min(*duration, record_length) : record_length;
    // Keep the samples up to the first one at or after `duration` (needed to interpolate up to it).
    const auto n_keep = std::min<std::size_t>(rec.values.size(),
                                              static_cast<std::size_t>(std::ceil(gm.duration / gm.dt - 1e-9)) + 1);
    gm.acc.resize(n_keep);
    for (std::size_t k = 0; k < n_keep; ++k) gm.acc[k] = rec.values[k] * unit_si * factor;
    gm.integrate();
    m.ground_motions.push_back(std::move(gm));
  }

  /// Multi-support excitation (D23 / F15), after support_extras: the fixed translations of every support a
  /// component moves become prescribed DOFs following the ground displacement (Support::prescribed_at), and
  /// the combinations not supported are refused.
  void ground_supports(Model& m) {
    if (!m.multi_support_excitation()) return;
    const json& g = doc_["ground_motion"];
    for (std::size_t k = 0; k < m.ground_motions.size(); ++k) {
      for (std::size_t j = 0; j < m.ground_motions[k].supports.size(); ++j) {
        const int node = m.ground_motions[k].supports[j];
        const Support* s = nullptr;
        for (const Support& x : m.supports)
          if (x.node == node) s = &x;
        const std::string sp = at(at(at("ground_motion", k), "supports"), j);
        if (!s || !(s->fixed[0] || s->fixed[1] || s->fixed[2]))
          c_.fail(sp, "node " + format_json(g[k]["supports"][j]) +
                          " has no fixed translation (expected a support with ux, uy or uz fixed: the ground moves "
                          "the fixed translations)");
      }
    }
    if (c_.n_problems() != 0) return;
    if (m.damping.integration == DampingIntegration::implicit_)
      c_.fail("damping.integration", "\"implicit\" with multi-support excitation is not supported (value "
                                     "\"implicit\"; expected \"explicit\")");
    if (m.analysis.type != AnalysisType::dynamic) return;
    for (Support& s : m.supports) {
      bool moved = false;
      for (std::size_t k = 0; k < m.ground_motions.size(); ++k) moved = moved || m.ground_moves(k, s.node);
      if (!moved) continue;
      if (s.has_springs())
        c_.fail("ground_motion", "support springs under a moving ground are not supported (the support at node \"" +
                                     m.node_ids[static_cast<std::size_t>(s.node)] +
                                     "\" has springs and a ground motion moves it; expected no springs there)");
      for (int c = 0; c < 3; ++c) {
        if (!s.fixed[c]) continue;
        s.prescribed[c] = true;
        s.prescribed_value[c] = 1;
        s.prescribed_function[c] = kGroundMotionFunction;
      }
    }
  }

  void damping(Model& m) {
    const json* d = c_.field(doc_, "", "damping", false);
    const std::string p = "damping";
    if (!d) return;
    if (!d->is_object()) {
      c_.object(*d, p, {});
      return;
    }
    const auto type = c_.choice(*d, p, "type", {"none", "rayleigh"}, true);
    if (!type) {
      c_.object(*d, p, {"type", "xi", "omega0", "alpha", "beta", "integration"});
      return;
    }
    if (*type == 0) {
      c_.object(*d, p, {"type"});
      m.damping.type = DampingType::none;
      return;
    }
    c_.object(*d, p, {"type", "xi", "omega0", "alpha", "beta", "integration"});
    m.damping.type = DampingType::rayleigh;
    const bool by_xi = d->contains("xi") || d->contains("omega0");
    const bool by_ab = d->contains("alpha") || d->contains("beta");
    if (by_xi == by_ab) {
      c_.fail(p, by_xi ? "both (xi, omega0) and (alpha, beta) given (expected exactly one pair)"
                       : "missing (xi, omega0) or (alpha, beta) (expected exactly one pair for Rayleigh damping)");
    } else if (by_xi) {
      const auto xi = c_.number(*d, p, "xi", Quantity::dimensionless, {0, 1, false, true}, true);
      m.damping.xi = xi.value_or(0);
      const json* w = c_.field(*d, p, "omega0", true, "a frequency in rad/" + c_.units().name(Quantity::time) +
                                                          " > 0 or \"auto\"");
      if (w && w->is_string() && w->get<std::string>() == "auto") {
        m.damping.omega0_auto = true;
      } else if (w) {
        if (const auto om = c_.number_value(*w, at(p, "omega0"), Quantity::frequency, Range::positive())) {
          m.damping.omega0 = *om;
          m.damping.alpha = m.damping.xi * *om;  // eq. (25)
          m.damping.beta = m.damping.xi / *om;   // eq. (25)
        }
      }
    } else {
      m.damping.alpha = c_.number(*d, p, "alpha", Quantity::frequency, Range::non_negative(), true).value_or(0);
      m.damping.beta = c_.number(*d, p, "beta", Quantity::time, Range::non_negative(), true).value_or(0);
    }
    if (const auto in = c_.choice(*d, p, "integration", {"explicit", "implicit"}, false))
      m.damping.integration = *in == 0 ? DampingIntegration::explicit_ : DampingIntegration::implicit_;
  }

  /// A time > 0, or "auto" (empty).
  std::optional<double> time_or_auto(const json& o, const std::string& p, const char* key, bool required,
                                     bool& ok) {
    ok = true;
    const json* j = c_.field(o, p, key, required, "a time in " + c_.units().name(Quantity::time) + " > 0 or \"auto\"");
    if (!j) {
      ok = !required;
      return std::nullopt;
    }
    if (j->is_string() && j->get<std::string>() == "auto") return std::nullopt;
    const auto v = c_.number_value(*j, at(p, key), Quantity::time, Range::positive());
    ok = v.has_value();
    return v;
  }

  void analysis(Model& m) {
    const std::string p = "analysis";
    const json* a = c_.field(doc_, "", "analysis", true, "an object");
    if (!a) return;
    if (!a->is_object()) {
      c_.object(*a, p, {});
      return;
    }
    Analysis& an = m.analysis;
    const auto type = c_.choice(*a, p, "type", {"static", "dynamic", "modal"}, true);
    if (!type) {
      c_.object(*a, p, {"type", "load_factors", "duration", "dt", "output_interval", "n_modes", "dem", "fem"});
    } else if (*type == 0) {
      an.type = AnalysisType::static_;
      c_.object(*a, p, {"type", "load_factors", "dem", "fem"});
      if (const json* lf = c_.array(*a, p, "load_factors", true, 1)) {
        double last = 0;
        for (std::size_t k = 0; k < lf->size(); ++k) {
          const std::string kp = at(at(p, "load_factors"), k);
          const auto v = c_.number_value((*lf)[k], kp, Quantity::dimensionless, Range::any());
          if (!v) continue;
          if (*v == 0)
            c_.fail(kp, "must be non-zero (value 0; expected a load factor != 0)");
          else if (std::abs(*v) < last)
            c_.fail(kp, "decreasing in magnitude (value " + format_number(*v) + "; expected |factor| >= " +
                            format_number(last) + ", the previous one)");
          last = std::max(last, std::abs(*v));
          an.load_factors.push_back(*v);
        }
      }
      // Entries that are themselves broken were reported where they are; here only a missing or empty list.
      const auto sup = doc_.find("supports");
      if (sup == doc_.end())
        c_.fail("supports", "missing: a static analysis needs at least one support (expected a non-empty array)");
      else if (sup->is_array() && sup->empty())
        c_.fail("supports", "empty: a static analysis needs at least one support (expected a non-empty array)");
    } else if (*type == 1) {
      an.type = AnalysisType::dynamic;
      c_.object(*a, p, {"type", "duration", "dt", "output_interval", "dem", "fem"});
      an.duration = c_.number(*a, p, "duration", Quantity::time, Range::positive(), true).value_or(0);
      bool ok = true;
      an.dt = time_or_auto(*a, p, "dt", true, ok);
      an.output_interval = c_.number(*a, p, "output_interval", Quantity::time, Range::positive(), false)
                               .value_or(an.duration / 1000);
    } else {
      an.type = AnalysisType::modal;
      c_.object(*a, p, {"type", "n_modes", "dem", "fem"});
      an.n_modes = static_cast<int>(c_.integer(*a, p, "n_modes", 1, true).value_or(0));
    }
    if (const json* d = c_.field(*a, p, "dem", false)) dem_settings(*d, at(p, "dem"), an.dem);
    if (const json* f = c_.field(*a, p, "fem", false)) fem_settings(*f, at(p, "fem"), an.fem);
  }

  void dem_settings(const json& o, const std::string& p, DemSettings& s) {
    if (!c_.object(o, p, {"dt_safety", "allow_unstable_dt", "static_tolerance", "static_solver", "static_max_steps",
                          "mass_scaling"}))
      return;
    if (const auto v = c_.number(o, p, "dt_safety", Quantity::dimensionless, left_open(0, 1), false)) s.dt_safety = *v;
    if (const auto v = c_.boolean(o, p, "allow_unstable_dt", false)) s.allow_unstable_dt = *v;
    if (const auto v = c_.number(o, p, "static_tolerance", Quantity::dimensionless, Range::positive(), false))
      s.static_tolerance = *v;
    if (const auto v = c_.choice(o, p, "static_solver",
                                 {"preconditioned", "secant_damping", "kinetic_damping", "fire", "adaptive_damping"},
                                 false))
      s.static_solver = static_cast<DemStaticSolver>(*v);
    if (const auto v = c_.integer(o, p, "static_max_steps", 1, false)) s.static_max_steps = *v;
    if (const auto v = c_.boolean(o, p, "mass_scaling", false)) s.mass_scaling = *v;
  }

  void fem_settings(const json& o, const std::string& p, FemSettings& s) {
    if (!c_.object(o, p, {"integrator", "hht_alpha", "dt", "time_tolerance", "newton_tolerance", "max_iterations",
                          "load_steps", "nonlinear_solver", "path_following", "arc_length", "damping_matrix",
                          "displacement_control"}))
      return;
    if (const auto v = c_.choice(o, p, "integrator", {"newmark", "hht"}, false))
      s.integrator = *v == 0 ? FemSettings::Integrator::newmark : FemSettings::Integrator::hht;
    if (const auto v = c_.number(o, p, "hht_alpha", Quantity::dimensionless, closed_interval(-1.0 / 3.0, 0), false))
      s.hht_alpha = *v;
    bool ok = true;
    s.dt = time_or_auto(o, p, "dt", false, ok);
    if (const auto v = c_.number(o, p, "time_tolerance", Quantity::dimensionless, Range::positive(), false))
      s.time_tolerance = *v;
    if (const auto v = c_.number(o, p, "newton_tolerance", Quantity::dimensionless, Range::positive(), false))
      s.newton_tolerance = *v;
    if (const auto v = c_.integer(o, p, "max_iterations", 1, false)) s.max_iterations = static_cast<int>(*v);
    if (const auto v = c_.integer(o, p, "load_steps", 1, false)) s.load_steps = static_cast<int>(*v);
    if (const auto v = c_.choice(o, p, "nonlinear_solver", {"newton", "kinsol"}, false))
      s.nonlinear_solver = *v == 0 ? FemSettings::NonlinearSolver::newton : FemSettings::NonlinearSolver::kinsol;
    if (const auto v = c_.choice(o, p, "path_following", {"load", "arc_length"}, false))
      s.path_following = *v == 0 ? FemSettings::PathFollowing::load : FemSettings::PathFollowing::arc_length;
    if (const auto v = c_.number(o, p, "arc_length", Quantity::dimensionless, Range::positive(), false))
      s.arc_length = *v;
    if (const auto v = c_.choice(o, p, "damping_matrix", {"initial", "tangent"}, false))
      s.damping_matrix = *v == 0 ? FemSettings::DampingMatrix::initial : FemSettings::DampingMatrix::tangent;
    if (const json* dc = c_.field(o, p, "displacement_control", false)) displacement_control(*dc, at(p, "displacement_control"), s);
  }
#include "reader_supports.inc"

  /// The first section used by a member with Iy != Iz (relative 1e-9), if any.
  static std::optional<int> unsymmetric_section(const Model& m) {
    for (const Member& mem : m.members) {
      if (mem.section < 0) continue;
      const Section& s = m.sections[mem.section];
      if (std::abs(s.Iy - s.Iz) > kSymmetricSection * std::max(s.Iy, s.Iz)) return mem.section;
      // (P7) one shear stiffness in D7 as well
      if (std::abs(s.alpha_y() - s.alpha_z()) > kSymmetricSection * std::max(s.alpha_y(), s.alpha_z()))
        return mem.section;
    }
    return std::nullopt;
  }

  void discretization(Model& m) {
    const std::string p = "discretization";
    const json* d = c_.field(doc_, "", "discretization", true, "an object");
    if (!d || !c_.object(*d, p, {"beam_theory", "dem", "fem"})) return;
    Discretization& ds = m.discretization;
    if (const auto v = c_.choice(*d, p, "beam_theory", {"timoshenko", "euler_bernoulli"}, false))
      ds.beam_theory = *v == 0 ? BeamTheory::timoshenko : BeamTheory::euler_bernoulli;
    if (const json* dem = c_.field(*d, p, "dem", false)) {
      const std::string q = at(p, "dem");
      if (c_.object(*dem, q, {"particles_per_member", "max_spacing", "bond_law", "slice_inertia"})) {
        if (dem->contains("particles_per_member") == dem->contains("max_spacing"))
          c_.fail(q, std::string(dem->contains("max_spacing") ? "both particles_per_member and max_spacing given"
                                                             : "missing particles_per_member or max_spacing") +
                         " (expected exactly one of them)");
        if (const auto v = c_.integer(*dem, q, "particles_per_member", 2, false))
          ds.dem_particles_per_member = static_cast<int>(*v);
        if (const auto v = c_.number(*dem, q, "max_spacing", Quantity::length, Range::positive(), false))
          ds.dem_max_spacing = *v;
        if (const auto v = c_.choice(*dem, q, "bond_law", {"incremental", "total"}, false)) {
          ds.bond_law = *v == 0 ? BondLaw::incremental : BondLaw::total;
          if (ds.bond_law == BondLaw::incremental)
            if (const auto bad = unsymmetric_section(m))
              c_.fail(at(q, "bond_law"),
                      "the incremental law (D7) needs Iy = Iz, but section \"" + m.sections[*bad].id + "\" has Iy = " +
                          format_number(m.sections[*bad].Iy) + " m^4, Iz = " + format_number(m.sections[*bad].Iz) +
                          " m^4, shear factors y " + format_number(m.sections[*bad].alpha_y()) + ", z " +
                          format_number(m.sections[*bad].alpha_z()) + " (both pairs must be equal, P7)" +
                          " (value \"incremental\"; expected \"total\" (D9), or no bond_law: the total law is "
                          "then chosen for such sections)");
          if (ds.bond_law == BondLaw::incremental && any_releases(m))
            c_.fail(at(q, "bond_law"), incremental_release_message(m));
        } else {
          ds.bond_law_auto = true;
          ds.bond_law = unsymmetric_section(m) || any_releases(m) ? BondLaw::total : BondLaw::incremental;
        }
        if (const auto v = c_.boolean(*dem, q, "slice_inertia", false)) ds.slice_inertia = *v;
      }
    }
    if (const json* fem = c_.field(*d, p, "fem", false)) {
      const std::string q = at(p, "fem");
      if (c_.object(*fem, q, {"elements_per_member", "max_element_length", "mass"})) {
        if (fem->contains("elements_per_member") == fem->contains("max_element_length"))
          c_.fail(q, std::string(fem->contains("max_element_length")
                                     ? "both elements_per_member and max_element_length given"
                                     : "missing elements_per_member or max_element_length") +
                         " (expected exactly one of them)");
        if (const auto v = c_.integer(*fem, q, "elements_per_member", 1, false))
          ds.fem_elements_per_member = static_cast<int>(*v);
        if (const auto v = c_.number(*fem, q, "max_element_length", Quantity::length, Range::positive(), false))
          ds.fem_max_element_length = *v;
        if (const auto v = c_.choice(*fem, q, "mass", {"lumped", "consistent"}, false))
          ds.fem_mass = *v == 0 ? MassMatrix::lumped : MassMatrix::consistent;
      }
    }
  }

  void stations(Model& m) {
    const json& arr = list("stations", false, 0);
    std::set<std::string> names;
    static const std::regex name_re("[A-Za-z0-9_]+");
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const std::string p = at("stations", i);
      const json& o = arr[i];
      if (!c_.object(o, p, {"name", "node", "member", "s"})) continue;
      Station st;
      if (const auto n = c_.string(o, p, "name", true)) {
        if (!std::regex_match(*n, name_re))
          c_.fail(at(p, "name"), "invalid name (value \"" + *n + "\"; expected letters, digits and _ only)");
        else if (!names.insert(*n).second)
          c_.fail(at(p, "name"), "duplicate name (value \"" + *n + "\"; expected names unique among stations)");
        st.name = *n;
      }
      const bool has_node = o.contains("node"), has_member = o.contains("member");
      if (has_node == has_member) {
        c_.fail(p, std::string(has_node ? "both node and member given" : "missing node or member") +
                       " (expected exactly one of them)");
      } else if (has_node) {
        st.node = reference(o, p, "node", true, node_index_, "node").value_or(-1);
        if (o.contains("s"))
          c_.fail(at(p, "s"), "only for member stations (value " + format_json(o["s"]) + "; expected no s with a node)");
      } else {
        st.member = reference(o, p, "member", true, member_index_, "member").value_or(-1);
        st.s = c_.number(o, p, "s", Quantity::dimensionless, closed_interval(0, 1), true).value_or(0);
      }
      m.stations.push_back(st);
    }
  }

  void output(Model& m) {
    const json* o = c_.field(doc_, "", "output", false);
    if (!o || !c_.object(*o, "output", {"history_interval", "vtk_interval", "member_forces"})) return;
    member_force_members(*o, m);
    m.output.history_interval =
        c_.number(*o, "output", "history_interval", Quantity::time, Range::non_negative(), false).value_or(0);
    m.output.vtk_interval =
        c_.number(*o, "output", "vtk_interval", Quantity::time, Range::non_negative(), false).value_or(0);
  }

  /// output.member_forces: "all", "none" or an array of member ids (histories of member end forces, D17 / F9).
  void member_force_members(const json& o, Model& m) {
    const json* mf = c_.field(o, "output", "member_forces", false);
    if (!mf) return;
    const std::string p = "output.member_forces";
    if (mf->is_string()) {
      const std::string v = mf->get<std::string>();
      if (v == "all") {
        for (std::size_t i = 0; i < m.n_members(); ++i) m.output.member_force_members.push_back(static_cast<int>(i));
      } else if (v != "none") {
        c_.fail(p, "invalid value (value \"" + v + "\"; expected \"all\", \"none\" or an array of member ids)");
      }
      return;
    }
    if (!mf->is_array()) {
      c_.fail(p, "invalid value (value " + format_json(*mf) + "; expected \"all\", \"none\" or an array of member ids)");
      return;
    }
    std::set<int> seen;
    for (std::size_t i = 0; i < mf->size(); ++i) {
      const auto id = c_.id_value((*mf)[i], at(p, i));
      if (!id) continue;
      const auto k = lookup(*id, at(p, i), member_index_, "member");
      if (!k) continue;
      if (!seen.insert(*k).second)
        c_.fail(at(p, i), "duplicate member (value \"" + *id + "\"; expected each member once)");
      else
        m.output.member_force_members.push_back(*k);
    }
  }
};

}  // namespace

std::vector<Problem> validate_model(const nlohmann::json& doc, const std::string& file,
                                    const std::filesystem::path& base_dir) {
  Model m;
  return Builder(doc, file, base_dir).run(m);
}

Model model_from_json(const nlohmann::json& doc, const std::string& file, const std::filesystem::path& base_dir) {
  Model m;
  std::vector<Problem> problems = Builder(doc, file, base_dir).run(m);
  if (!problems.empty()) throw InputError(std::move(problems));
  return m;
}

}  // namespace memdem::model
