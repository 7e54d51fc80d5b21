// The scene loop of Reconstruct on synthetic scans with ground truth (the harness scanner), and
// error handling.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>

#include "../scan/shapes.h"
#include "infermod/base/error.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/reconstruct/scene_loop.h"
#include "infermod/scan/scene.h"
#include "infermod/scan/simulate_scan.h"

namespace infermod {
namespace {

Mesh box_template() { return test::prism_mesh({{-0.1f, 0}, {0.1f, 0}, {0.1f, 0.08f}, {-0.1f, 0.08f}}, 0.12f); }
Mesh notched_template() {
  return test::prism_mesh({{0.04f, 0.04f}, {0.04f, 0.08f}, {-0.1f, 0.08f}, {-0.1f, 0}, {0.1f, 0}, {0.1f, 0.04f}}, 0.12f);
}

/// A tube of radius r bent along an arc of radius R over `sweep` radians, lying on the floor
/// (axis in the z = r plane, centered on +x), closed by flat caps; outward wound.
Mesh bent_tube(float R, float r, float sweep, int along = 48, int around = 16) {
  Mesh m;
  m.vertices.resize(along * around + 2, 3);
  for (int i = 0; i < along; ++i) {
    const float t = sweep * (static_cast<float>(i) / static_cast<float>(along - 1) - 0.5f);
    const Eigen::Vector3f c(R * std::cos(t), R * std::sin(t), r), radial(std::cos(t), std::sin(t), 0);
    for (int j = 0; j < around; ++j) {
      const float a = 2.0f * 3.14159265f * static_cast<float>(j) / static_cast<float>(around);
      m.vertices.row(i * around + j) = (c + r * (std::cos(a) * radial + std::sin(a) * Eigen::Vector3f::UnitZ())).transpose();
    }
  }
  const int c0 = along * around, c1 = c0 + 1, last = (along - 1) * around;
  m.vertices.row(c0) << R * std::cos(-0.5f * sweep), R * std::sin(-0.5f * sweep), r;
  m.vertices.row(c1) << R * std::cos(0.5f * sweep), R * std::sin(0.5f * sweep), r;
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i + 1 < along; ++i)
    for (int j = 0; j < around; ++j) {
      const int a = i * around + j, b = i * around + (j + 1) % around;
      f.push_back({a, a + around, b + around}), f.push_back({a, b + around, b});
    }
  for (int j = 0; j < around; ++j) f.push_back({c0, j, (j + 1) % around}), f.push_back({c1, last + (j + 1) % around, last + j});
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.faces.row(static_cast<Eigen::Index>(k)) = f[k].transpose();
  return m;
}

struct TestScene {
  std::vector<Mesh> templates;
  std::vector<std::string> names;
  std::vector<int> object_template;
  std::vector<Pose> poses;
  ScanResult scan;
};

TestScene scan_scene(std::vector<std::string> names, std::vector<Mesh> templates, std::vector<int> which, int views, int resolution,
                     double own_noise = 0.0) {
  TestScene s;
  s.names = std::move(names);
  s.templates = std::move(templates);
  s.object_template = std::move(which);
  std::vector<Mesh> posed;
  for (std::size_t i = 0; i < s.object_template.size(); ++i) {
    const double angle = 0.7 + 1.3 * static_cast<double>(i);
    const Eigen::Vector3d at(0.32 * std::cos(2.1 * static_cast<double>(i)), 0.32 * std::sin(2.1 * static_cast<double>(i)), 0.0);
    Pose p = compose_pose(1.0, Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(), at);
    if (i == 0) p = compose_pose(1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    s.poses.push_back(p);
    Mesh m = s.templates[static_cast<std::size_t>(s.object_template[i])];
    m.vertices = apply_pose(p, m.vertices);
    posed.push_back(m);
  }
  ScanOptions so;
  so.views = views;
  so.resolution = resolution;
  so.normals = ScanNormals::Estimated;
  so.noise = own_noise;
  so.noise_scale = ScanNoiseScale::Own;
  s.scan = simulate_scan(posed, so);
  return s;
}

std::vector<TemplateModel> prepare(const TestScene& s, const ReconstructOptions& o) {
  std::vector<TemplateModel> models;
  for (std::size_t t = 0; t < s.templates.size(); ++t) models.push_back(prepare_template(s.names[t], s.templates[t], {}));
  const KdTree tree(s.scan.cloud.positions);
  calibrate_tolerances(models, measure_cloud_density(s.scan.cloud.positions, tree), o);
  return models;
}

/// Index of the found object whose posed template center is nearest truth object i, with that
/// distance.
std::pair<int, double> nearest_found(const TestScene& s, const std::vector<TemplateModel>& models, const ReconstructResult& r, std::size_t i) {
  const Mesh& tm = s.templates[static_cast<std::size_t>(s.object_template[i])];
  const Eigen::Vector3d c = 0.5 * (tm.vertices.colwise().minCoeff() + tm.vertices.colwise().maxCoeff()).cast<double>().transpose();
  const Eigen::Vector3d truth = (s.poses[i] * c.homogeneous()).head<3>();
  int best = -1;
  double bd = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    const TemplateModel& m = models[static_cast<std::size_t>(r.objects[k].model)];
    const double d = (r.objects[k].pose.apply(0.5 * (m.box_min + m.box_max)) - truth).norm();
    if (d < bd) bd = d, best = static_cast<int>(k);
  }
  return {best, bd};
}

TEST(SceneLoop, FindsEachObjectWithItsTemplateAndBuildsClosedSolids) {
  const TestScene s = scan_scene({"box", "can"}, {box_template(), test::cylinder_mesh(0.05f, 0.15f, 48)}, {0, 1, 0}, 5, 200);
  ReconstructOptions o;
  const auto models = prepare(s, o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  ASSERT_EQ(r.objects.size(), 3u) << "stop: " << r.stats.stop_reason;
  EXPECT_GT(r.ground.size(), s.scan.cloud.size() / 3);  // the floor was taken out first
  for (std::size_t i = 0; i < 3; ++i) {
    const auto [k, d] = nearest_found(s, models, r, i);
    ASSERT_GE(k, 0);
    EXPECT_EQ(r.objects[static_cast<std::size_t>(k)].template_name, s.names[static_cast<std::size_t>(s.object_template[i])]) << "object " << i;
    EXPECT_LT(d, 0.01) << "object " << i << " center is " << d << " m off";
    ASSERT_TRUE(r.objects[static_cast<std::size_t>(k)].solid.has_value());
    const MeshTopology topo = mesh_topology(r.objects[static_cast<std::size_t>(k)].solid->mesh);
    EXPECT_TRUE(topo.watertight) << "object " << i;
    EXPECT_EQ(topo.components, 1u) << "object " << i;
    EXPECT_TRUE(topo.manifold) << "object " << i;
  }
  // Almost every object point was explained and removed.
  std::size_t object_points = 0, left_on_objects = 0;
  for (const auto inst : s.scan.instance) object_points += inst >= 0;
  for (const auto i : r.leftover) left_on_objects += s.scan.instance[static_cast<std::size_t>(i)] >= 0;
  EXPECT_LT(left_on_objects, object_points / 20);
}

TEST(SceneLoop, PointPairSweepFindsSparselyScannedObjects) {
  // 60x60 rays per view: a few points per support sphere, too few for the patch signatures.
  const TestScene s = scan_scene({"box", "can"}, {box_template(), test::cylinder_mesh(0.05f, 0.15f, 48)}, {0, 1, 0}, 5, 60);
  ReconstructOptions o;
  o.solid.build = false;
  const auto models = prepare(s, o);
  ReconstructOptions without = o;
  without.sweep.enabled = false;
  const ReconstructResult patches_only = run_scene_loop(s.scan.cloud, models, without);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  EXPECT_LT(patches_only.objects.size(), 3u);
  ASSERT_EQ(r.objects.size(), 3u) << "stop: " << r.stats.stop_reason;
  EXPECT_GE(r.stats.sweep_objects, 1u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto [k, d] = nearest_found(s, models, r, i);
    ASSERT_GE(k, 0);
    EXPECT_EQ(r.objects[static_cast<std::size_t>(k)].template_name, s.names[static_cast<std::size_t>(s.object_template[i])]) << "object " << i;
    EXPECT_LT(d, 0.015) << "object " << i << " center is " << d << " m off";
  }
}

/// A box with three small cans (radius 3.3 cm) touching it and a second box nearby (and with
/// fourth_can, a can behind the first box), scanned from views views at resolution x
/// resolution rays; one view sets PointCloud::viewpoint.
TestScene cans_around_a_box(int views, int resolution, bool fourth_can = false) {
  TestScene s;
  s.names = {"box", "can"};
  s.templates = {box_template(), test::cylinder_mesh(0.033f, 0.1f, 40)};
  s.object_template = {0, 1, 1, 1, 0};
  std::vector<Eigen::Vector3d> at = {{0, 0, 0}, {0.135, 0, 0}, {-0.03, 0.095, 0}, {0.07, -0.095, 0}, {0.05, 0.25, 0}};
  if (fourth_can) s.object_template.push_back(1), at.emplace_back(-0.15, 0, 0);
  std::vector<Mesh> posed;
  for (std::size_t i = 0; i < at.size(); ++i) {
    s.poses.push_back(compose_pose(1.0, Eigen::AngleAxisd(i == 4 ? 0.4 : 0.0, Eigen::Vector3d::UnitZ()).toRotationMatrix(), at[i]));
    Mesh m = s.templates[static_cast<std::size_t>(s.object_template[i])];
    m.vertices = apply_pose(s.poses.back(), m.vertices);
    posed.push_back(m);
  }
  ScanOptions so;
  so.views = views;
  so.resolution = resolution;
  so.normals = ScanNormals::Estimated;
  s.scan = simulate_scan(posed, so);
  return s;
}

/// Truth objects matched by a found object of their template within distance.
int correct_objects(const TestScene& s, const std::vector<TemplateModel>& models, const ReconstructResult& r, double distance) {
  int correct = 0;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const auto [k, d] = nearest_found(s, models, r, i);
    correct += k >= 0 && d < distance && r.objects[static_cast<std::size_t>(k)].template_name == s.names[static_cast<std::size_t>(s.object_template[i])];
  }
  return correct;
}

TEST(SceneLoop, SparseClutterGetsNormalsOfItsOwnSurfaces) {
  // At 34 rays per side the cans hold 1-2 points per support disc, and the scanner's
  // 16-nearest-point normals mix a can with the box and the floor beside it.
  const TestScene s = cans_around_a_box(5, 34);
  ReconstructOptions o;
  o.solid.build = false;
  const auto models = prepare(s, o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  EXPECT_TRUE(r.stats.sparse_normals);
  EXPECT_EQ(correct_objects(s, models, r, 0.015), 5);
  ReconstructOptions given = o;
  given.prepare.sparse_normal_points = 0.0;
  std::vector<TemplateModel> recalibrated = models;
  for (auto& m : recalibrated) m.tol_root = m.tol_ring = 0.0;
  const KdTree tree(s.scan.cloud.positions);
  calibrate_tolerances(recalibrated, measure_cloud_density(s.scan.cloud.positions, tree), given);
  const ReconstructResult g = run_scene_loop(s.scan.cloud, recalibrated, given);
  EXPECT_FALSE(g.stats.sparse_normals);
  EXPECT_LT(correct_objects(s, recalibrated, g, 0.015), correct_objects(s, models, r, 0.015));
  // A dense scan keeps the scanner's normals.
  const TestScene dense = cans_around_a_box(5, 80);
  o.search.max_objects = 1;
  EXPECT_FALSE(run_scene_loop(dense.scan.cloud, prepare(dense, o), o).stats.sparse_normals);
}

TEST(SceneLoop, OneViewIsJudgedByWhatTheScannerCouldSee) {
  // Judged by the whole templates, what one view cannot see of the right objects counts
  // against them, and nothing the scanner looked through counts against wrong ones.
  const TestScene s = cans_around_a_box(1, 80, true);
  ASSERT_TRUE(s.scan.cloud.viewpoint.has_value());
  ReconstructOptions o;
  o.solid.build = false;
  const auto models = prepare(s, o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  EXPECT_TRUE(r.stats.viewpoint);
  ReconstructOptions whole = o;
  whole.prepare.use_viewpoint = false;
  const ReconstructResult w = run_scene_loop(s.scan.cloud, models, whole);
  EXPECT_FALSE(w.stats.viewpoint);
  EXPECT_EQ(correct_objects(s, models, r, 0.015), 6);
  EXPECT_EQ(r.objects.size(), 6u);
  EXPECT_LT(correct_objects(s, models, w, 0.015), 6);
  EXPECT_GT(static_cast<int>(w.objects.size()) - correct_objects(s, models, w, 0.015), 0) << "no wrong candidate without the viewpoint";
}

TEST(SceneLoop, ObjectSeenInPiecesIsFoundFromAllOfThem) {
  // A bent tube whose middle the scanner did not see (as behind an occluder): two end pieces,
  // each smaller than the least an object may show (min_active_points, three quarters of the
  // tube's points), too far apart to link into one cluster. Only the pooled pass over all
  // leftover points votes on both together.
  const Mesh tube = bent_tube(0.1f, 0.018f, 2.2f);
  ASSERT_TRUE(mesh_topology(tube).watertight);
  TestScene s = scan_scene({"tube", "box"}, {tube, box_template()}, {0, 1}, 5, 40);
  const Eigen::Matrix4d to_tube = s.poses[0].inverse();
  Indices seen;
  int on_tube = 0;
  for (Eigen::Index i = 0; i < s.scan.cloud.positions.rows(); ++i) {
    if (s.scan.instance[static_cast<std::size_t>(i)] == 0) {
      const Eigen::Vector3d q = (to_tube * s.scan.cloud.positions.row(i).cast<double>().transpose().homogeneous()).head<3>();
      if (std::abs(std::atan2(q.y(), q.x())) < 0.25 * 2.2) continue;  // the hidden middle half
      ++on_tube;
    }
    seen.push_back(static_cast<std::int32_t>(i));
  }
  s.scan.cloud = select_points(s.scan.cloud, seen);
  ReconstructOptions o;
  o.solid.build = false;
  o.search.min_active_points = on_tube * 3 / 4;
  const auto models = prepare(s, o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  EXPECT_EQ(correct_objects(s, models, r, 0.015), 2);
  EXPECT_EQ(r.objects.size(), 2u);
  ReconstructOptions apart = o;
  apart.sweep.pool = false;
  EXPECT_LT(correct_objects(s, models, run_scene_loop(s.scan.cloud, models, apart), 0.015), 2);
}

/// A notched box on the floor and, between it and the one scanner, a thin pole that is not in
/// the library; the pole's top stands in empty space (rays past it hit nothing).
TestScene notched_box_behind_a_pole(int resolution, float pole_x) {
  TestScene s;
  s.names = {"notched"};
  s.templates = {notched_template()};
  s.object_template = {0};
  s.poses.push_back(compose_pose(1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()));
  Mesh pole = test::cylinder_mesh(0.015f, 0.35f, 16);
  pole.vertices = apply_pose(compose_pose(1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d(pole_x, -0.3, 0)), pole.vertices);
  ScanOptions so;
  so.viewpoints = {Eigen::Vector3f(0, -1.0f, 0.45f)};
  so.targets = {Eigen::Vector3f(0, 0, 0.04f)};
  so.resolution = resolution;
  so.normals = ScanNormals::Estimated;
  s.scan = simulate_scan({s.templates[0], pole}, so);
  return s;
}

TEST(SceneLoop, OneViewPutsNothingInTheFloorOrInEmptyAir) {
  // One view sees neither under an object nor past a pole's top, so a pose sunk into the floor
  // or floating beside the pole meets no observed point. The floor is solid (max_below_ground)
  // and a direction with no return around it was looked through (empty_gap_cells). Measured:
  // without the floor test the lowest corner went 4, 4 and 12 cm under the floor; without the
  // empty-gap test a box floated at the pole's top (34-38 cm up) in two of the three.
  int sunk = 0, floating = 0;
  for (const auto& [resolution, pole_x] : std::vector<std::pair<int, float>>{{60, 0.03f}, {100, 0.0f}, {120, 0.0f}}) {
    const TestScene s = notched_box_behind_a_pole(resolution, pole_x);
    ReconstructOptions o;
    o.solid.build = false;
    const auto models = prepare(s, o);
    const auto lowest = [&](const ReconstructResult& r) {
      double z = 1.0;
      for (const auto& ob : r.objects)
        for (Eigen::Index v = 0; v < s.templates[0].vertices.rows(); ++v)
          z = std::min(z, ob.pose.apply(s.templates[0].vertices.row(v).transpose().cast<double>()).z());
      return z;
    };
    const auto highest_center = [&](const ReconstructResult& r) {
      double z = -1.0;
      for (const auto& ob : r.objects) z = std::max(z, ob.pose.apply(0.5 * (models[0].box_min + models[0].box_max)).z());
      return z;
    };
    const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
    ASSERT_FALSE(r.objects.empty()) << resolution << " rays";
    EXPECT_GT(lowest(r), -0.01) << resolution << " rays";
    EXPECT_LT(highest_center(r), 0.1) << resolution << " rays";
    ReconstructOptions no_floor = o;
    no_floor.verify.max_below_ground = 1.0;
    sunk += lowest(run_scene_loop(s.scan.cloud, models, no_floor)) < -0.01;
    ReconstructOptions no_gap = o;
    no_gap.prepare.visibility.empty_gap_cells = -1;
    floating += highest_center(run_scene_loop(s.scan.cloud, models, no_gap)) > 0.2;
  }
  EXPECT_GE(sunk, 1);
  EXPECT_GE(floating, 1);
}

TEST(SceneLoop, ThinnedCloudStillReportsEveryInputPointOnce) {
  const TestScene s = scan_scene({"box", "can"}, {box_template(), test::cylinder_mesh(0.05f, 0.15f, 48)}, {0, 1, 0}, 5, 200);
  ReconstructOptions o;
  o.solid.build = false;
  o.prepare.max_patch_points = 4.0;  // forces thinning of this scan
  const auto models = prepare(s, o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  ASSERT_LT(r.stats.recognition_points, s.scan.cloud.size() * 3 / 4) << "the cloud was not thinned";
  ASSERT_EQ(r.objects.size(), 3u) << "stop: " << r.stats.stop_reason;
  // Ground, leftover and the objects' points partition the input's indices.
  std::vector<int> seen(s.scan.cloud.size(), 0);
  for (const auto i : r.ground) ++seen[static_cast<std::size_t>(i)];
  for (const auto i : r.leftover) ++seen[static_cast<std::size_t>(i)];
  std::size_t on_objects = 0;
  for (const auto& obj : r.objects)
    for (const auto i : obj.removed_points) {
      ++seen[static_cast<std::size_t>(i)];
      on_objects += s.scan.instance[static_cast<std::size_t>(i)] >= 0;
    }
  for (std::size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << "input point " << i;
  std::size_t object_points = 0;
  for (const auto inst : s.scan.instance) object_points += inst >= 0;
  EXPECT_GT(on_objects, object_points * 9 / 10);
}

TEST(SceneLoop, TellsSimilarButDifferentObjectsApart) {
  // Example 2 of the dissertation: a box and the same box with a notch; only the notch differs.
  const TestScene s = scan_scene({"box", "notched"}, {box_template(), notched_template()}, {0, 1, 1, 0}, 5, 200);
  ReconstructOptions o;
  o.solid.build = false;
  const auto models = prepare(s, o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  EXPECT_EQ(r.objects.size(), 4u) << "stop: " << r.stats.stop_reason;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const auto [k, d] = nearest_found(s, models, r, i);
    ASSERT_GE(k, 0);
    EXPECT_LT(d, 0.02) << "object " << i;
    EXPECT_EQ(r.objects[static_cast<std::size_t>(k)].template_name, s.names[static_cast<std::size_t>(s.object_template[i])]) << "object " << i;
  }
}

TEST(SceneLoop, NoisyScanIsMeasuredAndItsObjectsFound) {
  // The dissertation's Example 3: Gaussian noise of 5% of each object's largest dimension
  // (1 cm on the 20 cm boxes, 7.5 mm on the can).
  const TestScene s = scan_scene({"box", "can"}, {box_template(), test::cylinder_mesh(0.05f, 0.15f, 48)}, {0, 1, 0}, 5, 160, 0.05);
  ReconstructOptions o;
  o.solid.build = false;
  std::vector<TemplateModel> models;
  for (std::size_t t = 0; t < s.templates.size(); ++t) models.push_back(prepare_template(s.names[t], s.templates[t], {}));
  // The ground holds most points; its noise is the median object's: the box's 1 cm.
  o.prepare.noise = scene_noise(s.scan.cloud, models, o.prepare, o.seed).sigma;
  EXPECT_NEAR(o.prepare.noise, 0.01, 0.0025);
  const KdTree tree(s.scan.cloud.positions);
  calibrate_tolerances(models, measure_cloud_density(s.scan.cloud.positions, tree), o);
  const ReconstructResult r = run_scene_loop(s.scan.cloud, models, o);
  EXPECT_GT(r.ground.size(), s.scan.cloud.size() / 3);  // the floor still comes out
  ASSERT_EQ(r.objects.size(), 3u) << "stop: " << r.stats.stop_reason;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto [k, d] = nearest_found(s, models, r, i);
    ASSERT_GE(k, 0);
    EXPECT_EQ(r.objects[static_cast<std::size_t>(k)].template_name, s.names[static_cast<std::size_t>(s.object_template[i])]) << "object " << i;
    EXPECT_LT(d, 0.02) << "object " << i << " center is " << d << " m off";
  }
  // Without the allowance (the distance tests of a clean scan) the same cloud yields less.
  ReconstructOptions clean = o;
  clean.prepare.noise = 0.0;
  EXPECT_LT(run_scene_loop(s.scan.cloud, models, clean).objects.size(), 3u);
}

TEST(SceneLoop, SameSeedSameResult) {
  const TestScene s = scan_scene({"box"}, {box_template()}, {0, 0}, 4, 160);
  ReconstructOptions o;
  o.solid.build = false;
  const auto models = prepare(s, o);
  const ReconstructResult a = run_scene_loop(s.scan.cloud, models, o);
  const ReconstructResult b = run_scene_loop(s.scan.cloud, models, o);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) EXPECT_EQ(a.objects[k].pose.matrix(), b.objects[k].pose.matrix());
  EXPECT_EQ(a.leftover, b.leftover);
}

TEST(SceneLoop, BadInputGivesClearErrors) {
  const TestScene s = scan_scene({"box"}, {box_template()}, {0}, 3, 80);
  ReconstructOptions o;
  auto models = prepare(s, o);
  const auto message = [&](const PointCloud& c, const std::vector<TemplateModel>& m) {
    try {
      SceneLoop rec(c, m, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(s.scan.cloud, {}).find("library is empty"), std::string::npos);
  EXPECT_NE(message(PointCloud{}, models).find("cloud is empty"), std::string::npos);
  PointCloud no_normals = s.scan.cloud;
  no_normals.normals.resize(0, 3);
  EXPECT_NE(message(no_normals, models).find("no normals"), std::string::npos);
  PointCloud nan = s.scan.cloud;
  nan.positions(5, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(message(nan, models).find("finite"), std::string::npos) << message(nan, models);
  Mesh huge = box_template();
  huge.vertices *= 1000.0f;
  std::vector<TemplateModel> big{prepare_template("huge", huge, {})};
  big[0].tol_root = big[0].tol_ring = 0.1;
  EXPECT_NE(message(s.scan.cloud, big).find("larger than the cloud"), std::string::npos);
}

}  // namespace
}  // namespace infermod
