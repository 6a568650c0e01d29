#include "run_file_edits.hpp"

#include <algorithm>
#include <stdexcept>

#include <hdf5.h>

#include "output/hdf5_visit.hpp"

namespace deltasim::fuzz {
namespace {

herr_t collect(hid_t, const char* name, const H5O_info_t* info, void* data) {
  if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}

struct Shape {
  std::vector<hsize_t> dims;
  hsize_t count = 1;
  bool is_float = false;
};

bool shape_of(hid_t file, const std::string& dataset, Shape& shape) {
  if (H5Lexists(file, dataset.c_str(), H5P_DEFAULT) <= 0) return false;
  const hid_t d = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  if (d < 0) return false;
  const hid_t space = H5Dget_space(d), type = H5Dget_type(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  shape.dims.assign(static_cast<std::size_t>(std::max(rank, 0)), 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, shape.dims.data(), nullptr);
  for (hsize_t n : shape.dims) shape.count *= n;
  shape.is_float = H5Tget_class(type) == H5T_FLOAT;
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  return rank >= 0;
}

}  // namespace

RunFileEditor::RunFileEditor(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error(path + ": cannot open for editing");
}

RunFileEditor::~RunFileEditor() { H5Fclose(file_); }

std::vector<std::string> RunFileEditor::datasets() const {
  std::vector<std::string> names;
  deltasim::visit_objects(file_, collect, &names);
  std::sort(names.begin(), names.end());
  return names;
}

bool RunFileEditor::set_value(const std::string& dataset, std::size_t index, double value) {
  Shape shape;
  if (!shape_of(file_, dataset, shape) || !shape.is_float || shape.count == 0) return false;
  // The flat index as coordinates, last dimension fastest.
  std::vector<hsize_t> at(shape.dims.size());
  hsize_t rest = index % shape.count;
  for (std::size_t i = at.size(); i-- > 0;) at[i] = rest % shape.dims[i], rest /= shape.dims[i];
  const hid_t d = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  const hsize_t one = 1;
  const hid_t mem = H5Screate_simple(1, &one, nullptr);
  bool ok = H5Sselect_elements(space, H5S_SELECT_SET, 1, at.data()) >= 0 &&
            H5Dwrite(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, &value) >= 0;
  H5Sclose(mem);
  H5Sclose(space);
  H5Dclose(d);
  return ok;
}

bool RunFileEditor::fill(const std::string& dataset, double value) {
  Shape shape;
  if (!shape_of(file_, dataset, shape) || !shape.is_float) return false;
  const std::vector<double> values(shape.count, value);
  const hid_t d = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  const bool ok = shape.count == 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
  H5Dclose(d);
  return ok;
}

bool RunFileEditor::remove(const std::string& dataset) {
  return H5Lexists(file_, dataset.c_str(), H5P_DEFAULT) > 0 && H5Ldelete(file_, dataset.c_str(), H5P_DEFAULT) >= 0;
}

bool RunFileEditor::make_strings(const std::string& dataset) {
  Shape shape;
  if (!shape_of(file_, dataset, shape) || !remove(dataset)) return false;
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 4);
  const hid_t space = shape.dims.empty()
                          ? H5Screate(H5S_SCALAR)
                          : H5Screate_simple(static_cast<int>(shape.dims.size()), shape.dims.data(), nullptr);
  const std::vector<char> text(4 * shape.count, 'x');
  const hid_t d = H5Dcreate2(file_, dataset.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = d >= 0 && (shape.count == 0 || H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()) >= 0);
  if (d >= 0) H5Dclose(d);
  H5Sclose(space);
  H5Tclose(type);
  return ok;
}

bool RunFileEditor::resize(const std::string& dataset, std::size_t rows) {
  Shape shape;
  if (!shape_of(file_, dataset, shape) || shape.dims.empty()) return false;
  shape.dims[0] = rows;
  const hid_t d = H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT);
  const bool ok = H5Dset_extent(d, shape.dims.data()) >= 0;
  H5Dclose(d);
  return ok;
}

}  // namespace deltasim::fuzz
