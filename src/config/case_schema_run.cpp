// The schema of the run's sections: [safety] (singularity margins), [simulation] (duration) and
// [output] (sample interval, checked against the duration; the time series' compression), and
// [requirements] (what the verdict asks of a run).
#include <tuple>

#include <fmt/format.h>

#include "case_schema.hpp"

namespace deltasim::case_reader {

void read_safety(Section s, SafetyConfig& safety) {
  safety.serial_margin = s.number("serial_margin", safety.serial_margin);
  safety.parallel_margin = s.number("parallel_margin", safety.parallel_margin);
  if (!(safety.serial_margin >= 0 && safety.serial_margin < 1)) s.fail("serial_margin", "must be in [0, 1)");
  if (!(safety.parallel_margin >= 0 && safety.parallel_margin < 1)) s.fail("parallel_margin", "must be in [0, 1)");
  s.finish();
}

void read_requirements(Section s, RequirementsConfig& r) {
  for (auto [key, field, hi, unit] : {std::tuple{"tracking_error", &r.tracking_error, 10.0, "rad"},
                                      std::tuple{"platform_error", &r.platform_error, 10.0, "m"}}) {
    if (!s.has(key)) continue;
    const double x = s.number(key, 0.0);
    if (!(x > 0)) s.fail(key, fmt::format("must be positive, got {}", x));
    s.check_range(key, x, 0, hi, unit);
    *field = x;
  }
  r.settling_time = s.number("settling_time", r.settling_time);
  if (!(r.settling_time >= 0)) s.fail("settling_time", fmt::format("must be non-negative, got {}", r.settling_time));
  s.check_range("settling_time", r.settling_time, 0, 1e4, "s");
  r.margin = s.number("margin", r.margin);
  if (!(r.margin >= 0.1 && r.margin <= 100)) s.fail("margin", fmt::format("must be in [0.1, 100], got {}", r.margin));
  s.finish();
}

void read_simulation(Section s, SimulationConfig& simulation) {
  simulation.duration = s.number("duration", simulation.duration);
  if (!(simulation.duration > 0)) s.fail("duration", fmt::format("must be positive, got {}", simulation.duration));
  s.finish();
}

void read_output(Section s, OutputConfig& output, double duration) {
  output.interval = s.number("interval", output.interval);
  if (!(output.interval > 0 && output.interval <= duration))
    s.fail("interval", fmt::format("must be in (0, simulation.duration], got {}", output.interval),
           {"simulation.duration"});
  if (duration / output.interval > 1e8) s.fail("interval", "gives more than 1e8 samples", {"simulation.duration"});
  if (auto c = s.choice("compression", name_pairs(kCompressionNames))) output.compression = *c;
  s.finish();
}

}  // namespace deltasim::case_reader
