#include "deltasim/integrator/ida_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "compiled_vector_ops.hpp"
#include "sundials_compat.hpp"
#include "sundials_handles.hpp"

namespace deltasim {
namespace {

using namespace sundials;
struct IdaDeleter {
  void operator()(void* m) const { IDAFree(&m); }
};
using IdaPtr = std::unique_ptr<void, IdaDeleter>;

/// IDA's name for a return flag (IDAGetReturnFlagName returns a malloc'd string).
std::string flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "IDA_UNKNOWN";
  std::free(name);
  return out;
}

}  // namespace

/// What a run's IDA needs that does not depend on the run: the SUNDIALS context, IDA's memory,
/// the vectors, the matrix and the linear solver. Kept in the caller's SolverWorkspace when a
/// run ends, and taken by the next run on it of the same size, linear solver and sparsity
/// pattern (solver_workspace.hpp).
struct IdaResources {
  int n = 0;
  LinearSolverKind linear_solver_kind = LinearSolverKind::klu;
  SparsityPattern pattern;  // of the matrix, for KLU
  ContextPtr context;
  VectorPtr y, yp, id, atol, quad, quad_out, scratch, scratch_p;
  MatrixPtr matrix;
  SolverPtr linear_solver;
  IdaPtr mem;
  Eigen::MatrixXd jacobian;  // dense workspace the formulation fills (n x n)

  bool fits(const ImplicitSystem& f, const SolverConfig& c) const {
    if (f.size() != n || c.linear_solver != linear_solver_kind) return false;
    if (c.linear_solver != LinearSolverKind::klu) return true;
    const SparsityPattern& p = f.pattern();
    return p.column_start == pattern.column_start && p.row_index == pattern.row_index;
  }
};

SolverWorkspace::SolverWorkspace() = default;
SolverWorkspace::~SolverWorkspace() = default;
void SolverWorkspace::release() {
  if (in_use_) throw std::logic_error("SolverWorkspace::release during a run on it");
  ida_.reset();
}
void SolverWorkspace::claim() {
  if (in_use_.exchange(true))
    throw std::logic_error("this SolverWorkspace is in use by another run: give each thread its own");
}
std::unique_ptr<IdaResources> SolverWorkspace::take_ida() { return std::move(ida_); }
void SolverWorkspace::give_back(std::unique_ptr<IdaResources> resources) {
  if (resources) ida_ = std::move(resources);
  in_use_ = false;
}
void SolverWorkspace::give_back() { in_use_ = false; }

struct IdaIntegrator::Impl {
  const ImplicitSystem& formulation;
  SolverConfig config;
  int n;
  std::unique_ptr<IdaResources> r;
  double t_stop = 0;
  // No step since the start or the last restart: IDA holds (y, y') at t and has no history to
  // interpolate y' from (IDAGetDky refuses k = 1 at order 0).
  bool fresh = true;
  SolverStats before_reinit;  // counters accumulated before the last IDAReInit
  // A callback's exception is parked here and rethrown after IDA returns (never through C).
  std::exception_ptr pending;
  std::string last_ida_message;
  std::vector<int> roots_found;  // IDAGetRootInfo after a root return
  bool at_root = false;

  SolverWorkspace* workspace;  // where the memory goes when the run ends (none: freed)

  Impl(const ImplicitSystem& f, const SolverConfig& c, SolverWorkspace* w)
      : formulation(f), config(c), n(f.size()), workspace(w) {}
  ~Impl() {
    // The memory for the workspace's next run (only IDA memory that was made whole).
    if (workspace && r && r->mem)
      workspace->give_back(std::move(r));
    else if (workspace)
      workspace->give_back();
  }

  void check(int flag, const char* call) const {
    if (flag < 0)
      throw std::runtime_error(fmt::format("SUNDIALS call {} failed: {} {}", call, flag_name(flag), last_ida_message));
  }

