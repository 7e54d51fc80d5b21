// Template preparation (recognize/template_model.h): winding, hole caps, and the dense samples
// and bounds of a prepared box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../test_helpers.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/recognize/template_model.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

Mesh inward(Mesh m) {
  m.faces.col(1).swap(m.faces.col(2));
  return m;
}

/// The box without the faces of the given rows (box_mesh lists two triangles per side).
Mesh without_faces(const Mesh& m, Eigen::Index first, Eigen::Index count) {
  Mesh out = m;
  out.faces.resize(m.faces.rows() - count, 3);
  out.faces << m.faces.topRows(first), m.faces.bottomRows(m.faces.rows() - first - count);
  return out;
}

TEST(TemplateModel, OrientMeshOutwardFlipsAnInwardBoxOnly) {
  const Mesh outward = test::box_mesh();
  Mesh m = outward;
  EXPECT_FALSE(orient_mesh_outward(m));
  EXPECT_EQ(m.faces, outward.faces);
  m = inward(outward);
  m.vertex_normals = (-m.vertices).rowwise() + Eigen::RowVector3f(0.5f, 0.5f, 0.5f);  // pointing in, like its faces
  const Points normals_in = m.vertex_normals;
  EXPECT_TRUE(orient_mesh_outward(m));
  EXPECT_EQ(m.faces, outward.faces);
  EXPECT_EQ(m.vertex_normals, -normals_in);
}

TEST(TemplateModel, FillBoundaryLoopsClosesAnOpenBox) {
  const Mesh closed = test::box_mesh();
  Mesh no_top = without_faces(closed, 2, 2);  // z = 1
  EXPECT_EQ(mesh_topology(no_top).boundary_edges, 4u);
  EXPECT_EQ(fill_boundary_loops(no_top), 1);
  const MeshTopology t = mesh_topology(no_top);
  EXPECT_TRUE(t.watertight);
  EXPECT_EQ(t.boundary_edges, 0u);
  // A fan of four triangles around the hole's centroid.
  ASSERT_EQ(no_top.vertices.rows(), 9);
  EXPECT_EQ(no_top.faces.rows(), 14);
  EXPECT_LT((no_top.vertices.row(8) - Eigen::RowVector3f(0.5f, 0.5f, 1.0f)).norm(), 1e-6f);
  // Wound like the faces around it: outward, so nothing to flip.
  EXPECT_FALSE(orient_mesh_outward(no_top));

  Mesh no_top_or_bottom = without_faces(closed, 0, 4);
  EXPECT_EQ(fill_boundary_loops(no_top_or_bottom), 2);
  EXPECT_TRUE(mesh_topology(no_top_or_bottom).watertight);

  Mesh already = closed;
  EXPECT_EQ(fill_boundary_loops(already), 0);
  EXPECT_EQ(already.faces, closed.faces);
  EXPECT_EQ(already.vertices, closed.vertices);
}

/// Checks that every sample lies on a face of the box [lo, hi] with that face's outward normal.
void expect_on_box_surface(const PointsD& samples, const PointsD& normals, const Eigen::Vector3d& lo,
                           const Eigen::Vector3d& hi) {
  ASSERT_EQ(samples.rows(), normals.rows());
  int off = 0, wrong_normal = 0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const Eigen::Vector3d p = samples.row(i).transpose();
    double nearest = INFINITY;
    int face = -1;
    for (int f = 0; f < 6; ++f) {
      const double d = std::abs(p[f / 2] - (f % 2 ? hi[f / 2] : lo[f / 2]));
      if (d < nearest) nearest = d, face = f;
    }
    const bool inside = (p.array() >= lo.array() - 1e-6).all() && (p.array() <= hi.array() + 1e-6).all();
    off += !(inside && nearest < 1e-6);
    wrong_normal += (normals.row(i).transpose() - test::box_face_normal(face)).norm() > 1e-6;
  }
  EXPECT_EQ(off, 0) << "samples off the surface";
  EXPECT_EQ(wrong_normal, 0) << "samples without their face's outward normal";
}

