#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/sampling/area_weighted_sampling.h"
#include "infermod/sampling/hammersley_sphere.h"
#include "infermod/sampling/repulsion_relaxation.h"
#include "infermod/sampling/uniform_sampling.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

/// Coefficient of variation (std / mean) of each sample's nearest-neighbor distance, brute force.
double nn_cv(const PointsD& p) {
  const Eigen::Index n = p.rows();
  std::vector<double> d(static_cast<std::size_t>(n), 1e300);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (i != j) d[static_cast<std::size_t>(i)] = std::min(d[static_cast<std::size_t>(i)], (p.row(i) - p.row(j)).norm());
  double mean = 0, var = 0;
  for (double x : d) mean += x;
  mean /= n;
  for (double x : d) var += (x - mean) * (x - mean);
  return std::sqrt(var / n) / mean;
}

/// Distance from q to the nearest point of triangle abc (independent of the library: the
/// minimum over the plane projection when inside and the three edges).
double triangle_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d pr = q - (q - a).dot(n) * n;
  const double s0 = (b - a).cross(pr - a).dot(n), s1 = (c - b).cross(pr - b).dot(n), s2 = (a - c).cross(pr - c).dot(n);
  if (s0 >= 0 && s1 >= 0 && s2 >= 0) return std::abs((q - a).dot(n));
  auto seg = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const double t = std::clamp((q - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
    return (u + t * (v - u) - q).norm();
  };
  return std::min({seg(a, b), seg(b, c), seg(c, a)});
}

double surface_distance(const test::TestMesh& m, const Eigen::Vector3d& q) {
  double best = 1e300;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).cast<double>().transpose(),
                          b = m.vertices.row(m.faces(f, 1)).cast<double>().transpose(),
                          c = m.vertices.row(m.faces(f, 2)).cast<double>().transpose();
    best = std::min(best, triangle_distance(q, a, b, c));
  }
  return best;
}

void check_even_and_on_surface(const test::TestMesh& m, int n) {
  const SurfaceMesh mesh = build_surface_mesh(m.vertices, m.faces);
  SurfaceSamples s = sample_area_weighted(mesh, n, 7);
  const double cv_random = nn_cv(s.positions);
  RelaxationOptions opt;
  opt.iterations = 30;
  relax_samples(mesh, s, opt);
  const double cv_relaxed = nn_cv(s.positions);
  EXPECT_LE(cv_relaxed, 0.5 * cv_random) << "random " << cv_random << ", relaxed " << cv_relaxed;
  for (int i = 0; i < s.size(); ++i) {
    ASSERT_LT(surface_distance(m, s.positions.row(i).transpose()), 1e-6 * mesh.diagonal) << "sample " << i;
    // Each sample lies on the face it records.
    const auto f = s.faces[static_cast<std::size_t>(i)];
    const Eigen::Vector3d a = mesh.corner(f, 0), b = mesh.corner(f, 1), c = mesh.corner(f, 2);
    ASSERT_LT(triangle_distance(s.positions.row(i).transpose(), a, b, c), 1e-9 * mesh.diagonal) << "sample " << i;
  }
}

}  // namespace

