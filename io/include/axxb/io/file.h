// axxb/io/file.h: whole-file reading and atomic, never-clobbering writing.
#pragma once

#include <string>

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

/// The whole content of a regular file. Throws IoError when the file is missing, not a regular
/// file (e.g. a directory) or unreadable.
std::string read_file(const std::string& path);

/// Writes `content` to `path` atomically: to a temporary file in the same directory, flushed
/// to disk (fsync), then rename()d over `path`. On any failure the temporary file is removed,
/// an existing `path` keeps its old content, and IoError is thrown. The new file gets mode
/// 0666 & ~umask (as a plain fopen would), or the old file's mode when it replaces one.
void write_file_atomic(const std::string& path, const std::string& content);

/// Checks, before any work starts, that write_file_atomic(path, ...) can succeed: the
/// directory exists and a file can be created in it (by creating and removing a temporary
/// file there), and `path`, when it exists, is a regular file and not a directory.
/// Throws IoError naming the problem. "-" (stdout) is always accepted.
void check_writable(const std::string& path);

}  // namespace axxb::io
