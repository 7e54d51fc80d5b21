// The faces solid of Generate (carry_faces): the template's own triangles carried along the
// curve. Checked against analytic solids: a box along a straight line is exactly the box, and
// along a bent polyline the mitered sweep of its square section (volume = section area x curve
// length, every sharp edge a right angle, the sharp edges' total length known).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "generate_test_helpers.h"
#include "infermod/base/error.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/generate/generate_object.h"
#include "infermod/geometry/cut_by_plane.h"
#include "infermod/geometry/weld_seams.h"
#include "test_helpers.h"

namespace infermod {
namespace {

using test::block_annotations;
using test::block_template;
using test::lattice_box;
using test::error_message;
using test::pts;
using test::vertices_where;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

GenerateOptions faces_options() {
  GenerateOptions o;
  o.solid = GenerateSolid::Faces;
  o.sample_spacing = 0.1;  // the samples are still placed (counts, picks); coarse keeps it quick
  o.node_spacing = 0.3;
  return o;
}

Eigen::Vector3d vtx(const Mesh& m, int i) { return m.vertices.row(i).transpose().cast<double>(); }

double volume(const Mesh& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    v += vtx(m, m.faces(f, 0)).dot(vtx(m, m.faces(f, 1)).cross(vtx(m, m.faces(f, 2)))) / 6.0;
  return v;
}

double area(const Mesh& m) {
  double a = 0;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    a += 0.5 * (vtx(m, m.faces(f, 1)) - vtx(m, m.faces(f, 0))).cross(vtx(m, m.faces(f, 2)) - vtx(m, m.faces(f, 0))).norm();
  return a;
}

/// Per undirected edge: its length and the angle (degrees) between its two faces' normals
/// (0 = flat, 90 = a right-angle edge).
struct EdgeTurn {
  Eigen::Vector3d a, b;
  double turn = 0;
};
std::vector<EdgeTurn> edge_turns(const Mesh& m) {
  std::map<std::pair<int, int>, std::vector<Eigen::Index>> faces_of;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) faces_of[std::minmax(m.faces(f, k), m.faces(f, (k + 1) % 3))].push_back(f);
  auto normal = [&](Eigen::Index f) {
    return (vtx(m, m.faces(f, 1)) - vtx(m, m.faces(f, 0))).cross(vtx(m, m.faces(f, 2)) - vtx(m, m.faces(f, 0))).normalized();
  };
  std::vector<EdgeTurn> out;
  for (const auto& [e, fs] : faces_of) {
    if (fs.size() != 2) continue;
    EdgeTurn t;
    t.a = vtx(m, e.first);
    t.b = vtx(m, e.second);
    t.turn = std::acos(std::clamp(normal(fs[0]).dot(normal(fs[1])), -1.0, 1.0)) / kDeg;
    out.push_back(t);
  }
  return out;
}

}  // namespace

TEST(CutByPlane, SplitsConformingAndKeepsOneSide) {
  // A unit square of two triangles cut at x = 0.3: both triangles share the cut vertex on the
  // diagonal, and the part below has area 0.3.
  TriangleMeshD m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(cut_by_plane(m, Eigen::Vector3d::UnitX(), 0.3, 1e-9), 2);
  EXPECT_EQ(m.vertices.size(), 7u);  // cuts on edges 0-1, 0-2 (shared) and 2-3
  keep_below_plane(m, Eigen::Vector3d::UnitX(), 0.3, 1e-9);
  double a = 0;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    EXPECT_GT(n.z(), 0);  // orientation kept
    a += 0.5 * n.norm();
  }
  EXPECT_NEAR(a, 0.3, 1e-12);
  // A plane through a vertex splits without slivers: x = 0.5 through the midpoint vertex.
  TriangleMeshD t;
  t.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}};
  t.faces = {{0, 1, 2}};
  EXPECT_EQ(cut_by_plane(t, Eigen::Vector3d::UnitX(), 0.5, 1e-9), 1);
  EXPECT_EQ(t.faces.size(), 2u);
}

