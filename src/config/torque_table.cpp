// The CSV torque-table reader (input kind "table"): a file of rows time, tau1, tau2, tau3,
// bounded in size, with an optional header on its first line. A bad row is named by the CSV
// file's own line; a problem with the whole file is left to the caller to place in the case.
#include "torque_table.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include <fmt/format.h>

#include "deltasim/config/case_file.hpp"

namespace deltasim::case_reader {

TorqueTable read_torque_table(const std::filesystem::path& file) {
  constexpr std::uintmax_t kMaxTableBytes = 256u << 20;
  std::error_code fs_error;
  if (!std::filesystem::is_regular_file(file, fs_error))
    throw TorqueTableFileError(fmt::format("torque table '{}' is not a readable regular file", file.string()));
  if (std::filesystem::file_size(file, fs_error) > kMaxTableBytes)
    throw TorqueTableFileError(fmt::format("torque table '{}' is larger than 256 MB", file.string()));
  std::ifstream in(file);
  if (!in) throw TorqueTableFileError(fmt::format("cannot read torque table '{}'", file.string()));
  TorqueTable table;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    std::stringstream ls(line);
    bool numeric = true;
    for (std::string cell; std::getline(ls, cell, ',');) {
      const auto b = cell.find_first_not_of(" \t"), e = cell.find_last_not_of(" \t");
      cell = b == std::string::npos ? "" : cell.substr(b, e - b + 1);
      double x = 0;
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
      if (ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(x)) {
        numeric = false;
        break;
      }
      row.push_back(x);
    }
    if (!numeric && table.time.empty() && lineno == 1) continue;  // header
    if (!numeric || row.size() != 4)
      throw CaseError(fmt::format("{}:{}: expected 4 numbers: time, tau1, tau2, tau3", file.string(), lineno));
    if (!table.time.empty() && !(row[0] > table.time.back()))
      throw CaseError(fmt::format("{}:{}: times must increase strictly", file.string(), lineno));
    table.time.push_back(row[0]);
    for (int i = 0; i < 3; ++i) table.torque[i].push_back(row[i + 1]);
  }
  if (table.time.size() < 2)
    throw TorqueTableFileError(fmt::format("torque table '{}' needs at least two rows", file.string()));
  return table;
}

}  // namespace deltasim::case_reader
