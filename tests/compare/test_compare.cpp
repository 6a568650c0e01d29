// Tube comparison: the band's geometry, violations and their size, coverage, and the run-level
// verdicts (missing signals, shape mismatches, values that are not finite, bad time stamps,
// incomplete runs). The same on damaged files: test_compare_files.cpp. The regression references
// and the deliberate-change tests are in tests/cli/test_cli.cpp and tests/CMakeLists.txt.
#include <gtest/gtest.h>

#include <cmath>

#include "deltasim/compare/compare_runs.hpp"

namespace deltasim {
namespace {

std::vector<double> grid(double t0, double t1, int n) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(t0 + (t1 - t0) * k / (n - 1));
  return t;
}

std::vector<double> sine(const std::vector<double>& t, double shift = 0, double offset = 0) {
  std::vector<double> y;
  for (double x : t) y.push_back(std::sin(2 * M_PI * (x - shift)) + offset);
  return y;
}

TEST(Tube, IdenticalSignalsPass) {
  const auto t = grid(0, 2, 201);
  const TubeResult r = compare_tube(t, sine(t), t, sine(t), TubeTolerance{});
  EXPECT_EQ(r.violations, 0);
  EXPECT_EQ(r.max_violation, 0.0);
  EXPECT_TRUE(r.covered);
}

TEST(Tube, OffsetBeyondTheBandFailsByTheDistanceToTheBand) {
  const auto t = grid(0, 2, 201);
  TubeTolerance tol;
  tol.relative = 0;
  tol.range = 0;
  tol.time = 0;
  tol.absolute = 1e-3;
  const TubeResult r = compare_tube(t, sine(t), t, sine(t, 0, 3e-3), tol);
  EXPECT_EQ(r.violations, 201);
  EXPECT_NEAR(r.max_violation, 2e-3, 1e-12);
  const TubeResult inside = compare_tube(t, sine(t), t, sine(t, 0, 0.9e-3), tol);
  EXPECT_EQ(inside.violations, 0);
}

TEST(Tube, APassingRunSaysHowMuchOfTheTubeItUses) {
  const auto t = grid(0, 2, 201);
  TubeTolerance tol;
  tol.relative = 0;
  tol.range = 0;
  tol.time = 0;
  tol.absolute = 1e-3;
  EXPECT_EQ(compare_tube(t, sine(t), t, sine(t), tol).max_fraction, 0.0);
  EXPECT_NEAR(compare_tube(t, sine(t), t, sine(t, 0, 0.42e-3), tol).max_fraction, 0.42, 1e-9);
  EXPECT_NEAR(compare_tube(t, sine(t), t, sine(t, 0, -0.7e-3), tol).max_fraction, 0.7, 1e-9);  // below as above
  EXPECT_NEAR(compare_tube(t, sine(t), t, sine(t, 0, 3e-3), tol).max_fraction, 3.0, 1e-9);     // a failure: above 1
}

TEST(Tube, TimeToleranceAcceptsSmallShiftsOnly) {
  const auto t = grid(0, 2, 2001);
  TubeTolerance tol;
  tol.relative = 0;
  tol.range = 0;
  tol.time = 1e-3;  // X = 2 ms
  // Inside the span the rectangle sweep absorbs a 1.5 ms shift; at the very ends the reference
  // has no samples beyond its span to sweep, as in csv-compare.
  const TubeResult small = compare_tube(t, sine(t), t, sine(t, 1.5e-3), tol);
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 0.002 && t[k] < 1.998) {
      EXPECT_EQ(small.violation[k], 0.0) << "t = " << t[k];
    }
  EXPECT_GT(compare_tube(t, sine(t), t, sine(t, 6e-3), tol).violations, 100);
}

TEST(Tube, RunOnAFinerGridIsInterpolatedOntoTheReferenceTimes) {
  const auto tr = grid(0, 2, 201), tf = grid(0, 2, 2001);
  const TubeResult r = compare_tube(tr, sine(tr), tf, sine(tf), TubeTolerance{});
  EXPECT_EQ(r.violations, 0);
  for (std::size_t k = 0; k < tr.size(); ++k) EXPECT_NEAR(r.actual[k], std::sin(2 * M_PI * tr[k]), 1e-12);
}

