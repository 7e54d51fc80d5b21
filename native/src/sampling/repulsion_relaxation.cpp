#include "infermod/sampling/repulsion_relaxation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "infermod/base/error.h"
#include "infermod/sampling/surface_walk.h"

namespace infermod {
namespace {

using Vec3 = Eigen::Vector3d;

/// Sets at least this large compute their forces in parallel.
constexpr std::int32_t kParallelLimit = 1024;
/// Sets up to this size are searched by brute force over packed float coordinates (patch
/// sub-samples: a grid does not pay off for a hundred points).
constexpr std::int32_t kBruteForceLimit = 256;

/// Samples bucketed in cubic cells of side r, sorted by cell: the samples within r of a point
/// are in the 27 cells around it. Rebuilt each iteration (cheaper than a tree for this use).
class CellGrid {
 public:
  CellGrid(const PointsD& p, double cell) : cell_(cell), origin_(p.colwise().minCoeff().transpose()) {
    entries_.resize(static_cast<std::size_t>(p.rows()));
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      entries_[static_cast<std::size_t>(i)] = {key(cell_of(p.row(i).transpose())), static_cast<std::int32_t>(i)};
    std::sort(entries_.begin(), entries_.end());
  }
  /// Calls fn(j) for every sample j in the 27 cells around q.
  template <typename Fn>
  void around(const Vec3& q, Fn&& fn) const {
    const Eigen::Array3i c = cell_of(q);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint64_t k = key(c + Eigen::Array3i(dx, dy, dz));
          auto it = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(k, std::int32_t{-1}));
          for (; it != entries_.end() && it->first == k; ++it) fn(it->second);
        }
  }

 private:
  Eigen::Array3i cell_of(const Vec3& q) const {
    // Offset by one cell so that the neighbors of the lowest cell stay non-negative.
    return (((q - origin_) / cell_).array().floor() + 1.0).cast<int>();
  }
  static std::uint64_t key(const Eigen::Array3i& c) {
    auto part = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v) & 0x1FFFFFu); };
    return (part(c.x()) << 42) | (part(c.y()) << 21) | part(c.z());
  }
  double cell_;
  Vec3 origin_;
  std::vector<std::pair<std::uint64_t, std::int32_t>> entries_;
};

/// Snaps p (on face) back inside the region's sphere; returns false when it cannot.
bool keep_in_sphere(const SurfaceMesh& mesh, const RelaxationRegion& region, std::int32_t face, Vec3& p) {
  const double r = region.sphere_radius;
  if ((p - region.sphere_center).squaredNorm() <= r * r) return true;
  // The sphere cuts the face's plane in a disk around the center's projection.
  const Vec3 n = mesh.face_normals.row(face).transpose();
  const double h = (region.sphere_center - mesh.corner(face, 0)).dot(n);
  const Vec3 c = region.sphere_center - h * n;
  const double rho_sq = r * r - h * h;
  if (rho_sq <= 0.0) return false;
  const Vec3 radial = p - c;
  Vec3 q = c + radial * (std::sqrt(rho_sq) * (1.0 - 1e-9) / std::max(radial.norm(), 1e-300));
  q = closest_point_on_face(mesh, face, q);
  if ((q - region.sphere_center).squaredNorm() > r * r) return false;
  p = q;
  return true;
}

}  // namespace