  static int residual(double t, N_Vector yv, N_Vector ypv, N_Vector rv, void* data) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      return self->formulation.residual(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ypv), N_VGetArrayPointer(rv))
                 ? kOk
                 : kRecoverable;
    } catch (...) {
      self->pending = std::current_exception();
      return kUnrecoverable;
    }
  }

  static int root_fn(double t, N_Vector yv, N_Vector, double* g, void* data) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      self->formulation.roots(t, N_VGetArrayPointer(yv), g);
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }

  static int power(double t, N_Vector yv, N_Vector, N_Vector qv, void* data) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      NV_Ith_S(qv, 0) = self->formulation.input_power(t, N_VGetArrayPointer(yv));
      return std::isfinite(NV_Ith_S(qv, 0)) ? kOk : kRecoverable;
    } catch (...) {
      self->pending = std::current_exception();
      return kUnrecoverable;
    }
  }

  static int jacobian_fn(double t, double cj, N_Vector yv, N_Vector ypv, N_Vector, SUNMatrix J, void* data, N_Vector,
                         N_Vector, N_Vector) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      self->formulation.jacobian(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ypv), cj, self->r->jacobian);
      if (!self->r->jacobian.allFinite()) return kRecoverable;
      if (SUNMatGetID(J) == SUNMATRIX_SPARSE) {
        // IDA zeroes the whole matrix, index arrays included: restore the fixed pattern so KLU
        // can keep its symbolic factorisation, then gather the values.
        const SparsityPattern& p = self->formulation.pattern();
        sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
        sunindextype* rowind = SUNSparseMatrix_IndexValues(J);
        double* values = SUNSparseMatrix_Data(J);
        std::copy(p.column_start.begin(), p.column_start.end(), colptr);
        std::copy(p.row_index.begin(), p.row_index.end(), rowind);
        for (int c = 0; c < p.n; ++c)
          for (long k = p.column_start[c]; k < p.column_start[c + 1]; ++k)
            values[k] = self->r->jacobian(p.row_index[k], c);
      } else {
        std::memcpy(SUNDenseMatrix_Data(J), self->r->jacobian.data(), sizeof(double) * self->r->jacobian.size());
      }
      return kOk;
    } catch (...) {
      self->pending = std::current_exception();
      return kUnrecoverable;
    }
  }

  /// The components with the largest weighted local error estimate, for failure messages.
  std::string worst_components() const {
    VectorPtr weights(N_VClone(r->y.get())), errors(N_VClone(r->y.get()));
    if (IDAGetErrWeights(r->mem.get(), weights.get()) < 0 || IDAGetEstLocalErrors(r->mem.get(), errors.get()) < 0)
      return "";
    std::vector<std::pair<double, int>> ranked;
    for (int k = 0; k < n; ++k) ranked.emplace_back(std::abs(NV_Ith_S(weights, k) * NV_Ith_S(errors, k)), k);
    std::sort(ranked.rbegin(), ranked.rend());
    if (ranked.empty() || !(ranked[0].first > 0)) return "";  // no error estimate (the step failed before one)
    std::string out;
    for (int j = 0; j < std::min(3, n); ++j)
      out += fmt::format("{}{} ({:.2e})", j ? ", " : "", formulation.component_name(ranked[j].second), ranked[j].first);
    return out;
  }
};

