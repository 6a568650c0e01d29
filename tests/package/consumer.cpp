// Uses the installed library as a downstream project would: the report's robot built in code,
// no case file, run in memory and written to HDF5. run_package_test.sh checks that every dataset
// equals the CLI's run of cases/report-pd.toml to the bit.
#include <cstdio>
#include <exception>

#include <deltasim/app/commands.hpp>
#include <deltasim/error.hpp>
#include <deltasim/simulation/run_result.hpp>
#include <deltasim/version.hpp>

namespace {

/// cases/report-pd.toml, in code.
deltasim::CaseConfig report_pd() {
  deltasim::CaseConfig c;
  c.name = "report-pd";
  c.robot.upper_arm_length = 0.5;
  c.robot.forearm_length = 0.6;
  c.robot.base_radius = 0.1;
  c.robot.platform_radius = 0.05;
  c.robot.platform_mass = 0.5;
  c.robot.links.upper_arm_mass = 0.103;
  c.robot.links.forearm_mass = 0.124;
  c.model.variant = deltasim::Variant::lumped;
  c.model.alpha = 0.5;
  c.initial.phi = deltasim::Vec3Config{0.5, 0.5, 0.5};
  const double phase[3] = {0.0, 2.0943951023931953, 4.1887902047863905};
  for (int i = 0; i < 3; ++i) {
    deltasim::MotorInputConfig& m = c.input.motors[i];
    m.kind = deltasim::InputKind::pd;
    m.kp = 200.0;
    m.kd = 5.0;
    m.amplitude = 0.2;
    m.frequency = 1.0;
    m.phase = phase[i];
    m.feedforward = true;
  }
  c.solver.rtol = 1e-8;  // the absolute tolerances follow, as in a case file
  c.simulation.duration = 2.0;
  c.output.interval = 1e-3;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer OUT.h5\n");
    return 2;
  }
  try {
    const deltasim::CaseConfig config = report_pd();
    const deltasim::RunResult result = deltasim::run_in_memory(config);
    deltasim::write_run_file(config, result, argv[1]);
    std::printf("deltasim %s: %ld samples, %ld steps, %s\n", deltasim::kVersion, result.summary.samples,
                result.summary.stats.steps, result.summary.complete ? "complete" : result.summary.failure.c_str());
    return result.summary.complete ? 0 : 1;
  } catch (const deltasim::Error& e) {  // one type for every deliberate error
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: unexpected: %s\n", e.what());
    return 1;
  }
}
