#include "deltasim/simulation/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include <fmt/format.h>

#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/drive_system.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/torque_input.hpp"
#include "deltasim/simulation/run_record.hpp"

namespace deltasim {
namespace {

class SingularityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Detects IDA crawling: the mean step of the last `window` steps fell below `fraction` of the
/// largest step the run has taken (a measure that does not depend on the run's duration).
class CollapseMonitor {
 public:
  CollapseMonitor(const SolverConfig& c, double t0) : window_(c.collapse_window), fraction_(c.collapse_fraction), times_{t0} {}
  void record(double t, double h, long steps) {
    largest_ = std::max(largest_, h);
    times_.push_back(t);
    if (static_cast<int>(times_.size()) > window_ + 1) times_.pop_front();
    if (static_cast<int>(times_.size()) < window_ + 1) return;
    const double mean = (times_.back() - times_.front()) / window_;
    if (mean < fraction_ * largest_)
      throw SolverError(fmt::format("step size collapsed at t = {:.9g} s: the last {} steps averaged {:.2e} s against "
                                    "{:.2e} s earlier ({} steps so far); loosen solver.rtol or keep the multipliers "
                                    "out of the error test",
                                    t, window_, mean, largest_, steps),
                        "STEP_SIZE_COLLAPSE", t);
  }

 private:
  int window_;
  double fraction_;
  double largest_ = 0;
  std::deque<double> times_;
};

/// The run itself; simulate() gives its set-up errors one type.
RunSummary integrate(const CaseConfig& config, SampleSink* sink, const ProgressFn& progress,
                     const std::atomic<bool>* stop);

}  // namespace

std::unique_ptr<const Actuator> make_actuator(const Model& model, const CaseConfig& config, const Vec6& q0) {
  if (config.drive.mode != DriveMode::none)
    return std::make_unique<DriveSystem>(model, config.drive, config.trajectory, q0);
  return std::make_unique<TorqueInput>(model, config.input, config.trajectory, q0);
}

RunSummary simulate(const CaseConfig& config, SampleSink* sink, const ProgressFn& progress,
                    const std::atomic<bool>* stop) {
  try {
    return integrate(config, sink, progress, stop);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw SimulationError(e.what());  // the set-up's own checks (initial values, pose): one error type
  }
}

namespace {

/// Scratch for the mode check at controller samples, sized once per run.
struct SampleSwitch {
  SampleSwitch(int roots, int size)
      : before(static_cast<std::size_t>(roots)), after(before.size()), crossed(before.size()), residual(size) {}
  std::vector<double> before, after;  // the switching functions with the old and the new held output
  std::vector<int> crossed;
  Eigen::VectorXd residual;
};

/// The limit modes after a controller sample at t: each switching function that the sample's
/// jump carried across zero (from `before`, with the old held output, to its value now) is a
/// crossing in that direction (y the state at t, x its actuator states or nullptr). Returns whether
/// a mode changed (then the integrator restarts).
bool switch_at_sample(const Formulation& formulation, const Actuator& actuator, ActuatorState& state, double t,
                      const double* y, const double* x, const MechanicalState& now, SampleSwitch& s,
                      std::vector<ActuatorEvent>& events) {
  formulation.roots(t, y, s.after.data());
  bool any = false;
  for (std::size_t k = 0; k < s.before.size(); ++k) {
    s.crossed[k] = 0;
    if (s.before[k] <= 0 && s.after[k] > 0) s.crossed[k] = 1;
    if (s.before[k] >= 0 && s.after[k] < 0) s.crossed[k] = -1;
    any = any || s.crossed[k] != 0;
  }
  if (!any) return false;
  return actuator.switch_modes(state, t, now.q, now.v, x, s.crossed.data(), events);
}

/// The actuator states' y' from their own equations at (t, y): their rows are x' - f(t, q, v, x),
/// so the residual with those rates zero is -f.
void actuator_rates(const Formulation& formulation, double t, const Eigen::VectorXd& y, Eigen::VectorXd& yp,
                    Eigen::VectorXd& residual) {
  const int offset = formulation.actuator_offset(), count = formulation.size() - offset;
  if (count <= 0) return;
  yp.segment(offset, count).setZero();
  formulation.residual(t, y.data(), yp.data(), residual.data());
  yp.segment(offset, count) = -residual.segment(offset, count);
}

RunSummary integrate(const CaseConfig& config, SampleSink* sink, const ProgressFn& progress,
                     const std::atomic<bool>* stop) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model = build_model(config);
  const MechanicalPose pose = resolve_initial_pose(model, config.initial);
  // The actuator is the model's; what changes during the run (limit modes, held controller
  // outputs) is this run's state, which the formulation and the output see through `input`.
  const std::unique_ptr<const Actuator> actuator = make_actuator(model, config, pose.q);
  ActuatorState actuator_state = actuator->initial_state();
  actuator->sample(actuator_state, 0.0, pose.q, pose.v, nullptr);  // the first controller update, before the initial values
  const ActuatorView input(*actuator, actuator_state);
  const SolverConfig solver = resolved_solver(config);
  const std::unique_ptr<Formulation> formulation_ptr = make_formulation(model, input, solver);
  const Formulation& formulation = *formulation_ptr;
  const double t0 = 0.0, t_end = config.simulation.duration;
  const InitialValues iv = formulation.initial_values(pose, t0);

