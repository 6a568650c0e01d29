#pragma once
// H5Ovisit over HDF5's API generations: 1.10 (Debian 12) takes no field mask; from 1.12 on
// (Debian 13: 1.14) the call needs one, and H5O_info_t names the 1.12 record. Callbacks written
// against H5O_info_t compile on both and read only the basic fields (type).
#include <hdf5.h>

namespace deltasim {

inline herr_t visit_objects(hid_t root, H5O_iterate_t callback, void* data) {
#if H5_VERSION_GE(1, 12, 0)
  return H5Ovisit(root, H5_INDEX_NAME, H5_ITER_NATIVE, callback, data, H5O_INFO_BASIC);
#else
  return H5Ovisit(root, H5_INDEX_NAME, H5_ITER_NATIVE, callback, data);
#endif
}

}  // namespace deltasim
