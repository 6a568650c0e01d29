#include "reserving_driver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <system_error>

namespace deltasim {
namespace {

struct DriverInfo {
  Reservation* reservation;
};

struct OpenFile {
  H5FD_t pub;  // first: HDF5 sees the driver's files through it
  Reservation* r;
};

Reservation& of(const H5FD_t* file) { return *reinterpret_cast<const OpenFile*>(file)->r; }

bool is_full_disk(int error) { return error == ENOSPC || error == EDQUOT || error == EFBIG; }

void* info_copy(const void* info) {
  void* copy = std::malloc(sizeof(DriverInfo));
  if (copy) std::memcpy(copy, info, sizeof(DriverInfo));
  return copy;
}

void* info_get(H5FD_t* file) {
  const DriverInfo info{&of(file)};
  return info_copy(&info);
}

herr_t info_free(void* info) {
  std::free(info);
  return 0;
}

H5FD_t* open_file(const char* name, unsigned flags, hid_t fapl, haddr_t /*maxaddr*/) {
  const auto* info = static_cast<const DriverInfo*>(H5Pget_driver_info(fapl));
  if (!info || !info->reservation) return nullptr;
  int o = (flags & H5F_ACC_RDWR) ? O_RDWR : O_RDONLY;
  if (flags & H5F_ACC_TRUNC) o |= O_TRUNC;
  if (flags & H5F_ACC_CREAT) o |= O_CREAT;
  if (flags & H5F_ACC_EXCL) o |= O_EXCL;
  const int fd = ::open(name, o | O_CLOEXEC, 0644);
  if (fd < 0) return nullptr;
  struct stat st {};
  if (::fstat(fd, &st) < 0) {
    ::close(fd);
    return nullptr;
  }
  auto* file = new OpenFile{};
  file->r = info->reservation;
  *file->r = Reservation{};
  file->r->fd = fd;
  file->r->eof = static_cast<haddr_t>(st.st_size);
  return &file->pub;
}

herr_t close_file(H5FD_t* file) {
  auto* f = reinterpret_cast<OpenFile*>(file);
  const int status = ::close(f->r->fd);
  f->r->fd = -1;
  delete f;
  return status < 0 ? -1 : 0;
}

int compare(const H5FD_t* a, const H5FD_t* b) {
  const Reservation* x = &of(a);
  const Reservation* y = &of(b);
  return x < y ? -1 : (x > y ? 1 : 0);
}

// As the default driver (H5Fincrement_filesize wants SWMR-capable I/O: POSIX reads and writes are).
herr_t query(const H5FD_t* /*file*/, unsigned long* flags) {
  *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
           H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_POSIX_COMPAT_HANDLE | H5FD_FEAT_SUPPORTS_SWMR_IO |
           H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
  return 0;
}

haddr_t allocate(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, hsize_t size) {
  Reservation& r = of(file);
  const haddr_t addr = r.used;
  r.used += size;
  if (r.used > r.recorded) {
    if (!r.exact) r.overrun = true;
    r.recorded = r.used;
  }
  return addr;
}

// HDF5 gives space back here only at the end of the allocation (to shrink the file).
herr_t give_back(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t addr, hsize_t size) {
  Reservation& r = of(file);
  if (addr + size == r.used) {
    r.used = addr;
    if (r.exact) r.recorded = r.used;
  }
  return 0;
}

haddr_t get_eoa(const H5FD_t* file, H5FD_mem_t /*type*/) { return of(file).recorded; }

herr_t set_eoa(H5FD_t* file, H5FD_mem_t /*type*/, haddr_t addr) {
  Reservation& r = of(file);
  if (r.exact || r.used == r.recorded) {  // a block at the end grows or shrinks (or the superblock is read)
    if (!r.exact && addr > r.recorded) r.overrun = true;
    r.used = r.recorded = addr;
  } else if (addr >= r.recorded) {  // H5Fincrement_filesize: no block can end at `recorded` here
    r.recorded = addr;
  } else {
    r.used = std::min(r.used, addr);
  }
  return 0;
}

// In exact mode the file is as long as its allocation: H5Fincrement_filesize then records the end
// of the data, not that of the last reservation.
haddr_t get_eof(const H5FD_t* file, H5FD_mem_t /*type*/) {
  const Reservation& r = of(file);
  return r.exact ? std::min(r.eof, r.recorded) : r.eof;
}

herr_t get_handle(H5FD_t* file, hid_t /*fapl*/, void** handle) {
  *handle = &of(file).fd;
  return 0;
}

// A journal record: addr, size, the old bytes, then addr ^ size ^ kSeal (a record without its seal
// was cut by the kill, and its block was not overwritten yet).
// The first record of a journal has address kLengthRecord: its 8 bytes are the file's size at the
// checkpoint.
constexpr std::uint64_t kSeal = 0x6c616e72756f6a64ull;  // "djournal"
constexpr std::uint64_t kLengthRecord = ~0ull;

bool pread_all(int fd, unsigned char* out, std::size_t size, std::uint64_t at) {
  while (size > 0) {
    const ssize_t n = ::pread(fd, out, size, static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {  // past the end: zeros, as HDF5 reads them
      std::memset(out, 0, size);
      return true;
    }
    out += n;
    at += static_cast<std::uint64_t>(n);
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool pwrite_all(int fd, const unsigned char* in, std::size_t size, std::uint64_t at) {
  while (size > 0) {
    const ssize_t n = ::pwrite(fd, in, size, static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    in += n;
    at += static_cast<std::uint64_t>(n);
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool append_record(Reservation& r, std::uint64_t addr, const unsigned char* bytes, std::uint64_t n, int source_fd) {
  std::vector<unsigned char> record(3 * sizeof(std::uint64_t) + n);
  const std::uint64_t head[2] = {addr, n}, seal = addr ^ n ^ kSeal;
  std::memcpy(record.data(), head, sizeof head);
  if (bytes) {
    std::memcpy(record.data() + sizeof head, bytes, n);
  } else if (!pread_all(source_fd, record.data() + sizeof head, n, addr)) {
    return false;
  }
  std::memcpy(record.data() + sizeof head + n, &seal, sizeof seal);
  if (!pwrite_all(r.journal_fd, record.data(), record.size(), r.journal_end)) {
    r.journal_error = errno;
    return false;
  }
  r.journal_end += record.size();
  return true;
}

// Saves the old bytes of [addr, addr + size) below the checkpoint's end, once per range.
bool journal_old_bytes(Reservation& r, haddr_t addr, std::size_t size) {
  const haddr_t end = std::min<haddr_t>(addr + size, r.committed);
  for (const auto& [a, b] : r.saved)
    if (a <= addr && end <= b) return true;
  if (r.journal_end == 0) {
    const std::uint64_t length = r.committed_eof;
    if (!append_record(r, kLengthRecord, reinterpret_cast<const unsigned char*>(&length), sizeof length, -1)) return false;
  }
  if (!append_record(r, addr, nullptr, end - addr, r.fd)) return false;
  r.saved.emplace_back(addr, end);
  return true;
}

herr_t read_block(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t addr, size_t size, void* buffer) {
  const Reservation& r = of(file);
  if (addr + size > r.recorded) return -1;
  return pread_all(r.fd, static_cast<unsigned char*>(buffer), size, addr) ? 0 : -1;
}

herr_t write_block(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t addr, size_t size, const void* buffer) {
  Reservation& r = of(file);
  if (addr + size > r.recorded) return -1;
  if (r.journal_fd >= 0 && addr < r.committed && !journal_old_bytes(r, addr, size)) return -1;
  if (!pwrite_all(r.fd, static_cast<const unsigned char*>(buffer), size, addr)) return -1;
  r.eof = std::max<haddr_t>(r.eof, addr + size);
  return 0;
}

herr_t flush(H5FD_t* /*file*/, hid_t /*dxpl*/, hbool_t /*closing*/) { return 0; }

// HDF5 calls this at every flush, after the superblock is written. The file never becomes shorter
// than the recorded end (a reader would call it truncated); at the close it ends at its data.
herr_t truncate(H5FD_t* file, hid_t /*dxpl*/, hbool_t closing) {
  Reservation& r = of(file);
  const bool shrink = closing && r.exact && r.eof > r.recorded;
  if (r.eof >= r.recorded && !shrink) return 0;
  if (::ftruncate(r.fd, static_cast<off_t>(r.recorded)) < 0) return -1;
  r.eof = r.recorded;
  return 0;
}

H5FD_class_t make_class() {
  H5FD_class_t c{};
  c.name = "deltasim_reserving";
  c.maxaddr = (static_cast<haddr_t>(1) << (8 * sizeof(off_t) - 1)) - 1;
  c.fc_degree = H5F_CLOSE_WEAK;
  c.fapl_size = sizeof(DriverInfo);
  c.fapl_get = info_get;
  c.fapl_copy = info_copy;
  c.fapl_free = info_free;
  c.open = open_file;
  c.close = close_file;
  c.cmp = compare;
  c.query = query;
  c.alloc = allocate;
  c.free = give_back;
  c.get_eoa = get_eoa;
  c.set_eoa = set_eoa;
  c.get_eof = get_eof;
  c.get_handle = get_handle;
  c.read = read_block;
  c.write = write_block;
  c.flush = flush;
  c.truncate = truncate;
  const H5FD_mem_t map[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;
  std::copy(std::begin(map), std::end(map), std::begin(c.fl_map));
  return c;
}

hid_t driver_id() {
  static const H5FD_class_t cls = make_class();
  static hid_t id = H5I_INVALID_HID;
  if (id < 0 || H5Iis_valid(id) <= 0) id = H5FDregister(&cls);  // again after an H5close()
  return id;
}

}  // namespace

herr_t use_reserving_driver(hid_t fapl, Reservation& reservation) {
  const DriverInfo info{&reservation};
  const hid_t id = driver_id();
  return id < 0 ? -1 : H5Pset_driver(fapl, id, &info);
}

int reserve_ahead(Reservation& r, unsigned long long bytes) {
  const haddr_t target = r.used + bytes;
  r.exact = false;
  r.overrun = false;
  if (target <= r.recorded) return 0;
  if (target > r.eof) {
    // fallocate(2) takes the blocks (a full disk shows now, not mid-write); where the file system
    // cannot, a sparse extension keeps the file as long as its recorded end.
    if (::fallocate(r.fd, 0, static_cast<off_t>(r.eof), static_cast<off_t>(target - r.eof)) < 0) {
      const int error = errno;
      if (is_full_disk(error)) return error;
      if (::ftruncate(r.fd, static_cast<off_t>(target)) < 0) return errno;
    }
    r.eof = target;
  }
  r.recorded = target;
  return 0;
}

int commit_checkpoint(Reservation& r) {
  r.committed = r.used;
  r.committed_eof = r.eof;
  r.saved.clear();
  if (r.journal_fd < 0 || r.journal_end == 0) return 0;
  if (::ftruncate(r.journal_fd, 0) < 0) return errno;
  r.journal_end = 0;
  return 0;
}

std::string journal_path(const std::string& path) { return path + ".journal"; }

long recover_journal(const std::string& path) {
  const std::string journal = journal_path(path);
  const int jfd = ::open(journal.c_str(), O_RDONLY | O_CLOEXEC);
  if (jfd < 0) {
    if (errno == ENOENT) return 0;
    throw std::system_error(errno, std::generic_category(), "cannot open '" + journal + "'");
  }
  struct stat journal_stat {};
  if (::fstat(jfd, &journal_stat) < 0) {
    const int error = errno;
    ::close(jfd);
    throw std::system_error(error, std::generic_category(), "cannot read '" + journal + "'");
  }
  const auto journal_size = static_cast<std::uint64_t>(journal_stat.st_size);
  struct Record {
    std::uint64_t addr;
    std::vector<unsigned char> bytes;
  };
  std::vector<Record> records;
  std::uint64_t length = 0;
  for (std::uint64_t at = 0;;) {
    std::uint64_t head[2];
    if (!pread_all(jfd, reinterpret_cast<unsigned char*>(head), sizeof head, at)) break;
    if (head[1] == 0 && head[0] == 0) break;  // the end (reads past it are zeros)
    if (head[1] > journal_size || at + sizeof head + head[1] + sizeof(std::uint64_t) > journal_size) break;  // cut short
    Record rec{head[0], std::vector<unsigned char>(head[1])};
    std::uint64_t seal = 0;
    if (!pread_all(jfd, rec.bytes.data(), rec.bytes.size(), at + sizeof head) ||
        !pread_all(jfd, reinterpret_cast<unsigned char*>(&seal), sizeof seal, at + sizeof head + head[1]) ||
        seal != (head[0] ^ head[1] ^ kSeal))
      break;  // cut by the kill: its block was never overwritten
    at += sizeof head + head[1] + sizeof seal;
    if (rec.addr == kLengthRecord && rec.bytes.size() == sizeof length) {
      std::memcpy(&length, rec.bytes.data(), sizeof length);
      continue;
    }
    records.push_back(std::move(rec));
  }
  ::close(jfd);
  if (!records.empty()) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw std::system_error(errno, std::generic_category(), "cannot open '" + path + "'");
    // Newest first: where a range was saved twice, the older bytes are the ones left.
    for (auto it = records.rbegin(); it != records.rend(); ++it)
      if (!pwrite_all(fd, it->bytes.data(), it->bytes.size(), it->addr)) {
        const int error = errno;
        ::close(fd);
        throw std::system_error(error, std::generic_category(), "cannot write '" + path + "'");
      }
    struct stat st {};
    if (::fstat(fd, &st) == 0 && static_cast<std::uint64_t>(st.st_size) < length &&
        ::ftruncate(fd, static_cast<off_t>(length)) < 0) {
      const int error = errno;
      ::close(fd);
      throw std::system_error(error, std::generic_category(), "cannot lengthen '" + path + "'");
    }
    if (::fsync(fd) < 0 || ::close(fd) < 0)
      throw std::system_error(errno, std::generic_category(), "cannot write '" + path + "'");
  }
  ::unlink(journal.c_str());
  return static_cast<long>(records.size());
}

void end_reservation(Reservation& r) {
  r.exact = true;
  r.recorded = r.used;
}

}  // namespace deltasim
