#pragma once
// Finite-difference checks of a MechanicalSystem's analytic derivatives: what a user writing a
// system (docs/api.md) runs before integrating it, and what the bundled systems' tests assert.
#include <string>
#include <vector>

#include "deltasim/model/mechanical_system.hpp"

namespace deltasim {

struct DerivativeError {
  std::string what;  ///< e.g. "d(M a)/dq"
  double error;      ///< max |analytic - central difference| / (1 + max |central difference|)
};

/// Every derivative of `system` at (t, q, v), each against central differences along q or v,
/// with a (the accelerations), lambda and w the vectors the directional terms take. Steps are
/// 1e-7 relative (at least 1e-7) in q, scaled to v's size in v: errors of 1e-6 and below are
/// round-off, above that a derivative is wrong.
std::vector<DerivativeError> derivative_errors(const MechanicalSystem& system, double t, const Eigen::VectorXd& q,
                                               const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                                               const Eigen::VectorXd& lambda);

}  // namespace deltasim
