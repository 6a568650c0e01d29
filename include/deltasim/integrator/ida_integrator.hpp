#pragma once
// RAII driver around SUNDIALS IDAS (IDA with quadratures) for any Formulation: one internal step
// at a time (IDA_ONE_STEP), dense output by interpolation (IDAGetDky), the input work W(t) as a
// quadrature, KLU or dense linear algebra, and failures turned into exceptions with IDA's flag
// name, the time and the components with the largest weighted local error.
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/error.hpp"
#include "deltasim/formulation/formulation.hpp"

namespace deltasim {

/// Counters from IDA, cumulative over the run.
struct SolverStats {
  long steps = 0;
  long residual_evals = 0;       ///< by the nonlinear solver and the integrator
  long jacobian_evals = 0;
  long linear_setups = 0;
  long nonlinear_iters = 0;
  long nonlinear_conv_fails = 0;
  long error_test_fails = 0;
  long root_evals = 0;           ///< evaluations of the switching functions
};

/// A solver failure: IDA's flag name, the time reached and a readable account.
class SolverError : public Error {
 public:
  SolverError(const std::string& what, std::string flag, double time)
      : Error(what, kExitFailed), flag_(std::move(flag)), time_(time) {}
  const std::string& flag() const { return flag_; }
  double time() const { return time_; }

 private:
  std::string flag_;
  double time_;
};

class IdaIntegrator {
 public:
  IdaIntegrator(const Formulation& formulation, const SolverConfig& config, double t0,
                const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0, double t_stop);
  ~IdaIntegrator();
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  /// Take one internal step (never past t_stop); returns the time reached. Throws SolverError.
  double step();
  double time() const { return t_; }
  /// y at the end of the last step (size n).
  const double* current_state() const;

  /// True if the last step() stopped at a root of the formulation's switching functions; then
  /// root_directions()[k] is +1 (rising), -1 (falling) or 0 for each function.
  bool at_root() const;
  const std::vector<int>& root_directions() const;

  /// Do not step past t (a kink in the inputs); IDA keeps its history across it.
  void set_stop_time(double t);

  /// Restart from (y, y') at the current time (after a projection), keeping the work integral.
  void reinit(const Eigen::VectorXd& y, const Eigen::VectorXd& yp);

  /// Interpolated y (and y') at t within the last step.
  void interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const;
  /// Interpolated work W(t) = integral of the input power.
  double work(double t) const;

  int last_order() const;
  double last_step() const;
  SolverStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t_ = 0;
};

}  // namespace deltasim
