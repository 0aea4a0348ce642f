// Whole-file reading and atomic writing (POSIX: open/read/fstat/mkstemp/fsync/rename).
#include "axxb/io/file.h"

#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>

namespace axxb::io {

IoError::IoError(std::string path, const std::string& reason)
    : InvalidArgument(path + ": " + reason), path_(std::move(path)) {}

namespace {

std::string errno_text(int err) { return std::strerror(err); }

std::function<void(int, const std::string&)>& after_open_hook() {
  static std::function<void(int, const std::string&)> hook;
  return hook;
}

std::function<int(const std::string&)>& before_write_hook() {
  static std::function<int(const std::string&)> hook;
  return hook;
}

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

// Linux's own limit on symbolic links followed in one lookup (MAXSYMLINKS).
constexpr int kMaxSymlinkHops = 40;

// The file a write to `path` must replace: `path` itself, or, when its last component is a
// symbolic link, the file the chain of links finally names (which need not exist yet).
// Renaming over the link itself would turn it into a regular file and leave its target stale.
std::string final_target(const std::string& path) {
  std::string p = path;
  for (int hop = 0; hop < kMaxSymlinkHops; ++hop) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    std::string link(static_cast<size_t>(st.st_size > 0 ? st.st_size : PATH_MAX) + 1, '\0');
    const ssize_t n = ::readlink(p.c_str(), link.data(), link.size());
    if (n < 0) throw IoError(path, "cannot read the symbolic link " + p + ": " + errno_text(errno));
    link.resize(static_cast<size_t>(n));
    p = link.front() == '/' ? link : directory_of(p) + "/" + link;
  }
  throw IoError(path, "cannot follow the symbolic link: " + errno_text(ELOOP));
}

// The suffix mkstemp fills in, and the short name used when "." + base + it would not fit in
// one directory entry (a legal 250-byte output name must still be writable).
constexpr const char* kTempSuffix = ".tmp.XXXXXX";
constexpr const char* kShortTempName = ".axxb.tmp.XXXXXX";

// The temporary sits in the target's directory because rename() is atomic only within one
// file system; the leading dot keeps it out of globs while it exists.
std::string temp_template(const std::string& target) {
  std::string dir = directory_of(target);
  if (dir.back() != '/') dir += '/';
  const std::string base = base_of(target);
  if (1 + base.size() + std::strlen(kTempSuffix) > NAME_MAX) return dir + kShortTempName;
  return dir + "." + base + kTempSuffix;
}

mode_t current_umask() {
  // umask() can only be read by setting it; restore it immediately (single-threaded CLI use,
  // and a race would only change the new file's mode bits).
  const mode_t old = ::umask(022);
  ::umask(old);
  return old;
}

// ---- Temporaries removed by a fatal signal -------------------------------------------------
// The handler may only use async-signal-safe calls, so the paths live in preallocated
// buffers, each published by its flag after the path is complete.

// write_files_atomic's largest set; simulate writes 3 files at once.
constexpr int kMaxPendingTemps = 8;
char g_temp_paths[kMaxPendingTemps][PATH_MAX];
volatile std::sig_atomic_t g_temp_used[kMaxPendingTemps];
std::mutex g_temp_mutex;

// Signals that end a CLI run from the terminal or a supervisor; their default action is to
// terminate, which skips every destructor.
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void remove_temps_and_reraise(int sig) {
  const int saved_errno = errno;
  for (int i = 0; i < kMaxPendingTemps; ++i) {
    if (g_temp_used[i]) ::unlink(g_temp_paths[i]);
  }
  // The default action, raised again: the process ends by the same signal (exit status 128+N
  // in a shell), as it would have without this handler. The signal stays blocked until return.
  ::signal(sig, SIG_DFL);
  ::raise(sig);
  errno = saved_errno;
}

void install_cleanup_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int sig : kCleanupSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      // A program with its own handler (or ignoring the signal) decides what the signal does.
      if (!(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_DFL) {
        struct sigaction sa {};
        sa.sa_handler = remove_temps_and_reraise;
        sigemptyset(&sa.sa_mask);
        ::sigaction(sig, &sa, nullptr);
      }
    }
  });
}

// Registers a temporary path for removal on a fatal signal; unregisters on destruction.
class TempRegistration {
 public:
  explicit TempRegistration(const std::string& path) {
    if (path.size() >= PATH_MAX) return;  // mkstemp would have failed already
    install_cleanup_handlers();
    const std::lock_guard<std::mutex> lock(g_temp_mutex);
    for (int i = 0; i < kMaxPendingTemps; ++i) {
      if (g_temp_used[i]) continue;
      std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
      g_temp_used[i] = 1;
      slot_ = i;
      return;
    }
  }
  ~TempRegistration() {
    if (slot_ < 0) return;
    const std::lock_guard<std::mutex> lock(g_temp_mutex);
    g_temp_used[slot_] = 0;
  }
  TempRegistration(const TempRegistration&) = delete;
  TempRegistration& operator=(const TempRegistration&) = delete;

 private:
  int slot_ = -1;
};

// 1 MiB per write(2): few enough calls not to matter, and a large file is still written in
// pieces that a failure (or a test seam) can interrupt midway.
constexpr size_t kWriteChunk = size_t{1} << 20;

// A temporary file's name, removed from the directory on destruction unless disarmed (after
// it was renamed into place).
struct TempName {
  std::string path;
  bool armed = false;
  ~TempName() {
    if (armed) ::unlink(path.c_str());
  }
};

