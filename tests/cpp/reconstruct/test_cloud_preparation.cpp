// The prepare stage (reconstruct/cloud_preparation.h): the thinning map, the cloud's density
// and noise, the thinning decision and the floor, on grids and planes whose answers are known.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "../test_helpers.h"
#include "infermod/base/error.h"
#include "infermod/reconstruct/cloud_preparation.h"
#include "recognize/recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

Indices iota(std::int32_t n) {
  Indices r(static_cast<std::size_t>(n));
  std::iota(r.begin(), r.end(), 0);
  return r;
}

TEST(CloudPreparation, ThinningMapTranslatesBothWays) {
  // Five input points thinned to three: recognition point 0 stands for inputs 1 and 4, point 1
  // for input 3, point 2 for inputs 0 and 2.
  const ThinningMap map(Indices{2, 0, 2, 1, 0});
  EXPECT_FALSE(map.identity());
  EXPECT_EQ(map.to_input({2}), (Indices{0, 2}));
  EXPECT_EQ(map.to_input({2, 0}), (Indices{0, 1, 2, 4}));
  EXPECT_EQ(map.to_input({1, 0, 2}), (Indices{0, 1, 2, 3, 4}));
  EXPECT_EQ(map.to_input({}), Indices{});
  EXPECT_EQ(map.to_recognition({4, 1, 0}), (Indices{0, 2}));
  EXPECT_EQ(map.to_recognition({3, 3, 2}), (Indices{1, 2}));
  for (const std::int32_t bad : {5, -1})
    EXPECT_TRUE(test::mentions(test::error_message([&] { map.to_recognition({0, bad}); }), std::to_string(bad)));
  // Round trip: the inputs of some recognition points lead back to exactly those points.
  EXPECT_EQ(map.to_recognition(map.to_input({0, 2})), (Indices{0, 2}));
}

TEST(CloudPreparation, DefaultThinningMapIsTheIdentity) {
  const ThinningMap map;
  EXPECT_TRUE(map.identity());
  EXPECT_EQ(map.to_input({0, 3, 7}), (Indices{0, 3, 7}));
  EXPECT_EQ(map.to_recognition({1, 2, 9}), (Indices{1, 2, 9}));
}

TEST(CloudPreparation, SmallestDeltaIsTheFinestTemplatesSupportRadius) {
  std::vector<TemplateModel> models{box_model(), box_model(), box_model()};
  models[0].priors.delta = 0.03;
  models[1].priors.delta = 0.01;
  models[2].priors.delta = 0.02;
  EXPECT_EQ(smallest_delta(models), 0.01);
  EXPECT_THROW(smallest_delta({}), Error);
}

/// A square grid of side `side` cells `spacing` apart in the plane z = height (normals +z).
test::OrientedPoints floor_grid(double side, double spacing, double height = 0.0) {
  return test::box_face_grid(Eigen::Vector3d(-side / 2, -side / 2, height), Eigen::Vector3d(side / 2, side / 2, height),
                             5, spacing);
}

TEST(CloudPreparation, DensityOfASquareGridFollowsItsEighthNeighbor) {
  // On a square grid of spacing s the 8 nearest neighbors are the 4 at s and the 4 at s sqrt 2:
  // k / (pi r_k^2) = 8 / (2 pi s^2). Only the border row differs, far fewer than half.
  const double s = 0.01;
  const test::OrientedPoints g = floor_grid(0.4, s);
  const Points p = g.positions.cast<float>();
  const double density = measure_cloud_density(p, KdTree(p));
  EXPECT_NEAR(density, 4.0 / (M_PI * s * s), 1e-4 * density);
}

TEST(CloudPreparation, DensityOfUniformlyScatteredPointsIsTheirCountPerArea) {
  // For a uniform scatter of n points per unit area, pi r_8^2 n follows a Gamma(8) law whose
  // median is 7.67: the median of 8 / (pi r_8^2) is n x 1.04.
  const int n = 20000;
  const Points p = test::noisy_plane(n, 1e-9, 3);
  const double density = measure_cloud_density(p, KdTree(p));
  EXPECT_NEAR(density, 1.04 * n, 0.04 * n);
  const Points eight = p.topRows(8);
  EXPECT_EQ(measure_cloud_density(eight, KdTree(eight)), 0.0) << "fewer points than neighbors";
}

TEST(CloudPreparation, RecognitionDensityIsTheThinningTargetOnlyAboveThinAboveTimesIt) {
  const std::vector<TemplateModel> models{box_model()};
  const double delta = box_model().priors.delta;
  PrepareStageOptions o;
  const double target = o.max_patch_points / (M_PI * delta * delta);
  EXPECT_DOUBLE_EQ(recognition_density(0.99 * o.thin_above * target, models, o), 0.99 * o.thin_above * target);
  EXPECT_DOUBLE_EQ(recognition_density(1.01 * o.thin_above * target, models, o), target);
  EXPECT_DOUBLE_EQ(recognition_density(100 * target, models, o), target);
  o.max_patch_points = 0.0;  // every point
  EXPECT_EQ(recognition_density(100 * target, models, o), 100 * target);
}

