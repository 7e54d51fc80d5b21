#pragma once
// The prepare stage of Reconstruct (beyond the dissertation, which took a clean, evenly sampled
// scan as given): a cloud denser than recognition needs is thinned, its position noise measured
// and allowed for, a sparse cloud given normals of its own surfaces, the floor taken out, and a
// single view mapped as its scanner saw it.
#include <memory>
#include <optional>

#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"
#include "infermod/recognize/dominant_plane.h"
#include "infermod/recognize/template_model.h"
#include "infermod/recognize/visibility_map.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

enum class GroundRemoval {
  Off,   ///< the dissertation: no plane is taken out
  Auto,  ///< the dominant plane is removed when it holds at least ground_min_fraction of the points
  On,    ///< the dominant plane is always removed
};

struct PrepareStageOptions {
  int normal_neighbors = 16;                 ///< k of the PCA normals estimated for a cloud that has none
  std::optional<Eigen::Vector3f> viewpoint;  ///< scanner position of a single-view cloud; none = the cloud's own (PCD VIEWPOINT)
  bool use_viewpoint = true;                 ///< judge a single view by what its scanner could see (false: as several views)
  VisibilityMapOptions visibility;           ///< the depth map of that one view
  double max_incidence_degrees = 80.0;       ///< single view: points seen more obliquely (mixed pixels at depth edges) are not recognized from; 90 = all
  double max_patch_points = 6.0;             ///< thin a denser cloud to about this many points per support disc of the smallest template; 0 = every point
  double thin_above = 1.5;                   ///< ... when it is more than this many times denser than that
  double noise = -1.0;                       ///< sigma of the position noise (length); < 0 = measured, 0 = none
  double noise_floor_fraction = 0.1;         ///< a measured sigma below this fraction of the smallest delta counts as none
  double noise_distance_sigmas = 2.5;        ///< with noise, every distance test is at least this many sigmas
  double noise_normal_sigmas = 3.0;          ///< with noise, normals are estimated over this many sigmas
  double noise_smoothing_sigmas = 3.0;       ///< ... and points projected onto their local planes over this many; 0 = not projected
  double noise_after_smoothing = 0.5;        ///< share of the sigma the tests allow for after that projection
  double sparse_normal_points = 3.0;         ///< fewer points than this per disc of the smallest delta: adaptive-neighborhood normals; 0 = never
  GroundRemoval ground = GroundRemoval::Auto;
  double ground_min_fraction = 0.3;          ///< Auto removes the plane when it holds this share of the points
  double ground_distance_fraction = 0.3;     ///< plane inlier distance, fraction of the smallest delta
};

/// Which input points each recognition point stands for once a cloud is thinned; the identity
/// when it was used as given.
class ThinningMap {
 public:
  ThinningMap() = default;
  /// From voxel_downsample's map: per input point, the recognition point it went into.
  explicit ThinningMap(Indices recognition_point_of);
  bool identity() const { return point_of_.empty(); }
  /// Input indices of recognition points, sorted (the identity map returns them as given).
  Indices to_input(const Indices& recognition) const;
  /// Recognition indices of input points, sorted, without repeats; throws Error for an index
  /// out of range (the identity map returns them as given).
  Indices to_recognition(const Indices& input) const;

 private:
  Indices point_of_;                 // per input point
  Indices members_;                  // input points by recognition point
  std::vector<std::int32_t> offsets_;  // recognition point r holds members_[offsets_[r] .. offsets_[r + 1])
};

/// A cloud as recognition reads it.
struct PreparedCloud {
  PointCloud cloud;                        ///< thinned, smoothed when noisy, unit normals
  std::unique_ptr<KdTree> tree;            ///< over cloud
  ThinningMap thinning;
  double input_density = 0.0;              ///< points per unit area of the input
  double density = 0.0;                    ///< of cloud
  double noise = 0.0;                      ///< sigma of the input's position noise, measured or given
  double noise_allowed = 0.0;              ///< the sigma the distance tests allow for
  double least_test_distance = 0.0;        ///< noise_distance_sigmas x noise_allowed
  bool sparse_normals = false;             ///< the normals were estimated again for a sparse cloud
  Indices ground;                          ///< cloud indices of the removed plane
  std::optional<DominantPlane> ground_plane;  ///< when removed; its normal points to the objects' side
  /// The removed plane's spread (DominantPlane::spread), 0 without one: the error a rigid fit
  /// meets at object scale (a depth camera's smooth ripple, a warped board), which the local
  /// noise estimate does not see.
  double ground_spread() const { return ground_plane ? ground_plane->spread : 0.0; }
  /// Single view: points whose normal is more than max_incidence_degrees off their view ray.
  /// A depth camera's mixed pixels between an edge and the background form such streaks along
  /// the rays; they stay observations (the visibility map has them) but seed and explain nothing.
  Indices oblique;
  std::unique_ptr<VisibilityMap> visibility;  ///< a single view with a known scanner position only
  double seconds = 0.0, ground_seconds = 0.0;