  const std::unique_ptr<Integrator> integrator = make_integrator(formulation, solver, t0, iv.y, iv.yp, t_end);
  Integrator& ida = *integrator;
  RunSummary summary;
  Eigen::VectorXd y = iv.y, yp = iv.yp;
  SummaryAccumulator record(record_context(config));
  auto actuator_states = [&](const double* state) {
    return input.state_count() > 0 ? state + formulation.actuator_offset() : nullptr;
  };

  // Most formulations read y alone for a sample: interpolating y' as well would double its cost.
  const bool needs_rate = formulation.mechanical_state_needs_rate();
  auto emit = [&](double t, int order, double h) {
    const MechanicalState s = formulation.mechanical_state(t, y.data(), needs_rate ? yp.data() : nullptr);
    Sample out;
    out.t = t;
    out.q = s.q;
    out.v = s.v;
    out.lambda = s.lambda;
    out.tau = s.tau;
    const ConstraintResidual residual = constraint_and_velocity(model, s.q, s.v);
    out.constraint = residual.g;
    out.constraint_velocity = residual.gv;
    out.energy = kinetic_energy(model, s.q, s.v) + potential_energy(model, s.q) - (t > t0 ? ida.work(t) : 0.0);
    out.order = order;
    out.step = h;
    out.drive = input.electrical_state(t, s.q, s.v, actuator_states(y.data()), out.current, out.voltage);
    out.thermal = input.winding_temperatures(actuator_states(y.data()), out.winding_temperature);
    if (out.drive)
      for (int i = 0; i < kNumChains; ++i) {
        out.shaft_torque[i] = config.drive.motors[i].torque_constant * out.current[i];
        out.shaft_speed[i] = config.drive.gearboxes[i].ratio * s.v[kArms + i];
      }
    const Vec3 phi_ref(input.reference(0, t), input.reference(1, t), input.reference(2, t));
    if (phi_ref.allFinite()) {
      if (const auto pose_ref = pose_from_angles(model, phi_ref)) {
        out.tracking = true;
        out.reference = *pose_ref;
      }
    }
    record.add(out);
    if (sink) sink->write(out);
  };

  // Output grid t_k = k * interval; the last sample sits exactly on t_end.
  const long n_intervals = std::max(1L, std::lround(t_end / config.output.interval));
  auto sample_time = [&](long k) { return k == n_intervals ? t_end : t0 + static_cast<double>(k) * config.output.interval; };
  emit(t0, 0, 0.0);
  long next = 1;

  // Stop at the inputs' kinks (trajectory breakpoints) instead of stepping across them, and at
  // every controller sample of sampled control, where the held torque changes.
  std::vector<double> stops;
  for (double b : input.breakpoints())
    if (b > t0 && b < t_end) stops.push_back(b);
  const double period = input.sample_period();
  if (period > 0) {
    for (long k = 1; t0 + static_cast<double>(k) * period < t_end; ++k) stops.push_back(t0 + static_cast<double>(k) * period);
    std::sort(stops.begin(), stops.end());
  }
  // A breakpoint on a controller sample is one stop (IDA rejects a stop time it already reached).
  stops.erase(std::unique(stops.begin(), stops.end(),
                          [&](double a, double b) { return b - a <= 1e-12 * std::max(1.0, std::abs(t_end)); }),
              stops.end());
  stops.push_back(t_end);
  std::size_t next_stop = 0;
  ida.set_stop_time(stops[0]);

