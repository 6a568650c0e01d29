#pragma once
// RAII driver around SUNDIALS IDAS (IDA with quadratures) for any implicit system: one internal step
// at a time (IDA_ONE_STEP), dense output by interpolation (IDAGetDky), the input work W(t) as a
// quadrature, KLU or dense linear algebra, and failures turned into exceptions with IDA's flag
// name, the time and the components with the largest weighted local error.
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "deltasim/formulation/implicit_system.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/integrator/integrator.hpp"
#include "deltasim/integrator/solver_workspace.hpp"

namespace deltasim {

class IdaIntegrator final : public Integrator {
 public:
  /// With a workspace, the run starts on the memory its last run left (when it fits) and leaves
  /// its own there; without, it starts fresh and frees it.
  IdaIntegrator(const ImplicitSystem& formulation, const SolverConfig& config, double t0, const Eigen::VectorXd& y0,
                const Eigen::VectorXd& yp0, double t_stop, SolverWorkspace* workspace = nullptr);
  ~IdaIntegrator();
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  /// Take one internal step (never past t_stop); returns the time reached. Throws SolverError.
  double step() override;
  double time() const override { return t_; }
  /// y at the end of the last step (size n).
  const double* current_state() const override;

  /// True if the last step() stopped at a root of the formulation's switching functions; then
  /// root_directions()[k] is +1 (rising), -1 (falling) or 0 for each function.
  bool at_root() const override;
  const std::vector<int>& root_directions() const override;

  /// Do not step past t (a kink in the inputs); IDA keeps its history across it.
  void set_stop_time(double t) override;

  /// Restart from (y, y') at the current time (after a projection), keeping the work integral.
  void reinit(const Eigen::VectorXd& y, const Eigen::VectorXd& yp) override;
  /// IDA keeps its history across the jump (a restart at order 1 costs more steps).
  void inputs_changed() override {}

  /// Interpolated y (and y') at t within the last step.
  void interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const override;
  void interpolate_state(double t, Eigen::VectorXd& y) const override;
  /// Interpolated work W(t) = integral of the input power.
  double work(double t) const override;

  int last_order() const override;
  double last_step() const override;
  SolverStats stats() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t_ = 0;
};

}  // namespace deltasim
