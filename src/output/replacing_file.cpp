#include "deltasim/output/replacing_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fmt/format.h>

namespace deltasim {
namespace {

namespace fs = std::filesystem;

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

void fsync_directory(const fs::path& file) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // the rename happened; durability of the directory entry is best effort
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

bool is_full_disk(int error) { return error == ENOSPC || error == EFBIG || error == EDQUOT; }

std::string disk_full_message(const std::string& target) {
  return fmt::format(
      "writing '{}' failed: the disk is full (or a file-size limit was reached); the file keeps the "
      "samples up to the last checkpoint and is marked incomplete",
      target);
}

bool same_path(const fs::path& a, const fs::path& b) {
  if (same_file(a, b)) return true;
  std::error_code ea, eb;  // by name: another spelling ("./x", "a/../x"), or a file not made yet
  const fs::path ca = fs::weakly_canonical(a, ea), cb = fs::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

void refuse_output_over_inputs(const fs::path& output, const std::vector<fs::path>& inputs) {
  for (const fs::path& input : inputs)
    if (!input.empty() && same_path(output, input))
      throw OutputError(fmt::format("the output file '{}' is the input '{}': choose another output name",
                                    output.string(), input.string()));
}

ReplacingFile::ReplacingFile(const fs::path& target, const std::vector<fs::path>& inputs)
    : target_(target.string()), temporary_(target.string() + ".partial") {
  if (target.empty()) throw OutputError("the output file name is empty");
  refuse_output_over_inputs(target, inputs);
  refuse_output_over_inputs(temporary_, inputs);  // it is truncated below
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw OutputError(fmt::format("the output file '{}' is a directory", target_));
  // Open and lock the temporary; if another writer renamed or removed it between our open and
  // our lock, the file we hold is no longer the one at that name: try again.
  for (int attempt = 0;; ++attempt) {
    fd_ = ::open(temporary_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0)
      throw OutputError(
          fmt::format("cannot create the output file '{}' ({}: {}); check the directory and its permissions", target_,
                      temporary_, std::strerror(errno)));
    // An open-file-description lock: not dropped when HDF5 closes its own descriptor.
    struct flock lock {};
    lock.l_type = F_WRLCK;
    lock.l_whence = SEEK_SET;
    if (::fcntl(fd_, F_OFD_SETLK, &lock) < 0) {
      const int error = errno;
      close_descriptor();
      if (error == EAGAIN || error == EACCES)
        throw OutputError(
            fmt::format("another deltasim is writing '{}' (its temporary '{}' is locked): wait for it or "
                        "choose another output name",
                        target_, temporary_));
      throw OutputError(fmt::format("cannot lock '{}': {}", temporary_, std::strerror(error)));
    }
    struct stat held {
    }, named{};
    if (::fstat(fd_, &held) == 0 && ::stat(temporary_.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
        held.st_ino == named.st_ino && S_ISREG(held.st_mode))
      break;
    close_descriptor();
    if (attempt == 10)
      throw OutputError(fmt::format("'{}' keeps changing under us: is another program writing it?", temporary_));
  }
  if (::ftruncate(fd_, 0) < 0) {  // the leftover of a killed run (its lock died with it)
    const int error = errno;
    close_descriptor();
    throw OutputError(fmt::format("cannot truncate '{}': {}", temporary_, std::strerror(error)));
  }
}

void ReplacingFile::close_descriptor() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

ReplacingFile::~ReplacingFile() { close_descriptor(); }

void ReplacingFile::discard() {
  if (!committed_) ::unlink(temporary_.c_str());
}

void ReplacingFile::commit(bool durable) {
  if (committed_) return;
  // Without the fsync a power cut after the rename could leave the new name on empty data.
  if (durable && ::fsync(fd_) < 0) {
    if (is_full_disk(errno)) throw OutputError(disk_full_message(target_));
    throw OutputError(fmt::format("writing '{}' failed: {} (the previous '{}' is kept; the new data is in '{}')",
                                  target_, std::strerror(errno), target_, temporary_));
  }
  if (::rename(temporary_.c_str(), target_.c_str()) < 0)
    throw OutputError(fmt::format("cannot rename '{}' to '{}': {}", temporary_, target_, std::strerror(errno)));
  if (durable) fsync_directory(target_);
  committed_ = true;
}

}  // namespace deltasim
