// verify_object: at a known pose, how many cloud points the posed template explains, how many
// lie in its box or deep inside it, and how much of its surface the explained points cover.
#include <gtest/gtest.h>

#include <random>

#include "infermod/base/error.h"
#include "infermod/recognize/object_verification.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;
using test::kBoxHi;
using test::kBoxLo;

constexpr double kFit = 0.006, kInside = 0.01;
constexpr double kSpacing = 0.002;  // grid on the seen faces
// The seen faces' grids stay this far from the faces' edges, so that each point's nearest
// dense template sample lies on its own face (one on the next face has a normal 90 degrees
// off and would leave the point unexplained).
constexpr double kInset = 0.008;
const std::vector<int> kSeenFaces{1, 3, 5};  // +x, +y, +z: half the faces, half the area

struct VerificationScene {
  test::TestCloud cloud;
  Similarity pose = test::tilted_pose();
  int surface = 0, shallow = 0, deep = 0, wrong_normals = 0;
};

VerificationScene verification_scene() {
  VerificationScene s;
  // The seen faces, sampled 10 micrometers under the surface so that rounding in the pose
  // cannot move a point out of the box.
  for (const int f : kSeenFaces) {
    const test::OrientedPoints g = test::box_face_grid(kBoxLo, kBoxHi, f, kSpacing, kInset, 1e-5);
    s.cloud.add(g, s.pose);
    s.surface += static_cast<int>(g.size());
  }
  // Clutter in the box but off the surface: under every face's middle, deeper than the fit
  // distance and shallower than the violation depth.
  for (int f = 0; f < 6; ++f) {
    const test::OrientedPoints g = test::box_face_grid(kBoxLo, kBoxHi, f, 0.02, 0.02, 0.5 * (kFit + kInside));
    s.cloud.add(g, s.pose);
    s.shallow += static_cast<int>(g.size());
  }
  // Deep inside: 2 cm or more from every face.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (; s.deep < 40; ++s.deep) {
    const Eigen::Vector3d r(u(rng), u(rng), u(rng));
    const Eigen::Vector3d lo = kBoxLo.array() + 0.02, hi = kBoxHi.array() - 0.02;
    s.cloud.add_point(lo + (hi - lo).cwiseProduct(r), Eigen::Vector3d::UnitZ(), s.pose);
  }
  // On a hidden face but facing into the box: on the surface, yet nothing the template
  // would show there.
  const test::OrientedPoints back = test::box_face_grid(kBoxLo, kBoxHi, 0, 0.02, 0.02, 1e-5);
  s.cloud.add(back.positions, -back.normals, s.pose);
  s.wrong_normals = static_cast<int>(back.size());
  // Outside the box by more than the fit distance, over the middle of each face: in no count.
  for (int f = 0; f < 6; ++f) s.cloud.add(test::box_face_grid(kBoxLo, kBoxHi, f, 0.03, 0.02, -0.015), s.pose);
  return s;
}

VerificationOptions options() {
  VerificationOptions o;
  o.fit_distance = kFit;
  o.inside_depth = kInside;
  o.cover_radius = kSpacing;
  return o;
}

/// Dense template samples on a seen face, within the face's inset rectangle grown by grow.
int dense_on_seen_faces(const TemplateModel& model, double grow) {
  int count = 0;
  for (Eigen::Index i = 0; i < model.dense.rows(); ++i) {
    const Eigen::Vector3d p = model.dense.row(i).transpose();
    for (const int f : kSeenFaces) {
      const int axis = f / 2;
      if (std::abs(p[axis] - kBoxHi[axis]) > 1e-6) continue;
      bool in = true;
      for (const int a : {(axis + 1) % 3, (axis + 2) % 3})
        in = in && p[a] >= kBoxLo[a] + kInset - grow && p[a] <= kBoxHi[a] - kInset + grow;
      count += in;
      break;
    }
  }
  return count;
}

