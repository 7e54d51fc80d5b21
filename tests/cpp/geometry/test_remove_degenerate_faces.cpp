#include "infermod/geometry/remove_degenerate_faces.h"

#include <gtest/gtest.h>

using namespace infermod;

namespace {
// A unit square of two triangles (vertices 0-3), a vertex no face uses (4), and a sliver that
// reaches far out (vertices 5, 6 on one line with vertex 0).
Mesh square_with_sliver() {
  Mesh m;
  m.vertices.resize(7, 3);
  m.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 5, 5, 5, 50, 0, 0, 100, 0, 0;
  m.faces.resize(4, 3);
  m.faces << 0, 1, 2, 0, 2, 3, 0, 5, 6, 1, 1, 2;
  return m;
}
}  // namespace

TEST(RemoveDegenerateFaces, DropsZeroAreaFacesAndTheVerticesOnlyTheyUse) {
  const DegenerateFaceRemoval r = remove_degenerate_faces(square_with_sliver());
  EXPECT_EQ(r.faces_removed, 2u);     // the sliver and the face with a repeated vertex
  EXPECT_EQ(r.vertices_removed, 2u);  // 5 and 6; the unused vertex 4 stays as it was
  ASSERT_EQ(r.mesh.vertices.rows(), 5);
  ASSERT_EQ(r.mesh.faces.rows(), 2);
  EXPECT_EQ(r.mesh.faces(0, 0), 0);
  EXPECT_EQ(r.mesh.faces(0, 2), 2);
  EXPECT_EQ(r.mesh.faces(1, 2), 3);
  EXPECT_FLOAT_EQ(r.mesh.vertices(4, 0), 5.0f);  // vertex 4 kept, in its place
}

TEST(RemoveDegenerateFaces, ACleanMeshIsUnchanged) {
  Mesh m = square_with_sliver();
  m.faces.conservativeResize(2, 3);
  const DegenerateFaceRemoval r = remove_degenerate_faces(m);
  EXPECT_EQ(r.faces_removed, 0u);
  EXPECT_EQ(r.mesh.vertices, m.vertices);
  EXPECT_EQ(r.mesh.faces, m.faces);
}
