#include "deltasim/model/derivative_check.hpp"

#include <algorithm>
#include <cmath>

namespace deltasim {

namespace {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// Central differences of f (a vector function) along each component of x.
template <typename F>
Matrix central_differences(F f, const Vector& x, int rows, double scale) {
  Matrix J(rows, x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = 1e-7 * std::max(scale, std::abs(x[k]));
    Vector up = x, down = x;
    up[k] += h;
    down[k] -= h;
    J.col(k) = (f(up) - f(down)) / (2 * h);
  }
  return J;
}

double relative(const Matrix& analytic, const Matrix& fd) {
  if (fd.size() == 0) return 0.0;  // a system without constraints has no G to check
  return (analytic - fd).cwiseAbs().maxCoeff() / (1.0 + fd.cwiseAbs().maxCoeff());
}

}  // namespace

std::vector<DerivativeError> derivative_errors(const MechanicalSystem& s, double t, const Vector& q, const Vector& v,
                                               const Vector& a, const Vector& lambda) {
  const int n = s.coordinates(), m = s.constraints();
  const double v_scale = std::max(1.0, v.cwiseAbs().maxCoeff());
  std::vector<DerivativeError> out;
  Matrix nn(n, n), mn(m, n);
  auto G_at = [&](const Vector& x) {
    Matrix G(m, n);
    s.constraint_jacobian(x, G);
    return G;
  };

  s.mass_times_accel_dq(q, a, nn);
  out.push_back({"d(M a)/dq", relative(nn, central_differences(
                                               [&](const Vector& x) {
                                                 Matrix M(n, n);
                                                 s.mass_matrix(x, M);
                                                 return Vector(M * a);
                                               },
                                               q, n, 1.0))});
  s.forces_dq(t, q, v, nn);
  out.push_back({"df/dq", relative(nn, central_differences(
                                           [&](const Vector& x) {
                                             Vector f(n);
                                             s.forces(t, x, v, f);
                                             return f;
                                           },
                                           q, n, 1.0))});
  s.forces_dv(t, q, v, nn);
  out.push_back({"df/dv", relative(nn, central_differences(
                                           [&](const Vector& x) {
                                             Vector f(n);
                                             s.forces(t, q, x, f);
                                             return f;
                                           },
                                           v, n, v_scale))});
  out.push_back({"G = dg/dq", relative(G_at(q), central_differences(
                                                    [&](const Vector& x) {
                                                      Vector g(m);
                                                      s.constraint(x, g);
                                                      return g;
                                                    },
                                                    q, m, 1.0))});
  s.constraint_jacobian_dq(q, v, mn);
  out.push_back({"d(G w)/dq",
                 relative(mn, central_differences([&](const Vector& x) { return Vector(G_at(x) * v); }, q, m, 1.0))});
  s.constraint_transpose_dq(q, lambda, nn);
  out.push_back({"d(G^T lambda)/dq",
                 relative(nn, central_differences([&](const Vector& x) { return Vector(G_at(x).transpose() * lambda); },
                                                  q, n, 1.0))});
  // (dG/dt) v = d/ds [G(q + s v) v] at s = 0.
  Vector b(m);
  s.constraint_bias(q, v, b);
  const double h = 1e-7 / v_scale;
  out.push_back({"(dG/dt) v", relative(b, (G_at(q + h * v) - G_at(q - h * v)) * v / (2 * h))});
  s.constraint_bias_dq(q, v, mn);
  out.push_back({"d((dG/dt) v)/dq", relative(mn, central_differences(
                                                     [&](const Vector& x) {
                                                       Vector bx(m);
                                                       s.constraint_bias(x, v, bx);
                                                       return bx;
                                                     },
                                                     q, m, 1.0))});
  s.constraint_bias_dv(q, v, mn);
  out.push_back({"d((dG/dt) v)/dv", relative(mn, central_differences(
                                                     [&](const Vector& x) {
                                                       Vector bx(m);
                                                       s.constraint_bias(q, x, bx);
                                                       return bx;
                                                     },
                                                     v, m, v_scale))});
  return out;
}

}  // namespace deltasim
