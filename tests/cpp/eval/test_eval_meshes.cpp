#include <gtest/gtest.h>

#include "infermod/eval/chamfer_distance.h"
#include "infermod/eval/interpenetration_volume.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/eval/scene_surface_metrics.h"
#include "scan/shapes.h"

namespace infermod {
namespace {

Mesh merged(const Mesh& a, const Mesh& b) {
  Mesh m;
  m.vertices.resize(a.vertices.rows() + b.vertices.rows(), 3);
  m.vertices << a.vertices, b.vertices;
  m.faces.resize(a.faces.rows() + b.faces.rows(), 3);
  m.faces << a.faces, (b.faces.array() + static_cast<std::int32_t>(a.vertices.rows())).matrix();
  return m;
}

TEST(EvalMesh, ClosedBoxIsWatertight) {
  const MeshTopology t = mesh_topology(test::box_mesh());
  EXPECT_TRUE(t.watertight);
  EXPECT_TRUE(t.manifold);
  EXPECT_EQ(t.edges, 18u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(count_self_intersections(test::box_mesh()), 0u);
  EXPECT_TRUE(mesh_topology(test::cylinder_mesh(1, 2, 16)).watertight);
}

TEST(EvalMesh, UnweldedSeamsStillCountAsClosed) {
  Mesh m = test::box_mesh();
  Mesh split;  // every face with its own three vertices
  split.vertices.resize(36, 3);
  split.faces.resize(12, 3);
  for (int f = 0; f < 12; ++f)
    for (int c = 0; c < 3; ++c) split.vertices.row(3 * f + c) = m.vertices.row(m.faces(f, c)), split.faces(f, c) = 3 * f + c;
  EXPECT_TRUE(mesh_topology(split).watertight);
}

TEST(EvalMesh, HolesFlipsAndBowTiesAreFound) {
  Mesh hole = test::box_mesh();
  hole.faces.conservativeResize(11, 3);
  MeshTopology t = mesh_topology(hole);
  EXPECT_EQ(t.boundary_edges, 3u);
  EXPECT_FALSE(t.watertight);
  EXPECT_TRUE(t.manifold);

  Mesh flipped = test::box_mesh();
  std::swap(flipped.faces(0, 1), flipped.faces(0, 2));
  t = mesh_topology(flipped);
  EXPECT_EQ(t.misoriented_edges, 3u);
  EXPECT_FALSE(t.watertight);

  // Two cubes sharing one corner vertex: a non-manifold vertex.
  const Mesh bowtie = merged(test::box_mesh(), test::box_mesh(Eigen::Vector3f(1, 1, 1), Eigen::Vector3f(2, 2, 2)));
  t = mesh_topology(bowtie);
  EXPECT_EQ(t.nonmanifold_vertices, 1u);
  EXPECT_FALSE(t.manifold);
  EXPECT_EQ(t.components, 1u);
}

TEST(EvalMesh, SelfIntersectionsOfOverlappingPieces) {
  const Mesh crossing = merged(test::box_mesh(), test::box_mesh(Eigen::Vector3f(0.5f, 0.3f, 0.2f), Eigen::Vector3f(1.5f, 0.7f, 0.6f)));
  EXPECT_GT(count_self_intersections(crossing), 0u);
  const Mesh apart = merged(test::box_mesh(), test::box_mesh(Eigen::Vector3f(3, 0, 0), Eigen::Vector3f(4, 1, 1)));
  EXPECT_EQ(count_self_intersections(apart), 0u);
}

TEST(EvalOverlap, SharedVolumeOfTwoBoxes) {
  const std::vector<Mesh> boxes = {test::box_mesh(), test::box_mesh(Eigen::Vector3f(0.5f, 0.25f, 0), Eigen::Vector3f(1.5f, 1.25f, 1)),
                                   test::box_mesh(Eigen::Vector3f(5, 5, 5), Eigen::Vector3f(6, 6, 6))};
  const InterpenetrationResult r = interpenetration_volume(boxes, 0.01);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0].a, 0);
  EXPECT_EQ(r.pairs[0].b, 1);
  EXPECT_NEAR(r.total, 0.5 * 0.75, 0.02 * 0.375);
  EXPECT_NEAR(enclosed_volume(test::box_mesh(Eigen::Vector3f::Zero(), Eigen::Vector3f(2, 3, 4))), 24.0, 1e-9);
  // Touching faces share no volume.
  const std::vector<Mesh> touching = {test::box_mesh(), test::box_mesh(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 1, 2))};
  EXPECT_LT(interpenetration_volume(touching, 0.01).total, 1e-6);
}

TEST(EvalChamfer, IdenticalAndShiftedBoxes) {
  const Mesh a = test::box_mesh();
  const ChamferResult same = chamfer_distance(a, a, 20000);
  EXPECT_LT(same.chamfer, 0.01);
  Mesh b = a;
  b.vertices.col(0).array() += 0.1f;
  const ChamferResult shifted = chamfer_distance(a, b, 20000);
  // The two x faces move 0.1 off; the four others slide within their planes (1/3 of the area).
  EXPECT_GT(shifted.chamfer, 0.025);
  EXPECT_LT(shifted.chamfer, 0.045);
  EXPECT_NEAR(shifted.hausdorff, 0.1, 0.02);
}

TEST(EvalSceneSurface, SeparatedObjectsAndOneBlob) {
  const std::vector<Mesh> objects = {test::box_mesh(), test::box_mesh(Eigen::Vector3f(2, 0, 0), Eigen::Vector3f(3, 1, 1))};
  SceneSurfaceOptions o;
  o.samples = 20000;
  const SceneSurfaceMetrics good = scene_surface_metrics(merged(objects[0], objects[1]), objects, o);
  EXPECT_EQ(good.objects_separated, 2u);
  EXPECT_LT(good.chamfer, 1.0);  // percent of the diameter
  EXPECT_GT(good.coverage, 0.99);
  EXPECT_TRUE(good.topology.watertight);
  EXPECT_EQ(good.topology.components, 2u);
  // One box around both: nothing separated, the sides facing each other are not covered.
  const SceneSurfaceMetrics blob = scene_surface_metrics(test::box_mesh(Eigen::Vector3f::Zero(), Eigen::Vector3f(3, 1, 1)), objects, o);
  EXPECT_EQ(blob.objects_separated, 0u);
  EXPECT_LT(blob.coverage, 0.95);
}

}  // namespace
}  // namespace infermod
