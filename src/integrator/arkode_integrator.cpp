#include "deltasim/integrator/arkode_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include <arkode/arkode_arkstep.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include <Eigen/LU>

#include "compiled_vector_ops.hpp"
#include "sundials_compat.hpp"
#include "sundials_handles.hpp"

namespace deltasim {
namespace {

using namespace sundials;
struct ArkDeleter {
  void operator()(void* m) const { ARKODE_FN(Free)(&m); }
};
using ArkPtr = std::unique_ptr<void, ArkDeleter>;

std::string flag_name(int flag) {
  char* name = ARKODE_FN(GetReturnFlagName)(flag);
  std::string out = name ? name : "ARK_UNKNOWN";
  std::free(name);
  return out;
}

}  // namespace

struct ArkodeIntegrator::Impl {
  const ImplicitSystem& formulation;
  SolverConfig config;
  int n;          ///< the formulation's unknowns; component n of the integrator's vector is W
  bool additive;  ///< actuator states present: their part implicit
  int order;
  ContextPtr context;
  VectorPtr y, atol, dky, dky_rate;
  SolverPtr linear_solver;
  // Newton's matrix I - gamma df_actuator/dy, built and factored here (a matrix-embedded linear
  // solver: Debian's static SUNDIALS is built without optimisation, its dense LU cost a quarter
  // of the run). Only the actuator's rows of df_actuator/dy are nonzero, so the matrix is
  // [I 0; -gamma J_am, I - gamma J_aa] (and W's row the identity): the mechanical components
  // solve to themselves and the actuator block takes an m x m LU.
  int offset = 0;                  ///< the first actuator state
  Eigen::MatrixXd actuator_block;  ///< I - gamma J_aa (m x m)
  Eigen::MatrixXd coupling;        ///< J_am (m x offset), empty where the laws are pose-free
  Eigen::PartialPivLU<Eigen::MatrixXd> newton_lu;
  Eigen::VectorXd newton_rhs;  ///< the actuator block's right-hand side, one solve at a time
  long jacobian_evals = 0, newton_setups = 0;
  long newton_step = -1;  ///< the step count at which df_x/dy was evaluated (-1: renew)
  long newton_conv_fails = 0;
  double newton_gamma = NAN;
  ArkPtr mem;
  Eigen::MatrixXd jacobian;
  std::exception_ptr pending;
  std::string last_message;
  std::vector<int> roots_found;
  bool at_root = false;
  double t_stop = 0;
  SolverStats banked;             ///< counters from before a reset, should a reset zero them
  mutable double dky_time = NAN;  ///< where dky was last interpolated
  /// The largest step ARKODE proposed since the last restart: the first try after the next
  /// (the proposal after a step cut short by a stop time is only a capped growth of that stub).
  double proposed_step = 0;
  int backoff = 0;                ///< restarts left that take the proposal, not the whole interval
  bool watch_first_step = false;  ///< the first step after a restart is still to be judged
  long error_fails_at_reset = 0;

  Impl(const ImplicitSystem& f, const SolverConfig& c)
      : formulation(f),
        config(c),
        n(f.size()),
        additive(f.actuator_offset() < f.size()),
        order(c.arkode_order.value_or(SolverConfig::kArkodeOrderContinuous)) {}

  void check(int flag, const char* call) const {
    if (flag < 0)
      throw std::runtime_error(fmt::format("SUNDIALS call {} failed: {} {}", call, flag_name(flag), last_message));
  }