TEST(WeldSeams, JoinsLoopsCutAtDifferentPoints) {
  // Two unit squares side by side, the left one's shared side in one edge, the right one's in
  // two (a vertex at y = 0.4): after the weld the mesh has no boundary edge on the seam.
  TriangleMeshD m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},                 // left
                {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 0.4, 0}};   // right
  m.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 8}, {8, 5, 6}, {8, 6, 7}};
  const WeldSeamsResult r = weld_seams(m, 1e-9);
  EXPECT_EQ(r.welded, 2);
  EXPECT_EQ(r.split_edges, 1);
  std::map<std::pair<int, int>, int> uses;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(f[k], f[(k + 1) % 3])];
  int boundary = 0;
  for (const auto& [e, n] : uses) boundary += n == 1;
  EXPECT_EQ(boundary, 6);  // the outer rectangle: 2 + 1 + 2 + 1 edges (the right side of two pieces)
  EXPECT_EQ(m.vertices.size(), 7u);
}

// Straight line: the block (2 x 1 x 1, slab 0.5..1.5 repeated) along x of length 5.4 is laid out
// as head + 4 slabs + tail stretched by 5.4 / 5: exactly the box [0, 5.4] x [-0.5, 0.5]^2, with
// the template's own triangles tiled (no cut needed: the slab's planes lie on lattice lines).
TEST(CarryFaces, StraightLineGivesTheAnalyticBox) {
  const Mesh m = block_template();  // lattice 8 x 4 x 4: cells of 0.25
  const Parameterization c = make_parameterization(pts({{0, 0, 0}, {5.4, 0, 0}}));
  const GenerateResult r = generate_object(m.vertices, m.faces, block_annotations(m), c, faces_options());
  EXPECT_EQ(r.counts.repetitions, 4);
  const MeshTopology t = mesh_topology(r.mesh);
  EXPECT_TRUE(t.watertight);
  EXPECT_EQ(t.components, 1u);
  EXPECT_NEAR(volume(r.mesh), 5.4, 1e-5);
  EXPECT_NEAR(area(r.mesh), 2 * 1.0 + 4 * 5.4, 1e-5);
  // 32 triangles per 0.25 of length (4 sides x 4 cells x 2), 32 per end cap.
  EXPECT_EQ(r.mesh.faces.rows(), 32 * (2 + 4 * 4 + 2) + 2 * 32);
  EXPECT_EQ(r.counts.cut_triangles, 0);
  for (Eigen::Index i = 0; i < r.mesh.vertices.rows(); ++i) {
    const Eigen::Vector3d p = vtx(r.mesh, static_cast<int>(i));
    const double out = std::max({std::abs(p.x() - 2.7) - 2.7, std::abs(p.y()) - 0.5, std::abs(p.z()) - 0.5});
    EXPECT_NEAR(out, 0.0, 1e-5) << "vertex " << i << " off the box surface";
  }
}

