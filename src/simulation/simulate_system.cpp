#include "deltasim/simulation/simulate_system.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/formulation/system_formulation.hpp"

namespace deltasim {

namespace {

/// The output grid: 0, interval, 2 interval, ... and `duration` exactly as the last point.
std::vector<double> output_grid(double duration, double interval) {
  std::vector<double> grid;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * interval;
    if (!(t < duration * (1 - 1e-12))) break;  // a point within round-off of the end is the end
    grid.push_back(t);
  }
  grid.push_back(duration);
  return grid;
}

/// Samples as they come, one row of each quantity at a time.
struct Rows {
  std::vector<double> q, v, a, lambda, g, gv, energy;
  void append(std::vector<double>& to, const Eigen::VectorXd& x) { to.insert(to.end(), x.data(), x.data() + x.size()); }
  static Eigen::MatrixXd matrix(const std::vector<double>& data, Eigen::Index rows, Eigen::Index cols) {
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data.data(), rows,
                                                                                                    cols);
  }
};

}  // namespace

SystemRun simulate_system(const MechanicalSystem& system, const SolverConfig& solver, double duration, double interval,
                          const std::atomic<bool>* stop, SolverWorkspace* workspace) {
  const auto start = std::chrono::steady_clock::now();
  SolverConfig config = solver;
  if (config.integrator == IntegratorKind::arkode)
    throw std::invalid_argument(
        fmt::format("system {}: ARKODE integrates the Delta's task-space ODE only; use "
                    "solver.integrator = \"ida\"",
                    system.name()));
  config.integrator = IntegratorKind::ida;
  const SystemFormulation f(system, config);
  const int n = system.coordinates(), m = system.constraints();
  const MechanicalSystem::State initial = system.initial_state();
  Eigen::VectorXd y, yp;
  f.initial_values(0.0, initial.q, initial.v, y, yp);
  const std::unique_ptr<Integrator> integrator = make_integrator(f, config, 0.0, y, yp, duration, workspace);

  SystemRun run;
  Rows rows;
  Eigen::VectorXd q(n), v(n), g(m);
  Eigen::MatrixXd G(m, n);
  const double energy0 = system.energy(initial.q, initial.v);
  const bool conservative = std::isfinite(energy0);
  auto record = [&](double t, const Eigen::VectorXd& ys, const Eigen::VectorXd& yps) {
    q = ys.segment(f.q_offset(), n);
    v = ys.segment(f.v_offset(), n);
    system.constraint(q, g);
    system.constraint_jacobian(q, G);
    const Eigen::VectorXd gv = G * v;
    run.time.push_back(t);
    rows.append(rows.q, q);
    rows.append(rows.v, v);
    rows.append(rows.a, yps.segment(f.v_offset(), n));
    rows.append(rows.lambda, ys.segment(f.lambda_offset(), m));
    rows.append(rows.g, g);
    rows.append(rows.gv, gv);
    run.max_constraint = std::max(run.max_constraint, g.lpNorm<Eigen::Infinity>());
    run.max_constraint_velocity = std::max(run.max_constraint_velocity, gv.lpNorm<Eigen::Infinity>());
    if (conservative) {
      const double e = system.energy(q, v);
      rows.energy.push_back(e);
      run.max_energy_error = std::max(run.max_energy_error, std::abs(e - energy0));
    }
  };

  const std::vector<double> grid = output_grid(duration, interval);
  record(0.0, y, yp);
  std::size_t next = 1;
  Eigen::VectorXd ys(f.size()), yps(f.size());
  try {
    while (next < grid.size()) {
      if (stop && stop->load()) {
        run.failure = fmt::format("interrupted at t = {:.9g} s", integrator->time());
        break;
      }
      if (integrator->stats().steps >= config.max_steps)
        throw SolverError(
            fmt::format("solver.max_steps = {} reached at t = {:.9g} s", config.max_steps, integrator->time()),
            "MAX_STEPS", integrator->time());
      const double t = integrator->step();
      for (; next < grid.size() && grid[next] <= t; ++next) {
        integrator->interpolate(grid[next], ys, yps);
        record(grid[next], ys, yps);
      }
      if (f.may_project() && next < grid.size()) {
        integrator->interpolate(t, ys, yps);
        if (f.project(t, ys, yps)) {
          integrator->reinit(ys, yps);
          ++run.projections;
        }
      }
    }
    run.complete = next == grid.size();
  } catch (const SolverError& e) {
    run.failure = e.what();
  } catch (const std::runtime_error& e) {  // a projection's saddle point singular
    run.failure = e.what();
  }
  run.t_end = run.complete ? run.time.back() : integrator->time();  // a failed run: the time it reached
  run.stats = integrator->stats();
  const auto samples = static_cast<Eigen::Index>(run.time.size());
  run.q = Rows::matrix(rows.q, samples, n);
  run.v = Rows::matrix(rows.v, samples, n);
  run.a = Rows::matrix(rows.a, samples, n);
  run.lambda = Rows::matrix(rows.lambda, samples, m);
  run.constraint = Rows::matrix(rows.g, samples, m);
  run.constraint_velocity = Rows::matrix(rows.gv, samples, m);
  if (conservative) run.energy = Eigen::Map<const Eigen::VectorXd>(rows.energy.data(), samples);
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

}  // namespace deltasim
