#pragma once
// The ranking of a sizing search (docs/sizing.md): its feasible designs, best first by the
// search's objective, each with its smallest margin and what limits it. Written into the size
// file as /ranking by the study engine, whichever process (threads, ranks, a merge) finishes it.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "deltasim/simulation/run_metrics.hpp"
#include "deltasim/study/study_file.hpp"

namespace deltasim {

class Hdf5File;

struct RankedDesign {
  std::size_t run = 0;         ///< its row in /runs
  std::string motor, gearbox;  ///< catalogue names
  double ratio = 0;
  std::vector<std::pair<std::string, std::string>> varied;  ///< the --vary keys' values (TOML literals)
  double objective = 0;        ///< in the objective's unit (kg, EUR, kg m^2, degC; margin: 1)
  double smallest_margin = 0;  ///< the least of its envelope margins over every motor
  std::string limiting;        ///< the verdict's nearest limit
};

/// The smallest finite envelope margin of a run (motor and gearbox margins, every motor); NaN
/// when it has none.
double smallest_margin(const RunMetrics& m);

/// The feasible designs of a finished search, best first (ties: the larger smallest margin, then
/// the earlier row). Empty unless the study is a sizing search.
std::vector<RankedDesign> rank_designs(const StudyDefinition& study, const std::vector<StudyPoint>& points,
                                       const std::vector<std::optional<RunMetrics>>& rows);

/// The designs that ran but are not feasible, nearest first (the larger smallest margin): what a
/// search with no feasible design reports.
std::vector<RankedDesign> nearest_designs(const StudyDefinition& study, const std::vector<StudyPoint>& points,
                                          const std::vector<std::optional<RunMetrics>>& rows);

/// /ranking (one dataset per field, best first), /pruned (each pruned combination and why) and
/// the root attributes objective, feasible_designs, candidates, pruned_designs.
void write_ranking(Hdf5File& file, const SizeSpec& size, const std::vector<RankedDesign>& ranking);

}  // namespace deltasim