namespace {

std::unique_ptr<IdaResources> make_resources(const ImplicitSystem& formulation, const SolverConfig& config,
                                             const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0, double t0,
                                             IDAResFn residual, IDAQuadRhsFn power) {
  auto r = std::make_unique<IdaResources>();
  const int n = formulation.size();
  r->n = n;
  r->linear_solver_kind = config.linear_solver;
  SUNContext ctx = nullptr;
  if (create_context(&ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  r->context.reset(ctx);
  auto make_vector = [&](int size) {
    VectorPtr v(N_VNew_Serial(size, ctx));
    if (!v) throw std::runtime_error("N_VNew_Serial failed");
    // Fused vector operations (IDA's predictor and interpolation in one loop each instead of a
    // chain of N_VLinearSum calls), then every kernel compiled here (compiled_vector_ops.hpp): the
    // same numbers, several times faster than Debian's unoptimised SUNDIALS. IDA clones its own
    // vectors from these.
    N_VEnableFusedOps_Serial(v.get(), SUNTRUE);
    use_compiled_vector_ops(v.get());
    return v;
  };
  for (VectorPtr* v : {&r->y, &r->yp, &r->id, &r->atol, &r->scratch, &r->scratch_p}) *v = make_vector(n);
  r->quad = make_vector(1);
  r->quad_out = make_vector(1);
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(r->y.get()));
  std::copy(yp0.begin(), yp0.end(), N_VGetArrayPointer(r->yp.get()));
  NV_Ith_S(r->quad.get(), 0) = 0;
  r->jacobian = Eigen::MatrixXd::Zero(n, n);
  r->mem.reset(IDACreate(ctx));
  if (!r->mem) throw std::runtime_error("IDACreate failed");
  if (IDAInit(r->mem.get(), residual, t0, r->y.get(), r->yp.get()) < 0)
    throw std::runtime_error("SUNDIALS call IDAInit failed");
  if (config.linear_solver == LinearSolverKind::klu) {
    r->pattern = formulation.pattern();
    const SparsityPattern& p = r->pattern;
    r->matrix.reset(SUNSparseMatrix(n, n, static_cast<sunindextype>(p.nonzeros()), CSC_MAT, ctx));
    if (!r->matrix) throw std::runtime_error("SUNSparseMatrix failed");
    r->linear_solver.reset(SUNLinSol_KLU(r->y.get(), r->matrix.get(), ctx));
  } else {
    r->matrix.reset(SUNDenseMatrix(n, n, ctx));
    if (!r->matrix) throw std::runtime_error("SUNDenseMatrix failed");
    r->linear_solver.reset(SUNLinSol_Dense(r->y.get(), r->matrix.get(), ctx));
  }
  if (!r->linear_solver) throw std::runtime_error("creating the linear solver failed");
  if (IDASetLinearSolver(r->mem.get(), r->linear_solver.get(), r->matrix.get()) < 0)
    throw std::runtime_error("SUNDIALS call IDASetLinearSolver failed");
  if (IDAQuadInit(r->mem.get(), power, r->quad.get()) < 0) throw std::runtime_error("SUNDIALS call IDAQuadInit failed");
  return r;
}

}  // namespace

IdaIntegrator::IdaIntegrator(const ImplicitSystem& formulation, const SolverConfig& config, double t0,
                             const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0, double t_stop,
                             SolverWorkspace* workspace)
    : t_(t0) {
  if (workspace) workspace->claim();  // before Impl, whose destructor gives it back
  impl_ = std::make_unique<Impl>(formulation, config, workspace);
  Impl& m = *impl_;
  const bool reuse = workspace && workspace->ida() && workspace->ida()->fits(formulation, config);
  if (reuse) workspace->count_reuse();
  m.r = reuse ? workspace->take_ida() : make_resources(formulation, config, y0, yp0, t0, &Impl::residual, &Impl::power);
  IdaResources& r = *m.r;
  void* mem = r.mem.get();
  // Everything a run sets, set again on every run: a reused IDA keeps the last run's options.
  m.check(KEEP_SOLVER_ERRORS(IDA, mem, r.context.get(), &m.last_ida_message), "setting the error handler");
  m.check(IDASetUserData(mem, &m), "IDASetUserData");
  if (reuse) {
    std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(r.y.get()));
    std::copy(yp0.begin(), yp0.end(), N_VGetArrayPointer(r.yp.get()));
    m.check(IDAReInit(mem, t0, r.y.get(), r.yp.get()), "IDAReInit");
    NV_Ith_S(r.quad.get(), 0) = 0;
    m.check(IDAQuadReInit(mem, r.quad.get()), "IDAQuadReInit");
    // KLU starts again from its symbolic analysis (a refactorisation would keep the last run's
    // pivots, and other numbers).
    if (config.linear_solver == LinearSolverKind::klu)
      m.check(SUNLinSol_KLUReInit(r.linear_solver.get(), r.matrix.get(),
                                  static_cast<sunindextype>(r.pattern.nonzeros()), SUNKLU_REINIT_PARTIAL),
              "SUNLinSol_KLUReInit");
  }
  if (config.linear_solver == LinearSolverKind::klu) {
    std::copy(r.pattern.column_start.begin(), r.pattern.column_start.end(),
              SUNSparseMatrix_IndexPointers(r.matrix.get()));
    std::copy(r.pattern.row_index.begin(), r.pattern.row_index.end(), SUNSparseMatrix_IndexValues(r.matrix.get()));
  }
  const Eigen::VectorXd ids = formulation.differential_ids(), atol = formulation.absolute_tolerances();
  std::copy(ids.begin(), ids.end(), N_VGetArrayPointer(r.id.get()));
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(r.atol.get()));
  m.check(IDASVtolerances(mem, config.rtol, r.atol.get()), "IDASVtolerances");
  m.check(IDASetId(mem, r.id.get()), "IDASetId");
  m.check(IDASetSuppressAlg(mem, config.multipliers_in_error_test ? SUNFALSE : SUNTRUE), "IDASetSuppressAlg");
  m.check(IDASetMaxOrd(mem, config.max_order), "IDASetMaxOrd");
  m.check(IDASetMaxStep(mem, config.max_step > 0 ? config.max_step : 0.0), "IDASetMaxStep");  // 0: no bound
  m.check(IDASetInitStep(mem, config.initial_step > 0 ? config.initial_step : 0.0),
          "IDASetInitStep");  // 0: IDA's estimate
  m.t_stop = t_stop;
  m.check(IDASetStopTime(mem, t_stop), "IDASetStopTime");
  m.check(IDASetJacFn(mem, &Impl::jacobian_fn), "IDASetJacFn");
  const int roots = formulation.root_count();
  // Released first: IDARootInit with the count and function it has keeps a reused IDA's last
  // run's inactive roots (one that ended the run at exactly zero would start this one off).
  m.check(IDARootInit(mem, 0, nullptr), "IDARootInit");
  m.check(IDARootInit(mem, roots, roots > 0 ? &Impl::root_fn : nullptr), "IDARootInit");
  if (roots > 0) {
    m.check(IDASetNoInactiveRootWarn(mem), "IDASetNoInactiveRootWarn");  // a restart sits on a root
    m.roots_found.assign(static_cast<std::size_t>(roots), 0);
  }
  m.check(IDASetQuadErrCon(mem, SUNTRUE), "IDASetQuadErrCon");
  m.check(IDAQuadSStolerances(mem, config.rtol, config.work_atol()), "IDAQuadSStolerances");
}

