// Point-pair voting recovers a known pose of an asymmetric template from one sparse view.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../scan/shapes.h"
#include "infermod/base/error.h"
#include "infermod/recognize/point_pair_voting.h"
#include "infermod/scan/simulate_scan.h"

namespace infermod {
namespace {

/// A box with a cylinder standing off-center on its top: no proper rotation maps it onto itself.
Mesh box_with_post() {
  Mesh box = test::box_mesh({-0.1f, -0.06f, -0.04f}, {0.1f, 0.06f, 0.04f});
  Mesh post = test::cylinder_mesh(0.025f, 0.06f, 32);
  post.vertices.rowwise() += Eigen::RowVector3f(0.055f, 0.02f, 0.04f);
  Mesh m;
  m.vertices.resize(box.vertices.rows() + post.vertices.rows(), 3);
  m.vertices << box.vertices, post.vertices;
  m.faces.resize(box.faces.rows() + post.faces.rows(), 3);
  m.faces << box.faces, post.faces.array() + static_cast<std::int32_t>(box.vertices.rows());
  return m;
}

Mesh posed(Mesh m, const Similarity& t) {
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    m.vertices.row(i) = t.apply(m.vertices.row(i).cast<double>().transpose()).cast<float>().transpose();
  return m;
}

TEST(PointPairVoting, RecoversTheTruePoseFromOneSparseView) {
  const Mesh shape = box_with_post();
  ScanOptions all;
  all.views = 6, all.resolution = 90, all.ground = false;
  const ScanResult samples = simulate_scan({shape}, all);
  const PointsD tp = samples.cloud.positions.cast<double>(), tn = samples.cloud.normals.cast<double>();
  const double diameter = (tp.colwise().maxCoeff() - tp.colwise().minCoeff()).norm();
  const PointPairModel model = build_point_pair_model(tp, tn, diameter);
  ASSERT_GT(model.points.rows(), 50);
  ASSERT_FALSE(model.keys.empty());

  Similarity truth;
  truth.rotation = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.2, -0.1, 1.0).normalized()).toRotationMatrix();
  truth.translation = Eigen::Vector3d(0.3, -0.2, 0.5);
  ScanOptions one;
  one.views = 1, one.resolution = 40, one.ground = false;  // a few hundred points: sparse; the post faces the scanner
  const ScanResult view = simulate_scan({posed(shape, truth)}, one);
  ASSERT_GT(view.cloud.size(), 100u);
  ASSERT_LT(view.cloud.size(), 1200u);
  Indices all_points(view.cloud.size());
  for (std::size_t i = 0; i < all_points.size(); ++i) all_points[i] = static_cast<std::int32_t>(i);
  const auto poses = vote_poses(model, view.cloud.positions, view.cloud.normals, all_points);
  ASSERT_FALSE(poses.empty());
  const PoseVote& top = poses.front();
  EXPECT_LT(rotation_angle_degrees(top.pose.rotation, truth.rotation), 15.0);
  EXPECT_LT((top.pose.apply(model.center) - truth.apply(model.center)).norm(), 0.1 * diameter);
  for (std::size_t k = 1; k < poses.size(); ++k) EXPECT_GE(top.votes, poses[k].votes);
}

TEST(PointPairVoting, BadInputIsAnError) {
  const PointsD p = PointsD::Random(10, 3), n = PointsD::Random(9, 3);
  EXPECT_THROW(build_point_pair_model(p, n, 1.0), Error);
  EXPECT_THROW(build_point_pair_model(PointsD(0, 3), PointsD(0, 3), 1.0), Error);
  EXPECT_THROW(build_point_pair_model(p, p, 0.0), Error);
  PointPairOptions bad;
  bad.angle_step_degrees = 0.5;
  EXPECT_THROW(build_point_pair_model(p, p, 1.0, bad), Error);
  const PointPairModel m = build_point_pair_model(p, p, 2.0);
  const Points q = Points::Random(5, 3);
  EXPECT_THROW(vote_poses(m, q, q, Indices{7}), Error);
  EXPECT_TRUE(vote_poses(m, q, q, Indices{0, 1}).empty());  // fewer than three points: no pose
}

}  // namespace
}  // namespace infermod