  template <typename Body>
  static int guarded(void* data, Body body) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      return body(*self);
    } catch (...) {
      self->pending = std::current_exception();
      return kUnrecoverable;
    }
  }

  /// The explicit part (everything without actuator states) and the input power.
  static int explicit_part(double t, N_Vector yv, N_Vector fv, void* data) noexcept {
    return guarded(data, [&](Impl& self) {
      const double* state = N_VGetArrayPointer(yv);
      double* f = N_VGetArrayPointer(fv);
      const auto part = self.additive ? ImplicitSystem::RhsPart::mechanics : ImplicitSystem::RhsPart::all;
      if (!self.formulation.explicit_rhs(t, state, f, part, &f[self.n])) return kRecoverable;
      return std::isfinite(f[self.n]) ? kOk : kRecoverable;
    });
  }

  static int implicit_part(double t, N_Vector yv, N_Vector fv, void* data) noexcept {
    return guarded(data, [&](Impl& self) {
      double* f = N_VGetArrayPointer(fv);
      f[self.n] = 0.0;
      return self.formulation.explicit_rhs(t, N_VGetArrayPointer(yv), f, ImplicitSystem::RhsPart::actuator)
                 ? kOk
                 : kRecoverable;
    });
  }

  static Impl& of(SUNLinearSolver S) { return *static_cast<Impl*>(S->content); }
  static SUNLinearSolver_Type newton_type(SUNLinearSolver) { return SUNLINEARSOLVER_MATRIX_EMBEDDED; }

  /// Newton's matrix at the stage being solved (a matrix-embedded solver gets no setup call
  /// from ARKODE). Modified Newton, as ARKODE's own matrix-based solvers: df_x/dy (it moves with
  /// the platform only) is renewed every kJacobianSteps steps, after a Newton convergence failure
  /// and after a restart at a switch (the laws changed); the factorisation whenever gamma
  /// = h gamma_ii changes. A held input's jump leaves df_x/dy as it is.
  static constexpr long kJacobianSteps = 20;
  int update_newton_matrix() {
    double t = 0, gamma = 0;
    N_Vector zpred = nullptr, z = nullptr, fi = nullptr, sdata = nullptr;
    void* user = nullptr;
    long steps = 0, conv_fails = 0;
    void* m = mem.get();
    if (ARKODE_FN(GetNonlinearSystemData)(m, &t, &zpred, &z, &fi, &gamma, &sdata, &user) < 0 ||
        ARKODE_FN(GetNumSteps)(m, &steps) < 0 || ARKODE_FN(GetNumNonlinSolvConvFails)(m, &conv_fails) < 0)
      return kUnrecoverable;
    const bool renew = newton_step < 0 || steps - newton_step >= kJacobianSteps || conv_fails != newton_conv_fails;
    if (!renew && gamma == newton_gamma) return kOk;
    if (renew) {
      formulation.actuator_rhs_jacobian(t, N_VGetArrayPointer(zpred), jacobian);
      ++jacobian_evals;
      if (!jacobian.allFinite()) return kRecoverable;
      newton_step = steps;
      newton_conv_fails = conv_fails;
    }
    const int states = n - offset;
    if (renew) {
      const auto j_am = jacobian.block(offset, 0, states, offset);
      coupling = j_am.isZero(0.0) ? Eigen::MatrixXd() : Eigen::MatrixXd(j_am);
    }
    actuator_block = Eigen::MatrixXd::Identity(states, states) - gamma * jacobian.bottomRightCorner(states, states);
    newton_lu.compute(actuator_block);
    ++newton_setups;
    newton_gamma = gamma;
    return kOk;
  }

  static int newton_solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, double) noexcept {
    return guarded(S->content, [&](Impl& self) {
      if (const int flag = self.update_newton_matrix(); flag != kOk) return flag;
      const Eigen::Index size = self.n + 1, a = self.offset, m = self.n - self.offset;
      const Eigen::Map<const Eigen::VectorXd> rhs(N_VGetArrayPointer(b), size);
      Eigen::Map<Eigen::VectorXd> out(N_VGetArrayPointer(x), size);
      Eigen::VectorXd& block = self.newton_rhs;  // kept: this runs at every Newton iteration
      block = rhs.segment(a, m);
      if (self.coupling.size() > 0) block.noalias() += self.newton_gamma * self.coupling * rhs.head(a);
      out = rhs;  // the mechanical components and W
      out.segment(a, m) = self.newton_lu.solve(block);
      return kOk;
    });
  }

  static int newton_free(SUNLinearSolver S) {
    S->content = nullptr;
    SUNLinSolFreeEmpty(S);
    return kOk;
  }

  static int root_fn(double t, N_Vector yv, double* g, void* data) noexcept {
    return guarded(data, [&](Impl& self) {
      self.formulation.roots(t, N_VGetArrayPointer(yv), g);
      return kOk;
    });
  }

  SolverStats raw_stats() const {
    void* m = mem.get();
    SolverStats s;
    long fe = 0, fi = 0;
    ARKODE_FN(GetNumSteps)(m, &s.steps);
    ARKStepGetNumRhsEvals(m, &fe, &fi);
    s.residual_evals = fe + fi;
    if (additive) {
      s.jacobian_evals = jacobian_evals;
      s.linear_setups = newton_setups;
      ARKODE_FN(GetNumNonlinSolvIters)(m, &s.nonlinear_iters);
      ARKODE_FN(GetNumNonlinSolvConvFails)(m, &s.nonlinear_conv_fails);
    }
    ARKODE_FN(GetNumErrTestFails)(m, &s.error_test_fails);
    if (!roots_found.empty()) ARKODE_FN(GetNumGEvals)(m, &s.root_evals);
    return s;
  }

  /// Restart at t from the integrator's vector y (its W included), trying the proposed step first.
  void reset(double t) {
    const SolverStats before = raw_stats();
    // First try the whole way to the next stop (a controller sample interval): ARKODE's own
    // proposal is distorted by the stubs that stop times cut. If that try failed its error test
    // last time, take the proposal for a while.
    double h = proposed_step;
    if (backoff > 0)
      --backoff;
    else if (t_stop > t)
      h = t_stop - t;
    if (h > 0) check(ARKODE_FN(SetInitStep)(mem.get(), h), "ARKODE SetInitStep");
    proposed_step = 0;
    error_fails_at_reset = before.error_test_fails;
    watch_first_step = true;
    check(ARKODE_FN(Reset)(mem.get(), t, y.get()), "ARKODE Reset");
    if (raw_stats().steps < before.steps) newton_step = -1;  // the counters restarted
    if (raw_stats().steps < before.steps) {                  // the reset zeroed the counters: keep them
      banked.steps += before.steps;
      banked.residual_evals += before.residual_evals;
      banked.jacobian_evals += before.jacobian_evals;
      banked.linear_setups += before.linear_setups;
      banked.nonlinear_iters += before.nonlinear_iters;
      banked.nonlinear_conv_fails += before.nonlinear_conv_fails;
      banked.error_test_fails += before.error_test_fails;
      banked.root_evals += before.root_evals;
    }
    check(ARKODE_FN(SetStopTime)(mem.get(), t_stop), "ARKODE SetStopTime");
    dky_time = NAN;
  }

  std::string worst_components() const {
    VectorPtr weights(N_VClone(y.get())), errors(N_VClone(y.get()));
    if (ARKODE_FN(GetErrWeights)(mem.get(), weights.get()) < 0 ||
        ARKODE_FN(GetEstLocalErrors)(mem.get(), errors.get()) < 0)
      return "";
    std::vector<std::pair<double, int>> ranked;
    for (int k = 0; k <= n; ++k) ranked.emplace_back(std::abs(NV_Ith_S(weights, k) * NV_Ith_S(errors, k)), k);
    std::sort(ranked.rbegin(), ranked.rend());
    if (ranked.empty() || !(ranked[0].first > 0)) return "";
    std::string out;
    for (int j = 0; j < std::min(3, n + 1); ++j) {
      const int k = ranked[static_cast<std::size_t>(j)].second;
      out += fmt::format("{}{} ({:.2e})", j ? ", " : "", k == n ? "work" : formulation.component_name(k),
                         ranked[static_cast<std::size_t>(j)].first);
    }
    return out;
  }
};