TEST(Tube, ARunThatStopsEarlyDoesNotCoverTheReference) {
  const auto tr = grid(0, 2, 201), ts = grid(0, 1.5, 151);
  const TubeResult r = compare_tube(tr, sine(tr), ts, sine(ts), TubeTolerance{});
  EXPECT_FALSE(r.covered);
  EXPECT_EQ(r.violations, 50);
}

RunData synthetic(const std::string& path, int cols, double offset) {
  RunData run;
  run.path = path;
  run.status = "complete";
  run.time = grid(0, 1, 101);
  RunData::Series s;
  s.cols = cols;
  for (double t : run.time)
    for (int j = 0; j < cols; ++j) s.values.push_back(std::cos(t + j) + offset);
  for (int j = 0; j < cols; ++j) {
    std::string name = "c";  // (not "c" + ...: GCC 12 warns falsely about that)
    name += std::to_string(j);
    s.columns.push_back(name);
    s.units.push_back("m");
  }
  run.series["state/q"] = s;
  run.series["solver/order"] = s;
  return run;
}

TEST(CompareRuns, VerdictsForEqualChangedMissingMisshapenAndIncompleteRuns) {
  const CompareOptions o = default_compare_options();
  const RunData ref = synthetic("ref.h5", 2, 0);
  const CompareResult same = compare_runs(synthetic("run.h5", 2, 0), ref, o);
  EXPECT_TRUE(same.pass);
  EXPECT_EQ(same.signals.size(), 2u);  // solver/* is not compared by default
  EXPECT_FALSE(compare_runs(synthetic("run.h5", 2, 1e-3), ref, o).pass);

  RunData missing = synthetic("run.h5", 2, 0);
  missing.series.erase("state/q");
  const CompareResult m = compare_runs(missing, ref, o);
  EXPECT_FALSE(m.pass);
  EXPECT_EQ(m.signals[0].problem, "missing in the run");

  const CompareResult shape = compare_runs(synthetic("run.h5", 3, 0), ref, o);
  EXPECT_FALSE(shape.pass);
  EXPECT_NE(shape.signals[0].problem.find("shape mismatch"), std::string::npos);

  RunData incomplete = synthetic("run.h5", 2, 0);
  incomplete.status = "incomplete";
  incomplete.failure = "IDA failed";
  const CompareResult inc = compare_runs(incomplete, ref, o);
  EXPECT_FALSE(inc.pass);
  EXPECT_NE(format_compare_summary(inc).find("run.h5 is incomplete: IDA failed"), std::string::npos);
}

