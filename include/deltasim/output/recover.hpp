#pragma once
// A killed writer's file back to its last checkpoint.

#include <string>

namespace deltasim {

struct RecoveredFile {
  long restored_blocks = 0;  ///< blocks the undo journal put back (0: the file was whole already)
  std::string status;        ///< root attribute `status` ("incomplete" after a kill)
  long long samples = -1;    ///< root attribute `samples`, -1 where the file has none (study files)
  double t_end = 0;          ///< root attribute `t_end`
};

/// The undo journal a writer keeps beside `path` (PATH.journal). Not empty when HDF5 has rewritten
/// blocks since the last checkpoint (inside a checkpoint's flush, or a cache eviction between two).
std::string journal_file(const std::string& path);

/// Plays back the undo journal a killed run left beside `path` (PATH.journal), if not empty, and
/// checks that the file opens: the file is then exactly its last checkpoint. Refuses a file
/// another deltasim is still writing. `path` is what the run was writing, usually
/// OUT.partial. Throws OutputError when nothing can be recovered (a kill before the first
/// checkpoint) or the files cannot be read or written.
RecoveredFile recover_partial(const std::string& path);

}  // namespace deltasim
