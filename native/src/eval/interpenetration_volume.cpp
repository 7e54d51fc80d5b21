#include "infermod/eval/interpenetration_volume.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/spatial/ray_caster.h"
#include "infermod/surface/remove_small_components.h"

namespace infermod {

namespace {

// Inside intervals of a mesh along the vertical line through (x, y), from crossing parity.
std::vector<std::pair<float, float>> inside_intervals(const RayCaster& caster, float x, float y, float z0, float z1) {
  std::vector<float> hits;
  const Eigen::Vector3f origin(x, y, z0), up = Eigen::Vector3f::UnitZ();
  float t = 0;
  const float len = z1 - z0, eps = 1e-6f * std::max(len, 1e-20f);
  while (hits.size() < 4096) {
    const RayHit h = caster.cast(origin, up, t, len);
    if (!h.hit) break;
    hits.push_back(z0 + h.distance);
    t = h.distance + eps;
  }
  std::vector<std::pair<float, float>> in;
  for (std::size_t i = 0; i + 1 < hits.size(); i += 2) in.push_back({hits[i], hits[i + 1]});
  return in;
}

double overlap_length(const std::vector<std::pair<float, float>>& a, const std::vector<std::pair<float, float>>& b) {
  double sum = 0;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const float lo = std::max(a[i].first, b[j].first), hi = std::min(a[i].second, b[j].second);
    if (hi > lo) sum += hi - lo;
    if (a[i].second < b[j].second) ++i; else ++j;
  }
  return sum;
}

}  // namespace

double enclosed_volume(const Mesh& mesh) { return signed_volume(mesh); }

InterpenetrationResult interpenetration_volume(const std::vector<Mesh>& meshes, double cell_fraction, Progress& progress) {
  INFERMOD_CHECK(cell_fraction > 0 && cell_fraction <= 0.5, "interpenetration_volume: cell_fraction must be in (0, 0.5], got " << cell_fraction);
  std::vector<Eigen::Vector3f> mn(meshes.size()), mx(meshes.size());
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    validate_mesh(meshes[i], ("mesh " + std::to_string(i)).c_str());
    INFERMOD_CHECK(meshes[i].faces.rows() > 0, "interpenetration_volume: mesh " << i << " has no faces");
    mn[i] = meshes[i].vertices.colwise().minCoeff().transpose();
    mx[i] = meshes[i].vertices.colwise().maxCoeff().transpose();
  }
  std::vector<std::unique_ptr<RayCaster>> casters(meshes.size());
  InterpenetrationResult result;
  for (std::size_t a = 0; a < meshes.size(); ++a) {
    progress.step(static_cast<double>(a) / std::max<std::size_t>(1, meshes.size()), "interpenetration");
    for (std::size_t b = a + 1; b < meshes.size(); ++b) {
      const Eigen::Vector3f lo = mn[a].cwiseMax(mn[b]), hi = mx[a].cwiseMin(mx[b]);
      if ((hi.array() <= lo.array()).any()) continue;
      for (auto i : {a, b})
        if (!casters[i]) casters[i] = std::make_unique<RayCaster>(meshes[i].vertices, meshes[i].faces);
      const double cell = cell_fraction * std::min((mx[a] - mn[a]).norm(), (mx[b] - mn[b]).norm());
      // Columns at cell centers, offset by an irrational fraction so they avoid axis-aligned edges.
      const int nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)));
      const int ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)));
      const double cx = (hi.x() - lo.x()) / nx, cy = (hi.y() - lo.y()) / ny;
      const float z0 = std::min(mn[a].z(), mn[b].z()) - 1e-3f * static_cast<float>(cell);
      const float z1 = std::max(mx[a].z(), mx[b].z()) + 1e-3f * static_cast<float>(cell);
      std::vector<double> col(static_cast<std::size_t>(nx) * ny, 0.0);
      tbb::parallel_for(0, nx * ny, [&](int k) {
        const float x = static_cast<float>(lo.x() + cx * ((k % nx) + 0.5 + 0.0137 * std::sqrt(2.0)));
        const float y = static_cast<float>(lo.y() + cy * ((k / nx) + 0.5 + 0.0113 * std::sqrt(3.0)));
        const auto ia = inside_intervals(*casters[a], x, y, z0, z1);
        if (ia.empty()) return;
        col[k] = overlap_length(ia, inside_intervals(*casters[b], x, y, z0, z1));
      });
      double v = 0;
      for (double c : col) v += c;
      v *= cx * cy;
      if (v > 0) {
        result.pairs.push_back({static_cast<int>(a), static_cast<int>(b), v});
        result.total += v;
      }
    }
  }
  return result;
}

}  // namespace infermod
