// Your own closed-chain mechanism on deltasim's core: a planar four-bar linkage under gravity,
// written as a MechanicalSystem (docs/api.md), its derivatives checked against finite
// differences, integrated with each formulation, and written as a run file that `deltasim
// compare` and postprocess/plot_run.py read. Exits 1 if a check fails.
//
//   crank  O-A   length a, angle t1 about O = (0, 0)
//   coupler A-B  length b, angle t2
//   rocker C-B   length c, angle t3 about C = (d, 0)
//   loop:  a e(t1) + b e(t2) - c e(t3) - (d, 0) = 0,  e(t) = (cos t, sin t)
// Uniform bars; gravity along -y. q = (t1, t2, t3), 2 constraints: one degree of freedom.
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/LU>

#include <deltasim/model/derivative_check.hpp>
#include <deltasim/model/mechanical_system.hpp>
#include <deltasim/output/system_run_file.hpp>
#include <deltasim/simulation/simulate_system.hpp>

namespace {

using deltasim::MechanicalSystem;

class FourBar final : public MechanicalSystem {
 public:
  std::string name() const override { return "four_bar"; }
  int coordinates() const override { return 3; }
  int constraints() const override { return 2; }
  std::string coordinate_name(int k) const override { return "theta" + std::to_string(k + 1); }
  std::string coordinate_unit(int) const override { return "rad"; }
  std::string constraint_unit(int) const override { return "m"; }
  std::string multiplier_unit(int) const override { return "N"; }

  void mass_matrix(const Vector& q, Matrix& M) const override {
    M.setZero();
    M(0, 0) = m1 * a * a / 3 + m2 * a * a;
    M(0, 1) = M(1, 0) = k() * std::cos(q[0] - q[1]);
    M(1, 1) = m2 * b * b / 3;
    M(2, 2) = m3 * c * c / 3;
  }
  void mass_times_accel_dq(const Vector& q, const Vector& acc, Matrix& out) const override {
    const double s = k() * std::sin(q[0] - q[1]);  // dM01/dt1 = -s, dM01/dt2 = +s
    out.setZero();
    out(0, 0) = -s * acc[1];
    out(0, 1) = s * acc[1];
    out(1, 0) = -s * acc[0];
    out(1, 1) = s * acc[0];
  }
  // f: gravity and the coupler's velocity terms, from the Lagrangian.
  void forces(double, const Vector& q, const Vector& v, Vector& f) const override {
    const double s = k() * std::sin(q[0] - q[1]);
    f[0] = -s * v[1] * v[1] - g * (m1 * a / 2 + m2 * a) * std::cos(q[0]);
    f[1] = s * v[0] * v[0] - g * m2 * b / 2 * std::cos(q[1]);
    f[2] = -g * m3 * c / 2 * std::cos(q[2]);
  }
  void forces_dq(double, const Vector& q, const Vector& v, Matrix& out) const override {
    const double kc = k() * std::cos(q[0] - q[1]);
    out.setZero();
    out(0, 0) = -kc * v[1] * v[1] + g * (m1 * a / 2 + m2 * a) * std::sin(q[0]);
    out(0, 1) = kc * v[1] * v[1];
    out(1, 0) = kc * v[0] * v[0];
    out(1, 1) = -kc * v[0] * v[0] + g * m2 * b / 2 * std::sin(q[1]);
    out(2, 2) = g * m3 * c / 2 * std::sin(q[2]);
  }
  void forces_dv(double, const Vector& q, const Vector& v, Matrix& out) const override {
    const double s = k() * std::sin(q[0] - q[1]);
    out.setZero();
    out(0, 1) = -2 * s * v[1];
    out(1, 0) = 2 * s * v[0];
  }

  // The loop as a sum of links L_k e(t_k) with L = (a, b, -c): every term is one angle's.
  void constraint(const Vector& q, Vector& gq) const override {
    gq[0] = a * std::cos(q[0]) + b * std::cos(q[1]) - c * std::cos(q[2]) - d;
    gq[1] = a * std::sin(q[0]) + b * std::sin(q[1]) - c * std::sin(q[2]);
  }
  void constraint_jacobian(const Vector& q, Matrix& G) const override {
    for (int k = 0; k < 3; ++k) {
      G(0, k) = -link(k) * std::sin(q[k]);
      G(1, k) = link(k) * std::cos(q[k]);
    }
  }
  void constraint_bias(const Vector& q, const Vector& v, Vector& bias) const override {
    bias.setZero();  // (dG/dt) v = -sum L_k e(t_k) t_k'^2
    for (int k = 0; k < 3; ++k) {
      bias[0] -= link(k) * std::cos(q[k]) * v[k] * v[k];
      bias[1] -= link(k) * std::sin(q[k]) * v[k] * v[k];
    }
  }
  void constraint_jacobian_dq(const Vector& q, const Vector& w, Matrix& out) const override {
    for (int k = 0; k < 3; ++k) {
      out(0, k) = -link(k) * std::cos(q[k]) * w[k];
      out(1, k) = -link(k) * std::sin(q[k]) * w[k];
    }
  }
  void constraint_transpose_dq(const Vector& q, const Vector& lambda, Matrix& out) const override {
    out.setZero();
    for (int k = 0; k < 3; ++k) out(k, k) = -link(k) * (std::cos(q[k]) * lambda[0] + std::sin(q[k]) * lambda[1]);
  }
  void constraint_bias_dq(const Vector& q, const Vector& v, Matrix& out) const override {
    for (int k = 0; k < 3; ++k) {
      out(0, k) = link(k) * std::sin(q[k]) * v[k] * v[k];
      out(1, k) = -link(k) * std::cos(q[k]) * v[k] * v[k];
    }
  }

