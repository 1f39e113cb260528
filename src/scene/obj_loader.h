// Wavefront OBJ files (with their MTL libraries, mtl_loader.h), untriangulated,
// read by pmlab itself in one pass that checks every line it uses; not by
// tinyobjloader (Debian's 2.0.0rc10), which reads bad numbers as 0, names no
// lines and keeps a face's vertex count in 8 bits (a face of 256 or more
// vertices lost vertices and shifted the faces after it).
#pragma once

#include <string>
#include <vector>

#include "scene/polygon_soup.h"

namespace pmlab {

// What is read, in the lexical rules of obj_syntax.h (leading whitespace,
// CRLF and trailing '#' comments after numbers allowed):
// - `v x y z [more]`: a position (floats; values after z, w or colours, are
//   checked and dropped). `f` with `v`, `v/vt`, `v//vn` or `v/vt/vn` references, 1-based
//   or negative (relative), any number (at least 3) of them. Polygon i is the
//   i-th `f` line of the file, across all groups.
// - `g` names (joined by a space; none is the unnamed group) and `o` names
//   become group names, kept when a face uses them. `usemtl NAME` and
//   `newmtl NAME` take the rest of the line, so names may hold spaces (a
//   usemtl whose whole rest names no material takes its first word). Faces
//   before any `usemtl`, or after one naming no material of the libraries
//   loaded so far (a warning with file:line), get the material "default"
//   (albedo 0.5, no emission).
// - `mtllib`: the rest of the line names one file when that file exists,
//   else it is split at whitespace (a backslash escapes a space) into several
//   files, each loaded and checked; a missing one is a warning. All the
//   libraries' materials become the soup's first materials, in load order; a
//   name defined again keeps its first place and takes the last values (a
//   warning).
// - Texture coordinates, normals, lines, points, smoothing groups and display
//   attributes are skipped (a `vt` or `vn` reference out of range is a
//   warning); free-form geometry, `call`, `csh` and unknown statements are
//   skipped with a warning naming the line.
// Throws InputError naming the file and line for: a file that cannot be read
// or is not text (a NUL or control byte, a line not starting with a keyword);
// a bad number (see parse_obj_real), a vertex with fewer than 3 values; a
// vertex reference that is not an integer, 0, or out of range; a face with
// fewer than 3 vertices; a line continuation; a bad MTL file; and, naming
// the file, an OBJ with no faces.
PolygonSoup load_obj(const std::string& path, std::vector<std::string>& warnings);

// The existing MTL files the mtllib lines of `path` name, as load_obj finds
// them, for the check that no output is an input (cli); none when `path`
// is not a regular file (a FIFO is read once, by the loader). Reads only the
// lines, checks nothing: load_obj reports what is wrong.
std::vector<std::string> obj_material_libraries(const std::string& path);

}  // namespace pmlab
