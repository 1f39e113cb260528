#include "base/file_lock.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <memory>

#include "base/error.h"
#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;

TEST(FileLock, WritesHostAndPidAndRemovesTheFileOnRelease) {
  const std::string path = test::fresh_dir("lock_basic") + "/x.lock";
  {
    FileLock lock(path);
    EXPECT_EQ(test::read_file(path), host_name() + " " + std::to_string(::getpid()) + "\n");
  }
  EXPECT_FALSE(fs::exists(path));
  FileLock again(path);  // free once released
}

// flock locks an open file description: a second open, even in this
// process, is a second writer.
TEST(FileLock, ASecondLockIsBusyNamingTheHolder) {
  const std::string path = test::fresh_dir("lock_busy") + "/x.lock";
  FileLock lock(path);
  try {
    FileLock second(path);
    FAIL() << "a second lock was taken";
  } catch (const FileLockBusy& e) {
    EXPECT_EQ(e.host(), host_name());
    EXPECT_EQ(e.pid(), long(::getpid()));
    EXPECT_NE(std::string(e.what()).find(path + ": locked by pid " + std::to_string(::getpid())),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(path));  // the holder's file is left alone
}

TEST(FileLock, AFileNobodyLocksIsNotALock) {
  const std::string path = test::write_file("lock_stale/x.lock", "gone 123\n");
  FileLock lock(path);
  EXPECT_EQ(test::read_file(path), host_name() + " " + std::to_string(::getpid()) + "\n");
}

TEST(FileLock, AnUnlockableFileIsAnInputError) {
  EXPECT_THROW(FileLock(test::temp_dir() + "/no/such/dir/x.lock"), InputError);
}

// What is at the lock's path and is not a regular file is refused (exit 2)
// and left as it was: the old code followed a link and overwrote its
// target (and removed the link on a write error), and blocked on a FIFO.
std::string refusal(const std::string& path) {
  try {
    FileLock lock(path);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "taken";
}

TEST(FileLock, ALinkAtThePathIsRefusedAndItsTargetKept) {
  const std::string dir = test::fresh_dir("lock_link");
  const std::string target = test::write_file("lock_link/data.csv", "precious,data\n");
  const std::string path = dir + "/x.lock";
  fs::create_symlink("data.csv", path);
  EXPECT_EQ(refusal(path),
            path + ": is not a regular file (a symbolic link): not using it as a lock file");
  EXPECT_EQ(test::read_file(target), "precious,data\n");
  EXPECT_TRUE(fs::is_symlink(path));
  // A dangling one creates nothing at its target.
  fs::create_symlink("nowhere", dir + "/y.lock");
  EXPECT_NE(refusal(dir + "/y.lock").find("a symbolic link"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/nowhere"));
}

TEST(FileLock, AFifoAtThePathIsRefusedAndKept) {
  const std::string path = test::fresh_dir("lock_fifo") + "/x.lock";
  ASSERT_EQ(::mkfifo(path.c_str(), 0644), 0);
  EXPECT_EQ(
      refusal(path),
      path + ": is not a regular file (a FIFO, device or socket): not using it as a lock file");
  EXPECT_TRUE(fs::is_fifo(path));
  const std::string dir = test::fresh_dir("lock_dir") + "/x.lock";
  fs::create_directory(dir);
  EXPECT_EQ(refusal(dir),
            dir + ": is not a regular file (a directory): not using it as a lock file");
  EXPECT_TRUE(fs::is_directory(dir));
}

// A lock on a file the holder removed is taken again on the file there now.
TEST(FileLock, ALockOnARemovedFileIsRetaken) {
  const std::string path = test::fresh_dir("lock_removed") + "/x.lock";
  auto first = std::make_unique<FileLock>(path);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);  // as a waiting writer would
  first.reset();                                              // unlinks, then unlocks
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);               // the old inode is free, but gone
  FileLock second(path);                                      // a new file, not the old inode
  EXPECT_TRUE(fs::exists(path));
  ::close(fd);
}

}  // namespace
}  // namespace pmlab
