#pragma once
// Case files of the mechanical systems other than the Delta (`system = "andrews"`): the system,
// the solver, the duration and the sampling; no robot, drives or trajectory. The same errors
// (file, line, key; `--set` named) and the same [solver], [simulation] and [output] keys as a
// Delta case (docs/case-format.md).
#include <filesystem>
#include <string>
#include <vector>

#include "deltasim/simulation/system_case.hpp"

namespace deltasim {

/// The systems a case can name: "delta" (the default) and the bundled others.
const std::vector<std::string>& system_names();

/// The system a case file names: "delta" when it has no `system` key. Throws CaseError for a
/// name that is not one of system_names() (with the nearest suggested) or text that is not TOML.
std::string case_system(const std::string& text, const std::string& source,
                        const std::vector<std::string>& overrides = {});
std::string case_system_of_file(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// Throws CaseError (with file, line and key); a Delta key ([robot], [drive], ...) is refused
/// as not a key of the system.
SystemCaseConfig parse_system_case(const std::string& text, const std::string& source,
                                   const std::vector<std::string>& overrides = {});
SystemCaseConfig load_system_case(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

}  // namespace deltasim
