#include "infermod/surface/signed_distance_grid.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "surface/detail/check_samples.h"
#include "surface/detail/fast_exp.h"
#include "surface/detail/sdf_grid_impl.h"
#include "surface/detail/spacing.h"

namespace infermod {

namespace {

const char* const kStage = "signed distance grid";
constexpr std::size_t kLeafChunk = 2048;  // leaves (8^3 voxels each) between progress checks

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

void check_options(const SignedDistanceOptions& o) {
  INFERMOD_CHECK(std::isfinite(o.voxel_size) && o.voxel_size >= 0.0f,
                 "signed_distance_grid: voxel_size must be >= 0 (0 = from the sample spacing), got " << o.voxel_size);
  INFERMOD_CHECK(std::isfinite(o.voxel_factor) && o.voxel_factor > 0.0f,
                 "signed_distance_grid: voxel_factor must be > 0, got " << o.voxel_factor);
  INFERMOD_CHECK(o.band_width >= 1 && o.band_width <= 16,
                 "signed_distance_grid: band_width must be in [1, 16] voxels, got " << o.band_width);
  INFERMOD_CHECK(o.neighbors >= 1, "signed_distance_grid: neighbors must be >= 1, got " << o.neighbors);
  INFERMOD_CHECK(std::isfinite(o.kernel_width) && o.kernel_width >= 0.0f,
                 "signed_distance_grid: kernel_width must be >= 0 (0 = the sample spacing), got " << o.kernel_width);
}

openvdb::Coord nearest_voxel(const Eigen::Vector3f& p, float inv_voxel) {
  return openvdb::Coord(static_cast<int>(std::lround(p.x() * inv_voxel)), static_cast<int>(std::lround(p.y() * inv_voxel)),
                        static_cast<int>(std::lround(p.z() * inv_voxel)));
}

// Distance of v to the surface through the points nearest to it: the distances to their
// tangent planes, (v - q_j) . n_j, blended with Gaussian weights of |v - q_j| (relative to the
// nearest, so that far voxels keep representable weights).
float blended_distance(const Eigen::Vector3f& v, const Points& points, const Points& normals, const Indices& idx,
                       const std::vector<float>& sq, float inv_kernel2) {
  float weighted = 0, total = 0;
  const float nearest = sq.front();
  for (std::size_t j = 0; j < idx.size(); ++j) {
    const float w = detail::fast_exp((nearest - sq[j]) * inv_kernel2);
    const float d = (v - points.row(idx[j]).transpose()).dot(normals.row(idx[j]).transpose());
    weighted += w * d;
    total += w;
  }
  return weighted / total;
}

}  // namespace

SignedDistanceGrid::SignedDistanceGrid(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SignedDistanceGrid::~SignedDistanceGrid() = default;
SignedDistanceGrid::SignedDistanceGrid(SignedDistanceGrid&&) noexcept = default;
SignedDistanceGrid& SignedDistanceGrid::operator=(SignedDistanceGrid&&) noexcept = default;

float SignedDistanceGrid::voxel_size() const { return static_cast<float>(impl_->grid->voxelSize()[0]); }
float SignedDistanceGrid::band() const { return impl_->band; }
std::size_t SignedDistanceGrid::active_voxel_count() const { return impl_->grid->activeVoxelCount(); }

AxisAlignedBox SignedDistanceGrid::active_bounds() const {
  const openvdb::CoordBBox box = impl_->grid->evalActiveVoxelBoundingBox();
  const float vs = voxel_size();
  AxisAlignedBox b;
  b.min = Eigen::Vector3f(box.min().x(), box.min().y(), box.min().z()) * vs;
  b.max = Eigen::Vector3f(box.max().x(), box.max().y(), box.max().z()) * vs;
  return b;
}

float SignedDistanceGrid::value(const Eigen::Vector3f& position) const {
  const openvdb::Vec3d index = impl_->grid->worldToIndex(openvdb::Vec3d(position.x(), position.y(), position.z()));
  return openvdb::tools::BoxSampler::sample(impl_->grid->tree(), index);
}

SignedDistanceGrid signed_distance_grid(const Points& points, const Points& normals, const SignedDistanceOptions& options,
                                        Progress& progress) {
  check_options(options);
  const Points unit = detail::checked_unit_normals(points, normals, "signed_distance_grid");
  progress.step(0.0, kStage);
  init_openvdb();

  const KdTree tree(points);
  float spacing = 0.0f;
  if (options.voxel_size == 0.0f || options.kernel_width == 0.0f) spacing = detail::sample_spacing(tree, points);
  const float voxel = options.voxel_size > 0.0f ? options.voxel_size : options.voxel_factor * spacing;
  const float kernel = options.kernel_width > 0.0f ? options.kernel_width : spacing;
  const float band = static_cast<float>(options.band_width + 1) * voxel;
  const float extent = (points.colwise().maxCoeff() - points.colwise().minCoeff()).maxCoeff();
  const float center_reach = points.cwiseAbs().maxCoeff();
  INFERMOD_CHECK(center_reach / voxel < 1e9f && extent / voxel < 1e6f,
                 "signed_distance_grid: voxel size " << voxel << " is too small for points spanning " << extent
                                                      << " (more than a million voxels along an axis)");

  // Narrow-band topology: the voxel holding each point, dilated by band_width voxels.
  const float inv_voxel = 1.0f / voxel;
  openvdb::MaskTree mask;
  {
    openvdb::tree::ValueAccessor<openvdb::MaskTree> acc(mask);
    for (Eigen::Index i = 0; i < points.rows(); ++i) acc.setValueOn(nearest_voxel(points.row(i).transpose(), inv_voxel));
  }
  openvdb::tools::dilateActiveValues(mask, options.band_width,
                                     openvdb::tools::NN_FACE_EDGE_VERTEX, openvdb::tools::IGNORE_TILES);
  progress.step(0.1, kStage);

  auto sdf = std::make_shared<openvdb::FloatTree>(mask, band, openvdb::TopologyCopy());
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(*sdf);
  const std::size_t leaf_count = leaves.leafCount();
  const float inv_kernel2 = 1.0f / (kernel * kernel);
  const int k = std::min<int>(options.neighbors, static_cast<int>(points.rows()));
  for (std::size_t begin = 0; begin < leaf_count; begin += kLeafChunk) {
    progress.step(0.1 + 0.85 * static_cast<double>(begin) / static_cast<double>(std::max<std::size_t>(leaf_count, 1)), kStage);
    const std::size_t end = std::min(begin + kLeafChunk, leaf_count);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 4), [&](const tbb::blocked_range<std::size_t>& r) {
      Indices idx;
      std::vector<float> sq;
      for (std::size_t l = r.begin(); l != r.end(); ++l) {
        for (auto it = leaves.leaf(l).beginValueOn(); it; ++it) {
          const openvdb::Coord c = it.getCoord();
          const Eigen::Vector3f v(c.x() * voxel, c.y() * voxel, c.z() * voxel);
          tree.knn(v, k, idx, sq);
          const float d = blended_distance(v, points, unit, idx, sq, inv_kernel2);
          it.setValue(std::clamp(d, -band, band));
        }
      }
    });
  }
  // Voxels outside the band take -band inside the surface and +band outside it.
  openvdb::tools::signedFloodFill(*sdf);

  auto impl = std::make_unique<SignedDistanceGrid::Impl>();
  impl->grid = openvdb::FloatGrid::create(sdf);
  impl->grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
  impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
  impl->band = band;
  progress.report(1.0, kStage);
  return SignedDistanceGrid(std::move(impl));
}

}  // namespace infermod
