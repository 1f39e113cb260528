#include "scene/obj_loader.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "base/error.h"
#include "scene/mtl_loader.h"
#include "scene/obj_syntax.h"

namespace fs = std::filesystem;

namespace pmlab {

namespace {

constexpr uint32_t kNoMaterial = std::numeric_limits<uint32_t>::max();
constexpr uint32_t kNoGroup = std::numeric_limits<uint32_t>::max();
constexpr uint64_t kMaxCount = std::numeric_limits<uint32_t>::max();  // ids are uint32

// OBJ statements pmlab does not need and skips without a word: texture
// coordinates, normals, parameter-space vertices, lines, points, smoothing
// groups, merging groups, display and render attributes, and tinyobjloader's
// `t` (tags, e.g. creases) and `vw` (skin weights) extensions.
bool is_ignored(std::string_view k) {
  static const char* const kIgnored[] = {"vp",    "l",      "p",      "s",          "mg",
                                         "t",     "vw",     "bevel",  "c_interp",   "d_interp",
                                         "lod",   "maplib", "usemap", "shadow_obj", "trace_obj",
                                         "ctech", "stech"};
  for (const char* i : kIgnored)
    if (k == i) return true;
  return false;
}

// Free-form curves and surfaces: geometry pmlab does not read.
bool is_free_form(std::string_view k) {
  static const char* const kFreeForm[] = {"cstype", "deg",  "bmat", "step", "curv", "curv2", "surf",
                                          "parm",   "trim", "hole", "scrv", "sp",   "end",   "con"};
  for (const char* i : kFreeForm)
    if (k == i) return true;
  return false;
}

// The file names of an mtllib line: the whole rest when it names a file
// (names with spaces, as some exporters write them), else the words up to a
// '#' comment, with "\ " for a space inside a name (tinyobjloader's way).
std::vector<std::string> library_names(std::string_view rest, const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir / std::string(rest), ec)) return {std::string(rest)};
  std::vector<std::string> names;
  std::string name;
  for (size_t i = 0; i < rest.size(); ++i) {
    const char c = rest[i];
    if (c == '\\' && i + 1 < rest.size() && (rest[i + 1] == ' ' || rest[i + 1] == '\t')) {
      name += rest[++i];
    } else if (c == ' ' || c == '\t') {
      if (!name.empty()) names.push_back(name);
      name.clear();
    } else if (c == '#' && name.empty()) {
      break;  // a trailing comment
    } else {
      name += c;
    }
  }
  if (!name.empty()) names.push_back(name);
  return names;
}

// Everything one pass over the file builds.
class ObjReader {
 public:
  ObjReader(const std::string& path, std::vector<std::string>& warnings)
      : path_(path), dir_(fs::path(path).parent_path()), warnings_(warnings) {}

  PolygonSoup read() {
    ObjStatements file(path_, "OBJ");
    for (ObjStatement s; file.next(s);) {
      statement(s);
      ++statements_;
    }
    return finish();
  }

 private:
  void statement(const ObjStatement& s) {
    const std::string_view k = s.keyword;
    if (k == "v") {
      vertex(s);
    } else if (k == "f") {
      face(s);
    } else if (k == "vt") {
      ++texcoords_;
    } else if (k == "vn") {
      ++normals_;
    } else if (k == "g") {
      std::string name;
      for (std::string_view w : s.words) name += (name.empty() ? "" : " ") + std::string(w);
      set_group(name);
    } else if (k == "o") {
      set_group(std::string(s.rest));
    } else if (k == "usemtl") {
      use_material(s);
    } else if (k == "mtllib") {
      libraries(s);
    } else if (is_free_form(k)) {
      skipped_.add(k, s.line, "free-form geometry is not read, ignored");
    } else if (k == "call" || k == "csh") {
      skipped_.add(k, s.line, "other files and commands are not run, ignored");
    } else if (!is_ignored(k)) {
      skipped_.add(k, s.line, "unknown OBJ statement, ignored");
    }
  }

  void vertex(const ObjStatement& s) {
    const size_t n = words_before_comment(s.words);
    if (n < 3)
      throw InputError(
          located(path_, s.line, "vertex with " + std::to_string(n) + " coordinates (3 needed)"));
    float c[3] = {0, 0, 0};
    for (size_t i = 0; i < n; ++i) {
      const float v = parse_obj_real(s.words[i], path_, s.line, "coordinate");
      if (i < 3) c[i] = v;
    }
    if (soup_.positions.size() >= kMaxCount)
      throw InputError(located(path_, s.line, "more than 4294967295 vertices"));
    soup_.add_vertex({c[0], c[1], c[2]});
  }

