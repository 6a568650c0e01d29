// The IDA driver on a problem with a known solution (y' = -y), its dense output and quadrature,
// and the two ways a formulation can fail: an exception (rethrown, never through C) and a state
// it cannot evaluate (an IDA failure with flag name, time and component).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "deltasim/integrator/ida_integrator.hpp"

namespace deltasim {
namespace {

/// y0' + y0 = 0 and the algebraic y1 - 2 y0 = 0; power y0, so W(t) = 1 - exp(-t).
class Decay final : public ImplicitSystem {
 public:
  enum class Fault { none, throws, unevaluable };
  explicit Decay(Fault fault = Fault::none) : fault_(fault), pattern_(make_pattern()) {}
  int size() const override { return 2; }
  Eigen::VectorXd differential_ids() const override { return Eigen::Vector2d(1.0, 0.0); }
  Eigen::VectorXd absolute_tolerances() const override { return Eigen::Vector2d(1e-12, 1e-12); }
  std::string component_name(int k) const override { return k == 0 ? "decaying" : "algebraic"; }
  bool residual(double t, const double* y, const double* yp, double* r) const override {
    if (t > 0.5 && fault_ == Fault::throws) throw std::logic_error("model blew up");
    // From some point on, nothing can be evaluated (a time-based fault would let IDA creep up to it).
    if (fault_ == Fault::unevaluable && ++calls_ > 40) return false;
    r[0] = yp[0] + y[0];
    r[1] = y[1] - 2 * y[0];
    return true;
  }
  void jacobian(double, const double*, const double*, double cj, Eigen::MatrixXd& J) const override {
    J << cj + 1.0, 0.0, -2.0, 1.0;
  }
  const SparsityPattern& pattern() const override { return pattern_; }
  double input_power(double, const double* y) const override { return y[0]; }

 private:
  static SparsityPattern make_pattern() {
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> s(2, 2);
    s << true, false, true, true;
    return SparsityPattern::from_structure(s);
  }
  Fault fault_;
  SparsityPattern pattern_;
  mutable int calls_ = 0;
};

SolverConfig tight(LinearSolverKind solver) {
  SolverConfig c;
  c.rtol = 1e-10;
  c.linear_solver = solver;
  return c;
}

class BothSolvers : public ::testing::TestWithParam<LinearSolverKind> {};
INSTANTIATE_TEST_SUITE_P(LinearSolvers, BothSolvers, ::testing::Values(LinearSolverKind::klu, LinearSolverKind::dense),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST_P(BothSolvers, InterpolatedSolutionAndQuadratureMatchTheExactOnes) {
  const Decay f;
  IdaIntegrator ida(f, tight(GetParam()), 0.0, Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(-1.0, -2.0), 2.0);
  Eigen::VectorXd y, yp;
  double t = 0;
  int steps = 0;
  while (t < 2.0) {
    const double t_prev = t;
    t = ida.step();
    ++steps;
    const double mid = 0.5 * (t_prev + t);
    ida.interpolate(mid, y, yp);
    EXPECT_NEAR(y[0], std::exp(-mid), 1e-8);
    EXPECT_NEAR(y[1], 2 * std::exp(-mid), 2e-8);
    EXPECT_NEAR(yp[0], -std::exp(-mid), 1e-6);
    EXPECT_NEAR(ida.work(mid), 1 - std::exp(-mid), 1e-8);
  }
  EXPECT_EQ(t, 2.0);  // never past the stop time
  const SolverStats s = ida.stats();
  EXPECT_EQ(s.steps, steps);
  EXPECT_GT(s.residual_evals, s.steps);
  EXPECT_GT(s.jacobian_evals, 0);
}

TEST(IdaIntegrator, RightAfterAStartOrARestartTheStateIsItsOwnInterpolant) {
  // IDA has no history then (IDAGetDky refuses y' at order 0): a driver that restarts and then
  // asks for (y, y') at that time (a projection after a switch) gets the restart's values.
  const Decay f;
  IdaIntegrator ida(f, tight(LinearSolverKind::klu), 0.0, Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(-1.0, -2.0), 2.0);
  Eigen::VectorXd y, yp;
  ida.interpolate(0.0, y, yp);
  EXPECT_EQ(y, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(yp, Eigen::Vector2d(-1.0, -2.0));
  const double t = ida.step();
  ida.interpolate(t, y, yp);
  const Eigen::Vector2d y1 = y, yp1 = Eigen::Vector2d(-y[0], -2 * y[0]);
  ida.reinit(y1, yp1);
  ida.interpolate(t, y, yp);
  EXPECT_EQ(y, y1);
  EXPECT_EQ(yp, yp1);
  ida.interpolate_state(t, y);
  EXPECT_EQ(y, y1);
  EXPECT_NEAR(ida.work(t), 1 - std::exp(-t), 1e-8);
  const double t2 = ida.step();  // and it goes on from there
  ida.interpolate(t2, y, yp);
  EXPECT_NEAR(y[0], std::exp(-t2), 1e-8);
}

TEST(IdaIntegrator, ExceptionsInCallbacksAreRethrownAfterIdaReturns) {
  const Decay f(Decay::Fault::throws);
  IdaIntegrator ida(f, tight(LinearSolverKind::klu), 0.0, Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(-1.0, -2.0), 2.0);
  try {
    while (ida.time() < 2.0) ida.step();
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "model blew up");
  }
}

TEST(IdaIntegrator, UnevaluableStatesBecomeASolverErrorWithFlagTimeAndComponents) {
  const Decay f(Decay::Fault::unevaluable);
  IdaIntegrator ida(f, tight(LinearSolverKind::klu), 0.0, Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(-1.0, -2.0), 2.0);
  try {
    while (ida.time() < 2.0) ida.step();
    FAIL() << "no failure";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag().rfind("IDA_", 0), 0u) << e.flag();
    EXPECT_GT(e.time(), 0.0);
    EXPECT_LT(e.time(), 2.0);
    const std::string what = e.what();
    EXPECT_NE(what.find(e.flag()), std::string::npos) << what;
    EXPECT_NE(what.find("repeated recoverable residual errors"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace deltasim