IdaIntegrator::~IdaIntegrator() = default;

double IdaIntegrator::step() {
  Impl& m = *impl_;
  double tret = t_;
  const int flag = IDASolve(m.r->mem.get(), t_ + 1.0, &tret, m.r->y.get(), m.r->yp.get(), IDA_ONE_STEP);
  if (m.pending) std::rethrow_exception(std::exchange(m.pending, nullptr));
  if (flag < 0) {
    std::string what = fmt::format("IDA failed at t = {:.9g} s with {}", tret, flag_name(flag));
    const std::string worst = m.worst_components();
    if (!worst.empty()) what += "; largest weighted local errors: " + worst;
    if (!m.last_ida_message.empty()) what += " " + m.last_ida_message;
    throw SolverError(what, flag_name(flag), tret);
  }
  m.at_root = flag == IDA_ROOT_RETURN;
  if (m.at_root) m.check(IDAGetRootInfo(m.r->mem.get(), m.roots_found.data()), "IDAGetRootInfo");
  t_ = tret;
  m.fresh = false;
  return tret;
}

void IdaIntegrator::set_stop_time(double t) {
  impl_->t_stop = t;
  impl_->check(IDASetStopTime(impl_->r->mem.get(), t), "IDASetStopTime");
}

void IdaIntegrator::reinit(const Eigen::VectorXd& y, const Eigen::VectorXd& yp) {
  Impl& m = *impl_;
  const double w = work(t_);
  m.before_reinit = stats();  // IDAReInit zeroes IDA's counters
  std::copy(y.begin(), y.end(), N_VGetArrayPointer(m.r->y.get()));
  std::copy(yp.begin(), yp.end(), N_VGetArrayPointer(m.r->yp.get()));
  m.check(IDAReInit(m.r->mem.get(), t_, m.r->y.get(), m.r->yp.get()), "IDAReInit");
  NV_Ith_S(m.r->quad.get(), 0) = w;
  m.check(IDAQuadReInit(m.r->mem.get(), m.r->quad.get()), "IDAQuadReInit");
  m.check(IDASetStopTime(m.r->mem.get(), m.t_stop), "IDASetStopTime");
  m.fresh = true;
}

