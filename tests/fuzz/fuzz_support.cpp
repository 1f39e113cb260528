#include "fuzz_support.h"

#include <tbb/global_control.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <typeinfo>

namespace fs = std::filesystem;

namespace pmlab::fuzz {

namespace {

// One thread: libFuzzer runs one input at a time, the machine's other cores
// are the other harnesses', and a report then reproduces exactly.
const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);

std::string make_scratch_dir() {
  std::string base = "/dev/shm";
  if (access(base.c_str(), W_OK) != 0) {
    const char* tmp = std::getenv("TMPDIR");
    base = tmp && *tmp ? tmp : "/tmp";
  }
  // A crashed harness exits without its exit handlers: remove the
  // directories of processes that are gone.
  const std::string prefix = "pmlab-fuzz-";
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(base, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::atol(name.c_str() + prefix.size());
    if (pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
  std::string dir = base + "/" + prefix + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void remove_scratch_dir() {
  std::error_code ec;
  fs::remove_all(scratch_dir(), ec);
}

bool finite_float(double v) {
  return std::isfinite(v) && std::fabs(v) <= std::numeric_limits<float>::max();
}

void check_material(const Material& m, size_t i) {
  if (!m.albedo.isfinite() || m.albedo.min_component() < 0 || !m.emission.isfinite() ||
      m.emission.min_component() < 0)
    fail("material " + std::to_string(i) + " '" + m.name +
         "' has a non-finite or negative albedo or emission");
}

}  // namespace

const std::string& scratch_dir() {
  // Never destroyed: the exit handler that removes the directory runs after
  // static destructors would have.
  static const std::string* dir = [] {
    const std::string* d = new std::string(make_scratch_dir());
    std::atexit(remove_scratch_dir);
    return d;
  }();
  return *dir;
}

std::string write_input(const std::string& name, const void* data, size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), std::streamsize(size));
  if (!out) fail("cannot write " + path);
  return path;
}

std::string write_input(const std::string& name, const std::string& text) {
  return write_input(name, text.data(), text.size());
}

std::vector<std::string> split_input(const uint8_t* data, size_t size, size_t max_parts) {
  static const char kScissors[] = "\n--8<--\n";
  const size_t n = sizeof kScissors - 1;
  std::vector<std::string> parts;
  const char* p = reinterpret_cast<const char*>(data);
  const char* end = p + size;
  while (parts.size() + 1 < max_parts) {
    // memmem: libFuzzer intercepts it and learns the separator.
    const void* hit = memmem(p, size_t(end - p), kScissors, n);
    if (!hit) break;
    const char* h = static_cast<const char*>(hit);
    parts.emplace_back(p, size_t(h - p + 1));  // keeps the line's newline
    p = h + n;
  }
  parts.emplace_back(p, size_t(end - p));
  return parts;
}

void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void report_unexpected(const char* what) {
  fail(std::string("unexpected exception (not InputError or UsageError): ") + what);
}

const Scene& cornell() {
  static const Scene scene = load_scene("cornell");
  return scene;
}

const EmbreeScene& cornell_embree() {
  static const EmbreeScene embree(cornell().mesh);
  return embree;
}

void check_finite(const Vec3d& v, const std::string& what) {
  if (!isfinite(v)) fail(what + " is not finite");
}

void check_soup(const PolygonSoup& soup) {
  const size_t n = soup.polygon_count();
  if (soup.offsets.size() != n + 1 || soup.offsets[0] != 0 ||
      soup.offsets.back() != soup.indices.size() || soup.group.size() != n)
    fail("soup: offsets, material and group sizes disagree");
  for (size_t i = 0; i < n; ++i) {
    if (soup.offsets[i + 1] < soup.offsets[i] + 3)
      fail("soup: polygon " + std::to_string(i) + " has fewer than 3 vertices");
    if (soup.material[i] >= soup.materials.size() || soup.group[i] >= soup.groups.size())
      fail("soup: polygon " + std::to_string(i) + " has a material or group out of range");
  }
  for (uint32_t v : soup.indices)
    if (v >= soup.positions.size())
      fail("soup: vertex id " + std::to_string(v) + " out of range (" +
           std::to_string(soup.positions.size()) + " positions)");
  for (const Vec3d& p : soup.positions)
    if (!finite_float(p.x) || !finite_float(p.y) || !finite_float(p.z))
      fail("soup: a position is not finite or outside float range");
  for (size_t i = 0; i < soup.materials.size(); ++i) check_material(soup.materials[i], i);
}

void check_mesh(const Mesh& mesh) {
  const size_t n = mesh.polygon_count();
  if (mesh.normals.size() != n || mesh.areas.size() != n || mesh.degenerate.size() != n)
    fail("mesh: per-polygon arrays differ from the polygon count");
  for (size_t i = 0; i < n; ++i) {
    const Polygon& p = mesh.polygons[i];
    if (uint64_t(p.first) + p.count > mesh.indices.size())
      fail("mesh: polygon " + std::to_string(i) + " runs past the indices");
    for (uint32_t k = 0; k < p.count; ++k)
      if (mesh.indices[p.first + k] >= mesh.positions.size())
        fail("mesh: polygon " + std::to_string(i) + " has a vertex out of range");
    if (p.material >= mesh.materials.size() || p.group >= mesh.groups.size())
      fail("mesh: polygon " + std::to_string(i) + " has a material or group out of range");
    if (!isfinite(mesh.normals[i]) || !std::isfinite(mesh.areas[i]) || mesh.areas[i] < 0)
      fail("mesh: polygon " + std::to_string(i) + " has a non-finite normal or area");
  }
  for (const Vec3f& p : mesh.positions)
    if (!isfinite(p)) fail("mesh: a position is not finite");
  if (!isfinite(mesh.offset)) fail("mesh: the offset is not finite");
  if (mesh.triangles.size() != mesh.triangle_polygon.size())
    fail("mesh: triangles and triangle_polygon differ in size");
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (uint32_t v : mesh.triangles[t])
      if (v >= mesh.positions.size()) fail("mesh: triangle " + std::to_string(t) + " out of range");
    const uint32_t p = mesh.triangle_polygon[t];
    if (p >= n || mesh.degenerate[p])
      fail("mesh: triangle " + std::to_string(t) + " of a missing or degenerate polygon");
  }
  for (size_t i = 0; i < mesh.materials.size(); ++i) check_material(mesh.materials[i], i);
}

}  // namespace pmlab::fuzz
