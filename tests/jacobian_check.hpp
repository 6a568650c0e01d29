#pragma once
// The finite-difference check every analytic Jacobian goes through.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "deltasim/formulation/implicit_system.hpp"

namespace deltasim::test {

/// Every column of dF/dy + cj dF/dy' against a central difference along (e_k, cj e_k), with a step
/// of 1e-7 relative to the component (at least 1e-7), to 2e-6 relative to the column's size. `where` names the state in
/// failure messages.
inline void expect_jacobian_matches_central_differences(const ImplicitSystem& f, double t, const Eigen::VectorXd& y,
                                                        const Eigen::VectorXd& yp, double cj,
                                                        const std::string& where) {
  const int n = f.size();
  Eigen::MatrixXd J(n, n);
  f.jacobian(t, y.data(), yp.data(), cj, J);
  for (int k = 0; k < n; ++k) {
    // A step relative to the component's size: temperatures of 60 degC (drive.thermal) with a
    // step of 1e-7 would leave the difference to the round-off of rows whose terms are 1e5.
    const double h = 1e-7 * std::max(1.0, std::abs(y[k]));
    Eigen::VectorXd ya = y, yb = y, ypa = yp, ypb = yp, ra(n), rb(n);
    ya[k] += h;
    yb[k] -= h;
    ypa[k] += cj * h;
    ypb[k] -= cj * h;
    ASSERT_TRUE(f.residual(t, ya.data(), ypa.data(), ra.data())) << where;
    ASSERT_TRUE(f.residual(t, yb.data(), ypb.data(), rb.data())) << where;
    const Eigen::VectorXd fd = (ra - rb) / (2 * h);
    const double scale = 1.0 + fd.cwiseAbs().maxCoeff();
    // Each row's difference also carries the round-off of its residual, eps |r| / h (residuals of
    // 1e6 and more arise in the drives' states at random test points).
    const Eigen::ArrayXd roundoff =
        16 * std::numeric_limits<double>::epsilon() * ra.cwiseAbs().cwiseMax(rb.cwiseAbs()).array() / h;
    EXPECT_LT(((J.col(k) - fd).cwiseAbs().array() - roundoff).maxCoeff(), 2e-6 * scale)
        << "column " << f.component_name(k) << ", " << where << "\nanalytic " << J.col(k).transpose() << "\nfd       "
        << fd.transpose();
  }
}

}  // namespace deltasim::test
