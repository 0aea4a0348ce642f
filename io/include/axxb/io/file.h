// axxb/io/file.h: whole-file reading and atomic, never-clobbering writing.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "axxb/lie/core.h"

namespace axxb::io {

/// A file that cannot be read or written: what() = "PATH: reason" (the reason includes the
/// system's error text). An InvalidArgument, so the CLI maps it to exit code 2.
class IoError : public InvalidArgument {
 public:
  IoError(std::string path, const std::string& reason);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// A file opened once and read front to back with read(2): a regular file, a pipe or named
/// FIFO, a character device, /dev/stdin. Never memory-mapped, so a file truncated while it is
/// read just ends early (no SIGBUS), and never reopened, so a FIFO's data is read exactly once.
class InputFile {
 public:
  /// Opens `path`. Throws IoError when it is missing, unreadable or a directory.
  explicit InputFile(const std::string& path);
  /// Reads from an already open descriptor (e.g. 0, standard input), which stays open;
  /// `name` is used in messages. Throws IoError when it is a directory.
  InputFile(int fd, std::string name);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// Reads up to `n` bytes into `buf`; returns 0 only at the end of the file. Blocks like
  /// read(2) on pipes. Throws IoError on a read error.
  std::size_t read(char* buf, std::size_t n);
  /// The size fstat reported at open for a regular file, else 0 (a hint: the file may change).
  std::size_t size_hint() const { return size_hint_; }
  const std::string& name() const { return name_; }

 private:
  void check_type();
  int fd_ = -1;
  bool owned_ = false;
  std::size_t size_hint_ = 0;
  std::string name_;
};

/// The whole content of a file (opened once, see InputFile). Throws IoError when the file is
/// missing, a directory or unreadable.
std::string read_file(const std::string& path);

/// Writes `content` to `path` atomically: to a temporary file in the target's directory,
/// flushed to disk (fsync), then rename()d over the target. When `path` is a symbolic link
/// (or a chain of them), the file it finally points to is replaced and the link kept. On any
/// failure the temporary file is removed, an existing target keeps its old content, and
/// IoError is thrown; SIGINT, SIGTERM and SIGHUP during the write also remove the temporary
/// (when the program left those signals at their default action). The new file gets mode
/// 0666 & ~umask (as a plain fopen would), or the old file's mode when it replaces one.
void write_file_atomic(const std::string& path, const std::string& content);

/// Writes a set of files (path, content) as write_file_atomic does, all or none as far as
/// the file system allows: every file is written and flushed under a temporary name first;
/// only then are they renamed into place, in the given order (put the file that marks the set
/// complete last). A failure before the renames removes every temporary and leaves all old
/// files untouched. At most 8 files. Throws IoError (InvalidArgument for more than 8 files).
void write_files_atomic(const std::vector<std::pair<std::string, std::string>>& files);

/// Checks, before any work starts, that write_file_atomic(path, ...) can succeed: the
/// directory of the final target (through symbolic links) exists and a file can be created in
/// it (by creating and removing a temporary file there), and the target, when it exists, is
/// a regular file and not a directory. Throws IoError naming the problem. "-" (stdout) is
/// always accepted.
void check_writable(const std::string& path);

/// Hooks for tests only (deterministic fault injection); empty by default, not thread-safe.
namespace test_seams {
/// Called by InputFile right after a file is opened, before anything is read from it.
void set_after_open(std::function<void(int fd, const std::string& path)> hook);
/// Called before every write(2) of write_file_atomic / write_files_atomic with the final
/// target; a nonzero return makes that write fail with that errno value (e.g. ENOSPC).
void set_before_write(std::function<int(const std::string& target)> hook);
}  // namespace test_seams

}  // namespace axxb::io
