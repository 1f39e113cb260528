// What pmlab does with what is at an output path (base/output_path.h), and
// AtomicFile applying it: regular files and links to them replaced
// atomically, devices and FIFOs written directly, other kinds refused;
// outputs that are inputs refused; temporaries removed on SIGINT.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/interrupt_cleanup.h"
#include "base/output_path.h"
#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using test::stray_files;

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool is_usage_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError&) {
    return true;
  } catch (...) {
  }
  return false;
}

void write(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

// A character device like /dev/null (1, 3) or /dev/full (1, 7) in the test's
// own directory, so that no test can damage the machine's; "" when mknod is
// not allowed (not root).
std::string char_device(const std::string& dir, const std::string& name, unsigned minor) {
  const std::string path = dir + "/" + name;
  if (::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, minor)) != 0) return "";
  return path;
}

std::string make_socket(const std::string& path) {
  int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  const bool bound = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return bound ? path : "";
}

TEST(OutputPath, NewPathAndRegularFileAreReplaced) {
  const std::string dir = test::fresh_dir("op-regular");
  OutputTarget t = resolve_output(dir + "/new.csv");
  EXPECT_EQ(t.mode, OutputMode::replace);
  EXPECT_EQ(t.target, dir + "/new.csv");
  write(dir + "/new.csv", "one");
  t = resolve_output(dir + "/new.csv");
  EXPECT_EQ(t.mode, OutputMode::replace);
  EXPECT_EQ(t.target, dir + "/new.csv");
  write(dir + "/new.csv", "two");
  EXPECT_EQ(read_file(dir + "/new.csv"), "two");
  EXPECT_EQ(stray_files(dir), "new.csv ");

  // Without commit the old content stays and the temporary goes.
  {
    AtomicFile f(dir + "/new.csv");
    f.stream() << "three";
    EXPECT_NE(stray_files(dir), "new.csv ");  // the temporary, beside it
  }
  EXPECT_EQ(read_file(dir + "/new.csv"), "two");
  EXPECT_EQ(stray_files(dir), "new.csv ");
}

TEST(OutputPath, SymlinkTargetIsReplacedAndTheLinkStays) {
  const std::string dir = test::fresh_dir("op-link");
  fs::create_directories(dir + "/data");
  write(dir + "/data/real.csv", "old");
  fs::create_symlink("data/real.csv", dir + "/link.csv");     // relative
  fs::create_symlink(dir + "/link.csv", dir + "/chain.csv");  // a chain: chain -> link -> real

  OutputTarget t = resolve_output(dir + "/chain.csv");
  EXPECT_EQ(t.mode, OutputMode::replace);
  EXPECT_EQ(fs::path(t.target), fs::path(dir) / "data/real.csv");
  EXPECT_EQ(t.path, dir + "/chain.csv");

  write(dir + "/chain.csv", "new");
  EXPECT_TRUE(fs::is_symlink(dir + "/chain.csv"));
  EXPECT_TRUE(fs::is_symlink(dir + "/link.csv"));
  EXPECT_EQ(read_file(dir + "/data/real.csv"), "new");
  EXPECT_EQ(stray_files(dir), "chain.csv data link.csv ");
  EXPECT_EQ(stray_files(dir + "/data"), "real.csv ");

  // The temporary is beside the target, not the link.
  {
    AtomicFile f(dir + "/link.csv");
    EXPECT_EQ(stray_files(dir), "chain.csv data link.csv ");
    EXPECT_NE(stray_files(dir + "/data"), "real.csv ");
  }
  EXPECT_EQ(stray_files(dir + "/data"), "real.csv ");
}

TEST(OutputPath, DanglingSymlinkIsRefused) {
  const std::string dir = test::fresh_dir("op-dangling");
  fs::create_symlink(dir + "/missing.csv", dir + "/dangling.csv");
  EXPECT_TRUE(is_usage_error([&] { resolve_output(dir + "/dangling.csv"); }));
  EXPECT_NE(error_of([&] { AtomicFile f(dir + "/dangling.csv"); }).find("dangling symbolic link"),
            std::string::npos);
  EXPECT_EQ(stray_files(dir), "dangling.csv ");
  EXPECT_TRUE(fs::is_symlink(dir + "/dangling.csv"));

  // A loop is an error too (exit 1: the kernel's ELOOP).
  fs::create_symlink(dir + "/b", dir + "/a");
  fs::create_symlink(dir + "/a", dir + "/b");
  EXPECT_NE(error_of([&] { resolve_output(dir + "/a"); }).find("cannot write"), std::string::npos);
}

TEST(OutputPath, DirectoryIsAnInputError) {
  const std::string dir = test::fresh_dir("op-dir");
  try {
    resolve_output(dir);
    ADD_FAILURE() << "a directory was accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a directory");
  } catch (const InputError&) {
    ADD_FAILURE() << "a directory is a kind of file pmlab does not write to: exit 2";
  }
}

TEST(OutputPath, FifoIsWrittenDirectly) {
  const std::string dir = test::fresh_dir("op-fifo");
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  EXPECT_EQ(resolve_output(fifo).mode, OutputMode::direct);
  std::string got;
  std::thread reader([&] { got = read_file(fifo); });  // opening blocks until the writer opens
  write(fifo, "through the pipe");
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(stray_files(dir), "pipe ");
}

