/// Model queries, time functions, ground-motion interpolation and member geometry (straight, circular arc).
/// Geometry only: no mechanics lives here (DESIGN.md: the solvers share nothing else).

#include "model/model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace memdem::model {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// Relative size of |a x b| / (|a| |b|) below which three points count as collinear (sine of the angle).
constexpr double kCollinearSine = 1e-9;
/// Relative tolerance on the two end radii of an arc given by its centre (doc/model-schema.md).
constexpr double kCenterEquidistance = 1e-6;
/// Relative norm below which the part of the orientation vector normal to the tangent counts as zero.
constexpr double kParallelTolerance = 1e-9;

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(12);
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

}  // namespace

int Model::find_node(const std::string& id) const {
  for (std::size_t i = 0; i < node_ids.size(); ++i)
    if (node_ids[i] == id) return static_cast<int>(i);
  return -1;
}

double TimeFunction::operator()(double t) const {
  switch (type) {
    case FunctionType::constant:
      return value;
    case FunctionType::ramp:
      if (t < t_start) return 0;
      if (t_end && t >= *t_end) return 0;
      if (t < t_ramp) return value * (t - t_start) / (t_ramp - t_start);
      return value;
    case FunctionType::step:
      if (t < t_start) return 0;
      if (t_end && t >= *t_end) return 0;
      return value;
    case FunctionType::table: {
      if (points.empty()) return 0;
      if (t < points.front()[0]) return points.front()[1];
      if (t >= points.back()[0]) return hold_after ? points.back()[1] : (t == points.back()[0] ? points.back()[1] : 0.0);
      // First point with time > t; the segment [k-1, k] contains t. At a jump (equal times) the later
      // value wins (right-continuous).
      const auto it = std::upper_bound(points.begin(), points.end(), t,
                                       [](double x, const std::array<double, 2>& p) { return x < p[0]; });
      const auto& p1 = *it;
      const auto& p0 = *(it - 1);
      const double span = p1[0] - p0[0];
      if (span <= 0) return p1[1];
      return p0[1] + (p1[1] - p0[1]) * (t - p0[0]) / span;
    }
  }
  return 0;
}

// ---- member geometry ----

namespace {

/// Unit vector from the arc centre to node_a, and its in-plane perpendicular (normal x e1).
void arc_basis(const Model& m, const Member& mem, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  e1 = (m.nodes[mem.node_a] - mem.arc_center).normalized();
  e2 = mem.arc_normal.cross(e1);
}

}  // namespace

double member_length(const Model& m, const Member& mem) {
  if (mem.type == MemberType::arc) return mem.arc_radius * mem.arc_angle;
  return (m.nodes[mem.node_b] - m.nodes[mem.node_a]).norm();
}

Eigen::Vector3d member_point(const Model& m, const Member& mem, double s) {
  const Eigen::Vector3d& a = m.nodes[mem.node_a];
  if (mem.type == MemberType::arc) {
    Eigen::Vector3d e1, e2;
    arc_basis(m, mem, e1, e2);
    const double phi = s * mem.arc_angle;
    return mem.arc_center + mem.arc_radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
  }
  return a + s * (m.nodes[mem.node_b] - a);
}

Eigen::Vector3d member_tangent(const Model& m, const Member& mem, double s) {
  if (mem.type == MemberType::arc) {
    Eigen::Vector3d e1, e2;
    arc_basis(m, mem, e1, e2);
    const double phi = s * mem.arc_angle;
    return (-std::sin(phi) * e1 + std::cos(phi) * e2).normalized();
  }
  return (m.nodes[mem.node_b] - m.nodes[mem.node_a]).normalized();
}

