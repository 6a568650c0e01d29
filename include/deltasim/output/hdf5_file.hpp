#pragma once
// The crash-safe HDF5 file every deltasim output goes through (run, drift, workspace, study,
// compare report): written as `PATH.partial` (ReplacingFile) and renamed over PATH when closed;
// timestamps off (identical content gives identical bytes); a root attribute `status` that reads
// "complete" only once set so. With crash safety on, the file keeps an undo journal and each
// checkpoint (flush, journal emptied, room reserved on disk) is what a kill -9 returns to
// (recover_partial), so a full disk stops at a checkpoint instead of tearing the file.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "deltasim/output/output_error.hpp"

namespace deltasim {

/// How much a result file does to survive a crash.
struct Hdf5Options {
  /// Checkpoints (flush and room reserved on disk after every full chunk) and, for files that
  /// took 0.1 s or more, fsync before the rename. Off: the file is still replaced atomically, but
  /// a kill -9 leaves nothing readable.
  bool crash_safe = true;
};

/// An HDF5 result file with timestamps off and `status = incomplete` until set otherwise.
class Hdf5File {
 public:
  /// Writes `PATH.partial`; refuses an output that is one of `inputs`. Throws OutputError.
  explicit Hdf5File(const std::string& path, const std::vector<std::filesystem::path>& inputs = {},
                    Hdf5Options options = {});
  ~Hdf5File();  ///< without close(): PATH is untouched, PATH.partial keeps what was flushed
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  long long id() const;  ///< the HDF5 file identifier (hid_t)
  void set_status(bool complete, const std::string& failure);
  void flush();  ///< throws OutputError (e.g. disk full)
  /// Flush, and reserve `room` bytes on disk for what follows; a kill from here on leaves the file
  /// as it is now (after recover_partial()). Throws OutputError (disk full).
  void checkpoint(unsigned long long room);
  /// What has been flushed is what a kill returns to (checkpoint() without the flushes).
  void commit();
  bool crash_safe() const;
  /// Flush, close and rename over PATH. Throws OutputError.
  void close();
  const std::string& path() const;
  long checkpoints() const;

  /// A whole (rows x cols) table at `path` (groups made as needed; cols == 1 gives a 1-D dataset),
  /// stored as float64 or, with `integer`, int64; with `columns` and `units` attributes.
  void write_table(const std::string& path, const std::vector<double>& row_major, std::size_t rows, std::size_t cols,
                   const std::vector<std::string>& columns, const std::vector<std::string>& units,
                   bool integer = false);
  /// Overwrites the numbers of a table write_table made, in place (same size; stored as it was
  /// made): no metadata changes, so a crash between two rewrites leaves the earlier numbers.
  void rewrite_table(const std::string& path, const std::vector<double>& row_major);
  /// An N-dimensional array at `path` (C order, last dimension fastest), chunked by its first
  /// dimension and compressed, as float64 or as uint8, with `columns` and `units` attributes
  /// (one per entry of the last dimension, or one for the whole array).
  void write_array(const std::string& path, const std::vector<unsigned long long>& dims, const double* data,
                   const std::vector<std::string>& columns, const std::vector<std::string>& units);
  void write_array(const std::string& path, const std::vector<unsigned long long>& dims, const std::uint8_t* data,
                   const std::vector<std::string>& columns, const std::vector<std::string>& units);
  /// A 1-D dataset of UTF-8 strings at `path`.
  void write_strings(const std::string& path, const std::vector<std::string>& values);
  /// A root attribute.
  void set_root_attribute(const std::string& name, const std::string& value);
  void set_root_attribute(const std::string& name, long long value);
  /// A float64 root attribute (its own name: an integer argument would be ambiguous).
  void set_root_number(const std::string& name, double value);
  /// An attribute of group `group` ("solver"), made as needed.
  void set_group_attribute(const std::string& group, const std::string& name, long long value);
  void set_group_attribute(const std::string& group, const std::string& name, const std::string& value);
  void set_group_number(const std::string& group, const std::string& name, double value);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deltasim
