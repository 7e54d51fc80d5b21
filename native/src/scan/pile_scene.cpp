#include "infermod/scan/pile_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "infermod/base/error.h"
#include "infermod/base/random.h"

namespace infermod {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Uniformly distributed rotation (Shoemake's method from three uniforms).
Eigen::Matrix3d random_rotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  Eigen::Quaterniond q(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
                       b * std::sin(2 * kPi * u3));
  return q.normalized().toRotationMatrix();
}

// Per-template instance counts: count * weight / sum by largest remainder.
std::vector<int> instance_counts(int count, std::vector<double> weights, std::size_t templates) {
  if (weights.empty()) weights.assign(templates, 1.0);
  INFERMOD_CHECK(weights.size() == templates,
                 "pile: the mix gives " << weights.size() << " weights for " << templates << " templates");
  double sum = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    INFERMOD_CHECK(std::isfinite(weights[i]) && weights[i] >= 0, "pile: mix weight " << i << " is " << weights[i] << "; expected >= 0");
    sum += weights[i];
  }
  INFERMOD_CHECK(sum > 0, "pile: every mix weight is 0");
  std::vector<int> counts(templates);
  std::vector<std::pair<double, std::size_t>> rest;
  int given = 0;
  for (std::size_t i = 0; i < templates; ++i) {
    const double exact = count * weights[i] / sum;
    counts[i] = static_cast<int>(std::floor(exact + 1e-9));
    given += counts[i];
    rest.push_back({-(exact - counts[i]), i});
  }
  std::sort(rest.begin(), rest.end());
  for (std::size_t k = 0; given < count; ++k, ++given) ++counts[rest[k % rest.size()].second];
  return counts;
}

// Column intervals of one rotated, scaled object centered at the origin in xy: cells [x0, x0+nx)
// x [y0, y0+ny) of side cell; lo/hi = +inf/-inf where the object has no surface.
struct Columns {
  int x0 = 0, y0 = 0, nx = 0, ny = 0;
  std::vector<float> lo, hi;
  double radius = 0;  // xy radius of the footprint
};

void rasterize_triangle(Columns& c, double cell, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& d, int depth) {
  const double minx = std::min({a.x(), b.x(), d.x()}), maxx = std::max({a.x(), b.x(), d.x()});
  const double miny = std::min({a.y(), b.y(), d.y()}), maxy = std::max({a.y(), b.y(), d.y()});
  if (depth < 16 && (maxx - minx > cell || maxy - miny > cell)) {
    // Split at the midpoint of the longest edge until the triangle spans about one cell.
    const double lab = (a - b).squaredNorm(), lbd = (b - d).squaredNorm(), lda = (d - a).squaredNorm();
    if (lab >= lbd && lab >= lda) {
      const Eigen::Vector3d m = 0.5 * (a + b);
      rasterize_triangle(c, cell, a, m, d, depth + 1);
      rasterize_triangle(c, cell, m, b, d, depth + 1);
    } else if (lbd >= lda) {
      const Eigen::Vector3d m = 0.5 * (b + d);
      rasterize_triangle(c, cell, a, b, m, depth + 1);
      rasterize_triangle(c, cell, a, m, d, depth + 1);
    } else {
      const Eigen::Vector3d m = 0.5 * (d + a);
      rasterize_triangle(c, cell, a, b, m, depth + 1);
      rasterize_triangle(c, cell, m, b, d, depth + 1);
    }
    return;
  }
  const float zlo = static_cast<float>(std::min({a.z(), b.z(), d.z()}));
  const float zhi = static_cast<float>(std::max({a.z(), b.z(), d.z()}));
  const int ix0 = static_cast<int>(std::floor(minx / cell)) - c.x0, ix1 = static_cast<int>(std::floor(maxx / cell)) - c.x0;
  const int iy0 = static_cast<int>(std::floor(miny / cell)) - c.y0, iy1 = static_cast<int>(std::floor(maxy / cell)) - c.y0;
  for (int iy = std::max(iy0, 0); iy <= std::min(iy1, c.ny - 1); ++iy)
    for (int ix = std::max(ix0, 0); ix <= std::min(ix1, c.nx - 1); ++ix) {
      const std::size_t k = static_cast<std::size_t>(iy) * c.nx + ix;
      c.lo[k] = std::min(c.lo[k], zlo);
      c.hi[k] = std::max(c.hi[k], zhi);
    }
}