TEST(TemplateModel, PreparedBoxHasDenseSamplesOnItsSurfaceAndItsMeshesBounds) {
  const TemplateModel& m = test::box_model();
  // The bounds of the mesh's vertices (single precision: within 1e-7 of the box's).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (Eigen::Index v = 0; v < m.mesh.vertices.rows(); ++v)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<double>(m.mesh.vertices(v, a)));
      hi[a] = std::max(hi[a], static_cast<double>(m.mesh.vertices(v, a)));
    }
  EXPECT_LT((lo - test::kBoxLo).norm(), 1e-7);
  EXPECT_LT((hi - test::kBoxHi).norm(), 1e-7);
  EXPECT_EQ(m.dense.rows(), 20000);
  EXPECT_EQ(m.dense_tree->size(), 20000u);
  expect_on_box_surface(m.dense, m.dense_normals, lo, hi);
  EXPECT_EQ(m.box_min, lo);
  EXPECT_EQ(m.box_max, hi);
  EXPECT_DOUBLE_EQ(m.diameter, (hi - lo).norm());
  EXPECT_FALSE(m.winding_flipped);
  EXPECT_EQ(m.holes_filled, 0);
  // About sqrt(area / count) apart.
  const double area =
      2 * ((hi - lo).x() * (hi - lo).y() + (hi - lo).y() * (hi - lo).z() + (hi - lo).x() * (hi - lo).z());
  EXPECT_NEAR(m.dense_spacing, std::sqrt(area / 20000), 1e-9);
}

/// Options that analyze a box in a few milliseconds: these tests look at what comes after.
TemplateModelOptions quick_options() {
  TemplateModelOptions o;
  o.analysis.sample_count = 30;
  o.analysis.sample_iterations = 0;
  o.analysis.subsample_count = 20;
  o.analysis.subsample_iterations = 0;
  o.analysis.occlusion_rays = 16;
  o.dense_samples = 2000;
  return o;
}

TEST(TemplateModel, PrepareTemplateTurnsAnInwardMeshOutward) {
  const Eigen::Vector3f lo(0.1f, -0.2f, 0.3f), hi(0.4f, 0.0f, 0.5f);
  const TemplateModel m = prepare_template("inward box", inward(test::box_mesh(lo, hi)), quick_options());
  EXPECT_TRUE(m.winding_flipped);
  EXPECT_EQ(m.mesh.faces, test::box_mesh(lo, hi).faces);
  EXPECT_EQ(m.dense.rows(), 2000);
  expect_on_box_surface(m.dense, m.dense_normals, lo.cast<double>(), hi.cast<double>());
  EXPECT_LT((m.box_min - lo.cast<double>()).norm(), 1e-7);
  EXPECT_LT((m.box_max - hi.cast<double>()).norm(), 1e-7);
  EXPECT_NEAR(m.diameter, (hi.cast<double>() - lo.cast<double>()).norm(), 1e-7);
}

TEST(TemplateModel, PrepareTemplateCapsAHoleForTheSolidsOnly) {
  const Mesh open = without_faces(test::box_mesh(), 2, 2);  // no z = 1 face
  const TemplateModel m = prepare_template("open box", open, quick_options());
  EXPECT_EQ(m.holes_filled, 1);
  EXPECT_EQ(m.mesh.faces.rows(), 10) << "the analyzed mesh stays open";
  EXPECT_TRUE(mesh_topology(m.closed_mesh).watertight);
  ASSERT_GT(m.cap_samples.rows(), 0);
  ASSERT_EQ(m.cap_normals.rows(), m.cap_samples.rows());
  for (Eigen::Index i = 0; i < m.cap_samples.rows(); ++i) {
    EXPECT_NEAR(m.cap_samples(i, 2), 1.0, 1e-6);
    EXPECT_LT((m.cap_normals.row(i).transpose() - Eigen::Vector3d::UnitZ()).norm(), 1e-6);
  }
  // No dense sample on the missing face.
  int on_top = 0;
  for (Eigen::Index i = 0; i < m.dense.rows(); ++i) on_top += m.dense_normals(i, 2) > 0.5;
  EXPECT_EQ(on_top, 0);
}

TEST(TemplateModel, PrepareTemplateRejectsEmptyAndNonFiniteMeshes) {
  const TemplateModelOptions o = quick_options();
  EXPECT_TRUE(
      test::mentions(test::error_message([&] { prepare_template("nothing", Mesh{}, o); }), "nothing has no faces"));
  Mesh nan = test::box_mesh();
  nan.vertices(3, 1) = std::nanf("");
  const std::string message = test::error_message([&] { prepare_template("broken", nan, o); });
  EXPECT_TRUE(test::mentions(message, "broken"));
  EXPECT_TRUE(test::mentions(message, "vertex 3"));
  EXPECT_FALSE(test::error_message([&] { prepare_template("", test::box_mesh(), o); }).empty());
}

}  // namespace
}  // namespace infermod
