#pragma once
// What the run's driver asks of an integrator, whichever it is (IDA on any formulation, ARKODE
// on the task-space ODE): one internal step at a time up to a stop time, dense output, the input
// work W(t), switching roots, restarts, and SUNDIALS' counters.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "deltasim/error.hpp"
#include "deltasim/formulation/implicit_system.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/integrator/solver_workspace.hpp"

namespace deltasim {

/// Counters from the integrator, cumulative over the run.
struct SolverStats {
  long steps = 0;
  long residual_evals = 0;  ///< residual (IDA) or right-hand side (ARKODE, both parts) evaluations
  long jacobian_evals = 0;
  long linear_setups = 0;
  long nonlinear_iters = 0;
  long nonlinear_conv_fails = 0;
  long error_test_fails = 0;
  long root_evals = 0;  ///< evaluations of the switching functions
};

/// A solver failure: the integrator's flag name, the time reached and a readable account.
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

class Integrator {
 public:
  virtual ~Integrator() = default;

  /// Take one internal step (never past the stop time); returns the time reached. Throws SolverError.
  virtual double step() = 0;
  virtual double time() const = 0;
  /// y at the end of the last step (size n).
  virtual const double* current_state() const = 0;

  /// True if the last step() stopped at a root of the formulation's switching functions; then
  /// root_directions()[k] is +1 (rising), -1 (falling) or 0 for each function.
  virtual bool at_root() const = 0;
  virtual const std::vector<int>& root_directions() const = 0;

  /// Do not step past t (a kink in the inputs or a controller sample).
  virtual void set_stop_time(double t) = 0;
  /// Restart from (y, y') at the current time (after a projection or a switch), keeping W.
  virtual void reinit(const Eigen::VectorXd& y, const Eigen::VectorXd& yp) = 0;
  /// The inputs jumped at the current time (a held controller output changed) while the state
  /// did not: a multistep method carries on with its history, a one-step method restarts.
  virtual void inputs_changed() = 0;

  /// Interpolated y (and y') at t within the last step.
  virtual void interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const = 0;
  /// Interpolated y alone: half of interpolate() where y' is not needed (a sample of a
  /// formulation whose state needs no rate, a safety check).
  virtual void interpolate_state(double t, Eigen::VectorXd& y) const = 0;
  /// Interpolated work W(t) = integral of the input power.
  virtual double work(double t) const = 0;

  virtual int last_order() const = 0;
  virtual double last_step() const = 0;
  virtual SolverStats stats() const = 0;
};

/// The integrator config.integrator names, started at (t0, y0, y0'), on the caller's workspace
/// if given (solver_workspace.hpp; IDA only: a sampled ARKODE run restarts at every sample
/// anyway). Throws std::invalid_argument when it cannot take the formulation (ARKODE needs an
/// explicit form).
std::unique_ptr<Integrator> make_integrator(const ImplicitSystem& formulation, const SolverConfig& config, double t0,
                                            const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0, double t_stop,
                                            SolverWorkspace* workspace = nullptr);

}  // namespace deltasim
