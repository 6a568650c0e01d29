#pragma once
// Index-1 formulation: g = 0 replaced by its second derivative G q'' + (dG/dt) q' = 0.
//   y = (q, v, lambda)      rows: kinematics q' - v = 0           (6)
//                                 dynamics   M v' - Q - S tau - G^T lambda = 0   (6)
//                                 constraint G v' + (dG/dt) v = 0  (3)
#include "deltasim/config/case_config.hpp"
#include "deltasim/formulation/formulation.hpp"
#include "deltasim/model/torque_input.hpp"

namespace deltasim {

/// Offsets in y of the index-1 formulation.
struct Index1Layout {
  static constexpr int q = 0;       ///< (6) positions and angles
  static constexpr int v = 6;       ///< (6) their rates
  static constexpr int lambda = 12; ///< (3) multipliers
  static constexpr int size = 15;
};

class Index1Formulation final : public Formulation {
 public:
  Index1Formulation(const Model& model, const TorqueInput& input, const SolverConfig& solver);

  int size() const override { return Index1Layout::size; }
  Eigen::VectorXd differential_ids() const override;
  Eigen::VectorXd absolute_tolerances() const override;
  std::string component_name(int k) const override;
  bool residual(double t, const double* y, const double* yp, double* r) const override;
  void jacobian(double t, const double* y, const double* yp, double cj, Eigen::MatrixXd& J) const override;
  const SparsityPattern& pattern() const override { return pattern_; }
  double input_power(double t, const double* y) const override;
  MechanicalState mechanical_state(double t, const double* y) const override;

 private:
  const Model& model_;
  const TorqueInput& input_;
  SolverConfig solver_;
  SparsityPattern pattern_;
};

/// Name of coordinate j of q ("Xp", ..., "phi3").
const char* coordinate_name(int j);

}  // namespace deltasim
