#pragma once
// One HDF5 identifier that closes itself on every way out, and reading string attributes: shared
// by the writers, the study reader and `compare`'s reader.
#include <string>
#include <utility>
#include <vector>

#include <hdf5.h>

namespace deltasim {

class Hdf5Handle {
 public:
  Hdf5Handle() = default;
  Hdf5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Hdf5Handle(Hdf5Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Hdf5Handle& operator=(Hdf5Handle&& o) noexcept {
    reset();
    id_ = std::exchange(o.id_, -1);
    close_ = o.close_;
    return *this;
  }
  Hdf5Handle(const Hdf5Handle&) = delete;
  Hdf5Handle& operator=(const Hdf5Handle&) = delete;
  ~Hdf5Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  void release() { id_ = -1; }  ///< after the identifier was closed by hand

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

/// A variable-length string attribute (scalar or array) of `object`; empty when absent or not text.
std::vector<std::string> read_string_array_attribute(hid_t object, const char* name);
/// Its first value, or "".
std::string read_string_attribute(hid_t object, const char* name);

}  // namespace deltasim
