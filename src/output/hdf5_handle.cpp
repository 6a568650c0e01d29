#include "deltasim/output/hdf5_handle.hpp"

namespace deltasim {

std::vector<std::string> read_string_array_attribute(hid_t object, const char* name) {
  std::vector<std::string> out;
  if (H5Aexists(object, name) <= 0) return out;
  const Hdf5Handle a(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  if (!a.ok()) return out;
  const Hdf5Handle space(H5Aget_space(a.get()), H5Sclose);
  const Hdf5Handle type(H5Aget_type(a.get()), H5Tclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (H5Tget_class(type.get()) == H5T_STRING && H5Tis_variable_str(type.get()) > 0 && n > 0) {
    std::vector<char*> raw(static_cast<std::size_t>(n));
    const Hdf5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // HDF5 does not convert between ASCII and UTF-8
    if (H5Aread(a.get(), mem.get(), raw.data()) >= 0) {
      for (char* s : raw) out.emplace_back(s ? s : "");
      H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, raw.data());
    }
  }
  return out;
}

std::string read_string_attribute(hid_t object, const char* name) {
  const auto v = read_string_array_attribute(object, name);
  return v.empty() ? "" : v.front();
}

}  // namespace deltasim