  const int roots = formulation.root_count();
  SampleSwitch sample_switch(roots, formulation.size());
  CollapseMonitor collapse(config.solver, t0);
  double t_stopped = NAN;  // where a singularity stopped the run
  try {
    double t = t0;
    long steps = 0;
    auto violation_at = [&](double time) {
      ida.interpolate_state(time, y);
      return singularity_violation(model, config.safety, formulation.mechanical_state(time, y.data(), nullptr).q);
    };
    while (t < t_end) {
      const double t_prev = t;
      t = ida.step();
      ++steps;
      const int order = ida.last_order();
      const double h = ida.last_step();
      // Samples are valid up to t, or up to where the pose first crossed a safety margin in this
      // step (located by bisection on IDA's interpolant).
      double t_valid = t;
      auto violation =
          singularity_violation(model, config.safety, formulation.mechanical_state(t, ida.current_state(), nullptr).q);
      if (violation) {
        double lo = t_prev, hi = t;
        for (int k = 0; k < 60 && hi - lo > 1e-14 * std::max(1.0, std::abs(hi)); ++k) {
          const double mid = 0.5 * (lo + hi);
          if (auto v = violation_at(mid)) {
            hi = mid;
            violation = v;
          } else {
            lo = mid;
          }
        }
        t_valid = hi;
      }
      for (; next <= n_intervals && sample_time(next) <= t_valid; ++next) {
        if (needs_rate)
          ida.interpolate(sample_time(next), y, yp);
        else
          ida.interpolate_state(sample_time(next), y);
        emit(sample_time(next), order, h);
      }
      if (violation) {
        t_stopped = t_valid;
        throw SingularityError(fmt::format("stopped at t = {:.9g} s: {}", t_valid, *violation));
      }
      collapse.record(t, h, steps);
      bool restarted = false;  // then (y, y') are the state the integrator restarted from, at t
      if (ida.at_root()) {
        // A limit engaged or released: switch the drive's equations and restart IDA from the
        // state at the switching time (y and y' are continuous there; only the laws change).
        ida.interpolate(t, y, yp);
        const MechanicalState now = formulation.mechanical_state(t, y.data(), nullptr);
        if (actuator->switch_modes(actuator_state, t, now.q, now.v, actuator_states(y.data()),
                                   ida.root_directions().data(), summary.events)) {
          ida.reinit(y, yp);
          ++summary.restarts;
          restarted = true;
        }
      }
      if (t >= stops[next_stop] && next_stop + 1 < stops.size()) {
        if (period > 0) {
          // Zero-order hold: the controller sees the state at the sample and its output holds
          // until the next; IDA continues with its history, ARKODE restarts (a one-step method
          // must not reuse the old input's last stage).
          const MechanicalState now = formulation.mechanical_state(t, ida.current_state(), nullptr);
          if (roots > 0) formulation.roots(t, ida.current_state(), sample_switch.before.data());
          actuator->sample(actuator_state, t, now.q, now.v, actuator_states(ida.current_state()));
          ida.set_stop_time(stops[++next_stop]);
          // The held output jumps, and a limit's switching function with it: a crossing that a
          // restarted ARKODE starts past and IDA would see a step late, so the modes switch here.
          if (roots > 0 && switch_at_sample(formulation, *actuator, actuator_state, t, ida.current_state(),
                                            actuator_states(ida.current_state()), now, sample_switch, summary.events)) {
            if (!restarted) ida.interpolate(t, y, yp);
            // The voltage jumped with the mode: the states' rates from their new equations.
            actuator_rates(formulation, t, y, yp, sample_switch.residual);
            ida.reinit(y, yp);
            ++summary.restarts;
            restarted = true;
          } else {
            ida.inputs_changed();
          }
        } else {
          ida.set_stop_time(stops[++next_stop]);
        }
      }
      if (formulation.may_project() && t < t_end) {
        if (!restarted) ida.interpolate(t, y, yp);  // (IDA has no y' to interpolate right after a restart)
        if (formulation.project(t, y, yp)) {
          ida.reinit(y, yp);
          ++summary.projections;
        }
      }
      // IDA's own step limit counts per IDASolve call, which is one step here.
      if (steps >= config.solver.max_steps && t < t_end)
        throw SolverError(fmt::format("reached solver.max_steps = {} at t = {:.9g} s", config.solver.max_steps, t),
                          "MAX_STEPS", t);
      if (progress && steps % 64 == 0) progress(t, steps, h);
      if (stop && stop->load() && t < t_end) {
        summary.failure = fmt::format("interrupted at t = {:.9g} s (signal); samples up to here were kept", t);
        break;
      }
    }
    summary.complete = summary.failure.empty();
  } catch (const SolverError& e) {
    summary.failure = e.what();
  } catch (const SingularityError& e) {
    summary.failure = e.what();
  }
  summary.t_end = std::isnan(t_stopped) ? ida.time() : t_stopped;
  summary.stats = ida.stats();
  record.finish(summary);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace

}  // namespace deltasim
