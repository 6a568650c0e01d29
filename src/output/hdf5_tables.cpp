#include "deltasim/output/hdf5_file.hpp"

// Hdf5File's whole-dataset writers: tables, compressed arrays, strings and attributes, for the
// files that are written at once (drift tables, the study table, workspace maps, compare reports).
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <hdf5.h>

#include "hdf5_attributes.hpp"

namespace deltasim {

using namespace hdf5;

void Hdf5File::write_table(const std::string& path, const std::vector<double>& data, std::size_t rows, std::size_t cols,
                           const std::vector<std::string>& columns, const std::vector<std::string>& units,
                           bool integer) {
  std::string name;
  Handle parent = parent_group(id(), path, name);
  const std::array<hsize_t, 2> dims{rows, cols};
  Handle space(checked(H5Screate_simple(cols == 1 ? 1 : 2, dims.data(), nullptr), "H5Screate_simple"), H5Sclose);
  Handle plist = untimed_dataset_plist();
  Handle set(checked(H5Dcreate2(parent.get(), name.c_str(), integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, space.get(),
                                H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                     path.c_str()),
             H5Dclose);
  if (integer) {
    std::vector<long long> ints(data.size());
    for (std::size_t k = 0; k < data.size(); ++k) ints[k] = std::llround(data[k]);
    if (!ints.empty())
      check(H5Dwrite(set.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, ints.data()), path.c_str());
  } else if (!data.empty()) {
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), path.c_str());
  }
  if (!columns.empty()) set_attribute(set.get(), "columns", columns);
  if (!units.empty()) set_attribute(set.get(), "units", units);
}

void Hdf5File::rewrite_table(const std::string& path, const std::vector<double>& data) {
  Handle set(checked(H5Dopen2(id(), path.c_str(), H5P_DEFAULT), path.c_str()), H5Dclose);
  Handle space(checked(H5Dget_space(set.get()), "H5Dget_space"), H5Sclose);
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  if (points < 0 || static_cast<std::size_t>(points) != data.size())
    throw OutputError(fmt::format("HDF5: rewriting '{}' with {} values (it holds {})", path, data.size(), points));
  if (data.empty()) return;
  Handle type(checked(H5Dget_type(set.get()), "H5Dget_type"), H5Tclose);
  if (H5Tget_class(type.get()) == H5T_INTEGER) {
    std::vector<long long> ints(data.size());
    for (std::size_t k = 0; k < data.size(); ++k) ints[k] = std::llround(data[k]);
    check(H5Dwrite(set.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, ints.data()), path.c_str());
  } else {
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), path.c_str());
  }
}

namespace {

/// One dataset of `dims`, shuffled and deflated in chunks of one slice of the first dimension
/// (a 1-D array is one chunk).
void write_compressed_array(hid_t file, const std::string& path, const std::vector<unsigned long long>& dims,
                            hid_t file_type, hid_t memory_type, const void* data,
                            const std::vector<std::string>& columns, const std::vector<std::string>& units) {
  std::string name;
  Handle parent = parent_group(file, path, name);
  const std::vector<hsize_t> shape(dims.begin(), dims.end());
  const int rank = static_cast<int>(shape.size());
  Handle space(checked(H5Screate_simple(rank, shape.data(), nullptr), "H5Screate_simple"), H5Sclose);
  Handle plist = untimed_dataset_plist();
  const bool empty = std::find(shape.begin(), shape.end(), hsize_t{0}) != shape.end();
  if (!empty) {
    std::vector<hsize_t> chunk = shape;
    if (rank > 1) chunk[0] = 1;
    check(H5Pset_chunk(plist.get(), rank, chunk.data()), "H5Pset_chunk");
    check(H5Pset_shuffle(plist.get()), "H5Pset_shuffle");
    check(H5Pset_deflate(plist.get(), 1), "H5Pset_deflate");
  }
  Handle set(
      checked(H5Dcreate2(parent.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
              path.c_str()),
      H5Dclose);
  if (!empty) check(H5Dwrite(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path.c_str());
  set_attribute(set.get(), "columns", columns);
  set_attribute(set.get(), "units", units);
}

}  // namespace

void Hdf5File::write_array(const std::string& path, const std::vector<unsigned long long>& dims, const double* data,
                           const std::vector<std::string>& columns, const std::vector<std::string>& units) {
  write_compressed_array(id(), path, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, columns, units);
}

void Hdf5File::write_array(const std::string& path, const std::vector<unsigned long long>& dims,
                           const std::uint8_t* data, const std::vector<std::string>& columns,
                           const std::vector<std::string>& units) {
  write_compressed_array(id(), path, dims, H5T_STD_U8LE, H5T_NATIVE_UINT8, data, columns, units);
}

void Hdf5File::write_strings(const std::string& path, const std::vector<std::string>& values) {
  std::string name;
  Handle parent = parent_group(id(), path, name);
  const hsize_t n = values.size();
  Handle type = string_type();
  Handle space(checked(H5Screate_simple(1, &n, nullptr), "H5Screate_simple"), H5Sclose);
  Handle plist = untimed_dataset_plist();
  Handle set(
      checked(H5Dcreate2(parent.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
              path.c_str()),
      H5Dclose);
  std::vector<const char*> data;
  for (const auto& v : values) data.push_back(v.c_str());
  if (!data.empty()) check(H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), path.c_str());
}

void Hdf5File::set_root_attribute(const std::string& name, const std::string& value) {
  set_attribute(id(), name.c_str(), value);
}
void Hdf5File::set_root_attribute(const std::string& name, long long value) {
  set_attribute(id(), name.c_str(), value);
}
void Hdf5File::set_root_number(const std::string& name, double value) { set_attribute(id(), name.c_str(), value); }
void Hdf5File::set_group_attribute(const std::string& group, const std::string& name, long long value) {
  std::string leaf;
  const Handle parent = parent_group(id(), group + "/.", leaf);  // makes `group`
  set_attribute(parent.get(), name.c_str(), value);
}
void Hdf5File::set_group_attribute(const std::string& group, const std::string& name, const std::string& value) {
  std::string leaf;
  const Handle parent = parent_group(id(), group + "/.", leaf);
  set_attribute(parent.get(), name.c_str(), value);
}
void Hdf5File::set_group_number(const std::string& group, const std::string& name, double value) {
  std::string leaf;
  const Handle parent = parent_group(id(), group + "/.", leaf);
  set_attribute(parent.get(), name.c_str(), value);
}

}  // namespace deltasim
