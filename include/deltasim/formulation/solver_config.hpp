#pragma once
// Solver settings, owned where they are used: the formulation (its tolerances per component,
// stabilisation gains, projection threshold) and the integrator above it (order, steps, limits).
#include <optional>
#include "deltasim/enum_names.hpp"

namespace deltasim {

enum class LinearSolverKind { klu, dense };
inline constexpr EnumNames<LinearSolverKind, 2> kLinearSolverNames{
    {{"klu", LinearSolverKind::klu}, {"dense", LinearSolverKind::dense}}};
enum class FormulationKind { index1, baumgarte, ggl, minimal, projection };
inline constexpr EnumNames<FormulationKind, 5> kFormulationNames{{{"index1", FormulationKind::index1},
                                                                  {"baumgarte", FormulationKind::baumgarte},
                                                                  {"ggl", FormulationKind::ggl},
                                                                  {"minimal", FormulationKind::minimal},
                                                                  {"projection", FormulationKind::projection}}};

/// IDA (variable-order BDF) on any formulation, or ARKODE's one-step Runge-Kutta methods on the
/// task-space ODE (formulation minimal): explicit without actuator states, additive (the
/// actuator's stiff loops implicit, the mechanics explicit) with them. A one-step method restarts
/// for free where a held controller output jumps (docs/solver.md, sampled control). `automatic`
/// (the default) is arkode on minimal for sampled control, ida on `formulation` otherwise:
/// resolved by resolved_solver() (simulation/case.hpp).
enum class IntegratorKind { automatic, ida, arkode };
inline constexpr EnumNames<IntegratorKind, 3> kIntegratorNames{
    {{"auto", IntegratorKind::automatic}, {"ida", IntegratorKind::ida}, {"arkode", IntegratorKind::arkode}}};

struct SolverConfig {
  FormulationKind formulation = FormulationKind::baumgarte;
  IntegratorKind integrator = IntegratorKind::automatic;
  /// ARKODE's method order: explicit 2-8 (5 is Dormand-Prince), additive 3-5 (ARKODE's tables
  /// of that order). Unset: resolved_solver() takes 3 for sampled control (one step per sample,
  /// the step fixed by the sample interval: the fewest stages that pass the error test there win)
  /// and 4 otherwise, each measured cheapest at the cases' accuracy (docs/solver.md).
  std::optional<int> arkode_order;
  static constexpr int kArkodeOrderContinuous = 4, kArkodeOrderSampled = 3;
  LinearSolverKind linear_solver = LinearSolverKind::klu;
  double rtol = 1e-8;
  // Absolute tolerances per group. Unless set they follow rtol (SI units), here in the library,
  // so that setting rtol alone (in a case file or in code) sets the accuracy: read them through
  // the accessors below. The multipliers are out of the error test by default, so their atol
  // only sets how tightly Newton resolves them: 0.1 rtol measured fewest steps at equal accuracy
  // on report-pd (docs/solver.md).
  std::optional<double> atol_position;    ///< platform coordinates [m]; default rtol
  std::optional<double> atol_angle;       ///< motor angles [rad]; default rtol
  std::optional<double> atol_velocity;    ///< all velocities [m/s, rad/s]; default rtol
  std::optional<double> atol_multiplier;  ///< Lagrange multipliers [N/m]; default 0.1 rtol
  /// `ggl`'s lambda and mu are index-2 variables: Newton's corrections to them grow like 1/h, so
  /// their tolerance must be looser (default 1e4 rtol; 0.1 rtol makes Newton fail at once).
  std::optional<double> atol_index2_multiplier;  ///< [N/m, 1/s]
  double position_atol() const { return atol_position.value_or(rtol); }
  double angle_atol() const { return atol_angle.value_or(rtol); }
  double velocity_atol() const { return atol_velocity.value_or(rtol); }
  double multiplier_atol() const { return atol_multiplier.value_or(0.1 * rtol); }
  double index2_multiplier_atol() const { return atol_index2_multiplier.value_or(1e4 * rtol); }
  /// The input work W = integral of tau phi' (the energy diagnostic's reference) is in the error
  /// test with this tolerance [J], so the diagnostic measures the solution, not an unchecked
  /// quadrature (with drives it overstated the energy error about 3x); default 10 rtol.
  std::optional<double> atol_work;
  double work_atol() const { return atol_work.value_or(10.0 * rtol); }
  bool multipliers_in_error_test = false;
  int max_order = 5;
  /// Baumgarte stabilisation g'' + 2 alpha g' + beta^2 g = 0 [1/s] (docs/drift.md).
  double baumgarte_alpha = 100.0;
  double baumgarte_beta = 100.0;
  /// Projection: project back onto g = 0, G v = 0 when max|g| or max|G v| exceeds this
  /// [m^2, m^2/s]; default 10 rtol (tighter thresholds restart IDA so often that it crawls).
  std::optional<double> projection_threshold;
  double projection_limit() const { return projection_threshold.value_or(10.0 * rtol); }
  double max_step = 0.0;      ///< 0: no limit [s]
  double initial_step = 0.0;  ///< 0: IDA's choice [s]
  long max_steps = 2'000'000;
  /// Step-size collapse: stop when the mean step of the last `collapse_window` steps falls below
  /// `collapse_fraction` of the largest step taken (IDA would otherwise crawl for millions of steps).
  int collapse_window = 500;
  double collapse_fraction = 1e-3;
};

const char* to_string(LinearSolverKind k);
const char* to_string(FormulationKind k);
const char* to_string(IntegratorKind k);

}  // namespace deltasim
