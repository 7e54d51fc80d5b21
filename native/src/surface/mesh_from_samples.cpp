#include "infermod/surface/mesh_from_samples.h"

#include <openvdb/tools/VolumeToMesh.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/surface/remove_small_components.h"
#include "infermod/surface/sample_spacing.h"
#include "surface/detail/check_samples.h"
#include "surface/detail/sdf_grid_impl.h"
#include "surface/detail/sub_progress.h"

namespace infermod {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Contours the zero level of the grid. OpenVDB returns quads (and, when adaptive, triangles)
// wound clockwise seen from outside a level set (negative inside); they are reversed here so
// that faces wind counter-clockwise, the project's convention. Each quad is split along its
// shorter diagonal, which keeps the triangles closer to equilateral.
Mesh contour(const SignedDistanceGrid& grid, float adaptivity) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid.impl().grid, points, triangles, quads, 0.0, adaptivity, true);
  Mesh m;
  m.vertices.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    m.vertices.row(static_cast<Eigen::Index>(i)) << points[i].x(), points[i].y(), points[i].z();
  m.faces.resize(static_cast<Eigen::Index>(triangles.size() + 2 * quads.size()), 3);
  Eigen::Index f = 0;
  auto add = [&](unsigned a, unsigned b, unsigned c) {
    m.faces.row(f++) << static_cast<std::int32_t>(c), static_cast<std::int32_t>(b), static_cast<std::int32_t>(a);
  };
  for (const auto& t : triangles) add(t[0], t[1], t[2]);
  auto at = [&](unsigned i) { return m.vertices.row(i).transpose(); };
  for (const auto& q : quads) {
    if ((at(q[0]) - at(q[2])).squaredNorm() <= (at(q[1]) - at(q[3])).squaredNorm()) {
      add(q[0], q[1], q[2]);
      add(q[0], q[2], q[3]);
    } else {
      add(q[0], q[1], q[3]);
      add(q[1], q[2], q[3]);
    }
  }
  return m;
}

}  // namespace

MeshFromSamplesResult mesh_from_samples(const Points& samples, const Points& normals, const MeshFromSamplesOptions& options,
                                        Progress& progress) {
  const auto start = Clock::now();
  INFERMOD_CHECK(std::isfinite(options.adaptivity) && options.adaptivity >= 0.0f && options.adaptivity <= 1.0f,
                 "mesh_from_samples: adaptivity must be in [0, 1], got " << options.adaptivity);
  INFERMOD_CHECK(std::isfinite(options.min_component_volume_fraction) && options.min_component_volume_fraction >= 0.0 &&
                     options.min_component_volume_fraction <= 1.0,
                 "mesh_from_samples: min_component_volume_fraction must be in [0, 1], got "
                     << options.min_component_volume_fraction);
  const Points unit = detail::checked_unit_normals(samples, normals, "mesh_from_samples");
  MeshFromSamplesResult result;

  // 1. Smooth the samples onto the MLS surface (App. B).
  auto t = Clock::now();
  Points surface_points, surface_normals;
  if (options.project) {
    detail::SubProgress sub(progress, 0.0, 0.5);
    MlsResult mls = mls_project(samples, unit, options.mls, sub);
    result.h = mls.h;
    result.spacing = mls.spacing;
    // A point where the sample normals cancel (two opposite sheets closer than h) has no MLS
    // direction; it carries no orientation and is left out of the distance field.
    Eigen::Index kept = 0;
    for (Eigen::Index i = 0; i < mls.points.rows(); ++i)
      if (mls.normals.row(i).squaredNorm() > 0.5f) {
        mls.points.row(kept) = mls.points.row(i);
        mls.normals.row(kept) = mls.normals.row(i);
        ++kept;
      }
    INFERMOD_CHECK(kept >= detail::kMinSurfaceSamples,
                   "mesh_from_samples: the MLS projection left only " << kept << " oriented points (are the normals consistent?)");
    mls.points.conservativeResize(kept, 3);
    mls.normals.conservativeResize(kept, 3);
    surface_points = std::move(mls.points);
    surface_normals = std::move(mls.normals);
  } else {
    surface_points = samples;
    surface_normals = unit;
  }
  result.projection_seconds = seconds_since(t);

  // 2. Signed distance in a narrow band.
  t = Clock::now();
  SignedDistanceOptions grid_options = options.grid;
  if (result.spacing == 0.0f && (grid_options.voxel_size == 0.0f || grid_options.kernel_width == 0.0f))
    result.spacing = sample_spacing(samples);
  if (grid_options.voxel_size == 0.0f) grid_options.voxel_size = grid_options.voxel_factor * result.spacing;
  if (grid_options.kernel_width == 0.0f) grid_options.kernel_width = result.spacing;
  SignedDistanceGrid grid = [&] {
    detail::SubProgress sub(progress, 0.5, 0.85);
    return signed_distance_grid(surface_points, surface_normals, grid_options, sub);
  }();
  result.voxel_size = grid.voxel_size();
  result.active_voxels = grid.active_voxel_count();
  result.grid_seconds = seconds_since(t);

  // 3. Zero level -> triangles.
  t = Clock::now();
  progress.step(0.85, "meshing");
  result.mesh = contour(grid, options.adaptivity);
  result.meshing_seconds = seconds_since(t);

  // 4. Interior bubbles and loose fragments.
  t = Clock::now();
  progress.step(0.95, "removing small components");
  const ComponentRemovalResult removal = remove_small_components(result.mesh, options.min_component_volume_fraction);
  result.components = removal.components;
  result.components_removed = removal.removed;
  INFERMOD_CHECK(result.mesh.faces.rows() > 0,
                 "mesh_from_samples: the signed distance has no zero crossing (voxel size "
                     << result.voxel_size << " may be too large for the samples)");
  result.cleanup_seconds = seconds_since(t);
  progress.report(1.0, "meshing done");
  result.total_seconds = seconds_since(start);
  return result;
}

}  // namespace infermod
