/// Support springs and prescribed DOFs of model::Support (doc/theory.md D21, D22, F13, F14).

#include "model/model.h"

namespace memdem::model {

bool Support::has_springs() const {
  for (double k : springs)
    if (k != 0) return true;
  return false;
}

bool Support::has_prescribed() const {
  for (bool p : prescribed)
    if (p) return true;
  return false;
}

double Support::prescribed_at(const Model& m, int c, double t) const {
  const auto k = static_cast<std::size_t>(c);
  const int f = prescribed_function[k];
  if (f == kGroundMotionFunction) return m.ground_displacement_at(node, t)[k];  // (D23 / F15), c < 3
  return prescribed_value[k] * (f >= 0 ? m.functions[static_cast<std::size_t>(f)](t) : 1.0);
}

}  // namespace memdem::model