TEST(ObjectVerification, CountsMatchTheConstructionAtTheTruePose) {
  VerificationScene s = verification_scene();
  const TemplateModel& model = box_model();
  const Verification v = verify_object(s.cloud.view(), model, s.pose, options());
  EXPECT_EQ(v.explained, s.surface);
  EXPECT_EQ(v.explained_in_box, s.surface);
  EXPECT_EQ(v.in_box, s.surface + s.shallow + s.deep + s.wrong_normals);
  EXPECT_EQ(v.violations, s.deep);
  EXPECT_DOUBLE_EQ(v.purity(), static_cast<double>(s.surface) / (s.surface + s.shallow + s.deep + s.wrong_normals));
  EXPECT_DOUBLE_EQ(v.quality(), 2.0 * s.surface - v.in_box - 2.0 * s.deep);
  // The seen half of the surface, less the strips along its edges that the grid left out.
  const double dense = static_cast<double>(model.dense.rows());
  EXPECT_GE(v.coverage, dense_on_seen_faces(model, 0.0) / dense);
  EXPECT_LE(v.coverage, dense_on_seen_faces(model, 0.75 * kInset) / dense);
  EXPECT_GT(v.coverage, 0.3);
  EXPECT_LT(v.coverage, 0.5);
  // No viewpoint, no visibility counts.
  EXPECT_EQ(v.visibility_tested, 0);
}

TEST(ObjectVerification, RemovedPointsAreNotExplainedButStillViolate) {
  VerificationScene s = verification_scene();
  for (std::int32_t i = 0; i < s.cloud.size(); ++i) s.cloud.deactivate(i);
  const Verification v = verify_object(s.cloud.view(), box_model(), s.pose, options());
  EXPECT_EQ(v.explained, 0);
  EXPECT_EQ(v.in_box, 0);
  EXPECT_EQ(v.coverage, 0.0);
  // Something was seen there: a kept object's points inside a new pose still count against it.
  EXPECT_EQ(v.violations, s.deep);
}

TEST(ObjectVerification, PoseAwayFromTheCloudExplainsNothing) {
  VerificationScene s = verification_scene();
  Similarity away = s.pose;
  away.translation += Eigen::Vector3d(0.5, 0.0, 0.0);
  const Verification v = verify_object(s.cloud.view(), box_model(), away, options());
  EXPECT_EQ(v.explained, 0);
  EXPECT_EQ(v.in_box, 0);
  EXPECT_EQ(v.violations, 0);
  EXPECT_EQ(v.purity(), 0.0);
}

TEST(ObjectVerification, FitRmsIsTheRmsOfTheKnownOffsets) {
  // One face sampled 2 mm outside the surface, another 1 mm inside: the RMS is sqrt(2.5) mm
  // when both grids hold as many points. The same points under a pose of twice the size lie
  // twice as far in cloud units.
  for (const double scale : {1.0, 2.0}) {
    Similarity pose = test::tilted_pose();
    pose.scale = scale;
    test::TestCloud cloud;
    const test::OrientedPoints out = test::box_face_grid(kBoxLo, kBoxHi, 5, kSpacing, kInset, -0.002);
    const test::OrientedPoints in = test::box_face_grid(kBoxLo, kBoxHi, 3, kSpacing, kInset, 0.001);
    cloud.add(out, pose);
    cloud.add(in, pose);
    Indices all(static_cast<std::size_t>(cloud.size()));
    for (std::int32_t i = 0; i < cloud.size(); ++i) all[static_cast<std::size_t>(i)] = i;
    const double n_out = static_cast<double>(out.size()), n_in = static_cast<double>(in.size());
    const double expected = scale * std::sqrt((n_out * 4e-6 + n_in * 1e-6) / (n_out + n_in));
    EXPECT_NEAR(fit_rms(cloud.view(), box_model(), pose, all), expected, 1e-4 * scale) << "scale " << scale;
  }
  VerificationScene s = verification_scene();
  EXPECT_EQ(fit_rms(s.cloud.view(), box_model(), s.pose, {}), 0.0);
}

TEST(ObjectVerification, RejectsZeroDistances) {
  VerificationScene s = verification_scene();
  VerificationOptions o = options();
  o.fit_distance = 0.0;
  EXPECT_THROW(verify_object(s.cloud.view(), box_model(), s.pose, o), Error);
  o = options();
  o.inside_depth = 0.0;
  EXPECT_THROW(verify_object(s.cloud.view(), box_model(), s.pose, o), Error);
}

}  // namespace
}  // namespace infermod
