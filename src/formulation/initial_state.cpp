#include "deltasim/formulation/initial_state.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/LU>

#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"

namespace deltasim {

AccelerationSolution solve_accelerations(const Model& model, const Vec6& q, const Vec6& v, const Vec3& tau,
                                         const Vec3& stabilisation) {
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  const Mat36 G = constraint_jacobian(model, q);
  Mat9 A = Mat9::Zero();
  A.topLeftCorner<6, 6>() = mass_matrix(model, q);
  A.topRightCorner<6, 3>() = -G.transpose();
  A.bottomLeftCorner<3, 6>() = G;
  Vec9 b;
  b.head<6>() = passive_force(model, q, v);
  b.segment<3>(kArms) += tau;
  b.tail<3>() = -constraint_bias(model, q, v) - stabilisation;
  const Vec9 x = A.fullPivLu().solve(b);
  return {x.head<6>(), x.tail<3>()};
}

void check_initial_values(const Formulation& f, const Model& model, const MechanicalPose& pose, const Vec3& tau,
                          double t0, InitialValues& iv) {
  Eigen::VectorXd r(f.size());
  const bool ok = f.residual(t0, iv.y.data(), iv.yp.data(), r.data());
  iv.residual_norm = ok ? r.lpNorm<Eigen::Infinity>() : INFINITY;
  const double g = constraint(model, pose.q).lpNorm<Eigen::Infinity>();
  // Scale of the dynamic rows: the largest generalised force present.
  const double scale =
      1.0 + passive_force(model, pose.q, pose.v).lpNorm<Eigen::Infinity>() + tau.lpNorm<Eigen::Infinity>();
  if (!(iv.residual_norm <= 1e-9 * scale) || !(g <= 1e-10 * shortest_forearm(model) * shortest_forearm(model)))
    throw std::runtime_error(
        fmt::format("inconsistent initial values: residual {:.3e}, |g| {:.3e} m^2 (the pose may be singular)",
                    iv.residual_norm, g));
}

std::vector<GenericSample> generic_samples(const Model& model) {
  std::mt19937 rng(20261212);
  std::uniform_real_distribution<double> angle(0.2, 0.9), unit(-1.0, 1.0);
  auto vec = [&](auto& x, double scale) {
    for (auto& c : x) c = scale * unit(rng);
  };
  std::vector<GenericSample> out;
  // Assembled poses where the geometry allows them; the sparsity structure does not need it, so
  // after a bounded number of tries any generic q will do (a fuzzer found geometries where no
  // pose in this range assembles, and an unbounded search hung).
  for (int attempt = 0; out.size() < 3; ++attempt) {
    GenericSample s;
    const Vec3 phi(angle(rng), angle(rng), angle(rng));
    if (const auto q = pose_from_angles(model, phi)) {
      s.q = *q;
    } else if (attempt >= 200) {
      s.q << 0.1 * unit(rng), 0.1 * unit(rng), -model.chains[0].L1 - 0.5 * model.chains[0].L2 + 0.1 * unit(rng), phi;
    } else {
      continue;
    }
    vec(s.v, 1.0);
    vec(s.a, 5.0);
    vec(s.lambda, 3.0);
    vec(s.lambda_rate, 3.0);
    vec(s.mu, 0.1);
    vec(s.mu_rate, 0.1);
    vec(s.extra, 1.0);
    vec(s.extra_rate, 1.0);
    out.push_back(s);
  }
  return out;
}

}  // namespace deltasim
