#include "infermod/reconstruct/cloud_preparation.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/base/random.h"
#include "infermod/cloud/estimate_adaptive_normals.h"
#include "infermod/cloud/estimate_noise.h"
#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/cloud/project_to_local_planes.h"
#include "infermod/cloud/voxel_downsample.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Clouds this small are used as given: thinning them saves nothing.
constexpr std::size_t kMinPointsToThin = 1000;
/// Clouds this small are not measured for noise or searched for a floor.
constexpr std::size_t kMinPointsToMeasure = 100;
/// Density: the k-th neighbor's distance at this many points sampled.
constexpr int kDensityNeighbors = 8;
constexpr std::int32_t kDensitySamples = 2000;

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Points per unit area above which max_patch_points thins a cloud (0 = never).
double thinning_target(const std::vector<TemplateModel>& models, const PrepareStageOptions& o) {
  if (o.max_patch_points <= 0.0 || models.empty()) return 0.0;
  const double min_delta = smallest_delta(models);
  return o.max_patch_points / (kPi * min_delta * min_delta);
}

/// Normals over a wider neighborhood, for a noisy cloud: PCA over every point within radius,
/// signed like the given normals around each point (those face the scanner).
Points smoothed_normals(const PointCloud& cloud, double radius, Progress& progress) {
  NormalEstimationOptions ne;
  ne.radius = radius;
  return orient_normals_like(cloud.positions, estimate_normals(cloud.positions, ne, progress), cloud.normals);
}

/// Points the plane's normal to the side holding most of the cloud's other points.
void orient_to_objects(DominantPlane& g, const PointCloud& cloud) {
  std::vector<std::uint8_t> on(static_cast<std::size_t>(cloud.size()), 0);
  for (const std::int32_t i : g.inliers) on[static_cast<std::size_t>(i)] = 1;
  std::size_t above = 0, below = 0;
  for (Eigen::Index i = 0; i < cloud.positions.rows(); ++i) {
    if (on[static_cast<std::size_t>(i)]) continue;
    (g.normal.dot(cloud.positions.row(i).transpose().cast<double>()) + g.offset >= 0.0 ? above : below) += 1;
  }
  if (below > above) g.normal = -g.normal, g.offset = -g.offset;
}

void thin(PreparedCloud& p, const std::vector<TemplateModel>& models, const PrepareStageOptions& o, Progress& progress) {
  if (o.max_patch_points <= 0.0 || p.cloud.size() <= kMinPointsToThin) return;
  if (recognition_density(p.input_density, models, o) >= p.input_density) return;
  progress.step(0.0, "thinning the cloud");
  Indices point_of;
  p.cloud = voxel_downsample(p.cloud, static_cast<float>(1.0 / std::sqrt(thinning_target(models, o))), &point_of);
  p.thinning = ThinningMap(std::move(point_of));
  p.tree = std::make_unique<KdTree>(p.cloud.positions);
}

/// The noise allowance, or new normals for a sparse cloud (a noisy one gets them anyway).
void condition(PreparedCloud& p, const std::vector<TemplateModel>& models, const PrepareStageOptions& o, std::uint64_t seed,
               Progress& progress) {
  p.noise = scene_noise(p.cloud, models, o, seed).sigma;
  if (p.noise > 0.0) {
    progress.step(0.0, "smoothing a noisy cloud");
    p.noise_allowed = prepare_noisy_cloud(p.cloud, p.noise, o, progress);
    p.tree = std::make_unique<KdTree>(p.cloud.positions);
  } else {
    p.sparse_normals = renormal_sparse_cloud(p.cloud, p.input_density, models, o);
  }
  p.least_test_distance = o.noise_distance_sigmas * p.noise_allowed;
}

/// The points whose normal makes more than max_degrees with the ray from the viewpoint.
Indices oblique_points(const PointCloud& cloud, const Eigen::Vector3f& viewpoint, double max_degrees) {
  const float least_cos = static_cast<float>(std::cos(max_degrees * kPi / 180.0));
  Indices out;
  for (Eigen::Index i = 0; i < cloud.positions.rows(); ++i) {
    const Eigen::Vector3f ray = cloud.positions.row(i).transpose() - viewpoint;
    const float length = ray.norm();
    if (length > 0.0f && std::abs(cloud.normals.row(i).dot(ray.transpose())) < least_cos * length) out.push_back(static_cast<std::int32_t>(i));
  }
  return out;
}

