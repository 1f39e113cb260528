// Photon files: the photons of one trace, to reuse them with --photons-in
// (docs/formats.md, "Photon files"). Written by `pmlab trace --out F`.
//
// LAYOUT (format version 1). Little-endian; u32/u64 unsigned, i32 signed,
// f32/f64 IEEE 754. A 120-byte header, then the records.
//
//   offset size type     field
//        0    4 char[4]  magic "PMPH"
//        4    4 u32      format version (1)
//        8    8 u64      scene hash: FNV-1a 64 over the bytes of the welded
//                        positions (f32 x,y,z), the indices (u32), the
//                        polygons (u32 first, count, material, group) and
//                        each material's albedo and emission (f32 r,g,b)
//       16    8 u64      seed
//       24    4 u32      map: 0 indirect, 1 global
//       28    4 i32      max_depth
//       32    4 u32      batch (paths per batch)
//       36    4 u32      reserved, 0
//       40    8 u64      photons requested (--photons)
//       48    8 u64      stored: the number of records
//       56    8 u64      emitted: paths traced (the power normalisation)
//       64    8 u64      rays traced
//       72    8 u64      paths cut by max_depth
//       80    8 u64      paths escaped
//       88   12 f32[3]   emitted power, W (r, g, b)
//      100    4 u32      reserved, 0
//      104    8 f64      tracing time, seconds
//      112    4 u32      record size in bytes (40)
//      116    4 u32      record layout id (1: the one below)
//      120  40*stored    records, in tracer (path) order
//
//   record (layout 1, struct Photon in photon.h):
//        0   12 f32[3]   position, in the mesh's recentred frame
//       12   12 f32[3]   power: incident flux, W (r, g, b), normalised
//       24   12 f32[3]   direction of travel, unit, into the surface
//       36    4 u32      polygon id
//
// The file's size must be exactly 120 + 40 * stored.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "photon/photon_tracer.h"
#include "scene/mesh.h"

namespace pmlab {

constexpr uint32_t kPhotonFileVersion = 1;
constexpr uint32_t kPhotonRecordLayout = 1;
constexpr size_t kPhotonFileHeaderBytes = 120;

// FNV-1a 64 over the mesh's geometry and materials (see LAYOUT): equal for
// the same scene loaded with the same options.
uint64_t scene_hash(const Mesh& mesh);

// Through AtomicFile: the file appears whole or not at all. InputError naming
// the path when it cannot be written.
void write_photon_file(const std::string& path, const Mesh& mesh, const TraceParams& params,
                       const TraceResult& result);
// The same bytes to a stream (for a caller that opened its AtomicFile early).
void write_photon_file(std::ostream& out, const Mesh& mesh, const TraceParams& params,
                       const TraceResult& result);

// InputError naming the file when it is not a photon file, is of another
// version, another scene, is truncated or oversized, has an unknown record
// layout, a polygon id out of range, a position or direction that is not
// finite, or a power that is not finite and >= 0 (the record's index named),
// or an emitted power or tracing time in the header that is not. params_out (may be null) receives
// the tracer parameters it was made with. stats.stored_power is recomputed from the records.
TraceResult read_photon_file(const std::string& path, const Mesh& mesh, TraceParams* params_out);

}  // namespace pmlab