// One file of a set being written: its temporary, created, filled and flushed, but not yet
// renamed. Destroying it (also when its constructor throws) removes the temporary unless
// commit() renamed it.
class PendingFile {
 public:
  PendingFile(const std::string& path, const std::string& content) : path_(path) {
    if (path.empty()) throw IoError(path, "empty output path");
    target_ = final_target(path);
    struct stat old {};
    const bool exists = ::stat(target_.c_str(), &old) == 0;
    if (exists && S_ISDIR(old.st_mode)) throw IoError(path, "is a directory");
    tmp_.path = temp_template(target_);
    Fd fd(::mkstemp(tmp_.path.data()));
    if (fd.get() < 0)
      throw IoError(path, "cannot create a file in its directory: " + errno_text(errno));
    tmp_.armed = true;
    registration_ = std::make_unique<TempRegistration>(tmp_.path);
    const mode_t mode = exists ? (old.st_mode & 07777) : (0666 & ~current_umask());
    if (::fchmod(fd.get(), mode) != 0) fail("cannot set the file mode", errno);
    write_all(fd.get(), content);
    if (::fsync(fd.get()) != 0) fail("cannot flush to disk", errno);
    if (::close(fd.release()) != 0) fail("cannot close", errno);
  }
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  void commit() {
    if (::rename(tmp_.path.c_str(), target_.c_str()) != 0)
      fail("cannot rename the temporary file into place", errno);
    tmp_.armed = false;
  }

 private:
  [[noreturn]] void fail(const std::string& what, int err) {
    throw IoError(path_, what + ": " + errno_text(err));
  }
  void write_all(int fd, const std::string& content) {
    const char* p = content.data();
    size_t left = content.size();
    while (left > 0) {
      const int injected = before_write_hook() ? before_write_hook()(target_) : 0;
      if (injected != 0) fail("cannot write", injected);
      const ssize_t put = ::write(fd, p, std::min(left, kWriteChunk));
      if (put < 0) {
        if (errno == EINTR) continue;
        fail("cannot write", errno);
      }
      p += put;
      left -= static_cast<size_t>(put);
    }
  }

  std::string path_, target_;
  // Declared before tmp_, so destroyed after it: the temporary is unlinked while the signal
  // handler still knows it.
  std::unique_ptr<TempRegistration> registration_;
  TempName tmp_;
};

}  // namespace

InputFile::InputFile(const std::string& path) : owned_(true), name_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw IoError(path, "cannot open: " + errno_text(errno));
  check_type();
  if (after_open_hook()) after_open_hook()(fd_, path);
}

InputFile::InputFile(int fd, std::string name) : fd_(fd), owned_(false), name_(std::move(name)) {
  check_type();
}

void InputFile::check_type() {
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    if (owned_) ::close(fd_);
    throw IoError(name_, "cannot stat: " + errno_text(err));
  }
  if (S_ISDIR(st.st_mode)) {
    if (owned_) ::close(fd_);
    throw IoError(name_, "is a directory, not a pose file");
  }
  if (S_ISREG(st.st_mode) && st.st_size > 0) size_hint_ = static_cast<size_t>(st.st_size);
}

InputFile::~InputFile() {
  if (owned_ && fd_ >= 0) ::close(fd_);
}

size_t InputFile::read(char* buf, size_t n) {
  for (;;) {
    const ssize_t got = ::read(fd_, buf, n);
    if (got >= 0) return static_cast<size_t>(got);
    if (errno != EINTR) throw IoError(name_, "cannot read: " + errno_text(errno));
  }
}

std::string read_file(const std::string& path) {
  InputFile in(path);
  // Straight into the string (no bounce buffer), sized from fstat for a regular file; keep
  // reading past that size (the file may grow, or be a pipe) until EOF.
  std::string data(in.size_hint() > 0 ? in.size_hint() + 1 : size_t{1} << 16, '\0');
  size_t used = 0;
  for (;;) {
    if (used == data.size()) data.resize(2 * data.size());
    const size_t got = in.read(&data[used], data.size() - used);
    if (got == 0) break;
    used += got;
  }
  data.resize(used);
  return data;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  PendingFile file(path, content);
  file.commit();
}

void write_files_atomic(const std::vector<std::pair<std::string, std::string>>& files) {
  if (files.size() > static_cast<size_t>(kMaxPendingTemps)) {
    throw InvalidArgument("write_files_atomic: " + std::to_string(files.size()) +
                          " files, at most " + std::to_string(kMaxPendingTemps));
  }
  std::vector<std::unique_ptr<PendingFile>> pending;
  for (const auto& [path, content] : files) {
    pending.push_back(std::make_unique<PendingFile>(path, content));
  }
  for (const auto& p : pending) p->commit();
}

void check_writable(const std::string& path) {
  if (path == "-") return;
  if (path.empty()) throw IoError(path, "empty output path");
  const std::string target = final_target(path);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw IoError(path, "output path is a directory");
    if (!S_ISREG(st.st_mode)) throw IoError(path, "output path is not a regular file");
  }
  const std::string dir = directory_of(target);
  struct stat dst {};
  if (::stat(dir.c_str(), &dst) != 0) {
    throw IoError(path, "output directory " + dir + " does not exist: " + errno_text(errno));
  }
  if (!S_ISDIR(dst.st_mode)) throw IoError(path, "output directory " + dir + " is not a directory");
  // access() does not see read-only mounts or some ACLs; creating the temporary that the real
  // write would create is the only reliable test.
  std::string tmp = temp_template(target);
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    throw IoError(path,
                  "cannot create files in output directory " + dir + ": " + errno_text(errno));
  }
  ::close(fd);
  ::unlink(tmp.c_str());
}

namespace test_seams {
void set_after_open(std::function<void(int, const std::string&)> hook) {
  after_open_hook() = std::move(hook);
}
void set_before_write(std::function<int(const std::string&)> hook) {
  before_write_hook() = std::move(hook);
}
}  // namespace test_seams

}  // namespace axxb::io
