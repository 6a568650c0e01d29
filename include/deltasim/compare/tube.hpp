#pragma once
// Tube comparison of one signal (in the style of the Modelica regression tools, csv-compare and
// OpenModelica's diffSimulationResults): around the reference a band built from a time tolerance
// (the reference swept by a rectangle of half-width X and half-height Y), widened to at least a
// relative, a range-relative and an absolute tolerance; the run, interpolated linearly onto the
// reference times, violates it where it leaves the band.
#include <string>
#include <vector>

namespace deltasim {

struct TubeTolerance {
  double relative = 1e-5;  ///< of |y_ref|
  double range = 1e-5;     ///< of max(y_ref) - min(y_ref)
  double absolute = 0.0;   ///< in the signal's units
  double time = 1e-6;      ///< of the reference's time span, for the rectangle half-width X
};

struct TubeResult {
  std::vector<double> low, high, actual;  ///< per reference time
  std::vector<double> violation;          ///< distance outside [low, high], 0 inside
  double max_violation = 0;
  double time_of_max = 0;
  long violations = 0;
  /// The run's largest distance from the reference as a fraction of the tube's half-width on
  /// that side (high - ref above, ref - low below): how much of the tube a passing run uses;
  /// above 1 where it fails, infinity where a value is not finite.
  double max_fraction = 0;
  bool covered = true;  ///< the run spans every reference time (no extrapolation)
};

/// Band around (t_ref, y_ref) and the run (t_run, y_run) checked against it. Times ascending.
/// A sample whose value or band is not finite is a violation of size infinity.
TubeResult compare_tube(const std::vector<double>& t_ref, const std::vector<double>& y_ref,
                        const std::vector<double>& t_run, const std::vector<double>& y_run, const TubeTolerance& tol);

}  // namespace deltasim
