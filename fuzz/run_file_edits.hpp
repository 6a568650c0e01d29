#pragma once
// Edits of a run file through the HDF5 API: the damage `compare` must reject or fail on, made by
// the compare tests and the compare fuzz harness alike.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace deltasim::fuzz {

class RunFileEditor {
 public:
  /// Opens `path` for writing; throws std::runtime_error if it cannot.
  explicit RunFileEditor(const std::string& path);
  ~RunFileEditor();
  RunFileEditor(const RunFileEditor&) = delete;
  RunFileEditor& operator=(const RunFileEditor&) = delete;

  /// Every dataset, as "time", "state/q", ..., sorted.
  std::vector<std::string> datasets() const;
  /// Element `index` (row-major, modulo the element count) of a float dataset. False if it is not one.
  bool set_value(const std::string& dataset, std::size_t index, double value);
  /// Every element of a float dataset. False if it is not one.
  bool fill(const std::string& dataset, double value);
  bool remove(const std::string& dataset);
  /// Replaces a dataset by a string dataset of the same shape (without its attributes).
  bool make_strings(const std::string& dataset);
  /// Changes the number of rows (run datasets are chunked and extendable; new rows read as 0).
  bool resize(const std::string& dataset, std::size_t rows);

 private:
  std::int64_t file_;  // an hid_t, so that this header needs no hdf5.h
};

}  // namespace deltasim::fuzz