Columns rasterize(const std::vector<Eigen::Vector3d>& v, const Faces& faces, double cell) {
  Eigen::Vector3d mn = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), mx = -mn;
  for (const auto& p : v) mn = mn.cwiseMin(p), mx = mx.cwiseMax(p);
  Columns c;
  c.x0 = static_cast<int>(std::floor(mn.x() / cell)) - 1;
  c.y0 = static_cast<int>(std::floor(mn.y() / cell)) - 1;
  c.nx = static_cast<int>(std::floor(mx.x() / cell)) + 2 - c.x0;
  c.ny = static_cast<int>(std::floor(mx.y() / cell)) + 2 - c.y0;
  c.lo.assign(static_cast<std::size_t>(c.nx) * c.ny, std::numeric_limits<float>::infinity());
  c.hi.assign(c.lo.size(), -std::numeric_limits<float>::infinity());
  for (Eigen::Index f = 0; f < faces.rows(); ++f) rasterize_triangle(c, cell, v[faces(f, 0)], v[faces(f, 1)], v[faces(f, 2)], 0);
  for (const auto& p : v) c.radius = std::max(c.radius, std::hypot(p.x(), p.y()));
  return c;
}

// The heap's top surface: per global cell, the highest z of anything placed (ground_z initially).
struct HeightMap {
  int x0 = 0, y0 = 0, n = 0;
  std::vector<float> top;
  float ground = 0;
  float at(int gx, int gy) const {
    const int ix = gx - x0, iy = gy - y0;
    if (ix < 0 || iy < 0 || ix >= n || iy >= n) return ground;
    return top[static_cast<std::size_t>(iy) * n + ix];
  }
  // Lowest offset dz so that the object's columns, shifted by (sx, sy) cells, lie above the top.
  double rest(const Columns& c, int sx, int sy) const {
    double dz = -std::numeric_limits<double>::infinity();
    for (int iy = 0; iy < c.ny; ++iy)
      for (int ix = 0; ix < c.nx; ++ix) {
        const float lo = c.lo[static_cast<std::size_t>(iy) * c.nx + ix];
        if (lo == std::numeric_limits<float>::infinity()) continue;
        dz = std::max(dz, static_cast<double>(at(c.x0 + ix + sx, c.y0 + iy + sy)) - lo);
      }
    return dz;
  }
  void place(const Columns& c, int sx, int sy, double dz) {
    for (int iy = 0; iy < c.ny; ++iy)
      for (int ix = 0; ix < c.nx; ++ix) {
        const float hi = c.hi[static_cast<std::size_t>(iy) * c.nx + ix];
        if (hi == -std::numeric_limits<float>::infinity()) continue;
        const int gx = c.x0 + ix + sx - x0, gy = c.y0 + iy + sy - y0;
        INFERMOD_CHECK(gx >= 0 && gy >= 0 && gx < n && gy < n, "pile: internal error: object outside the height map");
        float& t = top[static_cast<std::size_t>(gy) * n + gx];
        // Nudge upwards by one float step so the next object cannot share the exact contact z.
        t = std::max(t, std::nextafter(static_cast<float>(hi + dz), std::numeric_limits<float>::infinity()));
      }
  }
};

}  // namespace

