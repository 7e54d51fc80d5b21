#pragma once
// Shared fixtures for the recognition-stage tests: one analyzed box template, points sampled on
// its faces on a regular grid (so counts and densities are known exactly), and a cloud that owns
// what a CloudView refers to.
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <vector>

#include "../scan/shapes.h"
#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/patch_similarity.h"
#include "infermod/recognize/similarity.h"
#include "infermod/recognize/template_model.h"

namespace infermod::test {

/// The test box: 20 x 12 x 8 cm, centered on the origin (the size of the scene tests' box).
inline const Eigen::Vector3d kBoxLo(-0.1, -0.06, -0.04);
inline const Eigen::Vector3d kBoxHi(0.1, 0.06, 0.04);

/// The box template, analyzed once for the whole binary (Algorithm 1 is the slow part). Its
/// dense samples lie about 2 mm apart, so a cloud point on the surface always has one within
/// a few millimeters, and distance tests that wide never fall between them.
inline const TemplateModel& box_model() {
  static const TemplateModel model = [] {
    TemplateModelOptions o;
    o.dense_samples = 20000;
    return prepare_template("box", box_mesh(kBoxLo.cast<float>(), kBoxHi.cast<float>()), o);
  }();
  return model;
}

/// A can about the box's size (5 cm radius, 10 cm tall). Its priors are analyzed at twice the
/// usual support radius (10% of the diagonal), which takes a quarter of the time; the tests
/// use it as a second template and for a quick calibration.
inline const TemplateModel& coarse_can_model() {
  static const TemplateModel model = [] {
    TemplateModelOptions o;
    o.analysis.delta_fraction = 0.1;
    return prepare_template("can", cylinder_mesh(0.05f, 0.1f, 48), o);
  }();
  return model;
}

/// A face of an axis-aligned box: 2 * axis for its low side, 2 * axis + 1 for its high side.
inline Eigen::Vector3d box_face_normal(int face) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[face / 2] = face % 2 ? 1.0 : -1.0;
  return n;
}

struct OrientedPoints {
  PointsD positions;
  PointsD normals;
  Eigen::Index size() const { return positions.rows(); }
};

/// Points on face `face` of the box [lo, hi] at the centers of a regular grid of cells about
/// spacing wide, over the face shrunk by inset on every side, moved depth into the box along
/// the face's outward normal (which every point gets).
inline OrientedPoints box_face_grid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int face, double spacing,
                                    double inset = 0.0, double depth = 0.0) {
  const int axis = face / 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
  const double u0 = lo[u] + inset, w0 = lo[w] + inset, du = hi[u] - lo[u] - 2 * inset, dw = hi[w] - lo[w] - 2 * inset;
  const int nu = std::max(1, static_cast<int>(std::lround(du / spacing)));
  const int nw = std::max(1, static_cast<int>(std::lround(dw / spacing)));
  const Eigen::Vector3d n = box_face_normal(face);
  OrientedPoints out;
  out.positions.resize(nu * nw, 3);
  out.normals.resize(nu * nw, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nw; ++j) {
      Eigen::Vector3d p;
      p[axis] = (face % 2 ? hi[axis] : lo[axis]) - depth * n[axis];
      p[u] = u0 + du * (i + 0.5) / nu;
      p[w] = w0 + dw * (j + 0.5) / nw;
      out.positions.row(i * nw + j) = p.transpose();
      out.normals.row(i * nw + j) = n.transpose();
    }
  return out;
}

/// Every face of a box, for box_faces_grid.
inline const std::vector<int> kAllFaces{0, 1, 2, 3, 4, 5};

/// The grid points of several faces of the test box, concatenated.
inline OrientedPoints box_faces_grid(const std::vector<int>& faces, double spacing, double inset = 0.0) {
  OrientedPoints out;
  out.positions.resize(0, 3);
  out.normals.resize(0, 3);
  for (const int f : faces) {
    const OrientedPoints g = box_face_grid(kBoxLo, kBoxHi, f, spacing, inset);
    const Eigen::Index at = out.size();
    out.positions.conservativeResize(at + g.size(), 3);
    out.normals.conservativeResize(at + g.size(), 3);
    out.positions.bottomRows(g.size()) = g.positions;
    out.normals.bottomRows(g.size()) = g.normals;
  }
  return out;
}

/// A cloud for the stages to read: points appended in template coordinates and mapped by a
/// pose, all active until a test says otherwise.
class TestCloud {
 public:
  /// Appends points mapped by pose; returns the index of the first one.
  std::int32_t add(const PointsD& positions, const PointsD& normals, const Similarity& pose = {}) {
    const auto at = static_cast<std::int32_t>(positions_.rows());
    positions_.conservativeResize(at + positions.rows(), 3);
    normals_.conservativeResize(at + positions.rows(), 3);
    positions_.bottomRows(positions.rows()) = apply_similarity(pose, positions).cast<float>();
    normals_.bottomRows(positions.rows()) = rotate_normals(pose, normals).cast<float>();
    active_.resize(static_cast<std::size_t>(positions_.rows()), 1);
    tree_.reset();
    return at;
  }
  std::int32_t add(const OrientedPoints& points, const Similarity& pose = {}) {
    return add(points.positions, points.normals, pose);
  }
  /// One point with its normal (template coordinates).
  std::int32_t add_point(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Similarity& pose = {}) {
    return add(PointsD(p.transpose()), PointsD(n.normalized().transpose()), pose);
  }
  void deactivate(std::int32_t i) { active_[static_cast<std::size_t>(i)] = 0; }
  void flip_normals() { normals_ = -normals_; }
  std::int32_t size() const { return static_cast<std::int32_t>(positions_.rows()); }
  const Points& positions() const { return positions_; }

  /// The view over the points added so far (valid until the next add).
  CloudView view() {
    if (!tree_) tree_ = std::make_unique<KdTree>(positions_);
    return CloudView{positions_, normals_, *tree_, active_};
  }

 private:
  Points positions_ = Points(0, 3), normals_ = Points(0, 3);
  std::vector<std::uint8_t> active_;
  std::unique_ptr<KdTree> tree_;
};

/// A pose with every component nonzero, so that no test passes only at the identity.
inline Similarity tilted_pose() {
  Similarity t;
  t.rotation = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  t.translation = Eigen::Vector3d(0.3, -0.2, 0.15);
  return t;
}

/// Descriptor comparison as Reconstruct configures it by default (omega 5, kappa 0.01, the
/// four sign flips, normal moments weighted 2).
inline SignatureComparator default_comparator() { return SignatureComparator(5, 0.01, true, 2.0); }

/// Corner c (bits 0, 1, 2: high x, y, z) of the test box.
inline Eigen::Vector3d box_corner(int c) {
  return {c & 1 ? kBoxHi.x() : kBoxLo.x(), c & 2 ? kBoxHi.y() : kBoxLo.y(), c & 4 ? kBoxHi.z() : kBoxLo.z()};
}

/// Largest distance from a corner of the test box placed by pose to the nearest corner placed
/// by truth: 0 when pose equals truth up to one of the box's symmetries.
inline double box_corner_error(const Similarity& pose, const Similarity& truth) {
  double worst = 0.0;
  for (int a = 0; a < 8; ++a) {
    double best = INFINITY;
    for (int b = 0; b < 8; ++b) best = std::min(best, (pose.apply(box_corner(a)) - truth.apply(box_corner(b))).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace infermod::test
