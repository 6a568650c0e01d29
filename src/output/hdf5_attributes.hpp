#pragma once
// The HDF5 calls every writer shares: errors turned into OutputError, attributes of every kind
// written in place, groups and datasets made without timestamps (so that identical runs give
// identical bytes). Internal to output/.
#include <string>
#include <type_traits>
#include <vector>

#include <hdf5.h>

#include "deltasim/model/model.hpp"
#include "deltasim/output/hdf5_handle.hpp"
#include "deltasim/output/output_error.hpp"

namespace deltasim::hdf5 {

using Handle = Hdf5Handle;

// Room kept on disk beyond the data at each checkpoint: two chunks of every dataset (what can be
// written before the next checkpoint, and at the end) and this much for the metadata.
inline constexpr unsigned long long kMetadataRoom = 128ull << 10;

void check(herr_t status, const char* what);
hid_t checked(hid_t id, const char* what);
/// A variable-length UTF-8 string type.
Handle string_type();
/// A string, string-array or per-motor (three float64) attribute, replaced if it exists.
void set_attribute(hid_t loc, const char* name, const std::string& value);
void set_attribute(hid_t loc, const char* name, const std::vector<std::string>& values);
void set_attribute(hid_t loc, const char* name, const Vec3& value);

/// A scalar float64 or int64 attribute, written in place if it exists (no new metadata).
template <typename T>
void set_attribute(hid_t loc, const char* name, T value) {
  const hid_t type = std::is_floating_point_v<T> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_LLONG;
  Handle attr;
  if (H5Aexists(loc, name) > 0) {
    attr = Handle(checked(H5Aopen(loc, name, H5P_DEFAULT), name), H5Aclose);  // in place: no new metadata
  } else {
    Handle space(checked(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
    attr = Handle(checked(H5Acreate2(loc, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), name), H5Aclose);
  }
  if constexpr (std::is_floating_point_v<T>) {
    const double v = value;
    check(H5Awrite(attr.get(), type, &v), name);
  } else {
    const long long v = value;
    check(H5Awrite(attr.get(), type, &v), name);
  }
}

/// A group without timestamps.
Handle make_group(hid_t file, const char* name);
/// The group that holds `path`'s last component, made as needed (every level without
/// timestamps); its last component goes to `name`.
Handle parent_group(hid_t file, const std::string& path, std::string& name);
/// A dataset-creation property list without timestamps.
Handle untimed_dataset_plist();

}  // namespace deltasim::hdf5
