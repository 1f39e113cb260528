#include "scene/edge_table.h"

#include <algorithm>
#include <tuple>

namespace pmlab {

EdgeTable build_edge_table(const Mesh& mesh) {
  struct Item {
    uint32_t v0, v1, polygon;
    bool forward;
  };
  std::vector<Item> items;
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
    if (mesh.degenerate[p]) continue;
    const Polygon& poly = mesh.polygons[p];
    for (uint32_t k = 0; k < poly.count; ++k) {
      uint32_t a = mesh.indices[poly.first + k];
      uint32_t b = mesh.indices[poly.first + (k + 1) % poly.count];
      items.push_back({std::min(a, b), std::max(a, b), p, a < b});
    }
  }
  std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
    return std::tie(x.v0, x.v1, x.polygon, x.forward) < std::tie(y.v0, y.v1, y.polygon, y.forward);
  });

  EdgeTable table;
  std::vector<EdgeUse> uses;
  for (size_t i = 0; i < items.size();) {
    size_t j = i;
    while (j < items.size() && items[j].v0 == items[i].v0 && items[j].v1 == items[i].v1) ++j;
    // Drop bridge pairs: one polygon walking the edge both ways.
    uses.clear();
    for (size_t k = i; k < j; ++k) {
      if (k + 1 < j && items[k + 1].polygon == items[k].polygon &&
          items[k + 1].forward != items[k].forward) {
        ++k;
        continue;
      }
      uses.push_back({items[k].polygon, items[k].forward});
    }
    if (!uses.empty()) {
      Edge e{items[i].v0, items[i].v1, uint32_t(table.uses.size()), uint32_t(uses.size())};
      table.uses.insert(table.uses.end(), uses.begin(), uses.end());
      table.edges.push_back(e);
      if (e.count == 1) ++table.boundary;
      if (e.count == 2) {
        ++table.manifold;
        if (uses[0].forward == uses[1].forward) ++table.inconsistent;
      }
      if (e.count > 2) ++table.nonmanifold;
    }
    i = j;
  }
  return table;
}

}  // namespace pmlab
