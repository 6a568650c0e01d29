// The schema of [solver]: the integrator and formulation, the tolerances (absolute ones follow
// rtol unless given), index reduction and step control.
#include <fmt/format.h>

#include "case_schema.hpp"

namespace deltasim::case_reader {

void read_solver(Section s, SolverConfig& c) {
  if (auto i = s.choice("integrator", name_pairs(kIntegratorNames))) c.integrator = *i;
  if (auto f = s.choice("formulation", name_pairs(kFormulationNames))) {
    c.formulation = *f;
    if (c.integrator == IntegratorKind::arkode && c.formulation != FormulationKind::minimal)
      s.fail("formulation",
             fmt::format("solver.integrator = arkode integrates the task-space ODE: it needs minimal, not {}",
                         to_string(c.formulation)),
             {"solver.integrator"});
    // A formulation named keeps IDA unless the case names arkode (auto would replace it).
    if (c.integrator == IntegratorKind::automatic) c.integrator = IntegratorKind::ida;
  } else if (c.integrator == IntegratorKind::arkode) {
    c.formulation = FormulationKind::minimal;  // the one formulation an ODE integrator takes
  }
  if (auto k = s.integer("arkode_order")) {
    if (c.integrator == IntegratorKind::ida) s.fail("arkode_order", "is not read with solver.integrator = \"ida\"");
    if (*k < 2 || *k > 8) s.fail("arkode_order", fmt::format("must be 2 to 8 (additive methods: 3 to 5), got {}", *k));
    c.arkode_order = static_cast<int>(*k);
  }
  if (auto l = s.choice("linear_solver", name_pairs(kLinearSolverNames))) c.linear_solver = *l;
  c.rtol = s.number("rtol", c.rtol);
  s.check_range("rtol", c.rtol, 1e-14, 0.1, "");
  // An absolute tolerance not given follows rtol; only a given one is checked, since a default
  // derived from an in-range rtol is in range (and an error there would name a key nobody set).
  // (The defaults that follow rtol are the library's: SolverConfig's accessors.)
  auto atol = [&](const std::string& key, std::optional<double>& field) {
    if (!s.has(key)) return;
    field = *s.number(key);
    if (!(*field > 0)) s.fail(key, fmt::format("must be positive, got {}", *field));
    s.check_range(key, *field, 1e-20, 1e3, "");
  };
  atol("atol_position", c.atol_position);
  atol("atol_angle", c.atol_angle);
  atol("atol_velocity", c.atol_velocity);
  atol("atol_multiplier", c.atol_multiplier);
  atol("atol_work", c.atol_work);
  atol("atol_index2_multiplier", c.atol_index2_multiplier);
  if (auto b = s.boolean("multipliers_in_error_test")) c.multipliers_in_error_test = *b;
  if (auto k = s.integer("max_order")) {
    if (*k < 1 || *k > 5) s.fail("max_order", fmt::format("must be 1 to 5, got {}", *k));
    c.max_order = static_cast<int>(*k);
  }
  c.baumgarte_alpha = s.number("baumgarte_alpha", c.baumgarte_alpha);
  if (!(c.baumgarte_alpha >= 0)) s.fail("baumgarte_alpha", "must not be negative");
  s.check_range("baumgarte_alpha", c.baumgarte_alpha, 0, 1e6, "1/s");
  c.baumgarte_beta = s.number("baumgarte_beta", c.baumgarte_beta);
  if (!(c.baumgarte_beta >= 0)) s.fail("baumgarte_beta", "must not be negative");
  s.check_range("baumgarte_beta", c.baumgarte_beta, 0, 1e6, "1/s");
  if (auto x = s.number("projection_threshold")) {  // as for the atols: only a given value is checked
    c.projection_threshold = *x;
    if (!(*x > 0)) s.fail("projection_threshold", "must be positive");
    s.check_range("projection_threshold", *x, 1e-16, 1, "");
  }
  // 0 switches these off; otherwise a step below 1e-9 s would only stall IDA.
  c.max_step = s.number("max_step", c.max_step);
  if (!(c.max_step >= 0)) s.fail("max_step", "must not be negative (0: no limit)");
  if (c.max_step != 0 && !(c.max_step >= 1e-9 && c.max_step <= 1e9))
    s.fail("max_step", fmt::format("must be 0 (no limit) or in [1e-09, 1e+09] s, got {}", c.max_step));
  c.initial_step = s.number("initial_step", c.initial_step);
  if (!(c.initial_step >= 0)) s.fail("initial_step", "must not be negative (0: IDA's choice)");
  if (c.initial_step != 0 && !(c.initial_step >= 1e-12 && c.initial_step <= 1e9))
    s.fail("initial_step", fmt::format("must be 0 (IDA's choice) or in [1e-12, 1e+09] s, got {}", c.initial_step));
  if (auto k = s.integer("max_steps")) {
    if (*k < 1) s.fail("max_steps", "must be positive");
    c.max_steps = *k;
  }
  if (auto k = s.integer("collapse_window")) {
    if (*k < 10 || *k > 10'000'000) s.fail("collapse_window", fmt::format("must be 10 to 10000000, got {}", *k));
    c.collapse_window = static_cast<int>(*k);
  }
  c.collapse_fraction = s.number("collapse_fraction", c.collapse_fraction);
  if (!(c.collapse_fraction > 0 && c.collapse_fraction < 1)) s.fail("collapse_fraction", "must be in (0, 1)");
  s.finish();
}

}  // namespace deltasim::case_reader
