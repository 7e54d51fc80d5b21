#include "infermod/cloud/voxel_downsample.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <cmath>
#include <limits>

#include "infermod/base/error.h"
#include "infermod/geometry/bounds.h"

namespace infermod {

namespace {

// Linear voxel numbering over the occupied box; the product of the per-axis counts must fit
// in int64, which also bounds each axis count.
struct Grid {
  Eigen::Vector3d origin;
  double voxel_size;
  std::int64_t ny;
  std::int64_t nz;

  std::int64_t key(const Eigen::Vector3f& p) const {
    // Clamping guards the last cell against float rounding just past the counted extent.
    const auto cell = [&](int axis, std::int64_t count) {
      const auto c = static_cast<std::int64_t>(std::floor((p[axis] - origin[axis]) / voxel_size));
      return std::min(std::max<std::int64_t>(c, 0), count - 1);
    };
    return (cell(0, std::numeric_limits<std::int64_t>::max()) * ny + cell(1, ny)) * nz + cell(2, nz);
  }
};

Grid make_grid(const Points& positions, float voxel_size) {
  const AxisAlignedBox box = bounding_box(positions);
  Grid g;
  g.origin = box.min.cast<double>();
  g.voxel_size = voxel_size;
  // Per-axis counts in long double, so that huge ratios are compared before any integer cast.
  long double total = 1.0L;
  std::int64_t counts[3];
  for (int axis = 0; axis < 3; ++axis) {
    const long double cells =
        std::floor(static_cast<long double>(box.max[axis] - box.min[axis]) / static_cast<long double>(voxel_size)) + 1.0L;
    total *= cells;
    INFERMOD_CHECK(total < static_cast<long double>(std::numeric_limits<std::int64_t>::max() / 2),
                   "voxel_downsample: voxel_size " << voxel_size << " is too small for a cloud of extent ("
                       << box.extent().x() << ", " << box.extent().y() << ", " << box.extent().z()
                       << "): the voxel grid would overflow");
    counts[axis] = static_cast<std::int64_t>(cells);
  }
  g.ny = counts[1];
  g.nz = counts[2];
  return g;
}

struct KeyedPoint {
  std::int64_t key;
  std::int32_t index;
  bool operator<(const KeyedPoint& o) const { return key != o.key ? key < o.key : index < o.index; }
};

// Runs of equal keys in sorted order, each identified by its first (smallest) input index.
struct Voxel {
  std::size_t begin;
  std::size_t end;
  std::int32_t first_point;
};

std::vector<Voxel> voxel_runs(const std::vector<KeyedPoint>& sorted) {
  std::vector<Voxel> voxels;
  for (std::size_t b = 0; b < sorted.size();) {
    std::size_t e = b + 1;
    while (e < sorted.size() && sorted[e].key == sorted[b].key) ++e;
    voxels.push_back(Voxel{b, e, sorted[b].index});
    b = e;
  }
  // Output order: by each voxel's first point in input order, as the contract promises.
  tbb::parallel_sort(voxels.begin(), voxels.end(),
                     [](const Voxel& a, const Voxel& b) { return a.first_point < b.first_point; });
  return voxels;
}

Eigen::Vector3f average_rows(const Points& values, const std::vector<KeyedPoint>& sorted, const Voxel& v) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t s = v.begin; s < v.end; ++s) sum += values.row(sorted[s].index).transpose().cast<double>();
  return (sum / static_cast<double>(v.end - v.begin)).cast<float>();
}

// Opposite normals can cancel; the voxel's first normal is then the least surprising answer.
Eigen::Vector3f average_normal(const Points& normals, const std::vector<KeyedPoint>& sorted, const Voxel& v) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t s = v.begin; s < v.end; ++s) sum += normals.row(sorted[s].index).transpose().cast<double>();
  const double length = sum.norm();
  if (length > 1e-12) return (sum / length).cast<float>();
  return normals.row(v.first_point).transpose().normalized();
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, float voxel_size, Indices* voxel_of) {
  INFERMOD_CHECK(std::isfinite(voxel_size) && voxel_size > 0.0f,
                 "voxel_downsample: voxel_size must be positive and finite, got " << voxel_size);
  validate_point_cloud(cloud, "voxel_downsample");
  PointCloud out;
  out.viewpoint = cloud.viewpoint;
  if (voxel_of) voxel_of->assign(cloud.size(), -1);
  if (cloud.empty()) return out;
  const Grid grid = make_grid(cloud.positions, voxel_size);
  const auto n = static_cast<std::int32_t>(cloud.size());
  std::vector<KeyedPoint> keyed(static_cast<std::size_t>(n));
  tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, n, 8192), [&](const tbb::blocked_range<std::int32_t>& r) {
    for (std::int32_t i = r.begin(); i != r.end(); ++i)
      keyed[static_cast<std::size_t>(i)] = KeyedPoint{grid.key(cloud.positions.row(i).transpose()), i};
  });
  // (key, index) pairs are unique, so the sorted order does not depend on the thread count.
  tbb::parallel_sort(keyed.begin(), keyed.end());
  const std::vector<Voxel> voxels = voxel_runs(keyed);

  const auto m = static_cast<Eigen::Index>(voxels.size());
  out.positions.resize(m, 3);
  if (cloud.has_normals()) out.normals.resize(m, 3);
  if (cloud.has_colors()) out.colors.resize(m, 3);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, m, 4096), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index v = r.begin(); v != r.end(); ++v) {
      const Voxel& voxel = voxels[static_cast<std::size_t>(v)];
      out.positions.row(v) = average_rows(cloud.positions, keyed, voxel).transpose();
      if (cloud.has_normals()) out.normals.row(v) = average_normal(cloud.normals, keyed, voxel).transpose();
      if (cloud.has_colors()) out.colors.row(v) = average_rows(cloud.colors, keyed, voxel).transpose();
      if (voxel_of)
        for (std::size_t k = voxel.begin; k < voxel.end; ++k) (*voxel_of)[static_cast<std::size_t>(keyed[k].index)] = static_cast<std::int32_t>(v);
    }
  });
  return out;
}

}  // namespace infermod
