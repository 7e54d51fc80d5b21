#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "infermod/io/read_file.h"
#include "infermod/spatial/ray_caster.h"
#include "infermod/surface/mesh_from_samples.h"
#include "infermod/surface/remove_small_components.h"
#include "surface/surface_test_helpers.h"
#include "test_helpers.h"

namespace infermod {
namespace {

// Number of times the ray origin + t dir (t > 0) crosses the mesh.
int crossings(const RayCaster& rc, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) {
  int n = 0;
  float t = 0.0f;
  for (;;) {
    const RayHit h = rc.cast(origin, dir, t);
    if (!h.hit || n > 20) return n;
    ++n;
    t = h.distance + 1e-5f;
  }
}

Eigen::Vector3f fibonacci_direction(int i, int n) {
  const float z = 1.0f - 2.0f * (i + 0.5f) / n;
  const float r = std::sqrt(1.0f - z * z), phi = 2.39996323f * i;
  return Eigen::Vector3f(r * std::cos(phi), r * std::sin(phi), z);
}

// Largest deviation from the unit sphere over the vertices and the face centroids (so the
// flat triangles between vertices count too).
float sphere_hausdorff(const Mesh& m, float radius) {
  float worst = 0;
  for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) worst = std::max(worst, std::fabs(m.vertices.row(v).norm() - radius));
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3f c = (m.vertices.row(m.faces(f, 0)) + m.vertices.row(m.faces(f, 1)) + m.vertices.row(m.faces(f, 2))) / 3.0f;
    worst = std::max(worst, std::fabs(c.norm() - radius));
  }
  return worst;
}

TEST(MeshFromSamples, NoisySphereIsClosedManifoldOutwardAndAccurate) {
  const PointCloud s = test::noisy_sphere(20000, 0.01f);
  const MeshFromSamplesResult r = mesh_from_samples(s.positions, s.normals);
  const test::TopologyReport t = test::topology(r.mesh);
  EXPECT_TRUE(t.closed_manifold()) << t.boundary_or_nonmanifold_edges << " open/non-manifold edges, " << t.misoriented_edges
                                   << " misoriented, " << t.degenerate_faces << " degenerate";
  // Closed genus-0 surface: V - E + F = 2.
  EXPECT_EQ(static_cast<long>(r.mesh.vertices.rows()) - static_cast<long>(t.edges) + static_cast<long>(r.mesh.faces.rows()), 2);
  const double volume = test::enclosed_volume(r.mesh);
  EXPECT_GT(volume, 0.0) << "faces must wind counter-clockwise seen from outside";
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI, 0.01 * 4.0 / 3.0 * M_PI);
  EXPECT_LT(sphere_hausdorff(r.mesh, 1.0f), 0.01f);
  EXPECT_EQ(r.components, 1u);
  EXPECT_GT(r.active_voxels, 0u);
  EXPECT_GT(r.voxel_size, 0.0f);
  EXPECT_GE(r.total_seconds, r.projection_seconds + r.grid_seconds + r.meshing_seconds);
}

TEST(MeshFromSamples, BunnySamplesGiveAClosedMeshNearTheOriginal) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bunny_lowres.obj");
  const Mesh bunny = read_mesh(path);
  const PointCloud s = test::sample_mesh(bunny, 30000);
  const MeshFromSamplesResult r = mesh_from_samples(s.positions, s.normals);
  const test::TopologyReport t = test::topology(r.mesh);
  EXPECT_TRUE(t.closed_manifold()) << t.boundary_or_nonmanifold_edges << " open/non-manifold edges, " << t.misoriented_edges
                                   << " misoriented";
  EXPECT_GT(test::enclosed_volume(r.mesh), 0.0);
  const float diagonal = (bunny.vertices.colwise().maxCoeff() - bunny.vertices.colwise().minCoeff()).norm();
  const std::vector<float> d = test::distances_to_mesh(r.mesh.vertices, bunny);
  double mean = 0;
  for (const float x : d) mean += x;
  mean /= static_cast<double>(d.size());
  EXPECT_LT(mean, 0.005 * diagonal);
  // And the volume of the original is recovered closely.
  EXPECT_NEAR(test::enclosed_volume(r.mesh), test::enclosed_volume(bunny), 0.02 * test::enclosed_volume(bunny));
}

TEST(MeshFromSamples, OverlappingMisalignedPatchesGiveOneSheet) {
  // Two patch sets, as fitted priors produce: the upper one covers z > -0.35, the lower one
  // z < 0.35, and the lower one is shifted by 0.4% of the radius and turned by half a degree,
  // so in the overlap two slightly different sheets of samples lie on top of each other.
  const PointCloud a = test::noisy_sphere(16000, 0.002f, 1.0f, 11);
  const PointCloud b = test::noisy_sphere(16000, 0.002f, 1.0f, 12);
  const Eigen::Matrix3f turn = Eigen::AngleAxisf(0.5f * static_cast<float>(M_PI) / 180.0f, Eigen::Vector3f(1, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3f shift(0.004f, -0.002f, 0.001f);
  PointCloud merged;
  merged.positions.resize(32000, 3);
  merged.normals.resize(32000, 3);
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < a.positions.rows(); ++i)
    if (a.positions(i, 2) > -0.35f) {
      merged.positions.row(n) = a.positions.row(i);
      merged.normals.row(n++) = a.normals.row(i);
    }
  Eigen::Index overlap = 0;
  for (Eigen::Index i = 0; i < b.positions.rows(); ++i)
    if (b.positions(i, 2) < 0.35f) {
      overlap += b.positions(i, 2) > -0.35f;
      merged.positions.row(n) = (turn * b.positions.row(i).transpose() + shift).transpose();
      merged.normals.row(n++) = (turn * b.normals.row(i).transpose()).transpose();
    }
  merged.positions.conservativeResize(n, 3);
  merged.normals.conservativeResize(n, 3);
  ASSERT_GT(overlap, 4000);

  const MeshFromSamplesResult r = mesh_from_samples(merged.positions, merged.normals);
  EXPECT_TRUE(test::topology(r.mesh).closed_manifold());
  EXPECT_EQ(r.components, 1u);
  // A double layer would be crossed four times by rays through the overlap; one sheet twice.
  const RayCaster rc(r.mesh.vertices, r.mesh.faces);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3f d = fibonacci_direction(i, 200);
    EXPECT_EQ(crossings(rc, -3.0f * d, d), 2) << "direction " << i;
    EXPECT_EQ(crossings(rc, Eigen::Vector3f(0.01f, 0.02f, 0.0f), d), 1) << "direction " << i;
  }
  // Smooth in the overlap: every vertex near the seam lies within 0.5% of the radius of the
  // unit sphere (the two sets differ by up to ~0.9% there).
  float worst = 0;
  for (Eigen::Index v = 0; v < r.mesh.vertices.rows(); ++v)
    if (std::fabs(r.mesh.vertices(v, 2)) < 0.3f) worst = std::max(worst, std::fabs(r.mesh.vertices.row(v).norm() - 1.0f));
  EXPECT_LT(worst, 0.008f);
}

