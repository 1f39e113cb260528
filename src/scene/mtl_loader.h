// Wavefront MTL material libraries, as pmlab reads them: the name, Kd (the
// albedo) and Ke (the emission) of each material; every other statement is
// skipped (textures, specular terms, illumination models).
#pragma once

#include <string>
#include <vector>

#include "scene/material.h"

namespace pmlab {

struct MtlMaterial {
  Material material;
  long line = 0;  // of its newmtl
};

// The materials of one MTL file, in file order (a name defined twice comes
// twice). A name is the rest of its newmtl line, trimmed, and may hold spaces.
// Kd and Ke take one value (grey) or three (r g b), each a finite number >= 0
// in the syntax of obj_syntax.h, after which a '#' word starts a comment.
// Without Kd the albedo is 0, or 0.6 when the material has a map_Kd texture
// (tinyobjloader's defaults, which pmlab used before reading MTL itself); Ke
// defaults to 0. Throws InputError naming the file and line for a file that
// is not text, a bad or negative value, two or more than three values,
// `Kd spectral` and `Kd xyz` (not read). Warnings for statements skipped.
std::vector<MtlMaterial> load_mtl(const std::string& path, std::vector<std::string>& warnings);

}  // namespace pmlab