ArkodeIntegrator::ArkodeIntegrator(const ImplicitSystem& formulation, const SolverConfig& config, double t0,
                                   const Eigen::VectorXd& y0, double t_stop)
    : impl_(std::make_unique<Impl>(formulation, config)), t_(t0) {
  if (!formulation.has_explicit_form())
    throw std::invalid_argument("ARKODE integrates an explicit ODE: use solver.formulation = minimal");
  Impl& m = *impl_;
  const int n = m.n;
  const bool additive = m.additive;
  if (additive ? (m.order < 3 || m.order > 5) : (m.order < 2 || m.order > 8))
    throw std::invalid_argument(fmt::format("solver.arkode_order = {}: ARKODE's {} methods have orders {}", m.order,
                                            additive ? "additive" : "explicit", additive ? "3 to 5" : "2 to 8"));
  SUNContext ctx = nullptr;
  if (create_context(&ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.context.reset(ctx);
  auto make_vector = [&](int size) {
    VectorPtr v(N_VNew_Serial(size, ctx));
    if (!v) throw std::runtime_error("N_VNew_Serial failed");
    N_VConst(0.0, v.get());
    return v;
  };
  m.y = make_vector(n + 1);
  N_VEnableFusedOps_Serial(m.y.get(), SUNTRUE);  // the stage sums in one loop each
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m.y.get()));
  m.atol = make_vector(n + 1);
  const Eigen::VectorXd atol = formulation.absolute_tolerances();
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(m.atol.get()));
  NV_Ith_S(m.atol, n) = config.work_atol();
  m.dky = make_vector(n + 1);
  m.dky_rate = make_vector(n + 1);
  for (const VectorPtr* v : {&m.y, &m.atol, &m.dky, &m.dky_rate}) {  // see compiled_vector_ops.hpp
    N_VEnableFusedOps_Serial(v->get(), SUNTRUE);
    use_compiled_vector_ops(v->get());
  }
  m.jacobian = Eigen::MatrixXd::Zero(n, n);

  m.mem.reset(ARKStepCreate(&Impl::explicit_part, additive ? &Impl::implicit_part : nullptr, t0, m.y.get(), ctx));
  if (!m.mem) throw std::runtime_error("ARKStepCreate failed");
  void* mem = m.mem.get();
  m.check(KEEP_SOLVER_ERRORS(ARKStep, mem, ctx, &m.last_message), "setting the error handler");
  m.check(ARKODE_FN(SetUserData)(mem, &m), "ARKODE SetUserData");
  m.check(ARKODE_FN(SVtolerances)(mem, config.rtol, m.atol.get()), "ARKODE SVtolerances");
  if (additive) {
    m.check(ARKODE_FN(SetOrder)(mem, m.order), "ARKODE SetOrder");
    m.linear_solver.reset(SUNLinSolNewEmpty(ctx));
    if (!m.linear_solver) throw std::runtime_error("SUNLinSolNewEmpty failed");
    SUNLinearSolver ls = m.linear_solver.get();
    ls->content = &m;
    ls->ops->gettype = &Impl::newton_type;
    ls->ops->solve = &Impl::newton_solve;
    ls->ops->free = &Impl::newton_free;
    m.offset = formulation.actuator_offset();
    m.actuator_block = Eigen::MatrixXd::Identity(n - m.offset, n - m.offset);
    m.newton_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n - m.offset);
    m.newton_rhs = Eigen::VectorXd::Zero(n - m.offset);
    m.check(ARKODE_FN(SetLinearSolver)(mem, ls, nullptr), "ARKODE SetLinearSolver");
    // The stage's f_x follows from its Newton solution: one evaluation less per stage.
    m.check(ARKODE_FN(SetDeduceImplicitRhs)(mem, SUNTRUE), "ARKODE SetDeduceImplicitRhs");
    if (formulation.actuator_rhs_is_affine()) m.check(ARKODE_FN(SetLinear)(mem, SUNTRUE), "ARKODE SetLinear");
  } else if (m.order == 5) {
    // Dormand-Prince 5(4): fewer error-test failures than ARKODE's default fifth-order table.
    m.check(ARKStepSetTableNum(mem, ARKODE_DIRK_NONE, ARKODE_DORMAND_PRINCE_7_4_5), "ARKStepSetTableNum");
  } else {
    m.check(ARKODE_FN(SetOrder)(mem, m.order), "ARKODE SetOrder");
  }
  if (config.max_step > 0) m.check(ARKODE_FN(SetMaxStep)(mem, config.max_step), "ARKODE SetMaxStep");
  if (config.initial_step > 0) m.check(ARKODE_FN(SetInitStep)(mem, config.initial_step), "ARKODE SetInitStep");
  m.t_stop = t_stop;
  m.check(ARKODE_FN(SetStopTime)(mem, t_stop), "ARKODE SetStopTime");
  if (const int roots = formulation.root_count(); roots > 0) {
    m.check(ARKODE_FN(RootInit)(mem, roots, &Impl::root_fn), "ARKODE RootInit");
    m.check(ARKODE_FN(SetNoInactiveRootWarn)(mem), "ARKODE SetNoInactiveRootWarn");
    m.roots_found.assign(static_cast<std::size_t>(roots), 0);
  }
}

