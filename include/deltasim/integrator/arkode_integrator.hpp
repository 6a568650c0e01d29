#pragma once
// RAII driver around SUNDIALS ARKODE's ARKStep for a formulation with an explicit form y' = f(t, y)
// (the task-space ODE): explicit Runge-Kutta without actuator states, additive Runge-Kutta with
// them (the actuator's part implicit: the current loops are stiff at a controller's sample
// interval; the mechanics explicit), dense Newton with the analytic Jacobian of the implicit
// part. The input work W(t) rides along as one more component, in the error test. A one-step
// method restarts at full order, so a held input that jumps costs a fresh first stage, not a
// restart of a multistep history.
#include <memory>
#include <vector>

#include "deltasim/integrator/integrator.hpp"

namespace deltasim {

class ArkodeIntegrator final : public Integrator {
 public:
  /// Throws std::invalid_argument if the formulation has no explicit form.
  ArkodeIntegrator(const ImplicitSystem& formulation, const SolverConfig& config, double t0, const Eigen::VectorXd& y0,
                   double t_stop);
  ~ArkodeIntegrator() override;
  ArkodeIntegrator(const ArkodeIntegrator&) = delete;
  ArkodeIntegrator& operator=(const ArkodeIntegrator&) = delete;

  double step() override;
  double time() const override { return t_; }
  const double* current_state() const override;
  bool at_root() const override;
  const std::vector<int>& root_directions() const override;
  void set_stop_time(double t) override;
  void reinit(const Eigen::VectorXd& y, const Eigen::VectorXd& yp) override;
  void inputs_changed() override;
  void interpolate(double t, Eigen::VectorXd& y, Eigen::VectorXd& yp) const override;
  void interpolate_state(double t, Eigen::VectorXd& y) const override;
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
