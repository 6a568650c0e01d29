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
#include "sundials_handles.hpp"

namespace deltasim {
namespace {

using namespace sundials;
struct IdaDeleter { void operator()(void* m) const { IDAFree(&m); } };
using IdaPtr = std::unique_ptr<void, IdaDeleter>;

/// IDA's name for a return flag (IDAGetReturnFlagName returns a malloc'd string).
std::string flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "IDA_UNKNOWN";
  std::free(name);
  return out;
}

}  // namespace

struct IdaIntegrator::Impl {
  const Formulation& formulation;
  SolverConfig config;
  int n;
  ContextPtr context;
  VectorPtr y, yp, id, atol, quad, quad_out, scratch, scratch_p;
  MatrixPtr matrix;
  SolverPtr linear_solver;
  IdaPtr mem;
  double t_stop = 0;
  SolverStats before_reinit;  // counters accumulated before the last IDAReInit
  Eigen::MatrixXd jacobian;  // dense workspace the formulation fills (n x n)
  // A callback's exception is parked here and rethrown after IDA returns (never through C).
  std::exception_ptr pending;
  std::string last_ida_message;
  std::vector<int> roots_found;  // IDAGetRootInfo after a root return
  bool at_root = false;

  Impl(const Formulation& f, const SolverConfig& c) : formulation(f), config(c), n(f.size()) {}

  void check(int flag, const char* call) const {
    if (flag < 0)
      throw std::runtime_error(fmt::format("SUNDIALS call {} failed: {} {}", call, flag_name(flag),
                                           last_ida_message));
  }

