#include "deltasim/output/hdf5_file.hpp"

// The file's life: created as PATH.partial through the journaling driver, checkpointed (flushed,
// the undo journal emptied, room reserved), and renamed over PATH when closed.
#include <cerrno>
#include <chrono>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <hdf5.h>

#include "deltasim/output/replacing_file.hpp"
#include "hdf5_attributes.hpp"
#include "journaling_driver.hpp"

namespace deltasim {

using namespace hdf5;

namespace {

// fsync before the rename (so that a power cut cannot leave the name on unwritten data) costs
// about a millisecond: files that took less than this to make skip it, so it stays a small
// fraction of any run that pays it.
constexpr double kFsyncAfterSeconds = 0.1;

}  // namespace

struct Hdf5File::Impl {
  Hdf5Options options;
  long checkpoints = 0;
  std::chrono::steady_clock::time_point created = std::chrono::steady_clock::now();
  std::unique_ptr<ReplacingFile> place;
  JournaledFile journaled;  // before `file`: the driver uses it until the file is closed
  Handle file;
  std::string path;
  bool full_disk = false;  // a checkpoint found no room: later writes must not tear the file

  /// Takes `room` on disk beyond the data (and room for the journal). Throws on a full disk.
  void reserve(unsigned long long room) {
    if (const int error = reserve_room(journaled, room); error != 0) {
      full_disk = true;
      throw OutputError(disk_full_message(path));
    }
  }

  /// What is on disk now is what a kill returns to (recover_partial): empties the undo journal.
  void commit() {
    if (journaled.journal_fd < 0) return;
    if (const int error = commit_checkpoint(journaled); error != 0)
      throw OutputError(fmt::format("writing '{}' failed: {}", journal_path(place->temporary()), std::strerror(error)));
  }

  /// The file was closed whole: its journal is not needed any more.
  void remove_journal() {
    if (journaled.journal_fd < 0) return;
    ::close(journaled.journal_fd);
    journaled.journal_fd = -1;
    ::unlink(journal_path(place->temporary()).c_str());
  }

  void commit_quietly() noexcept {
    try {
      commit();
    } catch (const OutputError&) {
      // Destructors must not throw; a journal left behind only restores the last checkpoint.
    }
  }

  void open_journal() {
    const std::string name = journal_path(place->temporary());
    journaled.journal_fd = ::open(name.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (journaled.journal_fd < 0) throw OutputError(fmt::format("cannot create '{}': {}", name, std::strerror(errno)));
  }
};

Hdf5File::Hdf5File(const std::string& path, const std::vector<std::filesystem::path>& inputs, Hdf5Options options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  // HDF5's exit-time cleanup crashes on a file whose close failed (a full disk): we close every
  // file ourselves, so it is not needed. Only effective before the library initialises.
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions with our own message
  impl_->path = path;
  impl_->place = std::make_unique<ReplacingFile>(path, inputs);
  Handle fcpl(checked(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate"), H5Pclose);
  check(H5Pset_obj_track_times(fcpl.get(), false), "H5Pset_obj_track_times");
  Handle fapl(checked(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
  // Our own lock guards the file; HDF5's flock would conflict with it where the kernel emulates
  // flock with fcntl locks (NFS). And a close must really close (not wait for open objects).
  check(H5Pset_file_locking(fapl.get(), false, true), "H5Pset_file_locking");
  check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_SEMI), "H5Pset_fclose_degree");
  if (options.crash_safe) check(use_journaling_driver(fapl.get(), impl_->journaled), "H5Pset_driver");
  const hid_t file = H5Fcreate(impl_->place->temporary().c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  if (file < 0) {
    impl_->place->discard();
    throw OutputError(
        fmt::format("cannot create the output file '{}' (as '{}'): check the directory and its permissions", path,
                    impl_->place->temporary()));
  }
  impl_->file = Handle(file, H5Fclose);
  try {
    if (options.crash_safe) {
      impl_->open_journal();
      impl_->reserve(kMetadataRoom);  // before the first write: a full disk fails here, cleanly
    }
    set_status(false,
               "the run did not finish: it is still running, or it was killed; the samples up to t_end were "
               "written");
    checkpoint(kMetadataRoom);
  } catch (const OutputError&) {
    H5Fclose(impl_->file.get());
    impl_->file.release();
    impl_->remove_journal();
    impl_->place->discard();  // nothing was computed; the target stays as it was
    throw;
  }
}

Hdf5File::~Hdf5File() {
  // Without close(): PATH.partial stays, whole if HDF5 could close it.
  if (impl_->file.get() >= 0) {
    const bool closed = H5Fclose(impl_->file.get()) >= 0;
    impl_->file.release();
    if (closed) {
      impl_->commit_quietly();
      impl_->remove_journal();
    }
  }
  if (impl_->journaled.journal_fd >= 0) ::close(impl_->journaled.journal_fd);
}

long long Hdf5File::id() const { return impl_->file.get(); }

void Hdf5File::set_status(bool complete, const std::string& failure) {
  set_attribute(impl_->file.get(), "status", std::string(complete ? "complete" : "incomplete"));
  set_attribute(impl_->file.get(), "failure", failure);
}

void Hdf5File::flush() {
  if (H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL) < 0) {
    if (is_full_disk(impl_->journaled.journal_error)) impl_->full_disk = true;  // the journal found no room
    throw OutputError(
        impl_->full_disk
            ? disk_full_message(impl_->path)
            : fmt::format("writing '{}' failed: the disk may be full or the file system failed", impl_->path));
  }
}

void Hdf5File::checkpoint(unsigned long long room) {
  if (!impl_->options.crash_safe) return;
  if (impl_->full_disk) throw OutputError(disk_full_message(impl_->path));
  ++impl_->checkpoints;
  flush();
  impl_->commit();
  impl_->reserve(room);  // after the commit: truncating the journal frees the room taken for it
}

bool Hdf5File::crash_safe() const { return impl_->options.crash_safe; }

void Hdf5File::commit() {
  if (impl_->options.crash_safe) impl_->commit();
}

void Hdf5File::close() {
  if (impl_->file.get() < 0) return;
  flush();
  if (H5Fclose(impl_->file.get()) < 0) {
    impl_->file.release();
    throw OutputError(fmt::format("closing '{}' failed: the disk may be full or the file system failed", impl_->path));
  }
  impl_->file.release();
  impl_->commit();  // the file is whole: a kill from here on keeps it as it is
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - impl_->created).count();
  impl_->place->commit(impl_->options.crash_safe && seconds >= kFsyncAfterSeconds);
  impl_->remove_journal();
}

const std::string& Hdf5File::path() const { return impl_->path; }
long Hdf5File::checkpoints() const { return impl_->checkpoints; }

}  // namespace deltasim
