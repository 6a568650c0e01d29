// The schema of the run's sections: [safety] (singularity margins), [simulation] (duration) and
// [output] (sample interval, checked against the duration; the time series' compression).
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

void read_simulation(Section s, SimulationConfig& simulation) {
  simulation.duration = s.number("duration", simulation.duration);
  if (!(simulation.duration > 0)) s.fail("duration", fmt::format("must be positive, got {}", simulation.duration));
  s.finish();
}

void read_output(Section s, OutputConfig& output, double duration) {
  output.interval = s.number("interval", output.interval);
  if (!(output.interval > 0 && output.interval <= duration))
    s.fail("interval", fmt::format("must be in (0, simulation.duration], got {}", output.interval), {"simulation.duration"});
  if (duration / output.interval > 1e8)
    s.fail("interval", "gives more than 1e8 samples", {"simulation.duration"});
  if (auto c = s.choice("compression", name_pairs(kCompressionNames))) output.compression = *c;
  s.finish();
}

}  // namespace deltasim::case_reader