TEST(SamplingAreaWeighted, DensityFollowsArea) {
  // Two separate triangles with areas 0.5 and 2.0: a fifth of the samples land on the first.
  Points v(6, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 7, 0, 0, 5, 2, 0;
  Faces f(2, 3);
  f << 0, 1, 2, 3, 4, 5;
  const SurfaceMesh mesh = build_surface_mesh(v, f);
  const int n = 20000;
  const SurfaceSamples s = sample_area_weighted(mesh, n, 3);
  const auto on_first = std::count(s.faces.begin(), s.faces.end(), 0);
  EXPECT_NEAR(static_cast<double>(on_first) / n, 0.2, 0.01);
  // Uniform inside a face: the mean of samples on triangle 0 is its centroid.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i)
    if (s.faces[static_cast<std::size_t>(i)] == 0) mean += s.positions.row(i).transpose();
  mean /= static_cast<double>(on_first);
  EXPECT_NEAR(mean.x(), 1.0 / 3, 0.01);
  EXPECT_NEAR(mean.y(), 1.0 / 3, 0.01);
}

TEST(SamplingAreaWeighted, SeededAndSkipsZeroAreaFaces) {
  Points v(5, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0;
  Faces f(3, 3);
  f << 1, 3, 4, 0, 1, 2, 0, 3, 4;  // faces 0 and 2 are collinear (zero area)
  const SurfaceMesh mesh = build_surface_mesh(v, f);
  const SurfaceSamples a = sample_area_weighted(mesh, 500, 11), b = sample_area_weighted(mesh, 500, 11),
                       c = sample_area_weighted(mesh, 500, 12);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_NE(a.positions, c.positions);
  for (auto face : a.faces) ASSERT_EQ(face, 1);
  EXPECT_THROW(sample_area_weighted(mesh, -1, 1), Error);
}

TEST(SamplingSurfaceMesh, DegenerateMeshesGiveClearErrors) {
  EXPECT_THROW(build_surface_mesh(Points(0, 3), Faces(0, 3)), Error);
  Points v(3, 3);
  v << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  Faces f(1, 3);
  f << 0, 1, 2;
  EXPECT_THROW(build_surface_mesh(v, f), Error);  // zero area
  f << 0, 1, 3;
  EXPECT_THROW(build_surface_mesh(v, f), Error);  // index out of range
  v(1, 1) = std::nanf("");
  f << 0, 1, 2;
  EXPECT_THROW(build_surface_mesh(v, f), Error);  // NaN
}

TEST(SamplingSurfaceMesh, WeldsDuplicateVerticesForAdjacency) {
  // The cube helper gives every face its own vertices; after welding every edge is manifold.
  const auto cube = test::cube_mesh(2);
  const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
  EXPECT_EQ((mesh.across.array() < 0).count(), 0);
  EXPECT_NEAR(mesh.total_area, 6.0, 1e-9);
}

TEST(SamplingRelaxation, MoreEvenAndOnSurfaceSphere) { check_even_and_on_surface(test::sphere_mesh(24, 48), 400); }

TEST(SamplingRelaxation, MoreEvenAndOnSurfaceCube) { check_even_and_on_surface(test::cube_mesh(3), 400); }

TEST(SamplingRelaxation, MoreEvenAndOnSurfaceBunny) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bunny_lowres.obj");
  const Mesh m = read_mesh(path);
  check_even_and_on_surface({m.vertices, m.faces}, 400);
}

TEST(SamplingRelaxation, StaysOnAllowedFacesAndInSphere) {
  const auto cube = test::cube_mesh(4);
  const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
  // Faces of the top side (z = 1) only, and a sphere around its center.
  std::vector<std::int32_t> top;
  for (std::int32_t f = 0; f < mesh.face_count(); ++f)
    if (mesh.face_normals(f, 2) > 0.5) top.push_back(f);
  SurfaceSamples s;
  s.positions.resize(50, 3);
  for (int i = 0; i < 50; ++i) {
    s.positions.row(i) << 0.45 + 0.002 * i, 0.5, 1.0;  // a tight cluster that must spread
    s.faces.push_back(-1);
  }
  // Find the face under each start point (brute force).
  for (int i = 0; i < 50; ++i)
    for (auto f : top) {
      const Eigen::Vector3d a = mesh.corner(f, 0), b = mesh.corner(f, 1), c = mesh.corner(f, 2);
      if (triangle_distance(s.positions.row(i).transpose(), a, b, c) < 1e-12) {
        s.faces[static_cast<std::size_t>(i)] = f;
        break;
      }
    }
  RelaxationOptions opt;
  opt.iterations = 40;
  opt.region_area = M_PI * 0.3 * 0.3;
  RelaxationRegion region;
  region.faces = &top;
  region.sphere_center = Eigen::Vector3d(0.5, 0.5, 1.0);
  region.sphere_radius = 0.3;
  relax_samples(mesh, s, opt, region);
  double spread = 0;
  for (int i = 0; i < 50; ++i) {
    EXPECT_TRUE(std::binary_search(top.begin(), top.end(), s.faces[static_cast<std::size_t>(i)]));
    EXPECT_NEAR(s.positions(i, 2), 1.0, 1e-12);
    EXPECT_LE((s.positions.row(i).transpose() - region.sphere_center).norm(), 0.3 * (1 + 1e-9));
    spread = std::max(spread, (s.positions.row(i).transpose() - region.sphere_center).norm());
  }
  EXPECT_GT(spread, 0.2);  // they did spread out over the disk
}

TEST(SamplingUniform, CountFromSpacingOrExplicit) {
  const auto cube = test::cube_mesh(1);
  const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
  UniformSamplingOptions o;
  o.count = 123;
  EXPECT_EQ(uniform_sample_count(mesh, o), 123);
  o.count = 0;
  o.spacing = 0.1;
  EXPECT_EQ(uniform_sample_count(mesh, o), static_cast<int>(std::ceil(6.0 / (0.5 * std::sqrt(3.0) * 0.01))));
  o.spacing = 0;
  EXPECT_THROW(uniform_sample_count(mesh, o), Error);
  o.spacing = 1e-6;
  EXPECT_THROW(uniform_sample_count(mesh, o), Error);  // far too many
}

TEST(Hammersley, UnitVectorsSpreadEvenly) {
  const int n = 512;
  const Points d = hammersley_sphere(n);
  ASSERT_EQ(d.rows(), n);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(d.row(i).norm(), 1.0f, 1e-6f);
  // Balanced: the mean direction is near zero and each octant holds about an eighth.
  EXPECT_LT(d.cast<double>().colwise().mean().norm(), 0.02);
  int octant[8] = {};
  for (int i = 0; i < n; ++i) ++octant[(d(i, 0) > 0) + 2 * (d(i, 1) > 0) + 4 * (d(i, 2) > 0)];
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(octant[k], n / 8, n / 8 * 0.15) << "octant " << k;
  EXPECT_EQ(hammersley_sphere(n), d);  // deterministic
  EXPECT_THROW(hammersley_sphere(0), Error);
}