void relax_samples(const SurfaceMesh& mesh, SurfaceSamples& samples, const RelaxationOptions& options,
                   const RelaxationRegion& region, Progress& progress) {
  INFERMOD_CHECK(options.iterations >= 0, "relaxation iterations must be >= 0, got " << options.iterations);
  INFERMOD_CHECK(std::isfinite(options.step) && options.step > 0.0, "relaxation step must be > 0, got " << options.step);
  INFERMOD_CHECK(std::isfinite(options.max_move) && options.max_move > 0.0,
                 "relaxation max_move must be > 0, got " << options.max_move);
  INFERMOD_CHECK(std::isfinite(options.radius) && options.radius >= 0.0,
                 "repulsion radius must be >= 0, got " << options.radius);
  const std::int32_t n = samples.size();
  if (n < 2 || options.iterations == 0) return;
  const double area = options.region_area > 0.0 ? options.region_area : mesh.total_area;
  const double r = options.radius > 0.0 ? options.radius : 2.0 * std::sqrt(area / n);  // Eq. A.1
  const double r_sq = r * r;

  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> force(n, 3);
  for (int it = 0; it < options.iterations; ++it) {
    progress.step(static_cast<double>(it) / options.iterations, "relaxing samples");
    std::unique_ptr<CellGrid> grid;
    std::vector<float> xs, ys, zs;
    if (n > kBruteForceLimit) {
      grid = std::make_unique<CellGrid>(samples.positions, r);
    } else {
      xs.resize(static_cast<std::size_t>(n)), ys.resize(static_cast<std::size_t>(n)), zs.resize(static_cast<std::size_t>(n));
      for (std::int32_t j = 0; j < n; ++j)
        xs[static_cast<std::size_t>(j)] = static_cast<float>(samples.positions(j, 0)),
        ys[static_cast<std::size_t>(j)] = static_cast<float>(samples.positions(j, 1)),
        zs[static_cast<std::size_t>(j)] = static_cast<float>(samples.positions(j, 2));
    }
    // A float prefilter a little wider than r; the exact test is in double.
    const float prefilter = static_cast<float>(r_sq * (1.0 + 1e-4));
    auto near_samples = [&](const Vec3& mu, auto&& fn) {
      if (grid) return grid->around(mu, fn);
      const float x = static_cast<float>(mu.x()), y = static_cast<float>(mu.y()), z = static_cast<float>(mu.z());
      for (std::int32_t j = 0; j < n; ++j) {
        const float dx = xs[static_cast<std::size_t>(j)] - x, dy = ys[static_cast<std::size_t>(j)] - y,
                    dz = zs[static_cast<std::size_t>(j)] - z;
        if (dx * dx + dy * dy + dz * dz < prefilter) fn(j);
      }
    };
    // Pass 1 (Algorithm 10, lines 3-9): the summed repulsion on each sample.
    auto forces = [&](std::int32_t begin, std::int32_t end) {
      for (std::int32_t i = begin; i < end; ++i) {
        const Vec3 mu = samples.positions.row(i).transpose();
        const std::int32_t a = samples.faces[static_cast<std::size_t>(i)];
        Vec3 v = Vec3::Zero();
        near_samples(mu, [&](std::int32_t j) {
          if (j == i || (samples.positions.row(j).transpose() - mu).squaredNorm() >= r_sq) return;
          const Vec3 g = map_onto_face_plane(mesh, a, samples.faces[static_cast<std::size_t>(j)],
                                                     samples.positions.row(j).transpose());
          const Vec3 diff = mu - g;
          const double d = diff.norm();
          if (d >= r) return;
          if (d > 1e-12 * r) {
            v += (1.0 - d / r) * diff / d;  // linear fall-off, zero at r
          } else {
            // Coincident samples: push apart along a fixed in-plane direction chosen by index.
            const Vec3 e = (mesh.corner(a, 1) - mesh.corner(a, 0)).normalized();
            v += (i < j ? 1.0 : -1.0) * e;
          }
        });
        force.row(i) = v.transpose();
      }
    };
    if (n >= kParallelLimit) {
      tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, n, 64),
                        [&](const tbb::blocked_range<std::int32_t>& b) { forces(b.begin(), b.end()); });
    } else {
      forces(0, n);
    }
    // Pass 2 (lines 11-13, Eq. A.2): move, then walk back onto the surface.
    auto move = [&](std::int32_t begin, std::int32_t end) {
      for (std::int32_t i = begin; i < end; ++i) {
        Vec3 d = options.step * r * force.row(i).transpose();
        const double len = d.norm();
        if (len > options.max_move * r) d *= options.max_move * r / len;
        if (len == 0.0) continue;
        std::int32_t f = samples.faces[static_cast<std::size_t>(i)];
        Vec3 p = samples.positions.row(i).transpose();
        walk_on_surface(mesh, f, p, d, region.faces);
        if (region.sphere_radius > 0.0 && !keep_in_sphere(mesh, region, f, p)) continue;  // undo the move
        samples.faces[static_cast<std::size_t>(i)] = f;
        samples.positions.row(i) = p.transpose();
      }
    };
    if (n >= kParallelLimit) {
      tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, n, 64),
                        [&](const tbb::blocked_range<std::int32_t>& b) { move(b.begin(), b.end()); });
    } else {
      move(0, n);
    }
  }
  progress.step(1.0, "relaxing samples");
}

}  // namespace infermod
