#include "scene/light_sampler.h"

#include "scene/scene.h"

namespace pmlab {

LightSampler::LightSampler(const Mesh& mesh) {
  std::vector<int> light_of(mesh.polygon_count(), -1);
  std::vector<uint32_t> polygon_of;  // per light
  double total = 0;
  std::vector<double> weights;
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p) {
    const Rgb power = emitted_power(mesh, p);
    const double w = double(power.r) + double(power.g) + double(power.b);
    if (!(w > 0)) continue;
    light_of[p] = int(lights_.size());
    Light light;
    light.radiance = mesh.material_of(p).emission;
    light.power = power;
    light.normal = Vec3f(mesh.normals[p]);
    lights_.push_back(light);
    polygon_of.push_back(p);
    weights.push_back(w);
    total += w;
  }
  // Triangles grouped by light, each light's area CDF normalised to 1.
  std::vector<std::vector<uint32_t>> triangles(lights_.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int l = light_of[mesh.triangle_polygon[t]];
    if (l >= 0) triangles[size_t(l)].push_back(uint32_t(t));
  }
  pdf_area_.assign(mesh.polygon_count(), 0.0f);
  double cumulative = 0;
  for (size_t l = 0; l < lights_.size(); ++l) {
    Light& light = lights_[l];
    cumulative += weights[l];
    light_cdf_.push_back(float(cumulative / total));
    // Selected with probability w / total: power / that, in double.
    const double scale = total / weights[l];
    light.power = Rgb(float(light.power.r * scale), float(light.power.g * scale),
                      float(light.power.b * scale));
    light.first = uint32_t(corners_.size());
    std::vector<double> areas;
    double area = 0;
    for (uint32_t t : triangles[l]) {
      const auto& tri = mesh.triangles[t];
      const Vec3d a = Vec3d(mesh.positions[tri[0]]), b = Vec3d(mesh.positions[tri[1]]),
                  c = Vec3d(mesh.positions[tri[2]]);
      areas.push_back(0.5 * length(cross(b - a, c - a)));
      area += areas.back();
      corners_.push_back({mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]});
    }
    light.inv_pdf = float(area * scale);
    pdf_area_[polygon_of[l]] = float(1 / (area * scale));
    double running = 0;
    for (double a : areas) triangle_cdf_.push_back(float((running += a) / area));
    if (!triangle_cdf_.empty()) triangle_cdf_.back() = 1;
    light.end = uint32_t(corners_.size());
  }
  if (!light_cdf_.empty()) light_cdf_.back() = 1;
}

}  // namespace pmlab
