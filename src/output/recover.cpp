#include "deltasim/output/recover.hpp"

#include <system_error>

#include <fmt/format.h>
#include <hdf5.h>

#include "deltasim/output/output_error.hpp"
#include "journaling_driver.hpp"

namespace deltasim {
namespace {

std::string string_attribute(hid_t file, const char* name) {
  if (H5Aexists(file, name) <= 0) return {};
  const hid_t a = H5Aopen(file, name, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  std::string value;
  if (H5Tis_variable_str(t) > 0) {
    char* s = nullptr;
    if (H5Aread(a, t, &s) >= 0 && s) value = s;
    H5free_memory(s);
  } else {
    value.resize(H5Tget_size(t));
    if (H5Aread(a, t, value.data()) < 0) value.clear();
    value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
  }
  H5Tclose(t);
  H5Aclose(a);
  return value;
}

template <typename T>
bool number_attribute(hid_t file, const char* name, hid_t type, T& value) {
  if (H5Aexists(file, name) <= 0) return false;
  const hid_t a = H5Aopen(file, name, H5P_DEFAULT);
  const bool ok = a >= 0 && H5Aread(a, type, &value) >= 0;
  if (a >= 0) H5Aclose(a);
  return ok;
}

}  // namespace

std::string journal_file(const std::string& path) { return journal_path(path); }

RecoveredFile recover_partial(const std::string& path) {
  RecoveredFile result;
  try {
    result.restored_blocks = recover_journal(path);
  } catch (const std::system_error& e) {
    throw OutputError(fmt::format("cannot recover '{}': {}", path, e.what()));
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw OutputError(fmt::format("'{}' cannot be recovered: it is not an HDF5 file deltasim finished a checkpoint of "
                                  "(a run killed before its first checkpoint leaves nothing)",
                                  path));
  result.status = string_attribute(file, "status");
  long long samples = 0;
  if (number_attribute(file, "samples", H5T_NATIVE_LLONG, samples)) result.samples = samples;
  number_attribute(file, "t_end", H5T_NATIVE_DOUBLE, result.t_end);
  H5Fclose(file);
  return result;
}

}  // namespace deltasim
