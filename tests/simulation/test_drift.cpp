// Constraint drift across formulations: GGL holds g at the tolerance over the long coast,
// Baumgarte bounds the drift index-1 lets grow, every formulation agrees with the drift-free
// minimal one to a tolerance-proportional bound, and the drift table matches its datasets.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <vector>

#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "test_support.hpp"

namespace deltasim {
namespace {

using test::source_path;

struct Drift : SampleSink {
  std::vector<double> t, g;
  void write(const Sample& s) override {
    t.push_back(s.t);
    g.push_back(s.constraint.lpNorm<Eigen::Infinity>());
  }
  /// max |g| over [a, b)
  double max_between(double a, double b) const {
    double m = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= a && t[k] < b) m = std::max(m, g[k]);
    return m;
  }
};

Drift run_long(const std::string& formulation) {
  Drift d;
  const RunSummary r =
      simulate(load_case(source_path("cases/report-coast-long.toml"), {"solver.formulation=" + formulation}), &d);
  EXPECT_TRUE(r.complete) << formulation << ": " << r.failure;
  return d;
}

const DriftRow& row(const std::vector<DriftRow>& rows, FormulationKind k) {
  return *std::find_if(rows.begin(), rows.end(), [&](const DriftRow& r) { return r.formulation == k; });
}

TEST(Drift, GglKeepsTheConstraintAtTheToleranceOverTheLongCoast) {
  const Drift ggl = run_long("ggl"), index1 = run_long("index1");
  const double rtol = 1e-8;                        // the case's tolerance
  EXPECT_LT(ggl.max_between(0, 61), 5 * rtol);     // between steps, the interpolant's error
  EXPECT_LT(ggl.max_between(59.9, 61), 5 * rtol);  // and no growth to the end
  EXPECT_GT(index1.max_between(59, 61), 100 * ggl.max_between(0, 61));
}

TEST(Drift, BaumgarteBoundsTheDriftThatIndex1LetsGrow) {
  const Drift index1 = run_long("index1"), baumgarte = run_long("baumgarte");
  // index-1: |g| grows roughly quadratically in time.
  EXPECT_GT(index1.max_between(50, 61), 10 * index1.max_between(0, 10));
  // Baumgarte: the late drift is no larger than the early one, and far below index-1's.
  EXPECT_LT(baumgarte.max_between(50, 61), 2 * baumgarte.max_between(0, 10) + 1e-10);
  EXPECT_LT(baumgarte.max_between(0, 61), index1.max_between(50, 61) / 100);
}

TEST(Drift, EveryFormulationAgreesWithMinimalInProportionToTheTolerance) {
  std::vector<std::vector<DriftRow>> studies;
  for (double rtol : {1e-8, 1e-10}) {
    const CaseConfig c = load_case(source_path("cases/report-pd.toml"), {fmt::format("solver.rtol={}", rtol)});
    studies.push_back(run_drift_study(c, parse_formulation_list("")));
    for (const DriftRow& r : studies.back()) {
      ASSERT_TRUE(r.complete) << to_string(r.formulation) << ": " << r.failure;
      EXPECT_LT(r.max_angle_deviation, 10 * rtol) << to_string(r.formulation) << " at rtol " << rtol;
      EXPECT_LT(r.max_position_deviation, 100 * rtol) << to_string(r.formulation) << " at rtol " << rtol;
    }
  }
  for (FormulationKind k :
       {FormulationKind::index1, FormulationKind::baumgarte, FormulationKind::ggl, FormulationKind::projection})
    EXPECT_LT(row(studies[1], k).max_angle_deviation, row(studies[0], k).max_angle_deviation / 10) << to_string(k);
  // Minimal holds the constraints to roundoff.
  EXPECT_LT(row(studies[0], FormulationKind::minimal).max_constraint, 1e-14);
}

std::vector<double> read_column_max(hid_t file, const std::string& name, bool last_only) {
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  const hid_t s = H5Dget_space(d);
  hsize_t dims[2];
  H5Sget_simple_extent_dims(s, dims, nullptr);
  std::vector<double> v(dims[0] * dims[1]);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  double m = 0;
  for (hsize_t k = last_only ? dims[0] - 1 : 0; k < dims[0]; ++k)
    for (hsize_t j = 0; j < dims[1]; ++j) m = std::max(m, std::abs(v[k * dims[1] + j]));
  return {m, static_cast<double>(dims[0])};
}

TEST(Drift, TableFiguresMatchTheDatasetsTheySummarise) {
  const std::string path = testing::TempDir() + "/drift-table-figures.h5";
  const CaseConfig c = load_case(source_path("cases/report-pd.toml"), {"simulation.duration=0.5"});
  std::vector<DriftRow> rows;
  rows = drift_to_file(c, "index1,ggl,projection", path);
  ASSERT_EQ(rows.size(), 4u);  // minimal added as the reference
  EXPECT_EQ(rows[0].formulation, FormulationKind::minimal);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const DriftRow& r : rows) {
    const std::string g = std::string("/") + to_string(r.formulation);
    const auto gmax = read_column_max(f, g + "/diagnostics/constraint", false);
    const auto gend = read_column_max(f, g + "/diagnostics/constraint", true);
    const auto gvmax = read_column_max(f, g + "/diagnostics/constraint_velocity", false);
    EXPECT_EQ(gmax[0], r.max_constraint) << g;
    EXPECT_EQ(gend[0], r.final_constraint) << g;
    EXPECT_EQ(gvmax[0], r.max_constraint_velocity) << g;
    EXPECT_EQ(static_cast<long>(gmax[1]), r.samples) << g;
  }
  // The compound table holds the same numbers.
  struct Cell {
    double max_abs_constraint;
    long long steps;
  };
  const hid_t type = H5Tcreate(H5T_COMPOUND, sizeof(Cell));
  H5Tinsert(type, "max_abs_constraint", HOFFSET(Cell, max_abs_constraint), H5T_NATIVE_DOUBLE);
  H5Tinsert(type, "steps", HOFFSET(Cell, steps), H5T_NATIVE_LLONG);
  std::vector<Cell> cells(rows.size());
  const hid_t d = H5Dopen2(f, "/drift_table", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, cells.data());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(cells[k].max_abs_constraint, rows[k].max_constraint);
    EXPECT_EQ(cells[k].steps, rows[k].stats.steps);
  }
  H5Dclose(d);
  H5Tclose(type);
  H5Fclose(f);
}

TEST(Drift, ProjectionCountsItsProjections) {
  const RunSummary r =
      simulate(load_case(source_path("cases/report-coast-long.toml"), {"solver.formulation=projection"}), nullptr);
  ASSERT_TRUE(r.complete);
  EXPECT_GT(r.projections, 0);
  EXPECT_LT(r.max_constraint, 2e-7);  // projection_threshold = 10 rtol = 1e-7, plus one step's growth
}

}  // namespace
}  // namespace deltasim
