// Tests of whole-file reading and atomic writing (axxb/io/file.h).
#include "axxb/io/file.h"

#include <dirent.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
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

}  // namespace
}  // namespace axxb::io