// Bent polyline, 90-degree bends in and out of the xy plane: the mitered sweep of the 1 x 1
// section. Volume = section area x curve length (the inner and outer wedges of a miter through
// the section's center cancel); every non-flat edge is a right angle; the right-angle edges
// total 4 corner lines x 17 (each inner line loses what the outer gains) + 2 per joint (the
// inner and outer walls' seams) + the two end squares' 8. The same curve given as many
// collinear points per run (a Bezier with vector handles, evaluated) gives the same solid: the
// inner overlap of a bend (0.5 at the walls) reaches past the 0.5-long pieces next to it.
TEST(CarryFaces, BentPolylineIsTheClosedMiteredSweep) {
  const Mesh m = block_template();
  const PointsD corners = pts({{0, 0, 0}, {5, 0, 0}, {5, 4, 0}, {9, 4, 0}, {9, 4, 4}});
  PointsD dense(1 + 4 * 8, 3);
  dense.row(0) = corners.row(0);
  for (int run = 0; run < 4; ++run)
    for (int k = 1; k <= 8; ++k)
      dense.row(1 + run * 8 + (k - 1)) = corners.row(run) + (corners.row(run + 1) - corners.row(run)) * (k / 8.0);
  for (const auto& [name, p] : std::vector<std::pair<std::string, PointsD>>{{"corners", corners}, {"dense", dense}}) {
    const GenerateResult r = generate_object(m.vertices, m.faces, block_annotations(m), make_parameterization(p), faces_options());
    const MeshTopology t = mesh_topology(r.mesh);
    EXPECT_TRUE(t.watertight) << name << ": boundary " << t.boundary_edges << ", non-manifold " << t.nonmanifold_edges;
    EXPECT_EQ(t.components, 1u) << name;
    EXPECT_EQ(count_self_intersections(r.mesh), 0u) << name;
    EXPECT_NEAR(volume(r.mesh), 17.0, 1e-4) << name;
    double sharp_length = 0;
    int other = 0;
    for (const EdgeTurn& e : edge_turns(r.mesh)) {
      if (e.turn < 1e-3) continue;
      if (std::abs(e.turn - 90) < 1e-3) sharp_length += (e.b - e.a).norm();
      else ++other;
    }
    EXPECT_EQ(other, 0) << name << ": edges neither flat nor right-angled";
    EXPECT_NEAR(sharp_length, 4 * 17 + 2 * 3 + 8, 1e-4) << name;
    // Face count: the template tiled (head and tail 96, each of the 16 slabs 128 triangles)
    // plus what the three joint planes split; within 3x the tiling (the target).
    const int tiled = 2 * 96 + r.counts.repetitions * 128;
    EXPECT_EQ(r.counts.repetitions, 16) << name;
    EXPECT_GE(r.mesh.faces.rows(), tiled) << name;
    EXPECT_LE(r.mesh.faces.rows(), 3 * tiled) << name;
  }
}

TEST(CarryFaces, RefusesWhatItCannotCarry) {
  const Mesh m = block_template();
  const Parameterization bent = make_parameterization(pts({{0, 0, 0}, {5, 0, 0}, {5, 4, 0}}));
  // Interchange parts: refused before any work, naming the set.
  const Annotations pegged = test::pegged_block_annotations(m);
  EXPECT_NE(error_message([&] { generate_object(m.vertices, m.faces, pegged, bent, faces_options()); })
                .find("faces solid does not carry interchange parts (the template has 1 interchange set(s), the first 'top')"),
            std::string::npos);
  // A twisted curve.
  const Parameterization twisted = make_parameterization(pts({{0, 0, 0}, {5, 0, 0}, {5, 4, 0}}), {0.0, 0.0, 0.5});
  EXPECT_NE(error_message([&] { generate_object(m.vertices, m.faces, block_annotations(m), twisted, faces_options()); })
                .find("needs a curve without twist"),
            std::string::npos);
  // A bump on the slab's top (0.75 <= x <= 1.25) that a joint cuts through: the two sides'
  // loops differ, and the open result is refused rather than returned.
  const Mesh bumpy = lattice_box({2, 1, 1}, {8, 4, 4}, [](Eigen::Vector3d p) {
    if (p.z() > 1 - 1e-9 && p.x() > 0.75 + 1e-9 && p.x() < 1.25 - 1e-9 && p.y() > 0.25 + 1e-9 && p.y() < 0.75 - 1e-9)
      p.z() += 0.2;
    return p;
  });
  const std::string open = error_message([&] {
    generate_object(bumpy.vertices, bumpy.faces, block_annotations(bumpy),
                    make_parameterization(pts({{0, 0, 0}, {5, 0, 0}, {5, 4, 0}})), faces_options());
  });
  EXPECT_NE(open.find("faces solid is not closed"), std::string::npos) << open;
  EXPECT_NE(open.find("near curve point 1"), std::string::npos) << open;
}

}  // namespace infermod
