#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "infermod/base/error.h"
#include "infermod/scan/simulate_scan.h"
#include "shapes.h"

namespace infermod {
namespace {

// The cube face (0..5 = -x, +x, -y, +y, -z, +z) a unit normal points along.
int face_of(const Eigen::Vector3f& n) {
  int axis;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] > 0 ? 1 : 0);
}

std::set<int> faces_seen(const ScanResult& r) {
  std::map<int, int> count;
  for (Eigen::Index i = 0; i < r.cloud.positions.rows(); ++i)
    if (r.instance[i] == 0) ++count[face_of(r.cloud.normals.row(i).transpose())];
  std::set<int> faces;
  for (auto [f, c] : count)
    if (c >= 10) faces.insert(f);
  return faces;
}

TEST(Scan, SingleViewOfACubeSeesAtMostThreeFaces) {
  const std::vector<Mesh> scene = {test::box_mesh(Eigen::Vector3f(-0.5f, -0.5f, 0), Eigen::Vector3f(0.5f, 0.5f, 1))};
  ScanOptions o;
  o.views = 1;
  o.resolution = 128;
  o.ground = false;
  const ScanResult one = simulate_scan(scene, o);
  ASSERT_GT(one.cloud.size(), 1000u);
  const std::set<int> f1 = faces_seen(one);
  EXPECT_LE(f1.size(), 3u);
  EXPECT_GE(f1.size(), 2u);
  // Every point is on the side facing the scanner.
  for (Eigen::Index i = 0; i < one.cloud.positions.rows(); ++i) {
    const Eigen::Vector3f p = one.cloud.positions.row(i).transpose(), n = one.cloud.normals.row(i).transpose();
    ASSERT_GT(n.dot(one.viewpoints[0] - p), 0.0f);
  }
  // Four views around it see the four sides and the top.
  o.views = 4;
  EXPECT_EQ(faces_seen(simulate_scan(scene, o)).size(), 5u);
}

TEST(Scan, NoiseSigmaMatchesTheRequest) {
  const std::vector<Mesh> scene = {test::box_mesh(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(2, 1, 1))};
  ScanOptions o;
  o.views = 2;
  o.resolution = 160;
  const ScanResult clean = simulate_scan(scene, o);
  o.noise = 0.01;
  const ScanResult noisy = simulate_scan(scene, o);
  EXPECT_DOUBLE_EQ(noisy.object_size, 2.0);  // largest side of the box
  ASSERT_EQ(clean.cloud.size(), noisy.cloud.size());
  ASSERT_GT(clean.cloud.size(), 20000u);
  double sum = 0, sum2 = 0;
  const auto n = static_cast<double>(clean.cloud.size() * 3);
  for (Eigen::Index i = 0; i < clean.cloud.positions.rows(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = noisy.cloud.positions(i, c) - clean.cloud.positions(i, c);
      sum += d, sum2 += d * d;
    }
  const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sigma, 0.02, 0.05 * 0.02);
  EXPECT_NEAR(sum / n, 0.0, 0.002);
}

TEST(Scan, NoiseOfOwnObjectFollowsEachObjectsSize) {
  // The dissertation's Example 3: sigma is a fraction of the largest dimension of the object a
  // point lies on. A 2 m box and a 0.5 m box; ground points get the median object's size.
  const std::vector<Mesh> scene = {test::box_mesh(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(2, 1, 1)),
                                   test::box_mesh(Eigen::Vector3f(3, 0, 0), Eigen::Vector3f(3.5f, 0.25f, 0.25f))};
  ScanOptions o;
  o.views = 3;
  o.resolution = 200;
  const ScanResult clean = simulate_scan(scene, o);
  o.noise = 0.01;
  o.noise_scale = ScanNoiseScale::Own;
  const ScanResult noisy = simulate_scan(scene, o);
  ASSERT_EQ(noisy.object_sizes.size(), 2u);
  EXPECT_NEAR(noisy.object_sizes[0], 2.0, 1e-4);
  EXPECT_NEAR(noisy.object_sizes[1], 0.5, 1e-4);
  std::map<int, std::pair<double, double>> sums;  // instance -> (sum of squares, count)
  for (Eigen::Index i = 0; i < clean.cloud.positions.rows(); ++i) {
    auto& [s2, n] = sums[noisy.instance[static_cast<std::size_t>(i)]];
    s2 += (noisy.cloud.positions.row(i) - clean.cloud.positions.row(i)).cast<double>().squaredNorm(), n += 3;
  }
  ASSERT_GT(sums[1].second, 3000);
  EXPECT_NEAR(std::sqrt(sums[0].first / sums[0].second), 0.02, 0.001);
  EXPECT_NEAR(std::sqrt(sums[1].first / sums[1].second), 0.005, 0.0004);
  EXPECT_NEAR(std::sqrt(sums[-1].first / sums[-1].second), 0.02, 0.001);  // median of {2, 0.5}: the upper one
}

