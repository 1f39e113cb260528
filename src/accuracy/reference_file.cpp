#include "accuracy/reference_file.h"

#include <cinttypes>
#include <cstdio>

#include "base/csv.h"
#include "base/error.h"
#include "base/fnv1a.h"
#include "photon/photon_file.h"
#include "photon/surface_queries.h"

namespace pmlab {

std::string scene_id(const Mesh& mesh) {
  Fnv1a h;
  h.add(scene_hash(mesh));
  for (double v : {mesh.offset.x, mesh.offset.y, mesh.offset.z}) h.add(v);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h.value());
  return buf;
}

ReferenceSet read_reference_file(const std::string& path, const Mesh& mesh,
                                 const EmbreeScene& scene) {
  ReferenceSet set;
  set.queries = read_surface_queries(path, mesh, scene).queries;
  CsvReader csv(path);  // the value columns, row for row with the queries
  size_t e[3], se[3];
  const char* channel = "rgb";
  for (int c = 0; c < 3; ++c) {
    e[c] = csv.column(std::string("e_") + channel[c]);
    se[c] = csv.column(std::string("se_") + channel[c]);
  }
  const std::optional<size_t> region = csv.find_column("region");
  const std::optional<size_t> id = csv.find_column("scene_id");
  const std::string ours = scene_id(mesh);
  while (csv.next()) {
    if (id && csv.text(*id) != ours)
      throw InputError(located(path, csv.line(),
                               "scene_id " + csv.text(*id) + " is another scene's (this scene's: " +
                                   ours + "): compute its reference with pmlab reference"));
    float v[3], s[3];
    for (int c = 0; c < 3; ++c) {
      v[c] = float(csv.number(e[c]));
      s[c] = float(csv.number(se[c]));
      if (s[c] < 0)
        throw InputError(
            located(path, csv.line(), std::string("se_") + channel[c] + " is negative"));
    }
    set.value.emplace_back(v[0], v[1], v[2]);
    set.se.emplace_back(s[0], s[1], s[2]);
    set.region.push_back(region ? csv.text(*region) : std::string());
  }
  return set;
}

}  // namespace pmlab
