// axxb/io/file.h: whole-file reading and atomic, never-clobbering writing.
#pragma once

#include <string>
#include <string_view>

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

/// A read-only view of a whole file: memory-mapped when it is a regular file (no copy), else
/// read into memory (pipes, /dev/stdin, /proc files). Throws IoError as read_file.
class MappedFile {
 public:
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
  std::string copy_;
};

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
