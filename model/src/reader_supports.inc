  // ---- supports: springs and prescribed DOFs (D21, D22, F13, F14), FEM displacement control -------------
  // Included inside class Builder of reader_build.cpp (its checker, indices and helpers).

  /// supports[i].springs and supports[i].prescribed, after functions and analysis (their references and
  /// the combinations refused with them).
  void support_extras(Model& m) {
    const json* arr = doc_.contains("supports") && doc_["supports"].is_array() ? &doc_["supports"] : nullptr;
    if (!arr) return;
    static const char* names[] = {"ux", "uy", "uz", "rx", "ry", "rz"};
    const double k_trans = c_.units().factor(Quantity::force) / c_.units().factor(Quantity::length);
    const double k_rot = c_.units().factor(Quantity::moment);
    const std::string k_trans_unit = c_.units().name(Quantity::force) + "/" + c_.units().name(Quantity::length);
    const std::string k_rot_unit = c_.units().name(Quantity::moment) + "/rad";
    bool any_springs = false, any_prescribed = false, any_prescribed_rotation = false;
    std::size_t k_sup = 0;  // index into m.supports (entries that were objects)
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const json& o = (*arr)[i];
      if (!o.is_object()) continue;
      if (k_sup >= m.supports.size()) break;
      Support& s = m.supports[k_sup++];
      const std::string p = at("supports", i);
      if (o.contains("springs")) {
        const std::string sp = at(p, "springs");
        const json& k = o["springs"];
        if (!k.is_array() || k.size() != 6) {
          c_.fail(sp, "invalid springs (value " + format_json(k) + "; expected an array of 6 stiffnesses kx ky kz [" +
                          k_trans_unit + "] krx kry krz [" + k_rot_unit + "], each >= 0)");
        } else {
          for (int c = 0; c < 6; ++c) {
            const auto v = c_.number_value(k[c], at(sp, c), Quantity::dimensionless, Range::non_negative());
            if (!v) continue;
            if (*v > 0 && s.fixed[c])
              c_.fail(at(sp, c), std::string("spring on the fixed dof ") + names[c] + " (value " + format_number(*v) +
                                     "; expected 0: a dof is either fixed or sprung)");
            s.springs[c] = *v * (c < 3 ? k_trans : k_rot);
            any_springs = any_springs || *v > 0;
          }
        }
      }
      if (o.contains("prescribed")) {
        const std::string pp = at(p, "prescribed");
        const json& pr = o["prescribed"];
        if (!c_.object(pr, pp, {"ux", "uy", "uz", "rx", "ry", "rz"})) continue;
        if (pr.empty()) c_.fail(pp, "empty (expected at least one of ux uy uz rx ry rz)");
        for (int c = 0; c < 6; ++c) {
          if (!pr.contains(names[c])) continue;
          const std::string dp = at(pp, names[c]);
          const json& e = pr[names[c]];
          if (!c_.object(e, dp, {"value", "function"})) continue;
          const auto v = c_.number(e, dp, "value", c < 3 ? Quantity::length : Quantity::dimensionless, Range::any(),
                                   true);
          if (const auto f = reference(e, dp, "function", false, function_index_, "function"))
            s.prescribed_function[c] = *f;
          if (!v) continue;
          if (s.springs[c] > 0)
            c_.fail(dp, std::string("prescribed dof ") + names[c] + " also has a spring (expected a spring of 0 on a "
                                                                    "prescribed dof)");
          s.prescribed[c] = true;
          s.fixed[c] = true;
          s.prescribed_value[c] = *v;
          any_prescribed = true;
          any_prescribed_rotation = any_prescribed_rotation || c >= 3;
        }
        bool rot = false;
        for (int c = 3; c < 6; ++c) rot = rot || s.prescribed[c];
        if (rot && !(s.fixed[3] && s.fixed[4] && s.fixed[5]))
          c_.fail(pp, "a prescribed rotation needs all three rotations of the support restrained (fixed or "
                      "prescribed; value " + format_json(pr) + "; expected rx, ry, rz each in dofs or prescribed): the "
                      "prescribed rotation is the rotation vector (rx, ry, rz) of the node");
      }
    }
    if (m.analysis.type == AnalysisType::dynamic)
      for (std::size_t i = 0; i < m.supports.size(); ++i)
        for (int c = 0; c < 6; ++c)
          if (m.supports[i].prescribed[c] && m.supports[i].prescribed_at(m, c, 0.0) != 0)
            c_.fail(at(at(at("supports", i), "prescribed"), names[c]),
                    "non-zero at t = 0 (value " + format_number(m.supports[i].prescribed_at(m, c, 0.0)) +
                        "; expected a history that starts at 0: the structure starts undeformed)");
    // Combinations not verified (exit 2 rather than a silently wrong result).
    if (any_prescribed && !m.ground_motions.empty())
      c_.fail("supports", "prescribed support displacements with a ground_motion are not supported (the uniform "
                          "excitation is relative to the ground; expected either prescribed dofs or ground_motion)");
    if (any_springs && m.damping.integration == DampingIntegration::implicit_)
      c_.fail("damping.integration", "\"implicit\" with support springs is not supported (value \"implicit\"; "
                                     "expected \"explicit\": the implicit dashpot solve holds the bonds only)");
    const FemSettings& fs = m.analysis.fem;
    if (any_prescribed && m.analysis.type == AnalysisType::static_ &&
        fs.path_following == FemSettings::PathFollowing::arc_length)
      c_.fail("analysis.fem.path_following", "\"arc_length\" with prescribed support displacements is not supported "
                                             "(value \"arc_length\"; expected \"load\")");
    if (fs.displacement_control) {
      const std::string dp = "analysis.fem.displacement_control";
      if (m.analysis.type != AnalysisType::static_)
        c_.fail(dp, "only for a static analysis (expected no displacement_control in a dynamic or modal analysis)");
      if (any_prescribed)
        c_.fail(dp, "with prescribed support displacements is not supported (expected one of them)");
      if (fs.path_following == FemSettings::PathFollowing::arc_length)
        c_.fail(dp, "with path_following \"arc_length\" is not supported (expected path_following \"load\")");
      for (const Support& s : m.supports)
        if (s.node == fs.displacement_control->node && s.fixed[static_cast<std::size_t>(fs.displacement_control->dof)])
          c_.fail(at(dp, "dof"), std::string("the dof ") + names[fs.displacement_control->dof] + " of node \"" +
                                     m.node_ids[static_cast<std::size_t>(s.node)] +
                                     "\" is restrained by its support (expected a free dof)");
      if (m.loads.empty())
        c_.fail(dp, "needs a reference load pattern (no loads given; expected loads whose factor the control finds)");
    }
    (void)any_prescribed_rotation;
  }

  /// analysis.fem.displacement_control {node, dof, target, steps} (F14; FEM only).
  void displacement_control(const json& o, const std::string& p, FemSettings& s) {
    if (!c_.object(o, p, {"node", "dof", "target", "steps"})) return;
    FemSettings::DisplacementControl dc;
    const auto node = reference(o, p, "node", true, node_index_, "node");
    const auto dof = c_.choice(o, p, "dof", {"ux", "uy", "uz", "rx", "ry", "rz"}, true);
    if (const auto st = c_.integer(o, p, "steps", 1, false)) dc.steps = static_cast<int>(*st);
    const json* t = c_.field(o, p, "target", true, "a displacement [length] or rotation [rad], or an array of them");
    if (!node || !dof || !t) return;
    dc.node = *node;
    dc.dof = *dof;
    const Quantity q = *dof < 3 ? Quantity::length : Quantity::dimensionless;
    const std::string tp = at(p, "target");
    if (t->is_array()) {
      if (t->empty()) c_.fail(tp, "empty (expected at least one target value)");
      for (std::size_t k = 0; k < t->size(); ++k)
        if (const auto v = c_.number_value((*t)[k], at(tp, k), q, Range::any())) dc.values.push_back(*v);
    } else if (const auto v = c_.number_value(*t, tp, q, Range::any())) {
      dc.values.push_back(*v);
    }
    for (double v : dc.values)
      if (v == 0) c_.fail(tp, "zero target (value 0; expected a non-zero displacement or rotation)");
    s.displacement_control = dc;
  }