Eigen::Matrix3d member_frame(const Model& m, const Member& mem, double s) {
  const Eigen::Vector3d t = member_tangent(m, mem, s);
  const Eigen::Vector3d y_raw = mem.orientation - mem.orientation.dot(t) * t;
  if (!(y_raw.norm() > kParallelTolerance * mem.orientation.norm()))
    throw std::invalid_argument("member " + mem.id + ": orientation " + vec_str(mem.orientation) +
                                " is parallel to the member axis at s = " + std::to_string(s));
  Eigen::Matrix3d frame;
  frame.col(0) = t;
  frame.col(1) = y_raw.normalized();
  frame.col(2) = t.cross(frame.col(1));
  // (P6) Principal axes of an unsymmetric section: y, z turned by the section's principal angle about x.
  if (mem.section >= 0 && mem.section < static_cast<int>(m.sections.size())) {
    const double th = m.sections[static_cast<std::size_t>(mem.section)].principal_angle;
    if (th != 0) {
      const Eigen::Vector3d y = frame.col(1), z = frame.col(2);
      frame.col(1) = std::cos(th) * y + std::sin(th) * z;
      frame.col(2) = -std::sin(th) * y + std::cos(th) * z;
    }
  }
  return frame;
}

void set_arc_geometry(const Model& m, Member& mem, const Eigen::Vector3d& p, bool is_center) {
  const Eigen::Vector3d& a = m.nodes.at(mem.node_a);
  const Eigen::Vector3d& b = m.nodes.at(mem.node_b);
  const double scale = std::max({(a - b).norm(), (p - a).norm(), (p - b).norm()});
  if (!(scale > 0)) throw std::invalid_argument("the arc's end nodes and third point coincide");
  if ((a - b).norm() <= 1e-12 * scale) throw std::invalid_argument("the arc's end nodes coincide");

  Eigen::Vector3d center, normal;
  double radius = 0, angle = 0;
  if (is_center) {
    center = p;
    const Eigen::Vector3d ra = a - center, rb = b - center;
    const double na = ra.norm(), nb = rb.norm();
    if (!(std::min(na, nb) > 1e-12 * scale))
      throw std::invalid_argument("an end node coincides with the centre");
    if (std::abs(na - nb) > kCenterEquidistance * std::max(na, nb)) {
      std::ostringstream os;
      os.precision(12);
      os << "the end nodes are not equidistant from the centre (radii differ by "
         << std::abs(na - nb) / std::max(na, nb) << " relative; allowed " << kCenterEquidistance << ")";
      throw std::invalid_argument(os.str());
    }
    const Eigen::Vector3d cr = ra.cross(rb);
    if (cr.norm() <= kCollinearSine * na * nb)
      throw std::invalid_argument("the end nodes and the centre are collinear (diametrically opposite "
                                  "ends: the plane of the arc is undefined; give a `through` point instead)");
    normal = cr.normalized();
    radius = na;
    angle = std::atan2(cr.norm(), ra.dot(rb));  // minor arc, in (0, pi)
  } else {
    const Eigen::Vector3d u = p - a, v = b - a;
    const Eigen::Vector3d cr = u.cross(v);
    if (cr.norm() <= kCollinearSine * u.norm() * v.norm() || (p - b).norm() <= 1e-12 * scale)
      throw std::invalid_argument("the end nodes and the through point are collinear (or coincide)");
    // Circumcentre of (a, p, b): a + (|u|^2 v - |v|^2 u) x (u x v) / (2 |u x v|^2).
    center = a + (u.squaredNorm() * v - v.squaredNorm() * u).cross(cr) / (2 * cr.squaredNorm());
    // a -> p -> b runs counter-clockwise about n = (p - a) x (b - a).
    normal = cr.normalized();
    radius = (a - center).norm();
    const Eigen::Vector3d e1 = (a - center) / radius, e2 = normal.cross(e1);
    const Eigen::Vector3d rb = b - center;
    angle = std::atan2(rb.dot(e2), rb.dot(e1));
    if (angle <= 0) angle += 2 * kPi;
  }
  mem.type = MemberType::arc;
  mem.arc_center = center;
  mem.arc_radius = radius;
  mem.arc_angle = angle;
  mem.arc_normal = normal;
}

}  // namespace memdem::model
