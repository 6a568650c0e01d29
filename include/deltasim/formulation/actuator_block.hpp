#pragma once
// The actuator's states appended to a formulation's unknowns: y = (q, v, ..., x) with x at
// `offset`, q and v at 0 and 6. Rows F_x at the same offset. Shared by the index1 family and ggl.
#include <string>

#include <Eigen/Core>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/actuator.hpp"

namespace deltasim {

class ActuatorBlock {
 public:
  ActuatorBlock(const ActuatorView& actuator, int offset) : actuator_(actuator), offset_(offset) {}

  int offset() const { return offset_; }
  int size() const { return actuator_.state_count(); }
  /// The states within y (nullptr when there are none).
  const double* states(const double* y) const { return size() > 0 ? y + offset_ : nullptr; }

  /// All actuator states are differential.
  void set_ids(Eigen::VectorXd& id) const { id.segment(offset_, size()).setOnes(); }
  void set_tolerances(Eigen::VectorXd& atol, double angle_tolerance) const {
    for (int k = 0; k < size(); ++k) atol[offset_ + k] = actuator_.state_tolerance(k, angle_tolerance);
  }
  std::string name(int k) const { return actuator_.state_name(k - offset_); }

  void residual(double t, const double* y, const double* yp, double* r) const {
    if (size() > 0) actuator_.state_residual(t, q(y), v(y), y + offset_, yp + offset_, r + offset_);
  }
  void add_jacobian(double t, const double* y, double cj, Eigen::MatrixXd& J) const {
    if (size() > 0) actuator_.add_state_jacobian(t, q(y), v(y), y + offset_, cj, J, offset_, {0, 6, offset_});
  }
  void mark_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s) const {
    if (size() > 0) actuator_.mark_state_structure(s, offset_, {0, 6, offset_});
  }
  int root_count() const { return actuator_.root_count(); }
  void roots(double t, const double* y, double* g) const { actuator_.roots(t, q(y), v(y), states(y), g); }

  /// Generic values for sparsity probing.
  void pack_generic(const GenericSample& s, Eigen::VectorXd& y, Eigen::VectorXd& yp) const {
    for (int k = 0; k < size(); ++k) {
      y[offset_ + k] = s.extra[static_cast<std::size_t>(k)];
      yp[offset_ + k] = s.extra_rate[static_cast<std::size_t>(k)];
    }
  }

 private:
  static Eigen::Map<const Vec6> q(const double* y) { return Eigen::Map<const Vec6>(y); }
  static Eigen::Map<const Vec6> v(const double* y) { return Eigen::Map<const Vec6>(y + 6); }
  ActuatorView actuator_;
  int offset_;
};

}  // namespace deltasim
