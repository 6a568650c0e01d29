#pragma once
// A forward run of any MechanicalSystem: its formulation (system_formulation.hpp) integrated by
// IDA from the system's consistent initial state to exactly `duration`, sampled on the output
// grid (the last sample at `duration`), with the drift of g and G v and the energy error where
// the system conserves one. A solver failure ends the run with what was computed and the reason.
#include <atomic>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/integrator/integrator.hpp"
#include "deltasim/model/mechanical_system.hpp"

namespace deltasim {

struct SystemRun {
  bool complete = false;
  std::string failure;  ///< why it stopped early (empty when complete)
  double t_end = 0;     ///< time reached [s]
  // One row per sample.
  std::vector<double> time;
  Eigen::MatrixXd q, v, a, lambda;                  ///< coordinates, rates, accelerations, multipliers
  Eigen::MatrixXd constraint, constraint_velocity;  ///< g(q) and G(q) v
  Eigen::VectorXd energy;                           ///< the system's energy (empty where it has none)
  SolverStats stats;
  long projections = 0;
  double max_constraint = 0, max_constraint_velocity = 0;  ///< max |g|, max |G v|
  double max_energy_error = 0;                             ///< max |E(t) - E(0)| (0 where the system has no energy)
  double wall_seconds = 0;
};

/// Throws std::invalid_argument for a formulation the system cannot take (minimal) or an
/// integrator other than IDA, std::runtime_error for inconsistent initial values.
/// A workspace carries IDA's memory from run to run, as simulate()'s does.
SystemRun simulate_system(const MechanicalSystem& system, const SolverConfig& solver, double duration, double interval,
                          const std::atomic<bool>* stop = nullptr, SolverWorkspace* workspace = nullptr);

}  // namespace deltasim