TEST(Scan, ThinningKeepsTheFraction) {
  const std::vector<Mesh> scene = {test::cylinder_mesh(0.5f, 1.0f)};
  ScanOptions o;
  o.views = 3;
  o.resolution = 128;
  const ScanResult all = simulate_scan(scene, o);
  o.keep = 0.3;
  const ScanResult some = simulate_scan(scene, o);
  EXPECT_EQ(all.hits, some.hits);
  EXPECT_NEAR(static_cast<double>(some.cloud.size()) / all.cloud.size(), 0.3, 0.01);
  // The kept points are points of the full scan, in order.
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < some.cloud.positions.rows(); ++i) {
    while (j < all.cloud.positions.rows() && all.cloud.positions.row(j) != some.cloud.positions.row(i)) ++j;
    ASSERT_LT(j, all.cloud.positions.rows()) << "point " << i << " of the thinned scan is not in the full scan";
  }
}

TEST(Scan, LabelsGroundAndEstimatedNormals) {
  const std::vector<Mesh> scene = {test::box_mesh(Eigen::Vector3f(-2, 0, 0), Eigen::Vector3f(-1, 1, 1)),
                                   test::box_mesh(Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(2, 1, 1))};
  ScanOptions o;
  o.views = 4;
  o.resolution = 96;
  o.normals = ScanNormals::Estimated;
  const ScanResult r = simulate_scan(scene, o);
  std::size_t ground = 0, agree = 0, object_points = 0;
  for (Eigen::Index i = 0; i < r.cloud.positions.rows(); ++i) {
    const Eigen::Vector3f p = r.cloud.positions.row(i).transpose();
    const int id = r.instance[i];
    if (id < 0) {
      ++ground;
      EXPECT_NEAR(p.z(), 0.0f, 1e-4f);
      continue;
    }
    ++object_points;
    const float x0 = id == 0 ? -2.0f : 1.0f;
    EXPECT_GE(p.x(), x0 - 1e-4f);
    EXPECT_LE(p.x(), x0 + 1 + 1e-4f);
    const Eigen::Vector3f n = r.cloud.normals.row(i).transpose();
    EXPECT_GE(n.dot(r.viewpoints[r.view[i]] - p), 0.0f);  // oriented to its scanner
    // Away from edges PCA normals are axis-aligned like the faces.
    agree += n.cwiseAbs().maxCoeff() > 0.95f;
  }
  EXPECT_GT(ground, 1000u);
  EXPECT_GT(agree, 0.8 * object_points);
  o.ground = false;
  for (auto id : simulate_scan(scene, o).instance) ASSERT_GE(id, 0);
}

TEST(Scan, BadOptionsAreErrors) {
  const std::vector<Mesh> scene = {test::box_mesh()};
  ScanOptions o;
  o.keep = 0;
  EXPECT_THROW(simulate_scan(scene, o), Error);
  o = ScanOptions();
  o.noise = -1;
  EXPECT_THROW(simulate_scan(scene, o), Error);
  EXPECT_THROW(simulate_scan({}, ScanOptions()), Error);
  o = ScanOptions();
  o.viewpoints = {Eigen::Vector3f(0, 0, 50)};
  o.targets = {Eigen::Vector3f(0, 0, 100)};  // looking away: nothing is hit
  o.ground = false;
  EXPECT_THROW(simulate_scan(scene, o), Error);
}

}  // namespace
}  // namespace infermod
