#pragma once
// Case files (TOML, docs/case-format.md): parse, apply --set overrides, check every key and value,
// and produce a CaseConfig. Every error names the file (or the --set argument), line and key.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "deltasim/config/case_config.hpp"
#include "deltasim/error.hpp"

namespace deltasim {

/// A problem with the case: "FILE:LINE: KEY: what is wrong".
class CaseError : public InputError {
 public:
  using InputError::InputError;
};

/// A key the case format does not have (a study refuses it up front, before any run).
class UnknownCaseKey : public CaseError {
 public:
  using CaseError::CaseError;
};

/// Read, parse and validate a case file; `overrides` are "key.path=value" strings applied in order.
CaseConfig load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The same from text; `source` names it in messages and resolves relative paths (table files).
CaseConfig parse_case(const std::string& text, const std::string& source,
                      const std::vector<std::string>& overrides = {});

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The nearest choice, within about a third of the word; case does not count (Forearm_Length is
/// a near miss of forearm_length). Empty if none is that near.
std::string nearest(const std::string& word, const std::vector<std::string>& choices);

}  // namespace deltasim
