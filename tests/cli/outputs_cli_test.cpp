// What every command does with what is at its output path, as a user runs it
// (base/output_path.h): a regular file replaced whole or kept, a symlink's
// target replaced and the link kept, a FIFO or a character device written
// directly (never replaced by a regular file), other kinds refused; an output
// that is one of the command's inputs refused before any work; a failed write
// to stdout is exit 1; an interrupt leaves no temporary behind.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::expect_failure;
using test::read_file;
using test::run_pmlab;
using test::RunResult;
using test::stray_files;
using Args = std::vector<std::string>;

const char kPoints[] = "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n";

// A unit square facing +z with an emitting material: enough for partition,
// samples and trace.
const char kObj[] = "mtllib sq.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl white\nf 1 2 3 4\n";

void put(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

Args knn(const std::string& points, const std::string& out) {
  return {"knn",  "--index", "brute", "--points", points, "--queries",
          points, "--k",     "2",     "--out",    out};
}

// The neighbours CSV of kPoints, as written to a new regular file.
std::string expected_knn_csv() {
  static const std::string csv = [] {
    const std::string dir = test::fresh_dir("outputs-expected");
    put(dir + "/p.csv", kPoints);
    RunResult r = run_pmlab(knn(dir + "/p.csv", dir + "/n.csv"));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read_file(dir + "/n.csv");
  }();
  return csv;
}

std::string char_device(const std::string& dir, const std::string& name, unsigned minor) {
  const std::string path = dir + "/" + name;
  if (::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, minor)) != 0) return "";
  return path;
}

TEST(OutputsCli, RegularFileIsReplacedWholeOrKept) {
  const std::string dir = test::fresh_dir("outputs-regular");
  put(dir + "/p.csv", kPoints);
  put(dir + "/n.csv", "old");
  ASSERT_EQ(run_pmlab(knn(dir + "/p.csv", dir + "/n.csv")).exit_code, 0);
  EXPECT_EQ(read_file(dir + "/n.csv"), expected_knn_csv());
  ASSERT_FALSE(expected_knn_csv().empty());
  put(dir + "/n.csv", "old");
  Args bad = knn(dir + "/p.csv", dir + "/n.csv");
  bad[6] = dir + "/missing.csv";  // --queries
  expect_failure(run_pmlab(bad), 1, "missing.csv: cannot open");
  EXPECT_EQ(read_file(dir + "/n.csv"), "old");
  EXPECT_EQ(stray_files(dir), "n.csv p.csv ");
}

TEST(OutputsCli, SymlinkTargetIsReplacedAndTheLinkStays) {
  const std::string dir = test::fresh_dir("outputs-link");
  fs::create_directories(dir + "/data");
  put(dir + "/p.csv", kPoints);
  put(dir + "/data/n.csv", "old");
  fs::create_symlink("data/n.csv", dir + "/link.csv");
  fs::create_symlink(dir + "/link.csv", dir + "/chain.csv");
  for (const char* name : {"link.csv", "chain.csv"}) {
    put(dir + "/data/n.csv", "old");
    RunResult r = run_pmlab(knn(dir + "/p.csv", dir + "/" + name));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir + "/link.csv")) << name;
    EXPECT_TRUE(fs::is_symlink(dir + "/chain.csv")) << name;
    EXPECT_EQ(fs::read_symlink(dir + "/link.csv"), "data/n.csv");
    EXPECT_EQ(read_file(dir + "/data/n.csv"), expected_knn_csv()) << name;
    EXPECT_EQ(stray_files(dir), "chain.csv data link.csv p.csv ");
    EXPECT_EQ(stray_files(dir + "/data"), "n.csv ");
  }
  // A dangling link is not written through (as cp): exit 2, nothing created.
  fs::create_symlink(dir + "/data/none.csv", dir + "/dangling.csv");
  expect_failure(run_pmlab(knn(dir + "/p.csv", dir + "/dangling.csv")), 2,
                 dir + "/dangling.csv: is a dangling symbolic link");
  EXPECT_TRUE(fs::is_symlink(dir + "/dangling.csv"));
  EXPECT_EQ(stray_files(dir + "/data"), "n.csv ");
}

TEST(OutputsCli, FifoIsWrittenDirectly) {
  const std::string dir = test::fresh_dir("outputs-fifo");
  put(dir + "/p.csv", kPoints);
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  // A second name of the FIFO, elsewhere: should pmlab replace `pipe`
  // instead of writing into it, opening this releases the reader.
  const std::string spare = test::fresh_dir("outputs-fifo-spare") + "/pipe";
  ASSERT_EQ(::link(fifo.c_str(), spare.c_str()), 0);
  std::string got;
  std::thread reader([&] { got = read_file(fifo); });  // blocks until pmlab opens it
  RunResult r = run_pmlab(knn(dir + "/p.csv", fifo));
  const int release = ::open(spare.c_str(), O_WRONLY | O_NONBLOCK);
  if (release >= 0) ::close(release);
  reader.join();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(got, expected_knn_csv());
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(stray_files(dir), "p.csv pipe ");
}

