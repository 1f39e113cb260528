// Wavefront OBJ/MTL through tinyobjloader, untriangulated, with a line-aware
// check first: tinyobjloader reads bad numbers as 0 and names no lines.
#pragma once

#include <string>
#include <vector>

#include "scene/polygon_soup.h"

namespace pmlab {

// Kd -> albedo, Ke -> emission; groups and objects become group names; face i
// of the file (across all groups) is polygon i. Throws InputError naming the
// file and line for an unreadable file, a non-numeric, NaN or infinite
// coordinate, a zero or out-of-range index, a face with fewer than 3 vertices,
// and a negative or non-finite Kd/Ke. A missing MTL file is a warning
// (materials get defaults).
PolygonSoup load_obj(const std::string& path, std::vector<std::string>& warnings);

}  // namespace pmlab