TEST(OutputPath, CharacterDeviceIsWrittenDirectlyAndStaysADevice) {
  const std::string dir = test::fresh_dir("op-chr");
  const std::string null = char_device(dir, "null", 3);
  if (null.empty()) GTEST_SKIP() << "mknod not allowed: run as root to test devices";
  EXPECT_EQ(resolve_output(null).mode, OutputMode::direct);
  write(null, "gone");
  EXPECT_TRUE(fs::is_character_file(null));
  EXPECT_EQ(stray_files(dir), "null ");
  check_writable(null);
  EXPECT_TRUE(fs::is_character_file(null));

  // A full device: the commit says why.
  const std::string full = char_device(dir, "full", 7);
  ASSERT_FALSE(full.empty());
  const std::string e = error_of([&] { write(full, std::string(100000, 'x')); });
  EXPECT_NE(e.find(full + ": write error (No space left on device)"), std::string::npos) << e;
  EXPECT_TRUE(fs::is_character_file(full));

  // The machine's /dev/null is only looked at, never written, here.
  EXPECT_EQ(resolve_output("/dev/null").mode, OutputMode::direct);
}

TEST(OutputPath, DescriptorNamesAreWrittenDirectly) {
  // /dev/stdout -> /proc/self/fd/1: whatever stdout is open on (here a
  // terminal, a pipe or a file), it is not a name to rename over.
  struct stat st {};
  if (::stat("/dev/stdout", &st) != 0 ||
      !(S_ISREG(st.st_mode) || S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)))
    GTEST_SKIP() << "stdout is not a file, device or FIFO here";
  const OutputTarget t = resolve_output("/dev/stdout");
  EXPECT_EQ(t.mode, OutputMode::direct);
  EXPECT_EQ(t.fd, 1);
  EXPECT_EQ(resolve_output("/proc/self/fd/2").fd, 2);
}

TEST(OutputPath, SocketIsRefused) {
  const std::string dir = test::fresh_dir("op-socket");
  const std::string sock = make_socket(dir + "/sock");
  ASSERT_FALSE(sock.empty());
  EXPECT_TRUE(is_usage_error([&] { AtomicFile f(sock); }));
  EXPECT_NE(error_of([&] { AtomicFile f(sock); }).find(sock + ": is a socket"), std::string::npos);
  EXPECT_TRUE(fs::is_socket(sock));
  EXPECT_EQ(stray_files(dir), "sock ");
  // This process's own descriptor is written whatever it is: stdout may be a
  // socket (systemd, socat), and --out /dev/stdout must still work.
  int pair[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, pair), 0);
  {
    AtomicFile f("/dev/fd/" + std::to_string(pair[0]));
    f.stream() << "through the socket\n";
    f.commit();
  }
  char buf[64] = {};
  EXPECT_EQ(::read(pair[1], buf, sizeof buf - 1), 19);
  EXPECT_EQ(std::string(buf), "through the socket\n");
  ::close(pair[0]);
  ::close(pair[1]);
}

TEST(OutputPath, OutputThatIsAnInputIsRefused) {
  const std::string dir = test::fresh_dir("op-same");
  write(dir + "/g.obj", "v 0 0 0\n");
  write(dir + "/other.obj", "v 0 0 0\n");
  fs::create_symlink(dir + "/g.obj", dir + "/link.obj");
  fs::create_hard_link(dir + "/g.obj", dir + "/hard.obj");
  const std::vector<NamedPath> inputs = {{"--scene", dir + "/g.obj"}, {"--queries", ""}};

  EXPECT_EQ(error_of([&] {
              check_outputs_are_not_inputs({{"--out", dir + "/g.obj"}}, inputs);
            }),
            "--out " + dir + "/g.obj is also the input --scene");
  EXPECT_EQ(error_of([&] {
              check_outputs_are_not_inputs({{"--out", dir + "/link.obj"}}, inputs);
            }),
            "--out " + dir + "/link.obj is also the input --scene (" + dir + "/g.obj)");
  EXPECT_TRUE(is_usage_error([&] {
    check_outputs_are_not_inputs({{"--out", dir + "/hard.obj"}}, inputs);
  }));
  // Other files, new paths and empty flags pass.
  check_outputs_are_not_inputs({{"--out", dir + "/other.obj"}, {"--image", ""}}, inputs);
  check_outputs_are_not_inputs({{"--out", dir + "/new.obj"}}, inputs);
  // Two outputs that are one file.
  EXPECT_EQ(error_of([&] {
              check_outputs_are_not_inputs(
                  {{"--out", dir + "/other.obj"}, {"--image", dir + "/other.obj"}}, {});
            }),
            "--out " + dir + "/other.obj and --image " + dir + "/other.obj are the same file");
  // A FIFO read and written is refused; a character device is not (writing
  // /dev/null while reading it destroys nothing).
  ASSERT_EQ(::mkfifo((dir + "/pipe").c_str(), 0666), 0);
  EXPECT_TRUE(is_usage_error([&] {
    check_outputs_are_not_inputs({{"--out", dir + "/pipe"}}, {{"--points", dir + "/pipe"}});
  }));
  check_outputs_are_not_inputs({{"--out", "/dev/null"}}, {{"--points", "/dev/null"}});
  EXPECT_EQ(read_file(dir + "/g.obj"), "v 0 0 0\n");
}

// In a child process: a registered temporary, then SIGINT. The child dies of
// the signal (not exit 0 or 1) and the file is gone.
TEST(InterruptCleanup, SigintRemovesRegisteredTemporaries) {
  const std::string dir = test::fresh_dir("op-signal");
  for (int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      AtomicFile f(dir + "/out.csv");
      f.stream() << "partial";
      f.stream().flush();
      ::raise(sig);
      ::_exit(3);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(stray_files(dir), "");
  }
  // An unregistered slot is forgotten: its file stays.
  const int slot = register_temporary(dir + "/kept");
  unregister_temporary(slot);
  unregister_temporary(-1);
  std::ofstream(dir + "/kept") << "x";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::raise(SIGINT);
    ::_exit(3);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(stray_files(dir), "kept ");
}

}  // namespace
}  // namespace pmlab