void IdaIntegrator::interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  Impl& m = *impl_;
  if (m.fresh && t == t_) {
    y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.r->y.get()), m.n);
    yp = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.r->yp.get()), m.n);
    return;
  }
  m.check(IDAGetDky(m.r->mem.get(), t, 0, m.r->scratch.get()), "IDAGetDky");
  m.check(IDAGetDky(m.r->mem.get(), t, 1, m.r->scratch_p.get()), "IDAGetDky");
  y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.r->scratch.get()), m.n);
  yp = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.r->scratch_p.get()), m.n);
}

void IdaIntegrator::interpolate_state(double t, Eigen::VectorXd& y) const {
  Impl& m = *impl_;
  m.check(IDAGetDky(m.r->mem.get(), t, 0, m.r->scratch.get()), "IDAGetDky");
  y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.r->scratch.get()), m.n);
}

double IdaIntegrator::work(double t) const {
  Impl& m = *impl_;
  m.check(IDAGetQuadDky(m.r->mem.get(), t, 0, m.r->quad_out.get()), "IDAGetQuadDky");
  return NV_Ith_S(m.r->quad_out.get(), 0);
}

const double* IdaIntegrator::current_state() const { return N_VGetArrayPointer(impl_->r->y.get()); }

int IdaIntegrator::last_order() const {
  int k = 0;
  IDAGetLastOrder(impl_->r->mem.get(), &k);
  return k;
}

double IdaIntegrator::last_step() const {
  double h = 0;
  IDAGetLastStep(impl_->r->mem.get(), &h);
  return h;
}

bool IdaIntegrator::at_root() const { return impl_->at_root; }
const std::vector<int>& IdaIntegrator::root_directions() const { return impl_->roots_found; }

SolverStats IdaIntegrator::stats() const {
  void* mem = impl_->r->mem.get();
  SolverStats s;
  IDAGetNumSteps(mem, &s.steps);
  IDAGetNumResEvals(mem, &s.residual_evals);
  long jac_res = 0;
  IDAGetNumLinResEvals(mem, &jac_res);  // 0 with an analytic Jacobian
  s.residual_evals += jac_res;
  IDAGetNumJacEvals(mem, &s.jacobian_evals);
  IDAGetNumLinSolvSetups(mem, &s.linear_setups);
  IDAGetNumNonlinSolvIters(mem, &s.nonlinear_iters);
  IDAGetNumNonlinSolvConvFails(mem, &s.nonlinear_conv_fails);
  IDAGetNumErrTestFails(mem, &s.error_test_fails);
  if (!impl_->roots_found.empty()) IDAGetNumGEvals(mem, &s.root_evals);
  const SolverStats& b = impl_->before_reinit;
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
