#include "scene/mtl_loader.h"

#include "base/error.h"
#include "scene/obj_syntax.h"

namespace pmlab {

namespace {

// MTL statements pmlab does not need; skipped without a word.
bool is_ignored(std::string_view k) {
  static const char* const kIgnored[] = {"Ka",   "Ks",   "Tf",    "Kt",    "Km",        "Ni",
                                         "Ns",   "d",    "Tr",    "illum", "sharpness", "Pr",
                                         "Pm",   "Ps",   "Pc",    "Pcr",   "aniso",     "anisor",
                                         "bump", "disp", "decal", "refl",  "norm"};
  for (const char* i : kIgnored)
    if (k == i) return true;
  return k.substr(0, 4) == "map_";
}

// Kd or Ke: one value (grey) or three.
Rgb colour(const ObjStatement& s, const std::string& path) {
  const std::string key(s.keyword);
  const std::vector<std::string_view> w(s.words.begin(),
                                        s.words.begin() + words_before_comment(s.words));
  if (!w.empty() && (w[0] == "spectral" || w[0] == "xyz"))
    throw InputError(located(path, s.line,
                             key + " " + std::string(w[0]) + " is not supported (pmlab reads " +
                                 key + " r g b or " + key + " grey)"));
  if (w.size() != 1 && w.size() != 3)
    throw InputError(located(
        path, s.line,
        key + " with " + std::to_string(w.size()) + " values (1 for grey or 3 for r g b needed)"));
  float v[3];
  for (size_t i = 0; i < w.size(); ++i) {
    v[i] = parse_obj_real(w[i], path, s.line, key + " value");
    if (v[i] < 0) throw InputError(located(path, s.line, "negative " + key));
  }
  return w.size() == 1 ? Rgb(v[0]) : Rgb(v[0], v[1], v[2]);
}

}  // namespace

std::vector<MtlMaterial> load_mtl(const std::string& path, std::vector<std::string>& warnings) {
  ObjStatements file(path, "MTL");
  SkippedLines skipped;
  std::vector<MtlMaterial> out;
  bool has_kd = false, has_map_kd = false;
  const auto finish = [&] {
    if (!out.empty() && !has_kd && has_map_kd) out.back().material.albedo = Rgb(0.6f);
  };
  for (ObjStatement s; file.next(s);) {
    if (s.keyword == "newmtl") {
      finish();
      MtlMaterial m;
      m.material.name = std::string(s.rest);
      m.material.albedo = Rgb(0.0f);
      m.line = s.line;
      out.push_back(m);
      has_kd = has_map_kd = false;
    } else if (s.keyword == "Kd" || s.keyword == "Ke") {
      const Rgb c = colour(s, path);
      if (out.empty()) {
        skipped.add(s.keyword, s.line, "before any newmtl, ignored");
      } else if (s.keyword == "Kd") {
        out.back().material.albedo = c;
        has_kd = true;
      } else {
        out.back().material.emission = c;
      }
    } else if (s.keyword == "map_Kd") {
      has_map_kd = true;
    } else if (!is_ignored(s.keyword)) {
      skipped.add(s.keyword, s.line, "unknown MTL statement, ignored");
    }
  }
  finish();
  skipped.report(path, "statements of more keywords, ignored", warnings);
  return out;
}

}  // namespace pmlab
