#pragma once
// An HDF5 file driver (POSIX reads and writes, like the default sec2 driver) whose end of
// allocation, the size the superblock records, runs ahead of the data by a reservation.
//
// Why: HDF5 flushes the objects' metadata before the superblock. With the default driver, a kill
// between the two leaves chunk indices that point past the recorded end, and readers refuse the
// data ("addr overflow"). Here the recorded end is moved ahead (and the disk space taken) at each
// checkpoint, so everything allocated until the next checkpoint lies inside what the superblock
// on disk already records. The file stays an ordinary HDF5 file for any reader.
//
// And a kill inside a flush: HDF5 then has rewritten some of the blocks a flush changes and not
// others (a B-tree node that points to one not yet written). So before a block that existed at
// the last checkpoint is first overwritten, its old bytes go to an undo journal beside the file;
// each checkpoint ends by emptying the journal. recover_partial() plays a non-empty journal back,
// which gives the file exactly as it was at its last checkpoint.

#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

namespace deltasim {

/// One file's allocation state, owned by the writer, shared with the driver's callbacks.
struct Reservation {
  haddr_t used = 0;      ///< end of what HDF5 has allocated
  haddr_t recorded = 0;  ///< the end of allocation HDF5 sees (and writes in the superblock), >= used
  haddr_t eof = 0;       ///< the file's size on disk, >= recorded
  bool exact = true;     ///< recorded follows used (at the start, and from finish() on)
  bool overrun = false;  ///< an allocation went past the reservation (unsafe until the next checkpoint)
  int fd = -1;
  int journal_fd = -1;    ///< the undo journal, or -1 (no journal)
  haddr_t committed = 0;  ///< end of the allocation at the last checkpoint: blocks below it are journaled
  haddr_t committed_eof = 0;  ///< the file's size then (the close shortens it; a recovery lengthens it back)
  haddr_t journal_end = 0;
  std::vector<std::pair<haddr_t, haddr_t>> saved;  ///< ranges journaled since the last checkpoint
  int journal_error = 0;  ///< errno of a failed journal write (the block was then not written)
};

/// `fapl` uses the reserving driver on `reservation` (which must outlive the file). Returns
/// H5Pset_driver's status.
herr_t use_reserving_driver(hid_t fapl, Reservation& reservation);

/// Records `bytes` beyond the data as allocated and takes them on disk. Returns 0 or the errno
/// of a full disk (ENOSPC, EDQUOT, EFBIG). Call H5Fincrement_filesize(file, 0) and flush after it:
/// that writes the superblock with the new end.
int reserve_ahead(Reservation& reservation, unsigned long long bytes);

/// The file as it is now is the one to recover to: empties the journal. Returns 0 or an errno.
int commit_checkpoint(Reservation& reservation);

/// The undo journal's name for HDF5 file `path`.
std::string journal_path(const std::string& path);

/// Plays back `path`'s undo journal, if it has one, and removes it. Returns the number of blocks
/// restored. Throws std::system_error when the file or the journal cannot be read or written.
long recover_journal(const std::string& path);

/// From now on the recorded end is the data's end (before the file's last flush and close, so the
/// file ends where its data ends). Call H5Fincrement_filesize(file, 0) after it.
void end_reservation(Reservation& reservation);

}  // namespace deltasim