ArkodeIntegrator::~ArkodeIntegrator() = default;

double ArkodeIntegrator::step() {
  Impl& m = *impl_;
  double tret = t_;
  const int flag = ARKODE_FN(Evolve)(m.mem.get(), m.t_stop, m.y.get(), &tret, ARK_ONE_STEP);
  if (m.pending) std::rethrow_exception(std::exchange(m.pending, nullptr));
  if (flag < 0) {
    std::string what = fmt::format("ARKODE failed at t = {:.9g} s with {}", tret, flag_name(flag));
    const std::string worst = m.worst_components();
    if (!worst.empty()) what += "; largest weighted local errors: " + worst;
    if (!m.last_message.empty()) what += " " + m.last_message;
    throw SolverError(what, flag_name(flag), tret);
  }
  if (m.watch_first_step) {
    m.watch_first_step = false;
    long fails = 0;
    ARKODE_FN(GetNumErrTestFails)(m.mem.get(), &fails);
    if (fails > m.error_fails_at_reset) m.backoff = 8;
  }
  double proposal = 0;
  if (ARKODE_FN(GetCurrentStep)(m.mem.get(), &proposal) == ARK_SUCCESS)
    m.proposed_step = std::max(m.proposed_step, proposal);
  m.at_root = flag == ARK_ROOT_RETURN;
  if (m.at_root) m.check(ARKODE_FN(GetRootInfo)(m.mem.get(), m.roots_found.data()), "ARKODE GetRootInfo");
  m.dky_time = NAN;
  t_ = tret;
  return tret;
}