  // A 1-based or negative (relative to the `count` read so far) index, made
  // 0-based in `out`; false when a negative one reaches before the first. A
  // positive one beyond `count` (a forward reference, allowed) is noted in
  // `ahead` and checked at the end.
  struct Ahead {
    int64_t index = 0;
    long line = 0;
  };
  static bool resolve(int64_t i, uint64_t count, Ahead& ahead, long line, uint64_t& out) {
    if (i < 0) {
      if (uint64_t(-i) > count) return false;
      out = count - uint64_t(-i);
    } else {
      if (uint64_t(i) > count && i > ahead.index) ahead = {i, line};
      out = uint64_t(i - 1);
    }
    return true;
  }

  void face(const ObjStatement& s) {
    const size_t n = words_before_comment(s.words);
    if (n < 3)
      throw InputError(located(path_, s.line,
                               "face with " + std::to_string(n) + " vertices (at least 3 needed)"));
    ring_.clear();
    for (size_t w = 0; w < n; ++w) {
      const std::string_view ref = s.words[w];
      const size_t a = ref.find('/');
      const size_t b = a == std::string_view::npos ? a : ref.find('/', a + 1);
      if (b != std::string_view::npos && ref.find('/', b + 1) != std::string_view::npos)
        bad_reference(s.line, ref);
      const std::string_view v = ref.substr(0, a);
      int64_t i;
      if (!parse_obj_integer(v, i))
        throw InputError(located(path_, s.line, "non-numeric vertex index " + quoted_word(ref)));
      if (i == 0) throw InputError(located(path_, s.line, "vertex index 0 (OBJ counts from 1)"));
      uint64_t id;
      if (!resolve(i, soup_.positions.size(), vertex_ahead_, s.line, id) || id >= kMaxCount)
        out_of_range(s.line, v, soup_.positions.size());
      ring_.push_back(uint32_t(id));
      if (a == std::string_view::npos) continue;
      // v/vt, v//vn or v/vt/vn: pmlab reads neither, but they must be indices.
      const std::string_view vt = ref.substr(a + 1, b == std::string_view::npos ? b : b - a - 1);
      if (!vt.empty() || b == std::string_view::npos)
        other_index(s.line, ref, vt, "texture coordinate", texcoords_, texcoord_ahead_,
                    texcoord_range_);
      if (b != std::string_view::npos)
        other_index(s.line, ref, ref.substr(b + 1), "normal", normals_, normal_ahead_,
                    normal_range_);
    }
    if (soup_.indices.size() + ring_.size() > kMaxCount)
      throw InputError(located(path_, s.line, "more than 4294967295 vertex references"));
    // A group is made by its first face: groups without faces are not kept.
    if (group_ == kNoGroup) {
      auto [it, added] = group_index_.try_emplace(group_name_, uint32_t(soup_.groups.size()));
      if (added) soup_.groups.push_back(group_name_);
      group_ = it->second;
    }
    soup_.add_polygon(ring_, material_, group_);
  }

  // A vt or vn index: an integer, not 0; out of range is a warning (the
  // first line), as these are not read.
  void other_index(long line, std::string_view ref, std::string_view word, const char* what,
                   uint64_t count, Ahead& ahead, long& range_line) {
    int64_t i;
    if (!parse_obj_integer(word, i)) bad_reference(line, ref);
    if (i == 0)
      throw InputError(
          located(path_, line,
                  std::string(what) + " index 0 in " + quoted_word(ref) + " (OBJ counts from 1)"));
    uint64_t id;
    if (!resolve(i, count, ahead, line, id) && range_line == 0) range_line = line;
  }

  [[noreturn]] void bad_reference(long line, std::string_view ref) {
    throw InputError(located(path_, line,
                             "bad vertex reference " + quoted_word(ref) +
                                 " (v, v/vt, v//vn or v/vt/vn, with integer indices)"));
  }

  [[noreturn]] void out_of_range(long line, std::string_view index, uint64_t count) {
    throw InputError(located(path_, line,
                             "vertex index " + std::string(index) + " out of range (" +
                                 std::to_string(count) + " vertices)"));
  }

  void set_group(std::string name) {
    group_name_ = std::move(name);
    group_ = kNoGroup;
  }

  void use_material(const ObjStatement& s) {
    auto it = material_index_.find(std::string(s.rest));
    // Else the first word, as tinyobjloader read the name ("usemtl red # x").
    if (it == material_index_.end() && s.words.size() > 1)
      it = material_index_.find(std::string(s.words[0]));
    if (it != material_index_.end()) {
      material_ = it->second;
      return;
    }
    material_ = kNoMaterial;
    unknown_materials_.add(s.rest, s.line,
                           libraries_.empty()
                               ? "material used, but no material library loaded: default material"
                               : "material not in the material libraries: default material");
  }

