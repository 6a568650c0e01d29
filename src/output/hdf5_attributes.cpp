#include "hdf5_attributes.hpp"

#include <fmt/format.h>

namespace deltasim::hdf5 {

void check(herr_t status, const char* what) {
  if (status < 0) throw OutputError(fmt::format("HDF5: {} failed", what));
}

hid_t checked(hid_t id, const char* what) {
  if (id < 0) throw OutputError(fmt::format("HDF5: {} failed", what));
  return id;
}

Handle string_type() {
  Handle t(checked(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  check(H5Tset_size(t.get(), H5T_VARIABLE), "H5Tset_size");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

void set_attribute(hid_t loc, const char* name, const std::string& value) {
  if (H5Aexists(loc, name) > 0) check(H5Adelete(loc, name), "H5Adelete");
  Handle type = string_type();
  Handle space(checked(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
  Handle attr(checked(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), name), H5Aclose);
  const char* data = value.c_str();
  check(H5Awrite(attr.get(), type.get(), &data), name);
}

void set_attribute(hid_t loc, const char* name, const std::vector<std::string>& values) {
  if (H5Aexists(loc, name) > 0) check(H5Adelete(loc, name), "H5Adelete");
  Handle type = string_type();
  const hsize_t n = values.size();
  Handle space(checked(H5Screate_simple(1, &n, nullptr), "H5Screate_simple"), H5Sclose);
  Handle attr(checked(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), name), H5Aclose);
  std::vector<const char*> data;
  for (const auto& v : values) data.push_back(v.c_str());
  check(H5Awrite(attr.get(), type.get(), data.data()), name);
}

void set_attribute(hid_t loc, const char* name, const Vec3& value) {
  const hsize_t n = 3;
  Handle space(checked(H5Screate_simple(1, &n, nullptr), "H5Screate_simple"), H5Sclose);
  Handle attr(checked(H5Acreate2(loc, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), name), H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, value.data()), name);
}

Handle make_group(hid_t file, const char* name) {
  Handle plist(checked(H5Pcreate(H5P_GROUP_CREATE), "H5Pcreate"), H5Pclose);
  check(H5Pset_obj_track_times(plist.get(), false), "H5Pset_obj_track_times");
  return Handle(checked(H5Gcreate2(file, name, H5P_DEFAULT, plist.get(), H5P_DEFAULT), name), H5Gclose);
}

Handle parent_group(hid_t file, const std::string& path, std::string& name) {
  Handle group(checked(H5Gopen2(file, "/", H5P_DEFAULT), "H5Gopen2"), H5Gclose);
  std::size_t start = 0;
  for (std::size_t slash; (slash = path.find('/', start)) != std::string::npos; start = slash + 1) {
    const std::string part = path.substr(start, slash - start);
    group = H5Lexists(group.get(), part.c_str(), H5P_DEFAULT) > 0
                ? Handle(checked(H5Gopen2(group.get(), part.c_str(), H5P_DEFAULT), "H5Gopen2"), H5Gclose)
                : make_group(group.get(), part.c_str());
  }
  name = path.substr(start);
  return group;
}

Handle untimed_dataset_plist() {
  Handle plist(checked(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
  check(H5Pset_obj_track_times(plist.get(), false), "H5Pset_obj_track_times");
  return plist;
}

}  // namespace deltasim::hdf5
