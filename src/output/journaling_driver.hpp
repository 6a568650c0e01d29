#pragma once
// An HDF5 file driver (POSIX reads and writes, and allocation, as the default sec2 driver) that
// keeps an undo journal, so that a kill at any instant leaves a file that can be brought back to
// its last checkpoint.
//
// Why: HDF5 writes the blocks a flush changes one at a time, the objects first and the superblock
// last, and its metadata cache may write some between flushes. A kill in the middle leaves some
// new blocks and some old (a B-tree node that points to one not yet written; a chunk past the end
// the superblock records). So before a block that existed at the last checkpoint is first
// overwritten (or cut off by a truncation), its old bytes go to PATH.journal; each checkpoint ends
// by emptying the journal. recover_journal() plays a non-empty journal back, which gives the file
// exactly as it was at its last checkpoint; with an empty journal the file is that already. The
// file stays an ordinary HDF5 file for any reader.

#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

namespace deltasim {

/// One file's state, owned by the writer, shared with the driver's callbacks.
struct JournaledFile {
  int fd = -1;
  haddr_t eoa = 0;        ///< HDF5's end of allocation
  haddr_t eof = 0;        ///< the file's size on disk
  int journal_fd = -1;    ///< the undo journal, or -1 (no journal: plain sec2 behaviour)
  haddr_t committed = 0;  ///< the allocation at the last checkpoint: bytes below it are journaled
  haddr_t journal_end = 0;
  std::vector<std::pair<haddr_t, haddr_t>> saved;  ///< ranges journaled since the last checkpoint
  int journal_error = 0;                           ///< errno of a failed journal write (the block was then not written)
};

/// `fapl` uses the journaling driver on `file` (which must outlive the HDF5 file). Returns
/// H5Pset_driver's status.
herr_t use_journaling_driver(hid_t fapl, JournaledFile& file);

/// Takes `bytes` on disk beyond the allocation, and room for the journal, so that a full disk
/// shows here and not mid-write. Returns 0 or the errno of a full disk (ENOSPC, EDQUOT, EFBIG).
int reserve_room(JournaledFile& file, unsigned long long bytes);

/// The file as it is on disk now is the one to recover to: empties the journal. Returns 0 or an
/// errno (the journal then still restores the previous checkpoint).
int commit_checkpoint(JournaledFile& file);

/// The undo journal's name for HDF5 file `path`.
std::string journal_path(const std::string& path);

/// Plays back `path`'s undo journal, if it has one, and removes it. Returns the number of blocks
/// restored. Throws std::system_error when the file or the journal cannot be read or written,
/// or when another process holds the file's lock (a writer still at work).
long recover_journal(const std::string& path);

}  // namespace deltasim