PileResult pile_scene(const std::vector<std::string>& names, const std::vector<Mesh>& templates,
                      const PileOptions& o, Progress& progress) {
  INFERMOD_CHECK(!templates.empty(), "pile: no templates given");
  INFERMOD_CHECK(names.size() == templates.size(), "pile: " << names.size() << " names for " << templates.size() << " templates");
  INFERMOD_CHECK(o.count >= 1, "pile: count must be >= 1, got " << o.count);
  INFERMOD_CHECK(o.scale_min > 0 && o.scale_max >= o.scale_min && std::isfinite(o.scale_max),
                 "pile: the scale range must satisfy 0 < lo <= hi, got " << o.scale_min << ", " << o.scale_max);
  INFERMOD_CHECK(o.cell_fraction > 0 && o.cell_fraction <= 0.5, "pile: cell_fraction must be in (0, 0.5], got " << o.cell_fraction);
  INFERMOD_CHECK(o.candidates >= 1, "pile: candidates must be >= 1, got " << o.candidates);
  INFERMOD_CHECK(o.spread > 0 && std::isfinite(o.spread), "pile: spread must be > 0, got " << o.spread);
  INFERMOD_CHECK(o.repose >= 0 && std::isfinite(o.repose), "pile: repose must be >= 0, got " << o.repose);
  INFERMOD_CHECK(std::isfinite(o.ground_z), "pile: ground_z is not finite");

  // Template centers (bounding-box center) and diameters (bounding-box diagonal).
  std::vector<Eigen::Vector3d> center(templates.size());
  std::vector<double> diameter(templates.size());
  for (std::size_t i = 0; i < templates.size(); ++i) {
    validate_mesh(templates[i], ("template \"" + names[i] + "\"").c_str());
    INFERMOD_CHECK(templates[i].faces.rows() > 0, "pile: template \"" << names[i] << "\" has no faces");
    const Eigen::Vector3d mn = templates[i].vertices.colwise().minCoeff().transpose().cast<double>();
    const Eigen::Vector3d mx = templates[i].vertices.colwise().maxCoeff().transpose().cast<double>();
    center[i] = 0.5 * (mn + mx);
    diameter[i] = (mx - mn).norm();
    INFERMOD_CHECK(diameter[i] > 0, "pile: template \"" << names[i] << "\" has zero size");
  }

  // The instance list: counts per template, shuffled so the templates mix in the heap.
  const std::vector<int> counts = instance_counts(o.count, o.mix, templates.size());
  std::vector<int> order;
  for (std::size_t i = 0; i < counts.size(); ++i) order.insert(order.end(), counts[i], static_cast<int>(i));
  Rng rng(o.seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.next() % i]);

  const double mean_scale = 0.5 * (o.scale_min + o.scale_max);
  double mean_diameter = 0, sum_r2 = 0, max_radius = 0;
  for (int t : order) {
    mean_diameter += diameter[t] * mean_scale / order.size();
    const double r = 0.5 * diameter[t] * mean_scale;
    sum_r2 += r * r;
    max_radius = std::max(max_radius, r * o.scale_max / mean_scale);
  }
  const double cell = o.cell_fraction * mean_diameter;
  const double disc = o.spread * std::sqrt(sum_r2);

  HeightMap map;
  map.ground = static_cast<float>(o.ground_z);
  const int half = static_cast<int>(std::ceil((disc + 2.5 * max_radius) / cell)) + 2;
  map.x0 = map.y0 = -half;
  map.n = 2 * half + 1;
  map.top.assign(static_cast<std::size_t>(map.n) * map.n, map.ground);

  PileResult result;
  result.cell = cell;
  for (std::size_t k = 0; k < order.size(); ++k) {
    progress.step(static_cast<double>(k) / order.size(), "pile: dropping objects");
    const int t = order[k];
    const Eigen::Matrix3d rot = random_rotation(rng);
    const double s = o.scale_min + (o.scale_max - o.scale_min) * rng.uniform();
    std::vector<Eigen::Vector3d> v(templates[t].vertices.rows());
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = s * rot * (templates[t].vertices.row(i).transpose().cast<double>() - center[t]);
    const Columns cols = rasterize(v, templates[t].faces, cell);

    // Candidate drop positions (in whole cells, so the object's columns align with the map's).
    const auto cost = [&](int sx, int sy, double& dz) {
      dz = map.rest(cols, sx, sy);
      return dz + o.repose * std::hypot(sx * cell, sy * cell);
    };
    int bx = 0, by = 0;
    double bdz = 0, best = std::numeric_limits<double>::infinity();
    for (int c = 0; c < o.candidates; ++c) {
      const double r = disc * std::sqrt(rng.uniform()), a = 2 * kPi * rng.uniform();
      const int sx = static_cast<int>(std::lround(r * std::cos(a) / cell));
      const int sy = static_cast<int>(std::lround(r * std::sin(a) / cell));
      double dz;
      const double value = cost(sx, sy, dz);
      if (value < best) best = value, bx = sx, by = sy, bdz = dz;
    }
    // Slide towards the axis, one cell at a time, while that does not lift the object.
    for (int step = 0; step < 4 * half && (bx != 0 || by != 0); ++step) {
      const double len = std::hypot(static_cast<double>(bx), static_cast<double>(by));
      int nx = bx - static_cast<int>(std::lround(bx / len)), ny = by - static_cast<int>(std::lround(by / len));
      if (nx == bx && ny == by) break;
      const double dz = map.rest(cols, nx, ny);
      if (dz > bdz + 1e-9 * mean_diameter) break;
      bx = nx, by = ny, bdz = dz;
    }
    map.place(cols, bx, by, bdz);

    const Eigen::Vector3d p(bx * cell, by * cell, bdz);
    SceneObject obj;
    obj.template_name = names[t];
    obj.pose = compose_pose(s, rot, p - s * rot * center[t]);
    result.objects.push_back(obj);
    result.template_of.push_back(t);
    result.radius = std::max(result.radius, std::hypot(p.x(), p.y()) + cols.radius);
    double top = -std::numeric_limits<double>::infinity();
    for (float h : cols.hi) top = std::max(top, static_cast<double>(h));
    result.height = std::max(result.height, top + bdz - o.ground_z);
  }
  progress.report(1.0, "pile: done");
  return result;
}

}  // namespace infermod