  static int residual(double t, N_Vector yv, N_Vector ypv, N_Vector rv, void* data) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      return self->formulation.residual(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ypv), N_VGetArrayPointer(rv))
                 ? kOk : kRecoverable;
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

  static int jacobian_fn(double t, double cj, N_Vector yv, N_Vector ypv, N_Vector, SUNMatrix J, void* data,
                         N_Vector, N_Vector, N_Vector) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      self->formulation.jacobian(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ypv), cj, self->jacobian);
      if (!self->jacobian.allFinite()) return kRecoverable;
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
          for (long k = p.column_start[c]; k < p.column_start[c + 1]; ++k) values[k] = self->jacobian(p.row_index[k], c);
      } else {
        std::memcpy(SUNDenseMatrix_Data(J), self->jacobian.data(), sizeof(double) * self->jacobian.size());
      }
      return kOk;
    } catch (...) {
      self->pending = std::current_exception();
      return kUnrecoverable;
    }
  }

  static void error_handler(int, const char*, const char* function, char* msg, void* data) noexcept {
    auto* self = static_cast<Impl*>(data);
    try {
      self->last_ida_message = fmt::format("({}: {})", function, msg);
    } catch (...) {
    }
  }

  /// The components with the largest weighted local error estimate, for failure messages.
  std::string worst_components() const {
    VectorPtr weights(N_VClone(y.get())), errors(N_VClone(y.get()));
    if (IDAGetErrWeights(mem.get(), weights.get()) < 0 || IDAGetEstLocalErrors(mem.get(), errors.get()) < 0) return "";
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

IdaIntegrator::IdaIntegrator(const Formulation& formulation, const SolverConfig& config, double t0,
                             const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0, double t_stop)
    : impl_(std::make_unique<Impl>(formulation, config)), t_(t0) {
  Impl& m = *impl_;
  const int n = m.n;
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.context.reset(ctx);

  auto make_vector = [&](const Eigen::VectorXd& values) {
    VectorPtr v(N_VNew_Serial(values.size(), ctx));
    if (!v) throw std::runtime_error("N_VNew_Serial failed");
    std::copy(values.begin(), values.end(), N_VGetArrayPointer(v.get()));
    return v;
  };
  m.y = make_vector(y0);
  // Fused vector operations (IDA's predictor and interpolation in one loop each instead of a
  // chain of N_VLinearSum calls), then every kernel compiled here (compiled_vector_ops.hpp): the
  // same numbers, several times faster than Debian's unoptimised SUNDIALS. IDA clones its own
  // vectors from these.
  N_VEnableFusedOps_Serial(m.y.get(), SUNTRUE);
  m.yp = make_vector(yp0);
  m.id = make_vector(formulation.differential_ids());
  m.atol = make_vector(formulation.absolute_tolerances());
  m.quad = make_vector(Eigen::VectorXd::Zero(1));
  m.scratch = make_vector(Eigen::VectorXd::Zero(n));
  m.scratch_p = make_vector(Eigen::VectorXd::Zero(n));
  m.quad_out = make_vector(Eigen::VectorXd::Zero(1));
  for (const VectorPtr* v : {&m.y, &m.yp, &m.id, &m.atol, &m.quad, &m.scratch, &m.scratch_p, &m.quad_out}) {
    N_VEnableFusedOps_Serial(v->get(), SUNTRUE);
    use_compiled_vector_ops(v->get());
  }
  m.jacobian = Eigen::MatrixXd::Zero(n, n);

  m.mem.reset(IDACreate(ctx));
  if (!m.mem) throw std::runtime_error("IDACreate failed");
  void* mem = m.mem.get();
  m.check(IDASetErrHandlerFn(mem, &Impl::error_handler, &m), "IDASetErrHandlerFn");
  m.check(IDAInit(mem, &Impl::residual, t0, m.y.get(), m.yp.get()), "IDAInit");
  m.check(IDASVtolerances(mem, config.rtol, m.atol.get()), "IDASVtolerances");
  m.check(IDASetUserData(mem, &m), "IDASetUserData");
  m.check(IDASetId(mem, m.id.get()), "IDASetId");
  m.check(IDASetSuppressAlg(mem, config.multipliers_in_error_test ? SUNFALSE : SUNTRUE), "IDASetSuppressAlg");
  m.check(IDASetMaxOrd(mem, config.max_order), "IDASetMaxOrd");
  if (config.max_step > 0) m.check(IDASetMaxStep(mem, config.max_step), "IDASetMaxStep");
  if (config.initial_step > 0) m.check(IDASetInitStep(mem, config.initial_step), "IDASetInitStep");
  m.t_stop = t_stop;
  m.check(IDASetStopTime(mem, t_stop), "IDASetStopTime");

  if (config.linear_solver == LinearSolverKind::klu) {
    const SparsityPattern& p = formulation.pattern();
    m.matrix.reset(SUNSparseMatrix(n, n, p.nonzeros(), CSC_MAT, ctx));
    if (!m.matrix) throw std::runtime_error("SUNSparseMatrix failed");
    std::copy(p.column_start.begin(), p.column_start.end(), SUNSparseMatrix_IndexPointers(m.matrix.get()));
    std::copy(p.row_index.begin(), p.row_index.end(), SUNSparseMatrix_IndexValues(m.matrix.get()));
    m.linear_solver.reset(SUNLinSol_KLU(m.y.get(), m.matrix.get(), ctx));
  } else {
    m.matrix.reset(SUNDenseMatrix(n, n, ctx));
    if (!m.matrix) throw std::runtime_error("SUNDenseMatrix failed");
    m.linear_solver.reset(SUNLinSol_Dense(m.y.get(), m.matrix.get(), ctx));
  }
  if (!m.linear_solver) throw std::runtime_error("creating the linear solver failed");
  m.check(IDASetLinearSolver(mem, m.linear_solver.get(), m.matrix.get()), "IDASetLinearSolver");
  m.check(IDASetJacFn(mem, &Impl::jacobian_fn), "IDASetJacFn");

  if (const int roots = formulation.root_count(); roots > 0) {
    m.check(IDARootInit(mem, roots, &Impl::root_fn), "IDARootInit");
    m.check(IDASetNoInactiveRootWarn(mem), "IDASetNoInactiveRootWarn");  // a restart sits on a root
    m.roots_found.assign(static_cast<std::size_t>(roots), 0);
  }
  m.check(IDAQuadInit(mem, &Impl::power, m.quad.get()), "IDAQuadInit");
  m.check(IDASetQuadErrCon(mem, SUNTRUE), "IDASetQuadErrCon");
  m.check(IDAQuadSStolerances(mem, config.rtol, config.work_atol()), "IDAQuadSStolerances");
}

IdaIntegrator::~IdaIntegrator() = default;

double IdaIntegrator::step() {
  Impl& m = *impl_;
  double tret = t_;
  const int flag = IDASolve(m.mem.get(), t_ + 1.0, &tret, m.y.get(), m.yp.get(), IDA_ONE_STEP);
  if (m.pending) std::rethrow_exception(std::exchange(m.pending, nullptr));
  if (flag < 0) {
    std::string what = fmt::format("IDA failed at t = {:.9g} s with {}", tret, flag_name(flag));
    const std::string worst = m.worst_components();
    if (!worst.empty()) what += "; largest weighted local errors: " + worst;
    if (!m.last_ida_message.empty()) what += " " + m.last_ida_message;
    throw SolverError(what, flag_name(flag), tret);
  }
  m.at_root = flag == IDA_ROOT_RETURN;
  if (m.at_root) m.check(IDAGetRootInfo(m.mem.get(), m.roots_found.data()), "IDAGetRootInfo");
  t_ = tret;
  return tret;
}

void IdaIntegrator::set_stop_time(double t) {
  impl_->t_stop = t;
  impl_->check(IDASetStopTime(impl_->mem.get(), t), "IDASetStopTime");
}

void IdaIntegrator::reinit(const Eigen::VectorXd& y, const Eigen::VectorXd& yp) {
  Impl& m = *impl_;
  const double w = work(t_);
  m.before_reinit = stats();  // IDAReInit zeroes IDA's counters
  std::copy(y.begin(), y.end(), N_VGetArrayPointer(m.y.get()));
  std::copy(yp.begin(), yp.end(), N_VGetArrayPointer(m.yp.get()));
  m.check(IDAReInit(m.mem.get(), t_, m.y.get(), m.yp.get()), "IDAReInit");
  NV_Ith_S(m.quad.get(), 0) = w;
  m.check(IDAQuadReInit(m.mem.get(), m.quad.get()), "IDAQuadReInit");
  m.check(IDASetStopTime(m.mem.get(), m.t_stop), "IDASetStopTime");
}

void IdaIntegrator::interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
  Impl& m = *impl_;
  m.check(IDAGetDky(m.mem.get(), t, 0, m.scratch.get()), "IDAGetDky");
  m.check(IDAGetDky(m.mem.get(), t, 1, m.scratch_p.get()), "IDAGetDky");
  y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.scratch.get()), m.n);
  yp = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(m.scratch_p.get()), m.n);
}

double IdaIntegrator::work(double t) const {
  Impl& m = *impl_;
  m.check(IDAGetQuadDky(m.mem.get(), t, 0, m.quad_out.get()), "IDAGetQuadDky");
  return NV_Ith_S(m.quad_out.get(), 0);
}

const double* IdaIntegrator::current_state() const { return N_VGetArrayPointer(impl_->y.get()); }

int IdaIntegrator::last_order() const {
  int k = 0;
  IDAGetLastOrder(impl_->mem.get(), &k);
  return k;
}

double IdaIntegrator::last_step() const {
  double h = 0;
  IDAGetLastStep(impl_->mem.get(), &h);
  return h;
}

bool IdaIntegrator::at_root() const { return impl_->at_root; }
const std::vector<int>& IdaIntegrator::root_directions() const { return impl_->roots_found; }

SolverStats IdaIntegrator::stats() const {
  void* mem = impl_->mem.get();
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
