#include <cmath>

#include "infermod/base/error.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/feature_weight.h"
#include "infermod/priors/patch_extraction.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

double corner_distance(const Eigen::Vector3d& p) {
  double best = 1e300;
  for (int c = 0; c < 8; ++c) best = std::min(best, (p - Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1)).norm());
  return best;
}

/// Distance from a point on the unit cube's surface to the nearest cube edge.
double edge_distance(const Eigen::Vector3d& p) {
  double best = 1e300;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    for (double a : {0.0, 1.0})
      for (double b : {0.0, 1.0}) best = std::min(best, std::hypot(p[u] - a, p[w] - b));
  }
  return best;
}

}  // namespace

TEST(FeatureWeight, CubeEdgesAreFeaturesAndLengthsClipToTheSphere) {
  const auto cube = test::cube_mesh(4);
  const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
  const auto edges = feature_edges(mesh, 45.0);
  EXPECT_EQ(edges.size(), 48u);  // 12 cube edges, 4 segments each; face diagonals are flat
  std::vector<char> is_feature(mesh.edges.size(), 0);
  for (auto e : edges) is_feature[static_cast<std::size_t>(e)] = 1;
  const double delta = 0.3;  // below the half edge
  const PatchExtractor ex(mesh, delta, 95.0);
  auto length_at = [&](const Eigen::Vector3d& mu, const Eigen::Vector3d& n) {
    return patch_feature_length(mesh, is_feature, ex.extract(mu, n), mu, delta);
  };
  const double corner = length_at({1, 1, 1}, {0, 0, 1});
  const double edge_mid = length_at({0.5, 1, 1}, {0, 0, 1});
  const double face_center = length_at({0.5, 0.5, 1}, {0, 0, 1});
  EXPECT_NEAR(corner, 3 * delta, 1e-9);     // three edges, each clipped to delta
  EXPECT_NEAR(edge_mid, 2 * delta, 1e-9);   // one edge through the center
  EXPECT_EQ(face_center, 0.0);              // no edge within delta
  // Eq. 3.5: squared ratio to the largest.
  const Eigen::VectorXd w = feature_density_weights(Eigen::Vector3d(corner, edge_mid, face_center));
  EXPECT_NEAR(w[0], 1.0, 1e-12);
  EXPECT_NEAR(w[1], 4.0 / 9.0, 1e-9);
  EXPECT_EQ(w[2], 0.0);
  EXPECT_TRUE(feature_density_weights(Eigen::Vector3d::Zero()).isOnes());
  EXPECT_THROW(feature_edges(mesh, -1.0), Error);
}

TEST(FeatureWeight, CubeCornerPatchesHighestFaceCentersZero) {
  const auto cube = test::cube_mesh(4);
  TemplateAnalysisOptions o;
  o.delta = 0.3;
  o.sample_count = 300;
  o.subsample_count = 40;
  o.occlusion_rays = 16;
  const TemplatePriors p = analyze_template(cube.vertices, cube.faces, o);
  ASSERT_EQ(p.size(), 300);
  Eigen::Index best;
  EXPECT_DOUBLE_EQ(p.feature_weights.maxCoeff(&best), 1.0);
  EXPECT_LT(corner_distance(p.samples.row(best).transpose()), o.delta);
  double nearest_corner_min = 1e300, far_max = 0;
  int centers = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    Eigen::Index nearest = 0;
    (p.samples.rowwise() - corner.transpose()).rowwise().norm().minCoeff(&nearest);
    nearest_corner_min = std::min(nearest_corner_min, p.feature_weights[nearest]);
  }
  for (int i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d s = p.samples.row(i).transpose();
    if (corner_distance(s) > 1.5 * o.delta) far_max = std::max(far_max, p.feature_weights[i]);
    if (edge_distance(s) > o.delta) {  // a face-center patch: no edge reaches its sphere
      ++centers;
      EXPECT_EQ(p.feature_weights[i], 0.0) << s.transpose();
    }
  }
  EXPECT_GT(centers, 10);
  EXPECT_GT(nearest_corner_min, far_max) << "corner patches must outweigh every patch away from corners";
  EXPECT_GE(p.feature_weights.minCoeff(), 0.0);
}

TEST(FeatureWeight, SphereHasNoFeaturesAllWeightsOne) {
  const auto sphere = test::sphere_mesh(24, 48);
  const SurfaceMesh mesh = build_surface_mesh(sphere.vertices, sphere.faces);
  EXPECT_TRUE(feature_edges(mesh, 45.0).empty());
  TemplateAnalysisOptions o;
  o.sample_count = 150;
  o.subsample_count = 30;
  o.occlusion_rays = 16;
  const TemplatePriors p = analyze_template(sphere.vertices, sphere.faces, o);
  EXPECT_TRUE(p.feature_lengths.isZero());
  EXPECT_TRUE((p.feature_weights.array() == 1.0).all());
}