  void libraries(const ObjStatement& s) {
    if (s.rest.empty()) {
      warnings_.push_back(located(path_, s.line, "warning: mtllib without a file name"));
      return;
    }
    for (const std::string& name : library_names(s.rest, dir_)) {
      const fs::path file = dir_ / name;
      std::error_code ec;
      if (!fs::exists(file, ec)) {
        warnings_.push_back(
            located(path_, s.line,
                    "warning: material library '" + name + "' not found; default materials used"));
        continue;
      }
      if (!libraries_.insert(file.lexically_normal().string()).second) continue;  // loaded
      for (const MtlMaterial& m : load_mtl(file.string(), warnings_)) {
        const std::string& n = m.material.name;
        auto [it, added] = material_index_.try_emplace(n, uint32_t(materials_.size()));
        if (added) {
          materials_.push_back(m.material);
          defined_at_.push_back(file.string() + ":" + std::to_string(m.line));
          continue;
        }
        // As before pmlab read MTL itself: the last values win.
        warnings_.push_back(located(file.string(), m.line,
                                    "warning: material '" + n + "' defined again (first at " +
                                        defined_at_[it->second] + "); this definition is used"));
        materials_[it->second] = m.material;
      }
    }
  }

  PolygonSoup finish() {
    if (uint64_t(vertex_ahead_.index) > soup_.positions.size())
      out_of_range(vertex_ahead_.line, std::to_string(vertex_ahead_.index), soup_.positions.size());
    if (uint64_t(texcoord_ahead_.index) > texcoords_ && texcoord_range_ == 0)
      texcoord_range_ = texcoord_ahead_.line;
    if (uint64_t(normal_ahead_.index) > normals_ && normal_range_ == 0)
      normal_range_ = normal_ahead_.line;
    if (texcoord_range_ > 0)
      warnings_.push_back(located(path_, texcoord_range_,
                                  "warning: texture coordinate index out of range (" +
                                      std::to_string(texcoords_) +
                                      " vt lines), ignored as pmlab reads none"));
    if (normal_range_ > 0)
      warnings_.push_back(located(path_, normal_range_,
                                  "warning: normal index out of range (" +
                                      std::to_string(normals_) +
                                      " vn lines), ignored as pmlab reads none"));
    skipped_.report(path_, "statements of more keywords, ignored", warnings_);
    unknown_materials_.report(path_, "more unknown materials: default material", warnings_);
    if (soup_.polygon_count() == 0)
      throw InputError(path_ + ": no faces (" +
                       (statements_ == 0
                            ? std::string("the file is empty or only comments")
                            : std::to_string(soup_.positions.size()) + " vertices, no f line") +
                       "): not a scene");

    // The libraries' materials first, then "default" when a face needs it (a
    // library material of that name serves).
    soup_.materials = materials_;
    uint32_t fallback = kNoMaterial;
    for (uint32_t& m : soup_.material) {
      if (m != kNoMaterial) continue;
      if (fallback == kNoMaterial) {
        const auto it = material_index_.find("default");
        fallback = it != material_index_.end() ? it->second : soup_.material_id("default");
      }
      m = fallback;
    }
    return std::move(soup_);
  }

  const std::string path_;
  const fs::path dir_;
  std::vector<std::string>& warnings_;
  PolygonSoup soup_;
  std::vector<uint32_t> ring_;
  uint64_t statements_ = 0, texcoords_ = 0, normals_ = 0;
  Ahead vertex_ahead_, texcoord_ahead_, normal_ahead_;
  long texcoord_range_ = 0, normal_range_ = 0;  // first line out of range
  std::string group_name_;                      // "" before any g or o
  uint32_t group_ = kNoGroup;
  uint32_t material_ = kNoMaterial;
  std::unordered_map<std::string, uint32_t> group_index_, material_index_;
  std::vector<Material> materials_;
  std::vector<std::string> defined_at_;  // "file:line" of each material's first newmtl
  std::unordered_set<std::string> libraries_;
  SkippedLines skipped_, unknown_materials_;
};

}  // namespace

std::vector<std::string> obj_material_libraries(const std::string& path) {
  std::vector<std::string> files;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return files;
  const fs::path dir = fs::path(path).parent_path();
  std::ifstream in(path, std::ios::binary);
  for (std::string line; std::getline(in, line);) {
    const size_t k = line.find_first_not_of(" \t");
    if (k == std::string::npos || line.compare(k, 6, "mtllib") != 0) continue;
    const size_t from = line.find_first_not_of(" \t", k + 6), to = line.find_last_not_of(" \t\r");
    if (from == std::string::npos || from == k + 6 || to < from) continue;  // "mtllibx", empty
    for (const std::string& name :
         library_names(std::string_view(line).substr(from, to + 1 - from), dir))
      if (fs::is_regular_file(dir / name, ec)) files.push_back((dir / name).string());
  }
  return files;
}

PolygonSoup load_obj(const std::string& path, std::vector<std::string>& warnings) {
  return ObjReader(path, warnings).read();
}

}  // namespace pmlab