void remove_ground(PreparedCloud& p, std::size_t input_points, double min_delta, const PrepareStageOptions& o, std::uint64_t seed) {
  if (o.ground == GroundRemoval::Off || input_points < kMinPointsToMeasure) return;
  DominantPlaneOptions dp;
  dp.distance = p.wide(o.ground_distance_fraction * min_delta);
  dp.seed = seed;
  DominantPlane plane = find_dominant_plane(p.cloud, dp);
  if (o.ground != GroundRemoval::On &&
      static_cast<double>(plane.inliers.size()) < o.ground_min_fraction * static_cast<double>(p.cloud.size()))
    return;
  orient_to_objects(plane, p.cloud);
  p.ground = plane.inliers;
  p.ground_plane = std::move(plane);
}

}  // namespace

ThinningMap::ThinningMap(Indices point_of) : point_of_(std::move(point_of)) {
  std::int32_t count = 0;
  for (const std::int32_t r : point_of_) count = std::max(count, r + 1);
  offsets_.assign(static_cast<std::size_t>(count) + 1, 0);
  for (const std::int32_t r : point_of_) ++offsets_[static_cast<std::size_t>(r) + 1];
  for (std::size_t k = 1; k < offsets_.size(); ++k) offsets_[k] += offsets_[k - 1];
  members_.resize(point_of_.size());
  std::vector<std::int32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t i = 0; i < point_of_.size(); ++i)
    members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(point_of_[i])]++)] = static_cast<std::int32_t>(i);
}

Indices ThinningMap::to_input(const Indices& recognition) const {
  if (identity()) return recognition;
  Indices out;
  for (const std::int32_t r : recognition)
    for (auto k = offsets_[static_cast<std::size_t>(r)]; k < offsets_[static_cast<std::size_t>(r) + 1]; ++k)
      out.push_back(members_[static_cast<std::size_t>(k)]);
  std::sort(out.begin(), out.end());
  return out;
}