// On a /dev/null and a /dev/full made in the test's directory: the machine's
// own devices are never at risk, whatever the binary under test does.
TEST(OutputsCli, CharacterDeviceIsWrittenDirectlyAndStaysADevice) {
  const std::string dir = test::fresh_dir("outputs-chr");
  put(dir + "/p.csv", kPoints);
  const std::string null = char_device(dir, "null", 3);
  if (null.empty()) GTEST_SKIP() << "mknod not allowed: run as root to test devices";
  RunResult r = run_pmlab(knn(dir + "/p.csv", null));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_character_file(null));
  // Every command's output goes the same way (render's and reference's
  // images through their early check, too).
  r = run_pmlab({"samples", "--scene", "cornell", "--n", "10", "--alpha", "30", "--edge-dist",
                 "0.01", "--out", null});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_character_file(null));
  const std::string png = dir + "/null.png";
  ASSERT_EQ(::mknod(png.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
  r = run_pmlab({"render", "--scene", "cornell", "--photons", "1000", "--width", "8", "--height",
                 "8", "--samples", "1", "--out", png});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_character_file(png));
  EXPECT_EQ(stray_files(dir), "null null.png p.csv ");

  const std::string full = char_device(dir, "full", 7);
  ASSERT_FALSE(full.empty());
  expect_failure(run_pmlab(knn(dir + "/p.csv", full)), 1,
                 full + ": write error (No space left on device)");
  EXPECT_TRUE(fs::is_character_file(full));
}

TEST(OutputsCli, SocketIsRefused) {
  const std::string dir = test::fresh_dir("outputs-socket");
  put(dir + "/p.csv", kPoints);
  const std::string sock = dir + "/sock";
  int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, sock.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ::close(fd);
  expect_failure(run_pmlab(knn(dir + "/p.csv", sock)), 2, sock + ": is a socket");
  EXPECT_TRUE(fs::is_socket(sock));
  EXPECT_EQ(stray_files(dir), "p.csv sock ");
}

// Each input stays as it was, byte for byte, and no temporary is left.
TEST(OutputsCli, OutputThatIsAnInputIsRefusedBeforeAnyWork) {
  const std::string dir = test::fresh_dir("outputs-same");
  const std::string g = dir + "/g.obj", p = dir + "/p.csv", f = dir + "/f.pmph";
  put(g, kObj);
  put(dir + "/sq.mtl", "newmtl white\nKd 0.5 0.5 0.5\nKe 1 1 1\n");
  put(p, kPoints);
  put(f, "not even a photon file");
  fs::create_symlink(g, dir + "/link.obj");
  fs::create_hard_link(p, dir + "/hard.csv");
  put(dir + "/s.toml", "[[mesh]]\npath = \"g.obj\"\n");
  const std::string before = stray_files(dir);

  expect_failure(run_pmlab({"partition", "--scene", g, "--out", g}), 2,
                 "--out " + g + " is also the input --scene");
  expect_failure(run_pmlab(knn(p, p)), 2, "--out " + p + " is also the input --points");
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", "random:10", "--queries", p,
                            "--k", "2", "--out", p}),
                 2, "--out " + p + " is also the input --queries");
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons-in", f, "--out", f}), 2,
                 "--out " + f + " is also the input --photons-in");
  // Through a symlink and a hard link.
  expect_failure(run_pmlab({"partition", "--scene", g, "--out", dir + "/link.obj"}), 2,
                 "--out " + dir + "/link.obj is also the input --scene (" + g + ")");
  expect_failure(run_pmlab(knn(p, dir + "/hard.csv")), 2,
                 "--out " + dir + "/hard.csv is also the input --points");
  // A mesh file a TOML scene names.
  expect_failure(run_pmlab({"samples", "--scene", dir + "/s.toml", "--n", "10", "--alpha", "30",
                            "--edge-dist", "0.01", "--out", g}),
                 2, "--out " + g + " is also the input mesh.path of --scene " + dir + "/s.toml");
  expect_failure(run_pmlab({"samples", "--scene", g, "--n", "10", "--alpha", "30", "--edge-dist",
                            "0.01", "--out", g}),
                 2, "is also the input --scene");
  expect_failure(run_pmlab({"irradiance", "--scene", "cornell", "--queries", p, "--out", p}), 2,
                 "--out " + p + " is also the input --queries");
  expect_failure(run_pmlab({"reference", "--scene", "cornell", "--paths", "4", "--queries", p,
                            "--out", p, "--no-cache"}),
                 2, "--out " + p + " is also the input --queries");
  const std::string png = dir + "/g.png";
  fs::create_hard_link(g, png);
  expect_failure(run_pmlab({"render", "--scene", g, "--photons", "1000", "--out", png}), 2,
                 "--out " + png + " is also the input --scene");
  expect_failure(
      run_pmlab({"reference", "--scene", g, "--paths", "4", "--image", png, "--no-cache"}), 2,
      "--image " + png + " is also the input --scene");
  fs::remove(png);
  // The MTL an OBJ names, directly and through a scene file's mesh.
  const std::string mtl = dir + "/sq.mtl", mtl_text = read_file(mtl);
  expect_failure(run_pmlab({"partition", "--scene", g, "--out", mtl}), 2,
                 "--out " + mtl + " is also the input mtllib of --scene " + g);
  expect_failure(run_pmlab({"partition", "--scene", dir + "/s.toml", "--out", mtl}), 2,
                 "is also the input mtllib of " + dir + "/g.obj");
  EXPECT_EQ(read_file(mtl), mtl_text);

  EXPECT_EQ(read_file(g), kObj);
  EXPECT_EQ(read_file(p), kPoints);
  EXPECT_EQ(read_file(f), "not even a photon file");
  EXPECT_EQ(stray_files(dir), before);
}

