// What every harness shares: a per-process scratch directory for loaders that
// take paths, the rule for which exceptions are expected, and invariants a
// successful load must satisfy (a load that returns must not be corrupt).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/error.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"
#include "scene/polygon_soup.h"
#include "scene/scene.h"

namespace pmlab::fuzz {

// A directory of this process's own (under /dev/shm when writable, else
// $TMPDIR or /tmp), created on first use and removed at exit.
const std::string& scratch_dir();
// Writes the bytes to scratch_dir()/name and returns the path.
std::string write_input(const std::string& name, const void* data, size_t size);
std::string write_input(const std::string& name, const std::string& text);

// The input cut at each separator line "--8<--" (the scissors): parts[0]
// before the first, and so on; at most `max_parts` (the last keeps the rest).
std::vector<std::string> split_input(const uint8_t* data, size_t size, size_t max_parts);

// Prints "fuzz invariant: what" and aborts: libFuzzer reports it as a crash.
[[noreturn]] void fail(const std::string& what);

// Runs f: pmlab::InputError and UsageError (ParamError is one) are the
// documented refusals and return false; any other exception is a finding
// (fail). True when f returned.
template <class F>
bool refused_or_ran(F&& f);

// A polygon soup as a loader hands it on: offsets consistent, every polygon
// of at least 3 vertices, every id in range, finite float-range positions,
// finite non-negative materials.
void check_soup(const PolygonSoup& soup);
// A built mesh: every index, material and group in range, per-polygon arrays
// the polygons' size, finite positions, normals and areas, triangles over
// non-degenerate polygons.
void check_mesh(const Mesh& mesh);

// The built-in Cornell box (default options) and its Embree scene, built once:
// the scene the query, reference and photon-file seeds were written for.
const Scene& cornell();
const EmbreeScene& cornell_embree();

// fail() unless every component is finite.
void check_finite(const Vec3d& v, const std::string& what);

void report_unexpected(const char* what);  // fail() for a non-pmlab exception

template <class F>
bool refused_or_ran(F&& f) {
  try {
    f();
    return true;
  } catch (const InputError&) {
  } catch (const UsageError&) {
  } catch (const std::exception& e) {
    report_unexpected(e.what());
  } catch (...) {
    report_unexpected("an exception not derived from std::exception");
  }
  return false;
}

}  // namespace pmlab::fuzz
