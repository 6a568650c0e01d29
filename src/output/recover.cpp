#include "deltasim/output/recover.hpp"

#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <hdf5.h>

#include "deltasim/output/hdf5_handle.hpp"
#include "deltasim/output/output_error.hpp"
#include "journaling_driver.hpp"

namespace deltasim {
namespace {

template <typename T>
bool number_attribute(hid_t file, const char* name, hid_t type, T& value) {
  if (H5Aexists(file, name) <= 0) return false;
  const Hdf5Handle a(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  return a.ok() && H5Aread(a.get(), type, &value) >= 0;
}

}  // namespace

std::string journal_file(const std::string& path) { return journal_path(path); }

RecoveredFile recover_partial(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  // "No such file" only when there is none: a directory we may not search is another reason.
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw OutputError(fmt::format("cannot recover '{}': {}", path, ec.message()));
  if (!std::filesystem::exists(status)) throw OutputError(fmt::format("cannot recover '{}': no such file", path));
  if (!std::filesystem::is_regular_file(status))
    throw OutputError(fmt::format("cannot recover '{}': not a regular file", path));
  RecoveredFile result;
  try {
    result.restored_blocks = recover_journal(path);
  } catch (const std::system_error& e) {
    throw OutputError(fmt::format("cannot recover '{}': {}", path, e.what()));
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Hdf5Handle handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  const hid_t file = handle.get();
  if (!handle.ok())
    throw OutputError(
        fmt::format("'{}' cannot be recovered: it is not an HDF5 file deltasim finished a checkpoint of "
                    "(a run killed before its first checkpoint leaves nothing)",
                    path));
  result.status = read_string_attribute(file, "status");
  long long samples = 0;
  if (number_attribute(file, "samples", H5T_NATIVE_LLONG, samples)) result.samples = samples;
  number_attribute(file, "t_end", H5T_NATIVE_DOUBLE, result.t_end);
  return result;
}

}  // namespace deltasim
