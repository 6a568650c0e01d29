#pragma once
// Consistent initial values: q on g = 0, v on G v = 0, then v' and lambda from the index-1
// system; plus generic sample states used to probe Jacobian sparsity.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "deltasim/formulation/formulation.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuation_config.hpp"
#include "deltasim/model/initial_pose.hpp"

namespace deltasim {

/// Accelerations a = q'' and multipliers lambda from [M -G^T; G 0] [a; lambda] = [Q + S tau;
/// -(dG/dt) v - stabilisation] (Baumgarte's 2 alpha G v + beta^2 g, zero on the constraints).
struct AccelerationSolution {
  Vec6 a;
  Vec3 lambda;
};
AccelerationSolution solve_accelerations(const Model& model, const Vec6& q, const Vec6& v, const Vec3& tau,
                                         const Vec3& stabilisation = Vec3::Zero());

/// Evaluate F at the initial values, store max |F| and throw std::runtime_error if F or g is not
/// zero to the expected precision.
void check_initial_values(const Formulation& f, const Model& model, const MechanicalPose& pose, const Vec3& tau,
                          double t0, InitialValues& iv);

/// Generic mechanical states (random but reproducible, on no special manifold, nonzero
/// multipliers and rates) for probing Jacobian sparsity.
struct GenericSample {
  Vec6 q, v, a;
  Vec3 lambda, lambda_rate, mu, mu_rate;
  std::array<double, 16> extra{}, extra_rate{};  ///< actuator states and rates
};
std::vector<GenericSample> generic_samples(const Model& model);

/// The sparsity pattern of f probed at the generic samples, each packed into f's layout by `pack`.
template <typename Pack>
SparsityPattern probe_generic_pattern(const Formulation& f, const Model& model, Pack pack) {
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> samples;
  for (const GenericSample& s : generic_samples(model)) {
    Eigen::VectorXd y(f.size()), yp(f.size());
    pack(s, y, yp);
    samples.emplace_back(y, yp);
  }
  return probe_pattern(f, samples);
}

}  // namespace deltasim
