// Photon files (--photons-in), read against the built-in Cornell box (the
// seeds are `pmlab trace --scene cornell` outputs, so the scene hash
// matches). A read that succeeds must give as many records as the header
// says, each on a polygon of the scene with a finite position and a finite,
// non-negative power.
#include "fuzz_support.h"
#include "photon/photon_file.h"

using namespace pmlab;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Mesh& mesh = fuzz::cornell().mesh;
  const std::string path = fuzz::write_input("photons.pmph", data, size);
  fuzz::refused_or_ran([&] {
    TraceParams params;
    const TraceResult r = read_photon_file(path, mesh, &params);
    if (r.photons.size() != r.stats.stored) fuzz::fail("stored differs from the record count");
    for (const Photon& p : r.photons) {
      if (p.polygon >= mesh.polygon_count()) fuzz::fail("a photon's polygon is out of range");
      if (!isfinite(p.position)) fuzz::fail("a photon's position is not finite");
      if (!p.power.isfinite() || p.power.min_component() < 0)
        fuzz::fail("a photon's power is not finite or is negative");
    }
  });
  return 0;
}