const double* ArkodeIntegrator::current_state() const { return N_VGetArrayPointer(impl_->y.get()); }
bool ArkodeIntegrator::at_root() const { return impl_->at_root; }
const std::vector<int>& ArkodeIntegrator::root_directions() const { return impl_->roots_found; }

void ArkodeIntegrator::set_stop_time(double t) {
  impl_->t_stop = t;
  impl_->check(ARKODE_FN(SetStopTime)(impl_->mem.get(), t), "ARKODE SetStopTime");
}

void ArkodeIntegrator::reinit(const Eigen::VectorXd& y, const Eigen::VectorXd&) {
  Impl& m = *impl_;
  const double w = work(t_);
  std::copy(y.begin(), y.end(), N_VGetArrayPointer(m.y.get()));
  NV_Ith_S(m.y, m.n) = w;
  m.newton_step = -1;  // a switch changed the actuator's laws
  m.reset(t_);
}

void ArkodeIntegrator::inputs_changed() { impl_->reset(t_); }

void ArkodeIntegrator::interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  Impl& m = *impl_;
  m.check(ARKODE_FN(GetDky)(m.mem.get(), t, 0, m.dky.get()), "ARKODE GetDky");
  m.check(ARKODE_FN(GetDky)(m.mem.get(), t, 1, m.dky_rate.get()), "ARKODE GetDky");
  m.dky_time = t;
  y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.dky.get()), m.n);
  yp = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.dky_rate.get()), m.n);
}

void ArkodeIntegrator::interpolate_state(double t, Eigen::VectorXd& y) const {
  Impl& m = *impl_;
  m.check(ARKODE_FN(GetDky)(m.mem.get(), t, 0, m.dky.get()), "ARKODE GetDky");
  m.dky_time = t;
  y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.dky.get()), m.n);
}

double ArkodeIntegrator::work(double t) const {
  Impl& m = *impl_;
  if (t != m.dky_time) {
    m.check(ARKODE_FN(GetDky)(m.mem.get(), t, 0, m.dky.get()), "ARKODE GetDky");
    m.dky_time = t;
  }
  return NV_Ith_S(m.dky, m.n);
}

int ArkodeIntegrator::last_order() const { return impl_->order; }

double ArkodeIntegrator::last_step() const {
  double h = 0;
  ARKODE_FN(GetLastStep)(impl_->mem.get(), &h);
  return h;
}

SolverStats ArkodeIntegrator::stats() const {
  SolverStats s = impl_->raw_stats();
  const SolverStats& b = impl_->banked;
  s.steps += b.steps;
  s.residual_evals += b.residual_evals;
  s.jacobian_evals += b.jacobian_evals;
  s.linear_setups += b.linear_setups;
  s.nonlinear_iters += b.nonlinear_iters;
  s.nonlinear_conv_fails += b.nonlinear_conv_fails;
  s.error_test_fails += b.error_test_fails;
  s.root_evals += b.root_evals;
  return s;
}

}  // namespace deltasim