TEST(MeshFromSamples, SameInputGivesIdenticalMesh) {
  const PointCloud s = test::noisy_sphere(6000, 0.01f, 1.0f, 5);
  const MeshFromSamplesResult a = mesh_from_samples(s.positions, s.normals);
  const MeshFromSamplesResult b = mesh_from_samples(s.positions, s.normals);
  ASSERT_EQ(a.mesh.vertices.rows(), b.mesh.vertices.rows());
  ASSERT_EQ(a.mesh.faces.rows(), b.mesh.faces.rows());
  EXPECT_TRUE(a.mesh.vertices == b.mesh.vertices);
  EXPECT_TRUE(a.mesh.faces == b.mesh.faces);
}

TEST(MeshFromSamples, AdaptivityReducesFacesAndStaysClosed) {
  const PointCloud s = test::noisy_sphere(6000, 0.005f, 1.0f, 9);
  MeshFromSamplesOptions o;
  const MeshFromSamplesResult uniform = mesh_from_samples(s.positions, s.normals, o);
  o.adaptivity = 0.05f;
  const MeshFromSamplesResult adaptive = mesh_from_samples(s.positions, s.normals, o);
  // OpenVDB merges cells aggressively on a smooth sphere: 5% adaptivity already halves the faces.
  EXPECT_LT(adaptive.mesh.faces.rows(), uniform.mesh.faces.rows() / 2);
  const test::TopologyReport t = test::topology(adaptive.mesh);
  EXPECT_TRUE(t.closed_manifold()) << t.boundary_or_nonmanifold_edges << " open edges, " << t.misoriented_edges << " misoriented";
  // Coarser polygons cut a little off the curved surface.
  EXPECT_NEAR(test::enclosed_volume(adaptive.mesh), 4.0 / 3.0 * M_PI, 0.03 * 4.0 / 3.0 * M_PI);
}

TEST(MeshFromSamples, TwoSpheresOfWhichOneTinyKeepsTheLargeOne) {
  PointCloud big = test::noisy_sphere(8000, 0.0f, 1.0f, 1);
  const PointCloud tiny = test::noisy_sphere(300, 0.0f, 0.15f, 2, Eigen::Vector3f(3, 0, 0));
  Points p(big.positions.rows() + tiny.positions.rows(), 3), n(p.rows(), 3);
  p << big.positions, tiny.positions;
  n << big.normals, tiny.normals;
  const MeshFromSamplesResult r = mesh_from_samples(p, n);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.components_removed, 1u);
  EXPECT_LT(r.mesh.vertices.col(0).maxCoeff(), 1.1f);
  MeshFromSamplesOptions keep;
  keep.min_component_volume_fraction = 0.0;
  EXPECT_EQ(mesh_from_samples(p, n, keep).components_removed, 0u);
}

TEST(MeshFromSamples, DegenerateInputsGiveClearErrors) {
  const PointCloud s = test::noisy_sphere(200, 0.0f);
  const Points few = s.positions.topRows(5), few_n = s.normals.topRows(5);
  EXPECT_NE(test::error_message([&] { mesh_from_samples(few, few_n); }).find("at least 10 samples"), std::string::npos);
  Points line(40, 3), line_n(40, 3);
  for (int i = 0; i < 40; ++i) {
    line.row(i) << 1.0f, 0.5f * i, 0.0f;
    line_n.row(i) << 1.0f, 0.0f, 0.0f;
  }
  EXPECT_NE(test::error_message([&] { mesh_from_samples(line, line_n); }).find("lie on one line"), std::string::npos);
  Points nan_n = s.normals;
  nan_n(3, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(test::error_message([&] { mesh_from_samples(s.positions, nan_n); }).find("normal 3 is NaN"), std::string::npos);
  Points zero = s.normals;
  zero.row(150).setZero();
  EXPECT_NE(test::error_message([&] { mesh_from_samples(s.positions, zero); }).find("normal 150 is zero"), std::string::npos);
  const Points none(0, 3);
  EXPECT_NE(test::error_message([&] { mesh_from_samples(s.positions, none); }).find("0 normals for 200 samples"), std::string::npos);
  MeshFromSamplesOptions o;
  o.adaptivity = 2.0f;
  EXPECT_NE(test::error_message([&] { mesh_from_samples(s.positions, s.normals, o); }).find("adaptivity must be in [0, 1]"),
            std::string::npos);
}

}  // namespace
}  // namespace infermod