Indices ThinningMap::to_recognition(const Indices& input) const {
  if (identity()) return input;
  Indices out;
  for (const std::int32_t i : input) {
    INFERMOD_CHECK(i >= 0 && static_cast<std::size_t>(i) < point_of_.size(), "reconstruct: point index " << i << " is out of range");
    out.push_back(point_of_[static_cast<std::size_t>(i)]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double smallest_delta(const std::vector<TemplateModel>& models) {
  INFERMOD_CHECK(!models.empty(), "reconstruct: the template library is empty");
  double d = models.front().priors.delta;
  for (const auto& m : models) d = std::min(d, m.priors.delta);
  return d;
}

bool in_sensor_frame(const Points& positions) {
  if (positions.rows() == 0) return false;
  const double cos_limit = std::cos(kCameraFrameHalfAngleDegrees * 3.14159265358979323846 / 180.0);
  for (Eigen::Index i = 0; i < positions.rows(); ++i) {
    const Eigen::Vector3d p = positions.row(i).transpose().cast<double>();
    if (!(p.z() > 0.0) || p.z() < cos_limit * p.norm()) return false;
  }
  return true;
}

double measure_cloud_density(const Points& positions, const KdTree& tree, std::uint64_t seed) {
  const auto n = static_cast<std::int32_t>(positions.rows());
  if (n < kDensityNeighbors + 1) return 0.0;
  Rng rng(seed);
  std::vector<double> d;
  Indices idx;
  std::vector<float> d2;
  for (int s = 0; s < std::min(n, kDensitySamples); ++s) {
    const auto i = static_cast<std::int32_t>(rng.uniform() * n);
    tree.knn(positions.row(i).transpose(), kDensityNeighbors + 1, idx, d2);
    const double r2 = d2.back();
    if (r2 > 0.0) d.push_back(kDensityNeighbors / (kPi * r2));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

double recognition_density(double cloud_density, const std::vector<TemplateModel>& models, const PrepareStageOptions& o) {
  const double target = thinning_target(models, o);
  return target > 0.0 && cloud_density > o.thin_above * target ? target : cloud_density;
}

SceneNoise scene_noise(const PointCloud& cloud, const std::vector<TemplateModel>& models, const PrepareStageOptions& o,
                       std::uint64_t seed) {
  SceneNoise n;
  if (o.noise >= 0.0) {
    n.sigma = o.noise;
    return n;
  }
  const double min_delta = smallest_delta(models);
  if (cloud.size() < kMinPointsToMeasure) return n;
  NoiseEstimationOptions no;
  no.radius = min_delta;
  no.seed = seed;
  const NoiseEstimate e = estimate_noise(cloud.positions, no);
  // Unsettled with too few neighbors in most balls is a sparse cloud, not a volume.
  if (!e.settled && 2 * e.measured >= e.sampled) {
    n.surface = false, n.spread = e.sigma, n.reach = e.reach;
    return n;
  }
  n.sigma = e.sigma >= o.noise_floor_fraction * min_delta ? e.sigma : 0.0;
  return n;
}

double prepare_noisy_cloud(PointCloud& cloud, double sigma, const PrepareStageOptions& o, Progress& progress) {
  INFERMOD_CHECK(sigma > 0.0 && std::isfinite(sigma), "prepare_noisy_cloud: sigma must be > 0, got " << sigma);
  INFERMOD_CHECK(cloud.has_normals(), "prepare_noisy_cloud: the cloud needs (oriented) normals");
  cloud.normals = smoothed_normals(cloud, o.noise_normal_sigmas * sigma, progress);
  if (o.noise_smoothing_sigmas <= 0.0) return sigma;
  cloud.positions = project_to_local_planes(cloud.positions, cloud.normals, o.noise_smoothing_sigmas * sigma, 1024, progress);
  const double left = o.noise_after_smoothing * sigma;
  cloud.normals = smoothed_normals(cloud, o.noise_normal_sigmas * left, progress);
  return left;
}

bool renormal_sparse_cloud(PointCloud& cloud, double cloud_density, const std::vector<TemplateModel>& models,
                           const PrepareStageOptions& o) {
  if (o.sparse_normal_points <= 0.0 || cloud.size() < 16 || !cloud.has_normals()) return false;
  const double min_delta = smallest_delta(models);
  if (cloud_density * kPi * min_delta * min_delta >= o.sparse_normal_points) return false;
  cloud.normals = orient_normals_like(cloud.positions, estimate_adaptive_normals(cloud.positions), cloud.normals);
  return true;
}

PreparedCloud prepare_cloud(const PointCloud& input, const std::vector<TemplateModel>& models, const PrepareStageOptions& o,
                            std::uint64_t seed, Progress& progress) {
  const auto t0 = Clock::now();
  const double min_delta = smallest_delta(models);
  PreparedCloud p;
  p.cloud.positions = input.positions;
  p.cloud.normals = input.normals;
  for (Eigen::Index i = 0; i < p.cloud.normals.rows(); ++i) {
    const float length = p.cloud.normals.row(i).norm();
    INFERMOD_CHECK(length > 0.0f, "reconstruct: normal " << i << " is zero");
    p.cloud.normals.row(i) /= length;
  }
  progress.step(0.0, "indexing the cloud");
  p.tree = std::make_unique<KdTree>(p.cloud.positions);
  p.input_density = measure_cloud_density(p.cloud.positions, *p.tree, seed);
  thin(p, models, o, progress);
  condition(p, models, o, seed, progress);
  p.seconds = since(t0);

  const auto tg = Clock::now();
  remove_ground(p, input.size(), min_delta, o, seed);
  p.ground_seconds = since(tg);

  p.density = measure_cloud_density(p.cloud.positions, *p.tree, seed);
  // Every point is an observation the one scanner made, the ground's too.
  const std::optional<Eigen::Vector3f> viewpoint = o.viewpoint ? o.viewpoint : input.viewpoint;
  if (o.use_viewpoint && viewpoint && p.density > 0.0) {
    p.visibility = std::make_unique<VisibilityMap>(p.cloud.positions, *viewpoint, p.density, o.visibility);
    if (p.visibility->empty()) p.visibility.reset();
  }
  if (p.visibility && o.max_incidence_degrees < 90.0) p.oblique = oblique_points(p.cloud, *viewpoint, o.max_incidence_degrees);
  return p;
}

}  // namespace infermod
