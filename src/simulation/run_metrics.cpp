#include "deltasim/simulation/run_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace deltasim {

void MetricsSink::write(const Sample& s) {
  ++n_;
  m_.max_abs_tau = m_.max_abs_tau.cwiseMax(s.tau.cwiseAbs());
  tau2_ += s.tau.cwiseAbs2();
  if (s.drive) {
    m_.drive = true;
    m_.max_abs_current = m_.max_abs_current.cwiseMax(s.current.cwiseAbs());
    m_.max_abs_voltage = m_.max_abs_voltage.cwiseMax(s.voltage.cwiseAbs());
    i2_ += s.current.cwiseAbs2();
  }
  if (s.tracking) {
    m_.tracking = true;
    if (s.t >= kTrackingSettlingTime) {
      const double e = (s.q.tail<3>() - s.reference.tail<3>()).lpNorm<Eigen::Infinity>();
      m_.max_tracking_error = std::max(m_.max_tracking_error, e);
      e2_ += e * e;
      ++tracked_;
    }
  }
}

RunMetrics MetricsSink::finish(const RunSummary& r) const {
  RunMetrics m = m_;
  m.status = r.complete ? 0 : 1;
  m.message = r.failure;
  m.t_end = r.t_end;
  m.steps = r.stats.steps;
  m.wall_s = r.wall_seconds;
  m.max_constraint = r.max_constraint;
  m.max_energy_error = r.max_energy_error;
  m.electrical_energy = r.electrical_energy;
  m.limit_events = static_cast<long>(r.events.size());
  const double n = static_cast<double>(std::max(1L, n_));
  m.rms_tau = (tau2_ / n).cwiseSqrt();
  m.rms_current = (i2_ / n).cwiseSqrt();
  m.rms_tracking_error = tracked_ > 0 ? std::sqrt(e2_ / static_cast<double>(tracked_)) : 0.0;
  return m;
}

}  // namespace deltasim