  /// A distance test's length, never below what the noise allows for.
  double wide(double length) const { return std::max(length, least_test_distance); }
};

/// Prepares input (finite, with normals pointing out of the objects; they are made unit) for
/// recognition of models. Throws Error for a zero normal. Deterministic for a seed.
PreparedCloud prepare_cloud(const PointCloud& input, const std::vector<TemplateModel>& models,
                            const PrepareStageOptions& options, std::uint64_t seed, Progress& progress = no_progress());

/// The smallest support radius of a non-empty library: the finest scale recognition looks at.
double smallest_delta(const std::vector<TemplateModel>& models);

/// Points per unit area of a cloud: the median over up to 2000 points of k / (pi r_k^2), r_k
/// the distance to the k-th neighbor (k = 8). Exact for uniformly scattered points; a square
/// grid reads 4 / pi too high (its 8 nearest lie on a square, not a disc).
double measure_cloud_density(const Points& positions, const KdTree& tree, std::uint64_t seed = 1);

/// Widest angle from the +z axis at which a depth camera's own frame holds points: beyond the
/// widest fields of view of depth cameras (about 75 degrees half-diagonal).
constexpr double kCameraFrameHalfAngleDegrees = 80.0;

/// Whether the cloud lies as a single view in its own sensor's frame does (the OpenCV
/// convention of depth cameras and of laser scans exported per view: the sensor at the origin,
/// looking along +z): every point in front of the origin (z > 0) and within
/// kCameraFrameHalfAngleDegrees of the +z axis. A scene in world coordinates, with a floor
/// through the origin or points around it, is not.
bool in_sensor_frame(const Points& positions);

/// The density recognition works at: cloud_density, or the thinning target when
/// max_patch_points thins the cloud.
double recognition_density(double cloud_density, const std::vector<TemplateModel>& models, const PrepareStageOptions& options);

struct SceneNoise {
  double sigma = 0.0;    ///< the position noise recognition assumes (length)
  bool surface = true;   ///< false: the points fill a volume at the templates' scale (the estimate never settled)
  double spread = 0.0;   ///< measured spread off the local planes, when not a surface
  double reach = 0.0;    ///< ... and the width of the widest balls it was measured in
};

/// The position noise recognition assumes: options.noise when >= 0, otherwise estimate_noise on
/// the cloud (first radius: the smallest delta), 0 when that is below noise_floor_fraction of
/// the smallest delta. A measured cloud whose spread keeps up with the ball through every
/// doubling (up to 32 smallest deltas) is no surface at the templates' scale: surface is false.
SceneNoise scene_noise(const PointCloud& cloud, const std::vector<TemplateModel>& models, const PrepareStageOptions& options,
                       std::uint64_t seed);

/// Readies a cloud with position noise sigma: normals re-estimated over noise_normal_sigmas
/// sigmas (signed like the given ones), points projected onto their local planes over
/// noise_smoothing_sigmas sigmas, normals estimated again. Returns the sigma the distance tests
/// then allow for. Calibration treats the templates' noisy scans the same way. Cancelled via
/// progress between chunks of each pass (on a cloud that is no surface a pass takes minutes).
double prepare_noisy_cloud(PointCloud& cloud, double sigma, const PrepareStageOptions& options, Progress& progress = no_progress());

/// Re-estimates the normals of a sparse cloud (sparse_normal_points) at cloud_density, its
/// density as measured, signed like the given ones. Returns whether it did.
bool renormal_sparse_cloud(PointCloud& cloud, double cloud_density, const std::vector<TemplateModel>& models,
                           const PrepareStageOptions& options);

}  // namespace infermod