  double energy(const Vector& q, const Vector& v) const override {
    Matrix M(3, 3);
    mass_matrix(q, M);
    const double V = g * (m1 * a / 2 * std::sin(q[0]) + m2 * (a * std::sin(q[0]) + b / 2 * std::sin(q[1])) +
                          m3 * c / 2 * std::sin(q[2]));
    return 0.5 * v.dot(M * v) + V;
  }

  State initial_state() const override {
    // The crank at 1 rad; B where the coupler's and the rocker's circles meet (the upper one);
    // the crank turning at 5 rad/s and the others' rates from G v = 0.
    const double t1 = 1.0;
    const double ax = a * std::cos(t1), ay = a * std::sin(t1), dx = d - ax, dy = -ay;
    const double dist = std::hypot(dx, dy), along = (b * b - c * c + dist * dist) / (2 * dist);
    const double across = std::sqrt(b * b - along * along);
    const double bx = ax + (along * dx - across * dy) / dist, by = ay + (along * dy + across * dx) / dist;
    State s{Vector(3), Vector(3)};
    s.q << t1, std::atan2(by - ay, bx - ax), std::atan2(by, bx - d);
    Matrix G(2, 3);
    constraint_jacobian(s.q, G);
    const double w1 = 5.0;
    const Eigen::Matrix2d rest_columns = G.rightCols<2>();
    const Eigen::Vector2d rest = -rest_columns.partialPivLu().solve(G.col(0) * w1);
    s.v << w1, rest[0], rest[1];
    return s;
  }

 private:
  double link(int k) const { return k == 0 ? a : (k == 1 ? b : -c); }
  double k() const { return m2 * a * b / 2; }
  double a = 0.1, b = 0.3, c = 0.25, d = 0.3;  // [m]
  double m1 = 0.2, m2 = 0.5, m3 = 0.4;         // [kg]
  double g = 9.81;                             // [m/s^2]
};

}  // namespace

int main(int argc, char** argv) {
  const FourBar system;
  int failures = 0;
  // 1. The derivatives, at the start and at a generic state off the constraints.
  const MechanicalSystem::State start = system.initial_state();
  const Eigen::VectorXd q_off = Eigen::Vector3d(0.3, -0.7, 1.9), v_off = Eigen::Vector3d(2.0, -1.0, 3.0);
  for (const auto& [q, v] : {std::pair{start.q, start.v}, std::pair{q_off, v_off}})
    for (const deltasim::DerivativeError& e :
         deltasim::derivative_errors(system, 0.0, q, v, Eigen::Vector3d(10, -20, 5), Eigen::Vector2d(3, -4)))
      if (!(e.error < 1e-6)) {
        std::printf("derivative %s: relative error %.2e\n", e.what.c_str(), e.error);
        ++failures;
      }
  // 2. Each formulation: g stays closed, energy is conserved, and they agree (over 2 s the crank
  // turns some 10 rad, and each run's global error is about 1e-5 of that).
  deltasim::SolverConfig solver;
  solver.rtol = 1e-9;
  deltasim::SystemRun reference;
  for (const auto kind : {deltasim::FormulationKind::index1, deltasim::FormulationKind::baumgarte,
                          deltasim::FormulationKind::projection, deltasim::FormulationKind::ggl}) {
    solver.formulation = kind;
    const deltasim::SystemRun run = deltasim::simulate_system(system, solver, 2.0, 1e-2);
    const double spread =
        run.q.rows() > 0 && reference.q.rows() == run.q.rows() ? (run.q - reference.q).cwiseAbs().maxCoeff() : 0.0;
    std::printf(
        "%-10s %s at t = %g s: %ld steps, %ld residual and %ld Jacobian evaluations, max |g| %.2e m, "
        "max |E - E0| %.2e J, max |q - q_index1| %.2e rad\n",
        deltasim::to_string(kind), run.complete ? "complete" : "stopped", run.t_end, run.stats.steps,
        run.stats.residual_evals, run.stats.jacobian_evals, run.max_constraint, run.max_energy_error, spread);
    if (!run.complete || !(run.max_energy_error < 1e-5) || !(run.max_constraint < 1e-6) || !(spread < 1e-3)) ++failures;
    if (kind == deltasim::FormulationKind::index1) reference = run;
  }
  // 3. The run file, for `deltasim compare` and postprocess/plot_run.py.
  if (argc > 1) {
    deltasim::SystemCaseConfig config;
    config.name = config.system = "four_bar";
    config.source = "examples/four_bar/four_bar.cpp";
    config.solver = solver;
    config.solver.formulation = deltasim::FormulationKind::index1;
    config.simulation.duration = 2.0;
    config.output.interval = 1e-2;
    deltasim::write_system_run(argv[1], config, system, reference);
    std::printf("-> %s\n", argv[1]);
  }
  if (failures) std::printf("%d checks failed\n", failures);
  return failures ? 1 : 0;
}