/// A box on a floor: a square floor grid at the box's bottom and the box's other five faces,
/// both on grids of spacing, placed by pose. floor: the floor's indices.
struct BoxOnFloor {
  test::TestCloud points;
  Indices floor;

  BoxOnFloor(double spacing, const Similarity& pose = {}, double floor_side = 0.3) {
    const test::OrientedPoints f = floor_grid(floor_side, spacing, test::kBoxLo.z());
    const std::int32_t first = points.add(f, pose);
    for (std::int32_t k = 0; k < f.size(); ++k) floor.push_back(first + k);
    points.add(test::box_faces_grid({0, 1, 2, 3, 5}, spacing), pose);
  }

  PointCloud cloud() {
    const CloudView v = points.view();
    PointCloud c;
    c.positions = v.positions;
    c.normals = v.normals;
    return c;
  }
};

TEST(CloudPreparation, PrepareThinsOnlyACloudDenserThanThinAboveTimesTheTarget) {
  const std::vector<TemplateModel> models{box_model()};
  const double delta = box_model().priors.delta;
  PrepareStageOptions o;
  o.noise = 0.0;
  o.ground = GroundRemoval::Off;
  const double target = o.max_patch_points / (M_PI * delta * delta);
  const double s = 0.0025;
  const double grid_density = 4.0 / (M_PI * s * s);  // as measured on a square grid, see above
  ASSERT_GT(grid_density, 4 * o.thin_above * target);
  BoxOnFloor scene(s);
  const PointCloud input = scene.cloud();

  const PreparedCloud thinned = prepare_cloud(input, models, o, 1);
  EXPECT_NEAR(thinned.input_density, grid_density, 0.01 * grid_density);
  EXPECT_FALSE(thinned.thinning.identity());
  const auto n = static_cast<std::int32_t>(thinned.cloud.size());
  EXPECT_LT(n, input.size() / 4);
  EXPECT_EQ(thinned.tree->size(), static_cast<std::size_t>(n));
  // Every input point stands behind exactly one recognition point, a voxel away at most.
  EXPECT_EQ(thinned.thinning.to_input(iota(n)), iota(static_cast<std::int32_t>(input.size())));
  const double voxel = 1.0 / std::sqrt(target);
  for (std::int32_t r = 0; r < n; ++r)
    for (const std::int32_t i : thinned.thinning.to_input({r}))
      ASSERT_LT((input.positions.row(i) - thinned.cloud.positions.row(r)).norm(), std::sqrt(3.0) * voxel);

  // Just below the threshold: used as given.
  o.thin_above = 1.05 * grid_density / target;
  const PreparedCloud kept = prepare_cloud(input, models, o, 1);
  EXPECT_TRUE(kept.thinning.identity());
  EXPECT_EQ(kept.cloud.size(), input.size());
  o.thin_above = 0.95 * grid_density / target;
  EXPECT_FALSE(prepare_cloud(input, models, o, 1).thinning.identity());
}

TEST(CloudPreparation, SceneNoiseTakesAGivenSigmaAsIs) {
  const std::vector<TemplateModel> models{box_model()};
  PrepareStageOptions o;
  PointCloud c;
  c.positions = test::noisy_plane(500, 0.01);
  o.noise = 0.003;
  EXPECT_EQ(scene_noise(c, models, o, 1).sigma, 0.003);
  o.noise = 0.0;
  EXPECT_EQ(scene_noise(c, models, o, 1).sigma, 0.0);
}

TEST(CloudPreparation, SceneNoiseMeasuresAPlanesGaussianNoise) {
  const std::vector<TemplateModel> models{box_model()};
  const double delta = box_model().priors.delta;
  PrepareStageOptions o;
  ASSERT_LT(o.noise, 0.0);  // measured
  PointCloud c;
  c.positions = floor_grid(0.3, 0.0025).positions.cast<float>();
  EXPECT_EQ(scene_noise(c, models, o, 1).sigma, 0.0) << "a noise-free plane";
  // A point every 2 mm: the first radius, delta, holds about 120 points (a sparser scan's
  // fewer points measure less spread).
  const double sigma = 0.003;
  ASSERT_GT(sigma, o.noise_floor_fraction * delta);
  c.positions = test::noisy_plane(62500, sigma, 2, 0.5f);
  EXPECT_NEAR(scene_noise(c, models, o, 1).sigma, sigma, 0.15 * sigma);
  // Below the floor (a tenth of delta, 1.2 mm) the noise counts as none.
  const double faint = 0.6 * o.noise_floor_fraction * delta;
  c.positions = test::noisy_plane(62500, faint, 2, 0.5f);
  EXPECT_EQ(scene_noise(c, models, o, 1).sigma, 0.0);
}

