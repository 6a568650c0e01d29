#pragma once
// An output file that never destroys what it replaces: the new content goes to `TARGET.partial`
// beside the target, locked so that a second writer is refused, and is renamed over the target
// only when committed (at the end of a run, or when it was interrupted). A kill -9 or a crash
// leaves the old target untouched and the `.partial` with what was flushed.
#include <filesystem>
#include <string>
#include <vector>

#include "deltasim/output/output_error.hpp"

namespace deltasim {

class ReplacingFile {
 public:
  /// Refuses (OutputError) a target that is one of `inputs` (also through `..`, symlinks or hard
  /// links), a target that is a directory, and a target another process is writing.
  ReplacingFile(const std::filesystem::path& target, const std::vector<std::filesystem::path>& inputs);
  ~ReplacingFile();  ///< without commit(): the target stays as it was, the .partial is kept
  ReplacingFile(const ReplacingFile&) = delete;
  ReplacingFile& operator=(const ReplacingFile&) = delete;

  const std::string& target() const { return target_; }
  const std::string& temporary() const { return temporary_; }

  /// Removes the temporary (a file that never held anything worth keeping).
  void discard();
  /// fsync (when `durable`), rename over the target, fsync the directory. Throws OutputError.
  void commit(bool durable = true);
  bool committed() const { return committed_; }

 private:
  void close_descriptor();
  std::string target_, temporary_;
  int fd_ = -1;  // holds the lock on the temporary for the writer's lifetime
  bool committed_ = false;
};

/// Throws OutputError when `output` is one of `inputs` (also through `..`, symlinks or hard links).
void refuse_output_over_inputs(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs);

/// Whether two paths are one file: by identity (links) or by name (another spelling, or a file
/// not made yet).
bool same_path(const std::filesystem::path& a, const std::filesystem::path& b);

/// The message of a write that failed for lack of room, naming the file.
std::string disk_full_message(const std::string& target);
/// ENOSPC, EDQUOT or EFBIG (a file-size limit counts as a full disk).
bool is_full_disk(int error);

}  // namespace deltasim
