#include "journaling_driver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <mutex>
#include <system_error>

#include "deltasim/output/replacing_file.hpp"

namespace deltasim {
namespace {

struct DriverInfo {
  JournaledFile* file;
};

struct OpenFile {
  H5FD_t pub;  // first: HDF5 sees the driver's files through it
  JournaledFile* f;
};

JournaledFile& of(const H5FD_t* file) { return *reinterpret_cast<const OpenFile*>(file)->f; }

// Room kept for the journal at each checkpoint: more than the blocks one checkpoint rewrites
// (superblock, object headers, B-tree nodes: tens of kB).
constexpr off_t kJournalRoom = 128 << 10;

bool pread_all(int fd, unsigned char* out, std::size_t size, std::uint64_t at) {
  while (size > 0) {
    const ssize_t n = ::pread(fd, out, size, static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {  // past the end of the file: zeros, as HDF5 reads them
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

// A journal record: addr, size, the bytes, then addr ^ size ^ kSeal. A record without its seal
// was cut by the kill, and what it saves was not overwritten yet. The first record of a journal
// has address kLengthRecord: its 8 bytes are the file's allocation at the checkpoint.
constexpr std::uint64_t kSeal = 0x6c616e72756f6a64ull;  // "djournal"
constexpr std::uint64_t kLengthRecord = ~0ull;

bool append_record(JournaledFile& f, std::uint64_t addr, const unsigned char* bytes, std::uint64_t n) {
  std::vector<unsigned char> record(3 * sizeof(std::uint64_t) + n);
  const std::uint64_t head[2] = {addr, n}, seal = addr ^ n ^ kSeal;
  std::memcpy(record.data(), head, sizeof head);
  if (bytes) {
    std::memcpy(record.data() + sizeof head, bytes, n);
  } else if (!pread_all(f.fd, record.data() + sizeof head, n, addr)) {
    return false;
  }
  std::memcpy(record.data() + sizeof head + n, &seal, sizeof seal);
  if (!pwrite_all(f.journal_fd, record.data(), record.size(), f.journal_end)) {
    f.journal_error = errno;
    return false;
  }
  f.journal_end += record.size();
  return true;
}

// Saves the bytes of [addr, addr + size) that lie below the checkpoint's size, once per range,
// before they change.
bool journal_old_bytes(JournaledFile& f, haddr_t addr, haddr_t size) {
  if (f.journal_fd < 0 || addr >= f.committed) return true;
  const haddr_t end = std::min<haddr_t>(addr + size, f.committed);
  for (const auto& [a, b] : f.saved)
    if (a <= addr && end <= b) return true;
  if (f.journal_end == 0) {
    const std::uint64_t length = f.committed;
    if (!append_record(f, kLengthRecord, reinterpret_cast<const unsigned char*>(&length), sizeof length)) return false;
  }
  if (!append_record(f, addr, nullptr, end - addr)) return false;
  f.saved.emplace_back(addr, end);
  return true;
}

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
  if (!info || !info->file) return nullptr;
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
  file->f = info->file;
  file->f->fd = fd;
  file->f->eoa = 0;
  file->f->eof = static_cast<haddr_t>(st.st_size);
  return &file->pub;
}

herr_t close_file(H5FD_t* file) {
  auto* f = reinterpret_cast<OpenFile*>(file);
  const int status = ::close(f->f->fd);
  f->f->fd = -1;
  delete f;
  return status < 0 ? -1 : 0;
}

int compare(const H5FD_t* a, const H5FD_t* b) {
  const JournaledFile* x = &of(a);
  const JournaledFile* y = &of(b);
  return x < y ? -1 : (x > y ? 1 : 0);
}

herr_t query(const H5FD_t* /*file*/, unsigned long* flags) {  // as the default driver
  *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
           H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_POSIX_COMPAT_HANDLE | H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
  return 0;
}

haddr_t get_eoa(const H5FD_t* file, H5FD_mem_t /*type*/) { return of(file).eoa; }

herr_t set_eoa(H5FD_t* file, H5FD_mem_t /*type*/, haddr_t addr) {
  of(file).eoa = addr;
  return 0;
}

haddr_t get_eof(const H5FD_t* file, H5FD_mem_t /*type*/) { return of(file).eof; }

herr_t get_handle(H5FD_t* file, hid_t /*fapl*/, void** handle) {
  *handle = &of(file).fd;
  return 0;
}

herr_t read_block(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t addr, size_t size, void* buffer) {
  const JournaledFile& f = of(file);
  if (addr + size > f.eoa) return -1;
  return pread_all(f.fd, static_cast<unsigned char*>(buffer), size, addr) ? 0 : -1;
}

herr_t write_block(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t addr, size_t size, const void* buffer) {
  JournaledFile& f = of(file);
  if (addr + size > f.eoa) return -1;
  if (!journal_old_bytes(f, addr, size)) return -1;
  if (!pwrite_all(f.fd, static_cast<const unsigned char*>(buffer), size, addr)) return -1;
  f.eof = std::max<haddr_t>(f.eof, addr + size);
  return 0;
}

herr_t flush(H5FD_t* /*file*/, hid_t /*dxpl*/, hbool_t /*closing*/) { return 0; }

// HDF5 calls this at every flush, after the superblock is written. As the default driver the
// file grows to its allocation; it shrinks to it only at the close (before that the room
// reserve_room() took stays), and what a shrink cuts off is journaled first.
herr_t truncate(H5FD_t* file, hid_t /*dxpl*/, hbool_t closing) {
  JournaledFile& f = of(file);
  if (f.eof == f.eoa || (f.eof > f.eoa && !closing)) return 0;
  // (What lies past `committed` is unreferenced at the checkpoint: journal_old_bytes skips it.)
  if (f.eoa < f.eof && !journal_old_bytes(f, f.eoa, f.eof - f.eoa)) return -1;
  if (::ftruncate(f.fd, static_cast<off_t>(f.eoa)) < 0) return -1;
  f.eof = f.eoa;
  return 0;
}

H5FD_class_t make_class() {
  H5FD_class_t c{};
#ifdef H5FD_CLASS_VERSION  // HDF5 1.14 (Debian 13): H5FDregister checks the struct's version; ids below 256 are HDF5's
  c.version = H5FD_CLASS_VERSION;
  c.value = static_cast<H5FD_class_value_t>(H5_VFD_RESERVED + 245);
#endif
  c.name = "deltasim_journaling";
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
  static std::mutex mutex;  // files are made on several threads (HDF5 serialises only its own calls)
  static hid_t id = H5I_INVALID_HID;
  const std::lock_guard<std::mutex> lock(mutex);
  if (id < 0 || H5Iis_valid(id) <= 0) id = H5FDregister(&cls);  // again after an H5close()
  return id;
}

/// The same lock the writer holds on its file (ReplacingFile): refuses a file still being written.
bool lock_exclusively(int fd) {
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  return ::fcntl(fd, F_OFD_SETLK, &lock) == 0;
}

}  // namespace

herr_t use_journaling_driver(hid_t fapl, JournaledFile& file) {
  const DriverInfo info{&file};
  const hid_t id = driver_id();
  return id < 0 ? -1 : H5Pset_driver(fapl, id, &info);
}

int reserve_room(JournaledFile& f, unsigned long long bytes) {
  const haddr_t target = f.eoa + bytes;
  if (target > f.eof) {
    // fallocate(2) takes the blocks; where the file system cannot, writes report their own errors.
    if (::fallocate(f.fd, 0, static_cast<off_t>(f.eof), static_cast<off_t>(target - f.eof)) == 0) {
      f.eof = target;
    } else if (is_full_disk(errno)) {
      return errno;
    }
  }
  if (f.journal_fd >= 0 && ::fallocate(f.journal_fd, FALLOC_FL_KEEP_SIZE, 0, kJournalRoom) < 0 && is_full_disk(errno))
    return errno;
  return 0;
}

int commit_checkpoint(JournaledFile& f) {
  if (f.journal_fd >= 0 && f.journal_end > 0) {
    if (::ftruncate(f.journal_fd, 0) < 0) return errno;  // the journal still restores the previous checkpoint
    f.journal_end = 0;
  }
  f.committed = f.eoa;  // what lies past it (the reserved room) nothing refers to yet
  f.saved.clear();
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
  bool has_length = false;
  for (std::uint64_t at = 0;;) {
    std::uint64_t head[2];
    if (at + sizeof head > journal_size || !pread_all(jfd, reinterpret_cast<unsigned char*>(head), sizeof head, at))
      break;
    if (head[1] > journal_size || at + sizeof head + head[1] + sizeof(std::uint64_t) > journal_size)
      break;  // cut short
    Record rec{head[0], std::vector<unsigned char>(head[1])};
    std::uint64_t seal = 0;
    if (!pread_all(jfd, rec.bytes.data(), rec.bytes.size(), at + sizeof head) ||
        !pread_all(jfd, reinterpret_cast<unsigned char*>(&seal), sizeof seal, at + sizeof head + head[1]) ||
        seal != (head[0] ^ head[1] ^ kSeal))
      break;  // cut by the kill: what it saves was never overwritten
    at += sizeof head + head[1] + sizeof seal;
    if (rec.addr == kLengthRecord && rec.bytes.size() == sizeof length) {
      std::memcpy(&length, rec.bytes.data(), sizeof length);
      has_length = true;
      continue;
    }
    records.push_back(std::move(rec));
  }
  ::close(jfd);
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "cannot open '" + path + "'");
  auto fail = [&](const std::string& what) {
    const int error = errno;
    ::close(fd);
    throw std::system_error(error, std::generic_category(), what);
  };
  if (!lock_exclusively(fd)) {
    errno = EBUSY;
    fail("'" + path + "' is being written by another deltasim");
  }
  // Newest first: where a range was saved twice, the older bytes are the ones left.
  for (auto it = records.rbegin(); it != records.rend(); ++it)
    if (!pwrite_all(fd, it->bytes.data(), it->bytes.size(), it->addr)) fail("cannot write '" + path + "'");
  // At least as long as its allocation at the checkpoint (a close may have shortened it).
  struct stat st {};
  if (::fstat(fd, &st) < 0) fail("cannot read '" + path + "'");
  if (has_length && static_cast<std::uint64_t>(st.st_size) < length && ::ftruncate(fd, static_cast<off_t>(length)) < 0)
    fail("cannot resize '" + path + "'");
  if (::fsync(fd) < 0) fail("cannot write '" + path + "'");
  ::close(fd);
  ::unlink(journal.c_str());
  return static_cast<long>(records.size());
}

}  // namespace deltasim