TEST(OutputsCli, FailedWritesToStdoutAreExitOne) {
  if (!fs::is_character_file("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string message = "pmlab: error writing to standard output: No space left on device";
  for (const Args& args : {Args{"info", "--json"}, Args{"info"}, Args{"--help"},
                           Args{"scene", "--scene", "cornell", "--json"}}) {
    RunResult r = test::run_pmlab_stdout_to("/dev/full", args);
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(r.exit_code, 1) << args[0];
    EXPECT_NE(r.err.find(message), std::string::npos) << args[0] << ": " << r.err;
  }
  // --out /dev/stdout is written directly, and checked too.
  const std::string dir = test::fresh_dir("outputs-stdout");
  put(dir + "/p.csv", kPoints);
  RunResult r = test::run_pmlab_stdout_to("/dev/full", knn(dir + "/p.csv", "/dev/stdout"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/dev/stdout: write error (No space left on device)"), std::string::npos)
      << r.err;
  // Into a file stdout is open on: the file gets the CSV (then the table).
  put(dir + "/stdout.txt", "");
  r = test::run_pmlab_stdout_to(dir + "/stdout.txt", knn(dir + "/p.csv", "/dev/stdout"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir + "/stdout.txt").rfind(expected_knn_csv(), 0), 0u)
      << read_file(dir + "/stdout.txt");
}

// Whether pid has ended (left to be reaped by wait_pmlab).
bool ended(int pid) {
  siginfo_t info{};
  return ::waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid;
}

bool has_temporary(const std::string& dir) {
  return stray_files(dir).find(".tmp.") != std::string::npos;
}

// Starts the command, waits (generously) until its temporary exists, then
// interrupts it: it dies of the signal and leaves the old output alone and
// no temporary. Skips when the command ends before its temporary is seen.
void interrupt_leaves_no_temporary(const std::string& name, Args args, int sig) {
  const std::string dir = test::fresh_dir("outputs-interrupt-" + name);
  put(dir + "/out.csv", "old");
  for (std::string& a : args)
    if (a == "OUT") a = dir + "/out.csv";
  const int pid = test::spawn_pmlab(args);
  bool seen = false;
  for (int i = 0; i < 120000 && !ended(pid); ++i) {  // up to 2 minutes
    if ((seen = has_temporary(dir))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!seen) {
    ::kill(pid, SIGKILL);
    test::wait_pmlab(pid);
    GTEST_SKIP() << name << " ended before its temporary was seen";
  }
  ::kill(pid, sig);
  RunResult r = test::wait_pmlab(pid);
  EXPECT_EQ(r.signal, sig) << name << ": exit " << r.exit_code << " " << r.err;
  EXPECT_EQ(stray_files(dir), "out.csv ") << name;
  EXPECT_EQ(read_file(dir + "/out.csv"), "old") << name;
}

TEST(OutputsCli, InterruptLeavesNoTemporary) {
  const std::string q = test::fresh_dir("outputs-interrupt-q") + "/q.csv";
  RunResult s = run_pmlab({"samples", "--scene", "cornell", "--n", "200", "--alpha", "30",
                           "--edge-dist", "0.01", "--out", q});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  interrupt_leaves_no_temporary("reference",
                                {"reference", "--scene", "cornell", "--queries", q, "--paths",
                                 "100000000", "--no-cache", "--out", "OUT"},
                                SIGINT);
  interrupt_leaves_no_temporary(
      "irradiance",
      {"irradiance", "--scene", "cornell", "--queries", q, "--photons", "3e6", "--out", "OUT"},
      SIGTERM);
  interrupt_leaves_no_temporary("samples",
                                {"samples", "--scene", "cornell", "--n", "5000000", "--alpha", "30",
                                 "--edge-dist", "0.01", "--out", "OUT"},
                                SIGINT);
}

}  // namespace
}  // namespace pmlab
