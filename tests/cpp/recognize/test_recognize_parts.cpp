// The building blocks of recognition, each against an independent expectation.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>
#include <set>

#include "../scan/shapes.h"
#include "infermod/base/error.h"
#include "infermod/priors/canonical_frame.h"
#include "infermod/priors/moment_signature.h"
#include "infermod/recognize/dominant_plane.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/io/read_file.h"
#include "infermod/recognize/icp_refine.h"
#include "infermod/recognize/object_solid.h"
#include "infermod/recognize/patch_similarity.h"
#include "infermod/recognize/seed_octree.h"
#include "infermod/recognize/similarity.h"
#include "infermod/scan/simulate_scan.h"
#include "../test_helpers.h"

namespace infermod {
namespace {

Points random_points(int n, std::uint32_t seed) {
  std::srand(seed);
  Points p(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) p(i, c) = static_cast<float>(std::rand()) / RAND_MAX;
  return p;
}

TEST(SeedOctree, HandsOutEveryPointOnceAndAtMostOnePerLeafPerRound) {
  const Points p = random_points(5000, 3);
  SeedOctreeOptions o;
  o.leaf_size = 0.1;
  SeedOctree tree(p, o);
  std::set<std::int32_t> seen;
  std::size_t rounds = 0;
  for (;; ++rounds) {
    const Indices r = tree.next_round(rounds);
    if (r.empty()) break;
    EXPECT_LE(r.size(), tree.leaf_count());
    for (const auto i : r) EXPECT_TRUE(seen.insert(i).second) << "point " << i << " handed out twice";
  }
  EXPECT_EQ(seen.size(), 5000u);
  EXPECT_EQ(tree.tried_active_count(), 5000u);
  tree.reset_tried();
  EXPECT_EQ(tree.tried_active_count(), 0u);
}

TEST(SeedOctree, RemovedPointsAreNeverSeeds) {
  const Points p = random_points(2000, 4);
  SeedOctreeOptions o;
  o.leaf_size = 0.2;
  SeedOctree tree(p, o);
  Indices gone;
  for (std::int32_t i = 0; i < 2000; i += 2) gone.push_back(i);
  tree.remove(gone);
  tree.remove(gone);  // idempotent
  EXPECT_EQ(tree.active_count(), 1000u);
  for (std::uint64_t r = 0;; ++r) {
    const Indices s = tree.next_round(r);
    if (s.empty()) break;
    for (const auto i : s) EXPECT_EQ(i % 2, 1);
  }
}

TEST(Similarity, FitRecoversAKnownSimilarityExactly) {
  Similarity truth;
  truth.scale = 1.7;
  truth.rotation = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  truth.translation = Eigen::Vector3d(0.3, -2.0, 5.0);
  const PointsD src = random_points(50, 5).cast<double>();
  const PointsD dst = apply_similarity(truth, src);
  const Similarity fit = fit_similarity(src, dst);
  EXPECT_NEAR(fit.scale, 1.7, 1e-9);
  EXPECT_LT(rotation_angle_degrees(fit.rotation, truth.rotation), 1e-6);
  EXPECT_LT((fit.translation - truth.translation).norm(), 1e-9);
  const Similarity rigid = fit_similarity(src, apply_similarity({1.0, truth.rotation, truth.translation}, src), {}, false);
  EXPECT_DOUBLE_EQ(rigid.scale, 1.0);
  EXPECT_LT((truth.compose(truth.inverse()).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_THROW(fit_similarity(src.topRows(2), dst.topRows(2)), Error);
}

TEST(SignatureComparator, FlippedAxesMatchOnlyWithFlips) {
  // A skewed point set and the same set rotated 180 degrees about z: canonical_frame's sign rule
  // follows the points, so the signatures agree; flipping two coordinates by hand in the
  // normalized frame (what noise does to a sparse patch's skew) is undone only with flips on.
  PointsD p = random_points(300, 6).cast<double>();
  p.col(0) = p.col(0).array().square();  // skewed along x
  const CanonicalFrame f = canonical_frame(p);
  PointsD n = apply_frame(f, p);
  // Descriptors are the signature followed by 9 normal moments (left at zero here).
  const auto descriptor = [](const PointsD& q) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(moment_count(5) + 9);
    d.head(moment_count(5)) = moment_signature(q, 5);
    return d;
  };
  const Eigen::VectorXd a = descriptor(n);
  n.col(0) *= -1.0, n.col(1) *= -1.0;
  const Eigen::VectorXd b = descriptor(n);
  const SignatureComparator with(5, 0.01, true), without(5, 0.01, false);
  EXPECT_LT(with.compare(a, b).distance, 1e-20);
  EXPECT_EQ(with.compare(a, b).flip, 3);
  EXPECT_GT(without.compare(a, b).distance, 1e-4);
  EXPECT_NEAR(with.compare(a, a).similarity, 1.0, 1e-12);
}

TEST(DominantPlane, FindsTheFloorUnderClutter) {
  PointCloud c;
  const int floor = 3000, clutter = 1000;
  c.positions.resize(floor + clutter, 3);
  const Points r = random_points(floor + clutter, 7);
  for (int i = 0; i < floor; ++i) c.positions.row(i) << 4 * r(i, 0), 4 * r(i, 1), 0.002f * (r(i, 2) - 0.5f);
  for (int i = floor; i < floor + clutter; ++i) c.positions.row(i) << r(i, 0), r(i, 1), 0.1f + r(i, 2);
  DominantPlaneOptions o;
  o.distance = 0.01;
  const DominantPlane p = find_dominant_plane(c, o);
  EXPECT_GT(std::abs(p.normal.z()), 0.999);
  EXPECT_EQ(p.inliers.size(), static_cast<std::size_t>(floor));
  for (const auto i : p.inliers) EXPECT_LT(i, floor);
}

TEST(DominantPlane, WidensToARoughFloor) {
  // A table with Gaussian depth noise of 4 mm under a test distance of 3 mm: the fixed
  // distance keeps about 55% of it; widened to 2.5 robust sigmas (10 mm) about 99%. The
  // clutter 5 cm and more above it stays out either way.
  PointCloud c;
  const int floor = 4000, clutter = 1000;
  c.positions.resize(floor + clutter, 3);
  const Points r = random_points(floor + clutter, 11);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.004f);
  for (int i = 0; i < floor; ++i) c.positions.row(i) << 4 * r(i, 0), 4 * r(i, 1), noise(rng);
  for (int i = floor; i < floor + clutter; ++i) c.positions.row(i) << r(i, 0), r(i, 1), 0.05f + r(i, 2);
  DominantPlaneOptions o;
  o.distance = 0.003;
  const DominantPlane widened = find_dominant_plane(c, o);
  o.spread_sigmas = 0.0;
  const DominantPlane fixed = find_dominant_plane(c, o);
  EXPECT_LT(fixed.inliers.size(), static_cast<std::size_t>(0.7 * floor));
  EXPECT_GT(widened.inliers.size(), static_cast<std::size_t>(0.97 * floor));
  for (const auto i : widened.inliers) EXPECT_LT(i, floor);
  EXPECT_GT(std::abs(widened.normal.z()), 0.999);
  // The spread is the floor's own sigma, with the clutter above it left out; a flat floor has none.
  EXPECT_NEAR(widened.spread, 0.004, 0.0004);
  EXPECT_LT(find_dominant_plane(c, o).spread, 0.0045);
  for (int i = 0; i < floor; ++i) c.positions(i, 2) = 0.0f;
  EXPECT_LT(find_dominant_plane(c, o).spread, 1e-6);
}

/// A six-view scan of a box centered on the origin, half extents h (no ground).
ScanResult box_scan(const Eigen::Vector3f& h) {
  ScanOptions so;
  so.views = 6;
  so.resolution = 120;
  so.ground = false;
  return simulate_scan({test::box_mesh(-h, h)}, so);
}

/// Every 5th point of a scan, with its normal: an ICP source.
void every_fifth_point(const ScanResult& scan, PointsD& points, PointsD& normals) {
  points.resize((scan.cloud.size() + 4) / 5, 3);
  normals.resize(points.rows(), 3);
  for (Eigen::Index k = 0; k < points.rows(); ++k) {
    points.row(k) = scan.cloud.positions.row(5 * k).cast<double>();
    normals.row(k) = scan.cloud.normals.row(5 * k).cast<double>();
  }
}

/// A box scan with everything an ICP reads it through (every point active).
struct ScannedBox {
  ScanResult scan;
  KdTree tree;
  std::vector<std::uint8_t> active;
  CloudView view() const { return {scan.cloud.positions, scan.cloud.normals, tree, active}; }
  explicit ScannedBox(const Eigen::Vector3f& h)
      : scan(box_scan(h)), tree(scan.cloud.positions), active(scan.cloud.size(), 1) {}
};

/// The ICP options of both tests: a rough start's wide first gate, then 1 cm.
IcpOptions box_icp(int iterations) {
  IcpOptions o;
  o.iterations = iterations;
  o.max_distance = 0.01;
  o.initial_max_distance = 0.03;
  return o;
}

Similarity small_motion(double angle, const Eigen::Vector3d& shift) {
  Similarity s;
  s.rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  s.translation = shift;
  return s;
}

TEST(IcpRefine, PullsAPerturbedBoxBackOntoItsScan) {
  const ScannedBox box({0.1f, 0.06f, 0.04f});
  // The scan itself (every 5th point) as the source, moved by a small rigid motion.
  PointsD src, srcn;
  every_fifth_point(box.scan, src, srcn);
  const IcpResult r = icp_refine(box.view(), src, srcn, small_motion(0.08, {0.006, -0.004, 0.003}), box_icp(30));
  EXPECT_TRUE(r.moved);
  EXPECT_LT(rotation_angle_degrees(r.transform.rotation, Eigen::Matrix3d::Identity()), 0.5);
  EXPECT_LT(r.transform.translation.norm(), 1e-3);
}

TEST(IcpRefine, WithScaleRecoversAnInstanceLargerThanItsTemplate) {
  // The template's own scan as the source; the cloud a scan of the same box 1.15 times larger.
  const ScannedBox big({0.115f, 0.069f, 0.046f});
  const CloudView cv = big.view();
  PointsD src, srcn;
  every_fifth_point(box_scan({0.1f, 0.06f, 0.04f}), src, srcn);
  const Similarity start = small_motion(0.05, {0.004, -0.003, 0.002});
  IcpOptions o = box_icp(40);
  o.estimate_scale = true;
  const IcpResult r = icp_refine(cv, src, srcn, start, o);
  EXPECT_NEAR(r.transform.scale, 1.15, 0.01);
  EXPECT_LT(rotation_angle_degrees(r.transform.rotation, Eigen::Matrix3d::Identity()), 0.5);
  EXPECT_LT(r.transform.translation.norm(), 1e-3);
  // Without the scale, the same start keeps scale 1.
  o.estimate_scale = false;
  EXPECT_EQ(icp_refine(cv, src, srcn, start, o).transform.scale, 1.0);
}

TEST(ObjectSolid, EveryYcbCanSolidIsClosed) {
  // The YCB cans' thin rims gave open patch-built surfaces; the solid must still be closed.
  for (const char* name : {"YcbTomatoSoupCan", "YcbMasterChefCan", "YcbPottedMeatCan"}) {
    INFERMOD_REQUIRE_SHARED(path, std::string("ycb/") + name + ".obj");
    const TemplateModel model = prepare_template(name, read_mesh(path), {});
    StructureResult s;
    s.state.assign(static_cast<std::size_t>(model.priors.size()), NodeState::Inferred);
    Similarity pose;
    pose.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    pose.translation = Eigen::Vector3d(0.5, -0.2, 0.1);
    s.transforms.assign(s.state.size(), pose);
    ObjectSolidOptions samples;
    samples.mesh = SolidMesh::Samples;
    const ObjectSolid solid = build_object_solid(model, s, pose, samples);
    const MeshTopology topo = mesh_topology(solid.mesh);
    EXPECT_TRUE(topo.watertight) << name << (solid.from_template ? " (template fallback)" : " (patches)");
    EXPECT_EQ(topo.components, 1u) << name;
    // Where the template was, at the pose: the center of its box moves with it.
    const Eigen::Vector3d center = 0.5 * (solid.mesh.vertices.colwise().minCoeff() + solid.mesh.vertices.colwise().maxCoeff()).cast<double>().transpose();
    const Eigen::Vector3d expected = pose.apply(0.5 * (model.box_min + model.box_max));
    EXPECT_LT((center - expected).norm(), 0.05 * model.diameter) << name;
  }
}

TEST(ObjectSolid, FacesSolidIsTheTemplatesOwnFacesAtThePose) {
  const Mesh box = test::box_mesh({-0.1f, -0.06f, -0.04f}, {0.1f, 0.06f, 0.04f});
  const TemplateModel model = prepare_template("box", box, {});
  StructureResult s;
  s.state.assign(static_cast<std::size_t>(model.priors.size()), NodeState::Inferred);
  Similarity pose;
  pose.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation = Eigen::Vector3d(0.5, -0.2, 0.1);
  pose.scale = 1.25;
  s.transforms.assign(s.state.size(), pose);
  ObjectSolidOptions o;
  o.mesh = SolidMesh::Faces;
  const ObjectSolid solid = build_object_solid(model, s, pose, o);
  EXPECT_TRUE(solid.from_template);
  ASSERT_EQ(solid.mesh.faces.rows(), box.faces.rows());
  EXPECT_TRUE(mesh_topology(solid.mesh).watertight);
  // Every corner of the box, moved by the pose by hand, is a vertex of the solid.
  for (float x : {-0.1f, 0.1f})
    for (float y : {-0.06f, 0.06f})
      for (float z : {-0.04f, 0.04f}) {
        const Eigen::Vector3d want = pose.scale * (pose.rotation * Eigen::Vector3d(x, y, z)) + pose.translation;
        double nearest = HUGE_VAL;
        for (Eigen::Index v = 0; v < solid.mesh.vertices.rows(); ++v)
          nearest = std::min(nearest, (solid.mesh.vertices.row(v).cast<double>().transpose() - want).norm());
        EXPECT_LT(nearest, 1e-6);
      }
  // The samples solid of the same object rounds the edges: many more faces.
  o.mesh = SolidMesh::Samples;
  EXPECT_GT(build_object_solid(model, s, pose, o).mesh.faces.rows(), 10 * box.faces.rows());
}

TEST(ObjectSolid, AnOpenTemplateSaysWhyItsFacesCannotBeTheSolid) {
  Mesh open = test::box_mesh({-0.1f, -0.06f, -0.04f}, {0.1f, 0.06f, 0.04f});
  open.faces.conservativeResize(open.faces.rows() - 2, 3);
  TemplateModelOptions to;
  to.fill_holes = false;
  const TemplateModel model = prepare_template("lidless", open, to);
  const std::string why = faces_solid_problem(model);
  EXPECT_NE(why.find("lidless"), std::string::npos) << why;
  EXPECT_NE(why.find("boundary"), std::string::npos) << why;
  EXPECT_EQ(faces_solid_problem(prepare_template("box", test::box_mesh(), {})), "");
  // Its objects get the samples solid instead.
  StructureResult s;
  s.state.assign(static_cast<std::size_t>(model.priors.size()), NodeState::Inferred);
  s.transforms.assign(s.state.size(), Similarity{});
  ObjectSolidOptions o;
  o.mesh = SolidMesh::Faces;
  o.template_fallback = false;
  const ObjectSolid solid = build_object_solid(model, s, Similarity{}, o);
  EXPECT_FALSE(solid.from_template);
  EXPECT_GT(solid.mesh.faces.rows(), 10 * open.faces.rows());
}

}  // namespace
}  // namespace infermod
