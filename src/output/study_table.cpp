#include "deltasim/output/study_table.hpp"

#include <fmt/format.h>
#include <hdf5.h>

namespace deltasim {

void write_study_columns(Hdf5File& file, const std::vector<StudyColumn>& columns) {
  for (const StudyColumn& c : columns) {
    if (c.text)
      file.write_strings(c.path, c.strings);
    else
      file.write_table(c.path, c.values, c.values.size() / c.cols, c.cols, c.columns, c.units, c.integer);
  }
}

namespace {

std::string read_string_attribute(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0) return {};
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  const hid_t t = H5Aget_type(a);
  char* value = nullptr;
  std::string out;
  if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0 && H5Aread(a, t, &value) >= 0 && value) out = value;
  H5free_memory(value);
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

struct Reader {
  std::vector<StudyColumn>* out;
  std::string error;
};

herr_t visit(hid_t group, const char* name, const H5L_info_t*, void* data) {
  auto& r = *static_cast<Reader*>(data);
  const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
  const bool dataset = object >= 0 && H5Iget_type(object) == H5I_DATASET;
  if (object >= 0) H5Oclose(object);
  if (!dataset) return 0;
  const hid_t set = H5Dopen2(group, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(set), type = H5Dget_type(set);
  StudyColumn c;
  c.path = std::string("runs/") + name;
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(space);
  const std::string path(name);
  const bool nested = path.find('/') != std::string::npos && path.rfind("parameters/", 0) != 0;
  if (rank < 1 || rank > 2 || nested) {
    // Not a table column (a kept run's time series under runs/<k>/): skip it.
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(set);
    return 0;
  }
  H5Sget_simple_extent_dims(space, dims, nullptr);
  c.cols = rank == 2 ? dims[1] : 1;
  herr_t status = 0;
  if (H5Tget_class(type) == H5T_STRING) {
    c.text = true;
    std::vector<char*> ptrs(dims[0], nullptr);
    const hid_t mem = H5Tcopy(H5T_C_S1);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5T_CSET_UTF8);
    if (dims[0] > 0) status = H5Dread(set, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data());
    for (char* p : ptrs) c.strings.emplace_back(p ? p : "");
    if (dims[0] > 0 && status >= 0) H5Dvlen_reclaim(mem, space, H5P_DEFAULT, ptrs.data());
    H5Tclose(mem);
  } else {
    c.integer = H5Tget_class(type) == H5T_INTEGER;
    c.values.resize(dims[0] * c.cols);
    if (!c.values.empty()) status = H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.values.data());
  }
  if (status < 0) r.error = c.path;
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(set);
  r.out->push_back(std::move(c));
  return 0;
}

}  // namespace

std::string read_study_attribute(const std::string& path, const char* name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw OutputError(fmt::format("cannot open the study file '{}'", path));
  std::string value = read_string_attribute(f, name);
  H5Fclose(f);
  return value;
}

std::vector<StudyColumn> read_study_columns(const std::string& path, std::string& study_text) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw OutputError(fmt::format("--resume: cannot open the study file '{}'", path));
  study_text = read_string_attribute(f, "study_text");
  std::vector<StudyColumn> columns;
  Reader reader{&columns, {}};
  if (H5Lexists(f, "runs", H5P_DEFAULT) > 0) {
    const hid_t runs = H5Gopen2(f, "runs", H5P_DEFAULT);
    H5Lvisit(runs, H5_INDEX_NAME, H5_ITER_INC, visit, &reader);
    H5Gclose(runs);
  }
  H5Fclose(f);
  if (!reader.error.empty()) throw OutputError(fmt::format("--resume: '{}': {} cannot be read", path, reader.error));
  return columns;
}

}  // namespace deltasim
