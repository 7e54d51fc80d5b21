#include "infermod/eval/scene_surface_metrics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "eval/detail/surface_points.h"
#include "eval/detail/weld.h"
#include "infermod/eval/match_objects.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

namespace {

std::vector<std::int32_t> face_components(const Mesh& m) {
  const auto weld = detail::weld_identical(m.vertices);
  std::vector<std::int32_t> parent(m.vertices.rows());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    for (int c = 1; c < 3; ++c) {
      const auto a = find(weld[m.faces(f, 0)]), b = find(weld[m.faces(f, c)]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<std::int32_t> comp(m.faces.rows());
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) comp[f] = find(weld[m.faces(f, 0)]);
  return comp;
}

}  // namespace

SceneSurfaceMetrics scene_surface_metrics(const Mesh& surface, const std::vector<Mesh>& objects, const SceneSurfaceOptions& o) {
  INFERMOD_CHECK(o.samples >= 100, "scene surface: samples must be >= 100, got " << o.samples);
  INFERMOD_CHECK(o.isolation > 0 && o.isolation <= 1, "scene surface: isolation must be in (0, 1], got " << o.isolation);
  INFERMOD_CHECK(o.near > 0 && std::isfinite(o.near), "scene surface: near must be > 0, got " << o.near);
  INFERMOD_CHECK(!objects.empty(), "scene surface: no true objects");
  INFERMOD_CHECK(surface.faces.rows() > 0, "scene surface: the surface mesh has no faces");
  SceneSurfaceMetrics r;
  r.topology = mesh_topology(surface);
  r.objects = objects.size();

  // Truth samples, labeled by object.
  const int per = std::max(200, o.samples / static_cast<int>(objects.size()));
  std::vector<double> diam(objects.size());
  Points truth(static_cast<Eigen::Index>(per) * objects.size(), 3);
  std::vector<int> label(truth.rows());
  double mean_diam = 0;
  for (std::size_t j = 0; j < objects.size(); ++j) {
    diam[j] = mesh_diameter(objects[j]);
    mean_diam += diam[j] / objects.size();
    truth.middleRows(static_cast<Eigen::Index>(j) * per, per) = detail::surface_points(objects[j], per, o.seed + 7 + j);
    std::fill(label.begin() + j * per, label.begin() + (j + 1) * per, static_cast<int>(j));
  }
  std::vector<std::int32_t> sface;
  const Points samples = detail::surface_points(surface, o.samples, o.seed, &sface);
  const std::vector<std::int32_t> comp = face_components(surface);
  const KdTree truth_tree(truth), surface_tree(samples);

  // Surface -> truth: accuracy over samples near some object, and their owner.
  std::vector<double> ds(samples.rows());
  std::vector<int> owner(samples.rows(), -1);
  tbb::parallel_for(Eigen::Index(0), samples.rows(), [&](Eigen::Index i) {
    Indices idx;
    std::vector<float> sq;
    truth_tree.knn(samples.row(i).transpose(), 1, idx, sq);
    ds[i] = std::sqrt(static_cast<double>(sq[0]));
    const int j = label[idx[0]];
    if (ds[i] < o.near * diam[j]) owner[i] = j;
  });
  double acc = 0;
  std::size_t counted = 0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i)
    if (owner[i] >= 0) acc += ds[i], ++counted;
  // Truth -> surface: completeness and coverage.
  std::vector<double> dt(truth.rows());
  tbb::parallel_for(Eigen::Index(0), truth.rows(), [&](Eigen::Index i) {
    Indices idx;
    std::vector<float> sq;
    surface_tree.knn(truth.row(i).transpose(), 1, idx, sq);
    dt[i] = std::sqrt(static_cast<double>(sq[0]));
  });
  double comp_sum = 0;
  std::size_t covered = 0;
  for (Eigen::Index i = 0; i < truth.rows(); ++i) {
    comp_sum += dt[i];
    covered += dt[i] < o.near * diam[label[i]];
  }
  r.accuracy = counted ? 100.0 * acc / counted / mean_diam : 0.0;
  r.completeness = 100.0 * comp_sum / truth.rows() / mean_diam;
  r.chamfer = 0.5 * (r.accuracy + r.completeness);
  r.coverage = static_cast<double>(covered) / truth.rows();

  // Components isolating one object and holding most of its samples.
  std::map<std::int32_t, std::map<int, std::size_t>> per_comp;  // component -> object -> samples
  std::vector<std::size_t> per_obj(objects.size(), 0);
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    if (owner[i] < 0) continue;
    ++per_comp[comp[sface[i]]][owner[i]];
    ++per_obj[owner[i]];
  }
  std::vector<char> separated(objects.size(), 0);
  for (const auto& [c, counts] : per_comp) {
    std::size_t total = 0, best = 0;
    int who = -1;
    for (const auto& [j, n] : counts) {
      total += n;
      if (n > best) best = n, who = j;
    }
    if (who >= 0 && best >= o.isolation * total && 2 * best >= per_obj[who]) separated[who] = 1;
  }
  r.objects_separated = static_cast<std::size_t>(std::count(separated.begin(), separated.end(), 1));
  return r;
}

}  // namespace infermod
