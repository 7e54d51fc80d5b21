#include <cmath>

#include "infermod/base/error.h"
#include "infermod/priors/patch_extraction.h"
#include "infermod/priors/patch_subsampling.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

/// Faces of the cube whose normal is the given axis direction.
std::vector<std::int32_t> faces_facing(const SurfaceMesh& m, const Eigen::Vector3d& n) {
  std::vector<std::int32_t> out;
  for (std::int32_t f = 0; f < m.face_count(); ++f)
    if (m.face_normals.row(f).dot(n) > 0.99) out.push_back(f);
  return out;
}

}  // namespace

TEST(PatchExtraction, CubeFaceCenterSmallSphereHoldsOnlyItsSide) {
  // A 12-triangle cube: the sphere at the center of the top side reaches no vertex, but both of
  // that side's triangles cross it (Eq. 3.1 with face-sphere intersection).
  const auto cube = test::cube_mesh(1);
  const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
  const Eigen::Vector3d top(0, 0, 1);
  const PatchExtractor small(mesh, 0.3, 95.0);
  EXPECT_EQ(small.extract({0.5, 0.5, 1.0}, top), faces_facing(mesh, top));
  // With delta 0.75 (beyond the top's corners, sqrt(1/2) away) both triangles of each of the
  // four sides (90 degrees, within alpha = 95) join; the bottom (1 away, 180 degrees) does not.
  // At delta 0.6 only the side triangles holding a whole top edge reach the sphere.
  EXPECT_EQ(PatchExtractor(mesh, 0.6, 95.0).extract({0.5, 0.5, 1.0}, top).size(), 6u);
  const PatchExtractor large(mesh, 0.75, 95.0);
  const auto p = large.extract({0.5, 0.5, 1.0}, top);
  EXPECT_EQ(p.size(), 10u);
  for (auto f : faces_facing(mesh, -top)) EXPECT_FALSE(std::binary_search(p.begin(), p.end(), f));
  // alpha = 80 degrees rejects the perpendicular sides again.
  const PatchExtractor narrow(mesh, 0.75, 80.0);
  EXPECT_EQ(narrow.extract({0.5, 0.5, 1.0}, top), faces_facing(mesh, top));
}

TEST(PatchExtraction, MatchesBruteForceOnFineMesh) {
  const auto sphere = test::sphere_mesh(20, 40);
  const SurfaceMesh mesh = build_surface_mesh(sphere.vertices, sphere.faces);
  const double delta = 0.35, alpha = 40.0;
  const PatchExtractor ex(mesh, delta, alpha);
  const Eigen::Vector3d mu = Eigen::Vector3d(0.3, -0.2, 0.9).normalized() * 0.999;
  const Eigen::Vector3d n = mu.normalized();
  // Brute force: sample each face densely and keep it when some point is within delta.
  std::vector<std::int32_t> expect;
  for (std::int32_t f = 0; f < mesh.face_count(); ++f) {
    if (mesh.face_areas[static_cast<std::size_t>(f)] == 0.0) continue;
    if (std::acos(std::clamp(mesh.face_normals.row(f).dot(n), -1.0, 1.0)) > alpha * M_PI / 180) continue;
    bool near = false;
    for (int i = 0; i <= 40 && !near; ++i)
      for (int j = 0; i + j <= 40 && !near; ++j) {
        const Eigen::Vector3d p = mesh.corner(f, 0) + (mesh.corner(f, 1) - mesh.corner(f, 0)) * (i / 40.0) +
                                  (mesh.corner(f, 2) - mesh.corner(f, 0)) * (j / 40.0);
        near = (p - mu).norm() <= delta;
      }
    if (near) expect.push_back(f);
  }
  const auto got = ex.extract(mu, n);
  // The grid test can only miss faces that barely touch the sphere; it never adds one.
  for (auto f : expect) EXPECT_TRUE(std::binary_search(got.begin(), got.end(), f)) << "face " << f;
  EXPECT_LE(got.size(), expect.size() + 3);
  EXPECT_THROW(PatchExtractor(mesh, 0.0, 95.0), Error);
  EXPECT_THROW(PatchExtractor(mesh, 0.1, 200.0), Error);
}

TEST(PatchSubsampling, InsideSphereOnPatchAndEven) {
  const auto cube = test::cube_mesh(3);
  const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
  const double delta = 0.4;
  const Eigen::Vector3d mu(0.9, 0.95, 1.0);  // near a corner: the patch wraps over two edges
  std::int32_t mu_face = -1;
  for (std::int32_t f = 0; f < mesh.face_count() && mu_face < 0; ++f) {
    if (mesh.face_normals(f, 2) < 0.99) continue;
    const Eigen::Vector3d a = mesh.corner(f, 0), b = mesh.corner(f, 1), c = mesh.corner(f, 2);
    const Eigen::Vector3d n = mesh.face_normals.row(f).transpose();
    if ((b - a).cross(mu - a).dot(n) >= 0 && (c - b).cross(mu - b).dot(n) >= 0 && (a - c).cross(mu - c).dot(n) >= 0) mu_face = f;
  }
  ASSERT_GE(mu_face, 0);
  const PatchExtractor ex(mesh, delta, 95.0);
  const auto faces = ex.extract(mu, {0, 0, 1});
  PatchSubsamplingOptions opt;
  opt.count = 120;
  const SurfaceSamples s = subsample_patch(mesh, faces, mu, mu_face, delta, opt, 5);
  ASSERT_EQ(s.size(), 120);
  int off_top = 0;
  for (int i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = s.positions.row(i).transpose();
    EXPECT_LE((p - mu).norm(), delta * (1 + 1e-9)) << i;
    EXPECT_TRUE(std::binary_search(faces.begin(), faces.end(), s.faces[static_cast<std::size_t>(i)])) << i;
    // On the cube's surface: one coordinate is 0 or 1, the others inside [0, 1].
    const double mn = p.minCoeff(), mx = p.maxCoeff();
    EXPECT_GE(mn, -1e-9);
    EXPECT_LE(mx, 1 + 1e-9);
    EXPECT_TRUE(std::abs(p.x() - 1) < 1e-9 || std::abs(p.y() - 1) < 1e-9 || std::abs(p.z() - 1) < 1e-9) << p.transpose();
    if (std::abs(p.z() - 1) > 1e-9) ++off_top;
  }
  EXPECT_GT(off_top, 10);  // sub-samples also cover the two sides the sphere reaches
  // Deterministic for a seed.
  EXPECT_EQ(subsample_patch(mesh, faces, mu, mu_face, delta, opt, 5).positions, s.positions);
}
