#include "deltasim/simulation/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/drive_system.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/safety.hpp"
#include "deltasim/model/torque_input.hpp"
#include "deltasim/model/trajectory.hpp"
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
  CollapseMonitor(const SolverConfig& c, double t0)
      : window_(c.collapse_window), fraction_(c.collapse_fraction), times_{t0} {}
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
                     const std::atomic<bool>* stop, SolverWorkspace* workspace);

}  // namespace

std::unique_ptr<const Actuator> make_actuator(const Model& model, const CaseConfig& config, const Vec6& q0) {
  if (config.drive.mode != DriveMode::none)
    return std::make_unique<DriveSystem>(model, config.drive, config.trajectory, q0);
  return std::make_unique<TorqueInput>(model, config.input, config.trajectory, q0);
}

RunSummary simulate(const CaseConfig& config, SampleSink* sink, const ProgressFn& progress,
                    const std::atomic<bool>* stop, SolverWorkspace* workspace) {
  try {
    return integrate(config, sink, progress, stop, workspace);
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

/// A time the integrator stops at rather than steps across, and whether a sampled controller
/// takes a sample there.
struct Stop {
  double t;
  bool sample;
};

/// The inputs' kinks (trajectory breakpoints), the payload's changes and every controller sample
/// of sampled control, where the held output changes, in time order; the last is t_end.
std::vector<Stop> stop_times(const ActuatorView& input, const std::vector<PayloadSchedule::Change>& payload, double t0,
                             double t_end) {
  std::vector<Stop> stops;
  for (double b : input.breakpoints())
    if (b > t0 && b < t_end) stops.push_back({b, false});
  for (const PayloadSchedule::Change& c : payload) stops.push_back({c.t, false});  // (inside (t0, t_end) already)
  const double period = input.sample_period();
  if (period > 0)
    for (long k = 1; t0 + static_cast<double>(k) * period < t_end; ++k)
      stops.push_back({t0 + static_cast<double>(k) * period, true});
  std::sort(stops.begin(), stops.end(), [](const Stop& a, const Stop& b) { return a.t < b.t; });
  // A breakpoint on a controller sample is one stop, a sample (IDA rejects a stop time it already reached).
  std::vector<Stop> merged;
  for (const Stop& s : stops) {
    if (!merged.empty() && s.t - merged.back().t <= 1e-12 * std::max(1.0, std::abs(t_end)))
      merged.back().sample = merged.back().sample || s.sample;
    else
      merged.push_back(s);
  }
  merged.push_back({t_end, false});
  return merged;
}

/// One run: the case's model, actuator, formulation and integrator, the state the samples are
/// interpolated into, and the summary being gathered. Its steps, in the order run() takes them:
/// step, find where the samples stay valid (a singularity crossed within the step), write the
/// samples, switch limit modes at a root, update a sampled controller at its stop, project.
class Run {
 public:
  Run(const CaseConfig& config, SampleSink* sink, SolverWorkspace* workspace)
      : config_(config),
        sink_(sink),
        model_(build_model(config)),
        payload_changes_(payload_schedule(config.trajectory).changes(0.0, config.simulation.duration)),
        pose_(resolve_initial_pose(model_, config.initial)),
        actuator_(make_actuator(model_, config, pose_.q)),
        actuator_state_(actuator_->initial_state()),
        input_((actuator_->sample(actuator_state_, 0.0, pose_.q, pose_.v, nullptr), *actuator_), actuator_state_),
        solver_(resolved_solver(config)),
        formulation_(make_formulation(model_, input_, solver_)),
        t_end_(config.simulation.duration),
        record_(record_context(config)) {
    // (The first controller update comes before the initial values: the comma above.)
    const InitialValues iv = formulation_->initial_values(pose_, t0_);
    integrator_ = make_integrator(*formulation_, solver_, t0_, iv.y, iv.yp, t_end_, workspace);
    y_ = iv.y;
    yp_ = iv.yp;
    needs_rate_ = formulation_->mechanical_state_needs_rate();
  }

  RunSummary run(const ProgressFn& progress, const std::atomic<bool>* stop,
                 std::chrono::steady_clock::time_point start);

 private:
  const double* actuator_states(const double* state) const {
    return input_.state_count() > 0 ? state + formulation_->actuator_offset() : nullptr;
  }
  /// The sample at t from the state in y_ (and y'_ where the formulation needs it).
  void emit(double t, int order, double h);
  /// Where the samples of the step (t_prev, t] stay valid: t, or where the pose first crossed a
  /// safety margin (bisection on the interpolant); *violation says which.
  double valid_until(double t_prev, double t, std::optional<std::string>& violation);
  /// A limit engaged or released at a root: the drive's equations switch and the integrator
  /// restarts from the state there (y and y' are continuous; only the laws change).
  bool switch_at_root(double t);
  /// At a controller sample: the zero-order hold's update, and the modes its jump switches.
  bool sample_controller(double t, bool restarted);
  /// At a pick or a place (trajectory.carry_payload): the model with or without the payload from
  /// t on, and the integrator restarted from the state there with the new model's multipliers
  /// and accelerations (q, v and the drives' states are continuous: the payload joins or leaves
  /// at the platform's velocity).
  bool change_payload(double t, bool restarted);
  void project(double t, bool restarted);

  const CaseConfig& config_;
  SampleSink* sink_;
  // The one thing a run changes in its model: the payload, at a pick or a place. Everything
  // that reads the model (formulation, actuator, samples) reads this member.
  Model model_;
  const std::vector<PayloadSchedule::Change> payload_changes_;
  std::size_t next_payload_change_ = 0;
  double payload_energy_ = 0;  ///< T + V the payload brought in at picks and took out at places [J]
  const MechanicalPose pose_;
  // The actuator is the model's; what changes during the run (limit modes, held controller
  // outputs) is this run's state, which the formulation and the output see through input_.
  const std::unique_ptr<const Actuator> actuator_;
  ActuatorState actuator_state_;
  const ActuatorView input_;
  const SolverConfig solver_;
  const std::unique_ptr<Formulation> formulation_;
  const double t0_ = 0.0, t_end_;
  std::unique_ptr<Integrator> integrator_;
  Eigen::VectorXd y_, yp_;
  bool needs_rate_ = false;  ///< most formulations read y alone for a sample: y' would double its cost
  RunSummary summary_;
  SummaryAccumulator record_;
  std::vector<Stop> stops_;
  std::size_t next_stop_ = 0;
  std::unique_ptr<SampleSwitch> sample_switch_;
};

void Run::emit(double t, int order, double h) {
  const Formulation& formulation = *formulation_;
  const MechanicalState s = formulation.mechanical_state(t, y_.data(), needs_rate_ ? yp_.data() : nullptr);
  Sample out;
  out.t = t;
  out.q = s.q;
  out.v = s.v;
  out.lambda = s.lambda;
  out.tau = s.tau;
  const ConstraintResidual residual = constraint_and_velocity(model_, s.q, s.v);
  out.constraint = residual.g;
  out.constraint_velocity = residual.gv;
  out.energy = kinetic_energy(model_, s.q, s.v) + potential_energy(model_, s.q) -
               (t > t0_ ? integrator_->work(t) : 0.0) - payload_energy_;
  out.order = order;
  out.step = h;
  out.drive = input_.electrical_state(t, s.q, s.v, actuator_states(y_.data()), out.current, out.voltage);
  out.thermal = input_.winding_temperatures(actuator_states(y_.data()), out.winding_temperature);
  if (out.drive)
    for (int i = 0; i < kNumChains; ++i) {
      out.shaft_torque[i] = config_.drive.motors[i].torque_constant * out.current[i];
      out.shaft_speed[i] = config_.drive.gearboxes[i].ratio * s.v[kArms + i];
    }
  const Vec3 phi_ref(input_.reference(0, t), input_.reference(1, t), input_.reference(2, t));
  if (phi_ref.allFinite()) {
    if (const auto pose_ref = pose_from_angles(model_, phi_ref)) {
      out.tracking = true;
      out.reference = *pose_ref;
    }
  }
  record_.add(out);
  if (sink_) sink_->write(out);
}

double Run::valid_until(double t_prev, double t, std::optional<std::string>& violation) {
  Integrator& ida = *integrator_;
  auto violation_at = [&](double time) {
    ida.interpolate_state(time, y_);
    return singularity_violation(model_, config_.safety, formulation_->mechanical_state(time, y_.data(), nullptr).q);
  };
  violation =
      singularity_violation(model_, config_.safety, formulation_->mechanical_state(t, ida.current_state(), nullptr).q);
  if (!violation) return t;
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
  return hi;
}

bool Run::switch_at_root(double t) {
  Integrator& ida = *integrator_;
  if (!ida.at_root()) return false;
  ida.interpolate(t, y_, yp_);
  const MechanicalState now = formulation_->mechanical_state(t, y_.data(), nullptr);
  if (!actuator_->switch_modes(actuator_state_, t, now.q, now.v, actuator_states(y_.data()),
                               ida.root_directions().data(), summary_.events))
    return false;
  ida.reinit(y_, yp_);
  ++summary_.restarts;
  return true;
}

bool Run::sample_controller(double t, bool restarted) {
  Integrator& ida = *integrator_;
  const Formulation& formulation = *formulation_;
  // Zero-order hold: the controller sees the state at the sample and its output holds until the
  // next; IDA continues with its history, ARKODE restarts (a one-step method must not reuse the
  // old input's last stage).
  const MechanicalState now = formulation.mechanical_state(t, ida.current_state(), nullptr);
  SampleSwitch& sw = *sample_switch_;
  const bool roots = formulation.root_count() > 0;
  if (roots) formulation.roots(t, ida.current_state(), sw.before.data());
  actuator_->sample(actuator_state_, t, now.q, now.v, actuator_states(ida.current_state()));
  ida.set_stop_time(stops_[++next_stop_].t);
  // The held output jumps, and a limit's switching function with it: a crossing that a restarted
  // ARKODE starts past and IDA would see a step late, so the modes switch here.
  if (roots && switch_at_sample(formulation, *actuator_, actuator_state_, t, ida.current_state(),
                                actuator_states(ida.current_state()), now, sw, summary_.events)) {
    if (!restarted) ida.interpolate(t, y_, yp_);
    // The voltage jumped with the mode: the states' rates from their new equations.
    actuator_rates(formulation, t, y_, yp_, sw.residual);
    ida.reinit(y_, yp_);
    ++summary_.restarts;
    return true;
  }
  ida.inputs_changed();
  return false;
}

bool Run::change_payload(double t, bool restarted) {
  if (next_payload_change_ >= payload_changes_.size() ||
      payload_changes_[next_payload_change_].t > t + 1e-12 * std::max(1.0, std::abs(t)))
    return false;
  const PayloadSchedule::Change change = payload_changes_[next_payload_change_++];
  Integrator& ida = *integrator_;
  const Formulation& formulation = *formulation_;
  if (!restarted) ida.interpolate(t, y_, yp_);
  SampleSwitch& sw = *sample_switch_;
  const bool roots = formulation.root_count() > 0;
  if (roots) formulation.roots(t, y_.data(), sw.before.data());  // the limits' functions with the old model
  const MechanicalState now = formulation.mechanical_state(t, y_.data(), nullptr);
  const double before = kinetic_energy(model_, now.q, now.v) + potential_energy(model_, now.q);
  model_ = build_model(config_, change.picked);
  actuator_state_.reference.time = NAN;  // the cached feed-forward is the old model's dynamics
  // The feed-forward jumps with the model, and a limit's switching function with it: a crossing
  // the restart would start past, so the modes switch here (as at a controller sample).
  if (roots)
    switch_at_sample(formulation, *actuator_, actuator_state_, t, y_.data(), actuator_states(y_.data()), now, sw,
                     summary_.events);
  formulation.restart_values(t, y_, yp_);
  const double energy = kinetic_energy(model_, now.q, now.v) + potential_energy(model_, now.q) - before;
  payload_energy_ += energy;
  summary_.payload_changes.push_back({t, change.picked, model_.mp, energy});
  ida.reinit(y_, yp_);
  ++summary_.restarts;
  return true;
}

void Run::project(double t, bool restarted) {
  Integrator& ida = *integrator_;
  if (!formulation_->may_project() || t >= t_end_) return;
  if (!restarted) ida.interpolate(t, y_, yp_);  // (IDA has no y' to interpolate right after a restart)
  if (formulation_->project(t, y_, yp_)) {
    ida.reinit(y_, yp_);
    ++summary_.projections;
  }
}

RunSummary Run::run(const ProgressFn& progress, const std::atomic<bool>* stop,
                    std::chrono::steady_clock::time_point start) {
  Integrator& ida = *integrator_;
  // Output grid t_k = k * interval; the last sample sits exactly on t_end.
  const long n_intervals = std::max(1L, std::lround(t_end_ / config_.output.interval));
  auto sample_time = [&](long k) {
    return k == n_intervals ? t_end_ : t0_ + static_cast<double>(k) * config_.output.interval;
  };
  emit(t0_, 0, 0.0);
  long next = 1;
  stops_ = stop_times(input_, payload_changes_, t0_, t_end_);
  ida.set_stop_time(stops_[0].t);
  sample_switch_ = std::make_unique<SampleSwitch>(formulation_->root_count(), formulation_->size());
  CollapseMonitor collapse(config_.solver, t0_);
  double t_stopped = NAN;  // where a singularity stopped the run
  try {
    double t = t0_;
    long steps = 0;
    while (t < t_end_) {
      const double t_prev = t;
      t = ida.step();
      ++steps;
      const int order = ida.last_order();
      const double h = ida.last_step();
      std::optional<std::string> violation;
      const double t_valid = valid_until(t_prev, t, violation);
      for (; next <= n_intervals && sample_time(next) <= t_valid; ++next) {
        if (needs_rate_)
          ida.interpolate(sample_time(next), y_, yp_);
        else
          ida.interpolate_state(sample_time(next), y_);
        emit(sample_time(next), order, h);
      }
      if (violation) {
        t_stopped = t_valid;
        throw SingularityError(fmt::format("stopped at t = {:.9g} s: {}", t_valid, *violation));
      }
      collapse.record(t, h, steps);
      bool restarted = switch_at_root(t);  // then (y, y') are the state the integrator restarted from, at t
      if (t >= stops_[next_stop_].t && next_stop_ + 1 < stops_.size()) {
        if (stops_[next_stop_].sample)
          restarted = sample_controller(t, restarted) || restarted;
        else
          ida.set_stop_time(stops_[++next_stop_].t);
      }
      restarted = change_payload(t, restarted) || restarted;  // after the sample: the restart sees its held output
      project(t, restarted);
      // IDA's own step limit counts per IDASolve call, which is one step here.
      if (steps >= config_.solver.max_steps && t < t_end_)
        throw SolverError(fmt::format("reached solver.max_steps = {} at t = {:.9g} s", config_.solver.max_steps, t),
                          "MAX_STEPS", t);
      if (progress && steps % 64 == 0) progress(t, steps, h);
      if (stop && stop->load() && t < t_end_) {
        summary_.failure = fmt::format("interrupted at t = {:.9g} s (signal); samples up to here were kept", t);
        break;
      }
    }
    summary_.complete = summary_.failure.empty();
  } catch (const SolverError& e) {
    summary_.failure = e.what();
  } catch (const SingularityError& e) {
    summary_.failure = e.what();
  }
  summary_.t_end = std::isnan(t_stopped) ? ida.time() : t_stopped;
  summary_.stats = ida.stats();
  record_.finish(summary_);
  summary_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary_;
}

RunSummary integrate(const CaseConfig& config, SampleSink* sink, const ProgressFn& progress,
                     const std::atomic<bool>* stop, SolverWorkspace* workspace) {
  const auto wall_start = std::chrono::steady_clock::now();
  Run run(config, sink, workspace);
  return run.run(progress, stop, wall_start);
}

}  // namespace

}  // namespace deltasim
