#pragma once
// Design studies (docs/studies.md): a base case and what varies (grid axes, zipped axes, random
// or Latin-hypercube samples over any case key), read from a study file or from --vary
// arguments, expanded into the study's points in a fixed order. Errors name the file, line and
// key (StudyError, exit 2).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "deltasim/error.hpp"

namespace deltasim {

class StudyError : public InputError {
 public:
  using InputError::InputError;
};

/// One varied key's values, as TOML literals (what --set takes): "0.6", "\"ggl\"".
struct StudyAxis {
  std::string key;
  std::vector<std::string> values;
};

/// Axes varied together, one row per point; a named group labels each row ("motor": "small",
/// "large"; or several names, "motor" and "gearbox", a label of each per row), and the study
/// file records each run's labels as the parameters of those names.
struct ZipGroup {
  std::vector<std::string> names;                ///< empty: unnamed
  std::vector<std::vector<std::string>> labels;  ///< [row][name]
  std::vector<StudyAxis> axes;                   ///< of equal length
};

/// A random parameter: uniform on [low, high] or normal (mean, std).
struct RandomParameter {
  std::string key;
  enum class Distribution { uniform, normal } distribution = Distribution::uniform;
  double low = 0, high = 0, mean = 0, std = 0;
};

/// What `deltasim size` adds to a study (docs/sizing.md): the first zip group's rows are the
/// designs; how to rank the feasible ones, each row's catalogue figures, and what was pruned.
struct SizeSpec {
  std::string objective = "mass";  ///< mass, price, rotor_inertia, temperature, margin
  long top = 5;                    ///< designs printed
  std::vector<double> mass, price,
      rotor_inertia;                ///< per design row: 3 motors and 3 gearboxes [kg]; [EUR]; Jm [kg m^2]
  long candidates = 0;              ///< combinations considered, pruned ones included
  std::vector<std::string> pruned;  ///< each pruned combination and why
  std::vector<std::string> varied;  ///< the --vary keys among the designs' keys
};

inline constexpr std::array<const char*, 5> kSizeObjectives{"mass", "price", "rotor_inertia", "temperature", "margin"};

struct StudyDefinition {
  std::string source;               ///< the study file ("" for --vary)
  std::string text;                 ///< its text, stored in the study file
  std::filesystem::path base_case;  ///< resolved against the study file's folder
  std::string base_case_text;       ///< the base case, read once per study (with_base_case_text)
  std::string system = "delta";     ///< the system it names, read with its text
  std::vector<std::string> fixed;   ///< "key=value" applied to every run
  std::vector<StudyAxis> grid;      ///< full grid over these (the first varies slowest)
  std::vector<ZipGroup> zipped;     ///< each group's axes varied together
  std::vector<RandomParameter> random;
  long samples = 0;              ///< random points per grid point
  bool latin_hypercube = false;  ///< stratified samples instead of independent ones
  std::uint64_t seed = 1;
  bool keep_runs = false;                     ///< also store each run's full result under /runs/<k>
  std::optional<SizeSpec> size;               ///< a sizing search ([size]): the study file gets /ranking
  std::vector<std::filesystem::path> inputs;  ///< other files it read (catalogues): no output may replace them
};

/// A batch job's share of a study: the points k with k % count == index.
struct StudyShard {
  long index = 0, count = 1;
};
/// "I/N" (0 <= I < N). Throws StudyError.
StudyShard parse_shard(const std::string& text);

/// One run of the study: its --set arguments (fixed ones first) and the varied values by key.
struct StudyPoint {
  std::vector<std::string> overrides;
  std::vector<std::pair<std::string, std::string>> values;  ///< key -> TOML literal
  std::vector<std::pair<std::string, std::string>> labels;  ///< named zip group -> this row's label
};

StudyDefinition load_study(const std::filesystem::path& file);
/// The same from the file's text; `source` names it and resolves the base case.
StudyDefinition parse_study(const std::string& text, const std::string& source);
/// A study again from what its study file stores (`study_text`, `study_source`, `base_case`):
/// for `sweep merge` and `--resume`.
StudyDefinition study_from_text(const std::string& text, const std::string& source,
                                const std::filesystem::path& base_case);

/// How --vary studies record themselves in `study_text`: one "--vary KEY=V1,V2" line per axis.
inline const std::string kVaryPrefix = "--vary ";
/// `deltasim sweep --case CASE --vary KEY=V1,V2,...`: a full grid over the --vary keys.
StudyDefinition study_from_arguments(const std::filesystem::path& base_case, const std::vector<std::string>& vary);

}  // namespace deltasim