TEST(CloudPreparation, SceneNoiseTellsAVolumeFromASurface) {
  const std::vector<TemplateModel> models{box_model()};
  PrepareStageOptions o;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PointCloud c;
  c.positions.resize(50000, 3);
  for (Eigen::Index i = 0; i < c.positions.rows(); ++i) c.positions.row(i) << u(rng), u(rng), u(rng);
  const SceneNoise v = scene_noise(c, models, o, 1);
  EXPECT_FALSE(v.surface);
  EXPECT_EQ(v.sigma, 0.0);
  EXPECT_GT(v.spread, 0.2 * v.reach) << "a surface settles once the ball is five spreads wide";
  // As sparse as the cube but flat: a surface.
  c.positions = test::noisy_plane(50000, 0.003, 2, 0.5f);
  EXPECT_TRUE(scene_noise(c, models, o, 1).surface);
  // Too sparse to measure is not a volume either.
  c.positions = test::noisy_plane(300, 0.003, 2, 5.0f);
  EXPECT_TRUE(scene_noise(c, models, o, 1).surface);
  // A given sigma is taken as it is, without a look at the points.
  o.noise = 0.0;
  c.positions.resize(50000, 3);
  for (Eigen::Index i = 0; i < c.positions.rows(); ++i) c.positions.row(i) << u(rng), u(rng), u(rng);
  EXPECT_TRUE(scene_noise(c, models, o, 1).surface);
}

TEST(CloudPreparation, FloorIsRemovedWhenItHoldsEnoughOfTheCloud) {
  const std::vector<TemplateModel> models{box_model()};
  PrepareStageOptions o;
  o.noise = 0.0;
  o.max_patch_points = 0.0;  // not thinned: recognition indices are the input's
  o.ground_min_fraction = 0.3;
  // Flipped, the box hangs under the floor: the plane's normal must follow it.
  Similarity flipped = test::tilted_pose();
  flipped.rotation = flipped.rotation * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (const Similarity& pose : {test::tilted_pose(), flipped}) {
    BoxOnFloor scene(0.005, pose);
    const PointCloud input = scene.cloud();
    const double share = static_cast<double>(scene.floor.size()) / static_cast<double>(input.size());
    ASSERT_GT(share, 0.5);
    ASSERT_LT(share, 0.6);

    o.ground = GroundRemoval::Auto;
    const PreparedCloud p = prepare_cloud(input, models, o, 1);
    EXPECT_EQ(p.ground, scene.floor);
    ASSERT_TRUE(p.ground_plane.has_value());
    const Eigen::Vector3d up = pose.apply_normal(Eigen::Vector3d::UnitZ());
    EXPECT_GT(p.ground_plane->normal.dot(up), 0.9999);
    const Eigen::Vector3d on_floor = pose.apply(Eigen::Vector3d(0.0, 0.0, test::kBoxLo.z()));
    EXPECT_NEAR(p.ground_plane->normal.dot(on_floor) + p.ground_plane->offset, 0.0, 1e-5);

    o.ground_min_fraction = 0.7;  // more than the floor holds
    EXPECT_TRUE(prepare_cloud(input, models, o, 1).ground.empty());
    o.ground = GroundRemoval::On;
    EXPECT_EQ(prepare_cloud(input, models, o, 1).ground, scene.floor);
    o.ground = GroundRemoval::Off;
    const PreparedCloud off = prepare_cloud(input, models, o, 1);
    EXPECT_TRUE(off.ground.empty());
    EXPECT_FALSE(off.ground_plane.has_value());
    o.ground_min_fraction = 0.3;
  }
}

TEST(CloudPreparation, ObliquePointsOfASingleViewAreTheOnesSeenAlongTheirSurface) {
  // A floor 1 m under the scanner, seen from straight above, and a streak of points along one
  // ray whose normals lie across it (as a depth camera's mixed pixels at an edge): only the
  // streak is oblique, and only with a viewpoint.
  const std::vector<TemplateModel> models{box_model()};
  const test::OrientedPoints floor = floor_grid(0.4, 0.005, -1.0);
  const int streak = 40;
  PointCloud input;
  input.positions.resize(floor.positions.rows() + streak, 3);
  input.normals.resize(input.positions.rows(), 3);
  input.positions.topRows(floor.positions.rows()) = floor.positions.cast<float>();
  input.normals.topRows(floor.positions.rows()) = floor.normals.cast<float>();
  const Eigen::Vector3f ray = Eigen::Vector3f(0.1f, 0.05f, -1.0f).normalized();
  Indices expected;
  for (int k = 0; k < streak; ++k) {
    const Eigen::Index i = floor.positions.rows() + k;
    input.positions.row(i) = (0.6f + 0.005f * static_cast<float>(k)) * ray.transpose();
    input.normals.row(i) = ray.cross(Eigen::Vector3f::UnitX()).normalized().transpose();
    expected.push_back(static_cast<std::int32_t>(i));
  }
  PrepareStageOptions o;
  o.noise = 0.0;
  o.max_patch_points = 0.0;
  o.ground = GroundRemoval::Off;
  EXPECT_TRUE(prepare_cloud(input, models, o, 1).oblique.empty());
  input.viewpoint = Eigen::Vector3f::Zero();
  EXPECT_EQ(prepare_cloud(input, models, o, 1).oblique, expected);
  o.max_incidence_degrees = 90.0;
  EXPECT_TRUE(prepare_cloud(input, models, o, 1).oblique.empty());
}

}  // namespace
}  // namespace infermod