TEST(CompareRuns, PassingLinesShowTheirMarginFailingLinesStayAsTheyWere) {
  CompareOptions o = default_compare_options();
  TubeTolerance tube;
  tube.relative = 0;
  tube.range = 0;
  tube.time = 0;
  tube.absolute = 1e-2;
  o.per_signal["state/q:c0"] = tube;
  const std::string text =
      format_compare_summary(compare_runs(synthetic("run.h5", 2, 5e-3), synthetic("ref.h5", 2, 0), o));
  EXPECT_NE(text.find("pass  state/q:c0                               max 0.5 of the tube\n"), std::string::npos)
      << text;
  EXPECT_NE(
      text.find("FAIL  state/q:c1                               101 of 101 samples outside the tube; max violation"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("FAIL: 2 signals, 1 failed"), std::string::npos) << text;
}

TEST(CompareRuns, ChosenSignalsAndPerSignalTolerances) {
  CompareOptions o = default_compare_options();
  o.signals = {"state/q:c1"};
  const CompareResult one = compare_runs(synthetic("run.h5", 2, 0), synthetic("ref.h5", 2, 0), o);
  ASSERT_EQ(one.signals.size(), 1u);
  EXPECT_EQ(one.signals[0].name, "state/q:c1");
  TubeTolerance loose;
  loose.absolute = 1e-2;
  o.per_signal["state/q:c1"] = loose;
  EXPECT_TRUE(compare_runs(synthetic("run.h5", 2, 5e-3), synthetic("ref.h5", 2, 0), o).pass);
  o.signals = {"state/nothing"};
  EXPECT_FALSE(compare_runs(synthetic("run.h5", 2, 0), synthetic("ref.h5", 2, 0), o).pass);
}

TEST(Tube, ANonFiniteValueIsAViolationNotACoverageGap) {
  const auto t = grid(0, 2, 201);
  auto y = sine(t);
  y[50] = NAN;
  const TubeResult run_nan = compare_tube(t, sine(t), t, y, TubeTolerance{});
  EXPECT_TRUE(run_nan.covered);
  EXPECT_EQ(run_nan.violations, 1);                                          // same grid: that sample only
  EXPECT_GT(compare_tube(t, y, t, sine(t), TubeTolerance{}).violations, 0);  // a NaN in the band
}

TEST(CompareRuns, BadTimeStampsAreRejectedNamingTheFileAndTheSample) {
  const CompareOptions o = default_compare_options();
  RunData ref = synthetic("ref.h5", 2, 0);
  ref.time[3] = NAN;  // crashed the tube's sliding window
  EXPECT_THROW(
      {
        try {
          compare_runs(synthetic("run.h5", 2, 0), ref, o);
        } catch (const CompareError& e) {
          EXPECT_STREQ(e.what(), "ref.h5: /time[3] = nan: time stamps must be finite");
          throw;
        }
      },
      CompareError);
  RunData run = synthetic("run.h5", 2, 0);
  std::swap(run.time[10], run.time[11]);
  EXPECT_THROW(compare_runs(run, synthetic("ref.h5", 2, 0), o), CompareError);
  run = synthetic("run.h5", 2, 0);
  run.time.resize(1);
  EXPECT_THROW(validate_run(run), CompareError);  // one sample (and the series' sizes no longer match)
  run = synthetic("run.h5", 2, 0);
  run.time[11] = run.time[10];  // a repeated stamp marks an event
  EXPECT_NO_THROW(validate_run(run));
}

TEST(CompareRuns, NonFiniteValuesAndSignalsMissingFromTheReferenceFail) {
  const CompareOptions o = default_compare_options();
  RunData nan_ref = synthetic("ref.h5", 2, 0);
  for (double& v : nan_ref.series["state/q"].values) v = NAN;
  const CompareResult r = compare_runs(synthetic("run.h5", 2, 0.5), nan_ref, o);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.signals[0].problem, "reference ref.h5: state/q:c0 is nan at t = 0 s (sample 0)");

  RunData inf_run = synthetic("run.h5", 2, 0);
  inf_run.series["state/q"].values[2 * 7 + 1] = -INFINITY;
  const CompareResult i = compare_runs(inf_run, synthetic("ref.h5", 2, 0), o);
  EXPECT_FALSE(i.pass);
  EXPECT_EQ(i.signals[1].problem, "run run.h5: state/q:c1 is -inf at t = 0.07 s (sample 7)");

  RunData no_q = synthetic("ref.h5", 2, 0);
  no_q.series.erase("state/q");
  const CompareResult m = compare_runs(synthetic("run.h5", 2, 0), no_q, o);
  EXPECT_FALSE(m.pass);
  ASSERT_EQ(m.signals.size(), 2u);
  EXPECT_EQ(m.signals[0].problem, "missing in the reference");
}

TEST(ToleranceCheck, ValuesMustBeFiniteAndNonNegative) {
  EXPECT_NO_THROW(check_tolerance_value("--relative", 0));
  for (double bad : {-1.0, double(NAN), double(INFINITY)})
    EXPECT_THROW(check_tolerance_value("--relative", bad), CompareError);
  TubeTolerance t;
  t.time = INFINITY;
  try {
    check_tolerance_options(t);
    ADD_FAILURE() << "--time inf was accepted";
  } catch (const CompareError& e) {
    EXPECT_STREQ(e.what(), "--time: expected a non-negative finite number, got inf");
  }
}

}  // namespace
}  // namespace deltasim
