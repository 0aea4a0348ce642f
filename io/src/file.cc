// Whole-file reading and atomic writing (POSIX: open/fstat/mkstemp/fsync/rename).
#include "axxb/io/file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

namespace axxb::io {

IoError::IoError(std::string path, const std::string& reason)
    : InvalidArgument(path + ": " + reason), path_(std::move(path)) {}

namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Closes a descriptor on every path out of a function.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

std::string directory_of(const std::string& path) {
  const std::string::size_type slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const std::string::size_type slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The temporary sits in the target's directory because rename() is atomic only within one
// file system; the leading dot keeps it out of globs while it exists.
std::string temp_template(const std::string& path) {
  std::string dir = directory_of(path);
  if (dir.back() != '/') dir += '/';
  return dir + "." + base_of(path) + ".tmp.XXXXXX";
}

mode_t current_umask() {
  // umask() can only be read by setting it; restore it immediately (single-threaded CLI use,
  // and a race would only change the new file's mode bits).
  const mode_t old = ::umask(022);
  ::umask(old);
  return old;
}

}  // namespace

std::string read_file(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw IoError(path, "cannot open: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw IoError(path, "cannot stat: " + errno_text(errno));
  if (S_ISDIR(st.st_mode)) throw IoError(path, "is a directory, not a pose file");
  // Read straight into the string (no bounce buffer): for a regular file, size it from fstat
  // and fill it; keep reading past that size (the file may grow, or be a pipe) until EOF.
  std::string data;
  size_t used = 0;
  data.resize(S_ISREG(st.st_mode) && st.st_size > 0 ? static_cast<size_t>(st.st_size) + 1
                                                    : size_t{1} << 16);
  for (;;) {
    if (used == data.size()) data.resize(2 * data.size());
    const ssize_t got = ::read(fd.get(), &data[used], data.size() - used);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      throw IoError(path, "cannot read: " + errno_text(errno));
    }
    used += static_cast<size_t>(got);
  }
  data.resize(used);
  return data;
}

MappedFile::MappedFile(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw IoError(path, "cannot open: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw IoError(path, "cannot stat: " + errno_text(errno));
  if (S_ISDIR(st.st_mode)) throw IoError(path, "is a directory, not a pose file");
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd.get(), 0);
    if (p != MAP_FAILED) {
      ::madvise(p, static_cast<size_t>(st.st_size), MADV_SEQUENTIAL);
      data_ = static_cast<const char*>(p);
      size_ = static_cast<size_t>(st.st_size);
      mapped_ = true;
      return;
    }
  }
  // Not mappable (pipe, character device, empty or special file): read it instead.
  copy_ = read_file(path);
  data_ = copy_.data();
  size_ = copy_.size();
}

MappedFile::~MappedFile() {
  if (mapped_) ::munmap(const_cast<char*>(data_), size_);
}

void write_file_atomic(const std::string& path, const std::string& content) {
  if (path.empty()) throw IoError(path, "empty output path");
  struct stat old {};
  const bool exists = ::stat(path.c_str(), &old) == 0;
  if (exists && S_ISDIR(old.st_mode)) throw IoError(path, "is a directory");
  std::string tmp = temp_template(path);
  Fd fd(::mkstemp(tmp.data()));
  if (fd.get() < 0)
    throw IoError(path, "cannot create a file in its directory: " + errno_text(errno));
  // From here on, any failure removes the temporary and leaves `path` untouched.
  auto fail = [&](const std::string& what) {
    const int err = errno;
    ::close(fd.release());
    ::unlink(tmp.c_str());
    throw IoError(path, what + ": " + errno_text(err));
  };
  const mode_t mode = exists ? (old.st_mode & 07777) : (0666 & ~current_umask());
  if (::fchmod(fd.get(), mode) != 0) fail("cannot set the file mode");
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t put = ::write(fd.get(), p, left);
    if (put < 0) {
      if (errno == EINTR) continue;
      fail("cannot write");
    }
    p += put;
    left -= static_cast<size_t>(put);
  }
  if (::fsync(fd.get()) != 0) fail("cannot flush to disk");
  if (::close(fd.release()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(path, "cannot close: " + errno_text(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(path, "cannot rename the temporary file into place: " + errno_text(err));
  }
}

void check_writable(const std::string& path) {
  if (path == "-") return;
  if (path.empty()) throw IoError(path, "empty output path");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw IoError(path, "output path is a directory");
    if (!S_ISREG(st.st_mode)) throw IoError(path, "output path is not a regular file");
  }
  const std::string dir = directory_of(path);
  struct stat dst {};
  if (::stat(dir.c_str(), &dst) != 0) {
    throw IoError(path, "output directory " + dir + " does not exist: " + errno_text(errno));
  }
  if (!S_ISDIR(dst.st_mode)) throw IoError(path, "output directory " + dir + " is not a directory");
  // access() does not see read-only mounts or some ACLs; creating the temporary that the real
  // write would create is the only reliable test.
  std::string tmp = temp_template(path);
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    throw IoError(path,
                  "cannot create files in output directory " + dir + ": " + errno_text(errno));
  }
  ::close(fd);
  ::unlink(tmp.c_str());
}

}  // namespace axxb::io
