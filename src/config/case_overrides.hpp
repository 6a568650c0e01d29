#pragma once
// `--set KEY.PATH=VALUE` merged into a parsed case document, each remembered in the Origin so that
// errors name the argument; `KEY[i]` recorded as one element for its reader to apply. Shared by
// the Delta's case files and the other systems' (system_case_file.cpp). Internal to src/config.
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "case_section.hpp"

namespace deltasim::case_reader {

/// Apply "a.b.c=value" to the document: the value is read as TOML, or taken as a bare string.
/// One argument sets one key: anything that would set more (a newline, a table) is refused.
void apply_override(toml::table& doc, const std::string& arg, Origin& origin);

/// The case text parsed (its nesting bounded) with the overrides applied; `origin` remembers them.
/// Throws CaseError naming the file and line of a syntax error.
toml::table parse_document(const std::string& text, const std::string& source,
                           const std::vector<std::string>& overrides, Origin& origin);

/// Every `KEY[i]` a reader applied, or a CaseError (UnknownCaseKey) at the first one none did.
void check_elements_applied(const Origin& origin);

}  // namespace deltasim::case_reader
