// Tests of whole-file reading and atomic writing (axxb/io/file.h).
#include "axxb/io/file.h"

#include <dirent.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace axxb::io {
namespace {

using ::testing::HasSubstr;

// A fresh directory per test, removed (with its files) at the end.
class TempDir {
 public:
  TempDir() {
    std::string t = ::testing::TempDir() + "/axxb_io_XXXXXX";
    path_ = ::mkdtemp(t.data());
  }
  ~TempDir() {
    for (const std::string& f : files()) std::remove((path_ + "/" + f).c_str());
    ::rmdir(path_.c_str());
  }
  const std::string& path() const { return path_; }
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    DIR* d = ::opendir(path_.c_str());
    if (d == nullptr) return out;
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") out.push_back(n);
    }
    ::closedir(d);
    return out;
  }

 private:
  std::string path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesAndReplaces) {
  TempDir dir;
  const std::string p = dir.path() + "/out.json";
  write_file_atomic(p, "first\n");
  EXPECT_EQ(slurp(p), "first\n");
  write_file_atomic(p, "second, longer content\n");
  EXPECT_EQ(read_file(p), "second, longer content\n");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.json"});  // no temporary left behind
}

TEST(AtomicFile, KeepsTheOldFileMode) {
  TempDir dir;
  const std::string p = dir.path() + "/out.txt";
  write_file_atomic(p, "a");
  ASSERT_EQ(::chmod(p.c_str(), 0640), 0);
  write_file_atomic(p, "b");
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST(AtomicFile, FailureNeverClobbersAndLeavesNoTemporary) {
  TempDir dir;
  // The target is a directory holding a file: the write fails and the file is untouched.
  const std::string sub = dir.path() + "/sub";
  ASSERT_EQ(::mkdir(sub.c_str(), 0755), 0);
  write_file_atomic(sub + "/keep.txt", "precious");
  EXPECT_THROW(write_file_atomic(sub, "new"), IoError);
  EXPECT_EQ(slurp(sub + "/keep.txt"), "precious");
  // A missing directory: IoError naming the path, nothing created.
  try {
    write_file_atomic(dir.path() + "/missing/out.json", "x");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/missing/out.json: cannot create a file in its directory"));
    EXPECT_EQ(e.path(), dir.path() + "/missing/out.json");
  }
  EXPECT_EQ(dir.files(), std::vector<std::string>{"sub"});
  std::remove((sub + "/keep.txt").c_str());
  ::rmdir(sub.c_str());
}

TEST(AtomicFile, UnwritableDirectoryLeavesTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  TempDir dir;
  const std::string p = dir.path() + "/out.json";
  write_file_atomic(p, "old");
  ASSERT_EQ(::chmod(dir.path().c_str(), 0555), 0);
  EXPECT_THROW(write_file_atomic(p, "new"), IoError);
  EXPECT_THROW(check_writable(p), IoError);
  ::chmod(dir.path().c_str(), 0755);
  EXPECT_EQ(slurp(p), "old");
}

TEST(CheckWritable, AcceptsWritablePathsWithoutCreatingThem) {
  TempDir dir;
  check_writable(dir.path() + "/new.json");
  check_writable("-");
  EXPECT_TRUE(dir.files().empty());  // the probe file is removed
  write_file_atomic(dir.path() + "/old.json", "x");
  check_writable(dir.path() + "/old.json");
  EXPECT_EQ(slurp(dir.path() + "/old.json"), "x");
}

TEST(CheckWritable, RejectsBadPathsUpFront) {
  TempDir dir;
  EXPECT_THAT(
      [&] {
        try {
          check_writable(dir.path() + "/no/such/dir/out.json");
        } catch (const IoError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("does not exist"));
  EXPECT_THROW(check_writable(dir.path()), IoError);  // a directory
  EXPECT_THROW(check_writable(""), IoError);
  EXPECT_THROW(check_writable("/proc/version"), IoError);  // exists, but /proc takes no files
}

TEST(ReadFile, ReportsMissingDirectoryAndReadsBinary) {
  TempDir dir;
  EXPECT_THAT(
      [&] {
        try {
          read_file(dir.path() + "/nope");
        } catch (const IoError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("/nope: cannot open: No such file or directory"));
  EXPECT_THROW(read_file(dir.path()), IoError);
  const std::string bin("a\0b\r\n", 5);
  write_file_atomic(dir.path() + "/b", bin);
  EXPECT_EQ(read_file(dir.path() + "/b"), bin);
  EXPECT_EQ(read_file("/dev/null"), "");
}

TEST(AtomicFile, WritesThroughSymbolicLinks) {
  TempDir dir;
  const std::string real = dir.path() + "/real.json";
  write_file_atomic(real, "old");
  ASSERT_EQ(::symlink("real.json", (dir.path() + "/link1").c_str()), 0);  // relative
  ASSERT_EQ(::symlink((dir.path() + "/link1").c_str(), (dir.path() + "/link2").c_str()), 0);
  check_writable(dir.path() + "/link2");
  write_file_atomic(dir.path() + "/link2", "new");
  struct stat st {};
  ASSERT_EQ(::lstat((dir.path() + "/link2").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link was replaced by a file";
  ASSERT_EQ(::lstat((dir.path() + "/link1").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(slurp(real), "new");
  // A dangling link: the file it names is created.
  ASSERT_EQ(::symlink("later.json", (dir.path() + "/dangling").c_str()), 0);
  write_file_atomic(dir.path() + "/dangling", "made");
  EXPECT_EQ(slurp(dir.path() + "/later.json"), "made");
  ASSERT_EQ(::lstat((dir.path() + "/dangling").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(dir.files().size(), 5u);  // no temporary left behind
}

TEST(AtomicFile, WritesTheLongestLegalName) {
  TempDir dir;
  for (const size_t n : {243, 244, 252, 255}) {  // "." + name + ".tmp.XXXXXX" fits up to 243
    const std::string p = dir.path() + "/" + std::string(n, 'n');
    check_writable(p);
    write_file_atomic(p, "x");
    EXPECT_EQ(slurp(p), "x") << n;
    write_file_atomic(p, "y");  // and replaces it
    EXPECT_EQ(slurp(p), "y") << n;
    std::remove(p.c_str());
  }
  EXPECT_TRUE(dir.files().empty());
}

// SIGTERM (or SIGINT) in the middle of a write removes the temporary, then ends the process by
// that signal as before. The write seam raises it deterministically after the first 1 MiB.
TEST(AtomicFile, AFatalSignalDuringTheWriteRemovesTheTemporary) {
  for (const int sig : {SIGTERM, SIGINT}) {
    TempDir dir;
    const std::string p = dir.path() + "/big.tum";
    write_file_atomic(p, "old");
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      int calls = 0;
      test_seams::set_before_write([&](const std::string&) {
        if (++calls == 2) ::raise(sig);
        return 0;
      });
      write_file_atomic(p, std::string(size_t{4} << 20, 'x'));
      _exit(0);  // not reached when the signal works
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(dir.files(), std::vector<std::string>{"big.tum"}) << "a temporary was left";
    EXPECT_EQ(slurp(p), "old");
  }
}

TEST(AtomicFileSet, AFailedWriteLeavesTheOldSetAndNoTemporary) {
  TempDir dir;
  const std::string a = dir.path() + "/a", b = dir.path() + "/b", c = dir.path() + "/c";
  write_files_atomic({{a, "a1"}, {b, "b1"}, {c, "c1"}});
  EXPECT_EQ(slurp(a) + slurp(b) + slurp(c), "a1b1c1");
  test_seams::set_before_write([&](const std::string& target) { return target == b ? ENOSPC : 0; });
  try {
    write_files_atomic({{a, "a2"}, {b, "b2"}, {c, "c2"}});
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), b + ": cannot write: " + std::strerror(ENOSPC));
  }
  test_seams::set_before_write(nullptr);
  EXPECT_EQ(slurp(a) + slurp(b) + slurp(c), "a1b1c1");
  EXPECT_EQ(dir.files().size(), 3u);
  write_files_atomic({{a, "a3"}, {b, "b3"}, {c, "c3"}});
  EXPECT_EQ(slurp(a) + slurp(b) + slurp(c), "a3b3c3");
}

}  // namespace
}  // namespace axxb::io
