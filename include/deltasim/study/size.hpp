#pragma once
// `deltasim size` (docs/sizing.md): every motor of a catalogue with every gearbox and ratio of
// another (and the --vary points), pruned by the planned trajectory's needs before any
// simulation, the survivors run with drives in the loop as one study (threads, --resume,
// shards, mpirun), and the feasible designs ranked by an objective.
#include <filesystem>
#include <string>
#include <vector>

#include "deltasim/study/study_file.hpp"
#include "deltasim/study/sweep.hpp"

namespace deltasim {

struct SizeOptions {
  std::string motors, gearboxes;   ///< catalogue files; empty: the bundled ones
  std::vector<double> ratios;      ///< only these (each offered by some gearbox); empty: all offered
  std::vector<std::string> vary;   ///< KEY=V1,V2,...: every design at each point of their grid
  std::vector<std::string> set;    ///< KEY=VALUE applied to the case for every design (as --set)
  std::string objective = "mass";  ///< kSizeObjectives
  long top = 5;
  bool prune = true;  ///< false: simulate every combination
  int threads = 0;    ///< for the pruning pass (0: every core)
};

/// A plan's margin below this share of requirements.margin prunes a design before simulating:
/// a followed run needs at least what its plan needs (tests/study/test_size.cpp checks that no
/// design the full runs find feasible is pruned).
inline constexpr double kPruneShare = 0.9;
/// Combinations at most (before pruning).
inline constexpr long kMaxSizeCombinations = 100000;

/// The search as a study: one zip group of the surviving designs (labels: motor and gearbox
/// names; keys: their catalogue numbers, the ratio, the --vary keys) and its [size] table.
/// Throws CatalogError, CaseError, StudyError.
StudyDefinition size_study(const std::filesystem::path& case_file, const SizeOptions& options);

/// size_study, then the study into `output` (a study file with /ranking and /pruned).
SweepSummary size_to_file(const std::filesystem::path& case_file, const SizeOptions& options, const std::string& output,
                          const SweepOptions& sweep = {});

}  // namespace deltasim
