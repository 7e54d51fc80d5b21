#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "infermod/base/error.h"
#include "infermod/spatial/ray_caster.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The unit cube [0, 1]^3 as 12 triangles, counter-clockwise seen from outside.
struct Cube {
  Points v;
  Faces f;
  Cube() {
    v.resize(8, 3);
    for (int i = 0; i < 8; ++i) v.row(i) = Eigen::RowVector3f(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    // Each quad's corners go counter-clockwise around its outward axis.
    const int quads[6][4] = {{0, 2, 3, 1},   // z = 0, normal -z
                             {4, 5, 7, 6},   // z = 1, +z
                             {0, 1, 5, 4},   // y = 0, -y
                             {2, 6, 7, 3},   // y = 1, +y
                             {0, 4, 6, 2},   // x = 0, -x
                             {1, 3, 7, 5}};  // x = 1, +x
    f.resize(12, 3);
    for (int q = 0; q < 6; ++q) {
      f.row(2 * q) << quads[q][0], quads[q][1], quads[q][2];
      f.row(2 * q + 1) << quads[q][0], quads[q][2], quads[q][3];
    }
  }
  Eigen::Vector3f face_normal(int face) const {
    const Eigen::Vector3f a = v.row(f(face, 0)), b = v.row(f(face, 1)), c = v.row(f(face, 2));
    return (b - a).cross(c - a).normalized();
  }
};

}  // namespace

TEST(RayCaster, CubeFixtureIsCounterClockwiseFromOutside) {
  const Cube cube;
  for (int face = 0; face < 12; ++face) {
    Eigen::Vector3f center = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) center += cube.v.row(cube.f(face, k)).transpose() / 3.0f;
    EXPECT_GT(cube.face_normal(face).dot(center - Eigen::Vector3f::Constant(0.5f)), 0.0f) << "face " << face;
  }
}

TEST(RayCaster, HitsFromOutsideAlongEachAxis) {
  const Cube cube;
  const RayCaster rc(cube.v, cube.f);
  struct Case {
    Eigen::Vector3f origin, direction, normal;
    float distance;
  };
  const Case cases[] = {
      {{0.3f, 0.4f, -2.0f}, {0, 0, 1}, {0, 0, -1}, 2.0f},  {{0.3f, 0.4f, 5.0f}, {0, 0, -1}, {0, 0, 1}, 4.0f},
      {{0.3f, -1.5f, 0.6f}, {0, 1, 0}, {0, -1, 0}, 1.5f},  {{0.3f, 3.0f, 0.6f}, {0, -1, 0}, {0, 1, 0}, 2.0f},
      {{-0.25f, 0.7f, 0.2f}, {1, 0, 0}, {-1, 0, 0}, 0.25f}, {{10.0f, 0.7f, 0.2f}, {-1, 0, 0}, {1, 0, 0}, 9.0f},
  };
  for (const Case& c : cases) {
    const RayHit h = rc.cast(c.origin, c.direction);
    ASSERT_TRUE(h.hit) << c.origin.transpose();
    EXPECT_NEAR(h.distance, c.distance, 1e-6f);
    ASSERT_GE(h.face, 0);
    ASSERT_LT(h.face, 12);
    EXPECT_LT((h.normal - c.normal).norm(), 1e-6f) << "face " << h.face << " normal " << h.normal.transpose();
    EXPECT_LT((cube.face_normal(h.face) - c.normal).norm(), 1e-6f);  // the face id names the face hit
  }
}

TEST(RayCaster, NonUnitDirectionReportsEuclideanDistance) {
  const Cube cube;
  const RayCaster rc(cube.v, cube.f);
  const RayHit h = rc.cast({0.5f, 0.5f, -3.0f}, {0, 0, 4});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 3.0f, 1e-6f);
  // t_far is in units of the given direction: t = 0.5 reaches z = -1 only.
  EXPECT_FALSE(rc.cast({0.5f, 0.5f, -3.0f}, {0, 0, 4}, 0.0f, 0.5f).hit);
}

TEST(RayCaster, MissesReportNoFace) {
  const Cube cube;
  const RayCaster rc(cube.v, cube.f);
  const RayHit away = rc.cast({0.5f, 0.5f, -1.0f}, {0, 0, -1});
  EXPECT_FALSE(away.hit);
  EXPECT_EQ(away.face, -1);
  EXPECT_EQ(away.distance, kInf);
  EXPECT_FALSE(rc.cast({1.5f, 0.5f, -1.0f}, {0, 0, 1}).hit);  // passes beside the cube
  EXPECT_FALSE(rc.cast({0.5f, 0.5f, 2.0f}, {0.7f, 0.0f, 0.7f}).hit);
}

TEST(RayCaster, RayFromInsideHitsTheFarWallFromBehind) {
  const Cube cube;
  const RayCaster rc(cube.v, cube.f);
  const RayHit h = rc.cast({0.5f, 0.5f, 0.25f}, {0, 0, 1});
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance, 0.75f, 1e-6f);
  // The normal is the face's outward one, whichever side the ray comes from.
  EXPECT_LT((h.normal - Eigen::Vector3f(0, 0, 1)).norm(), 1e-6f);
}

TEST(RayCaster, TNearAndTFarLimitTheSegment) {
  const Cube cube;
  const RayCaster rc(cube.v, cube.f);
  const Eigen::Vector3f o(0.5f, 0.5f, -2.0f), d(0, 0, 1);
  EXPECT_FALSE(rc.cast(o, d, 0.0f, 1.999f).hit);
  EXPECT_TRUE(rc.cast(o, d, 0.0f, 2.001f).hit);
  const RayHit far_wall = rc.cast(o, d, 2.5f);  // starts inside, past the near wall
  ASSERT_TRUE(far_wall.hit);
  EXPECT_NEAR(far_wall.distance, 3.0f, 1e-6f);
  EXPECT_FALSE(rc.cast(o, d, 3.5f).hit);
  EXPECT_THROW(rc.cast(o, d, 2.0f, 1.0f), Error);
  EXPECT_THROW(rc.cast(o, Eigen::Vector3f::Zero()), Error);
}

TEST(RayCaster, CastAllAgreesWithCastAndOccluded) {
  const Cube cube;
  const RayCaster rc(cube.v, cube.f);
  const int n = 10000;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.0f, 3.0f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  Points origins(n, 3), directions(n, 3);
  std::uniform_real_distribution<float> inside(0.0f, 1.0f);
  for (int i = 0; i < n; ++i) {
    origins.row(i) << u(rng), u(rng), u(rng);
    if (i % 2) directions.row(i) << g(rng), g(rng), g(rng);  // mostly misses
    else directions.row(i) = Eigen::RowVector3f(inside(rng), inside(rng), inside(rng)) - origins.row(i);  // aimed
  }
  const float t_far = 2.0f;  // cuts some aimed rays short too
  const RayHits all = rc.cast_all(origins, directions, 0.0f, t_far);
  ASSERT_EQ(all.distance.size(), n);
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f o = origins.row(i), d = directions.row(i);
    const RayHit h = rc.cast(o, d, 0.0f, t_far);
    ASSERT_EQ(h.face, all.face[i]) << "ray " << i;
    ASSERT_EQ(h.distance, all.distance[i]) << "ray " << i;
    ASSERT_EQ(h.normal, Eigen::Vector3f(all.normal.row(i))) << "ray " << i;
    ASSERT_EQ(h.hit, rc.occluded(o, d, 0.0f, t_far)) << "ray " << i;
    if (h.hit) {
      ++hits;
      // The hit point lies on the cube's surface and on the face's plane.
      const Eigen::Vector3f p = o + h.distance * d.normalized();
      EXPECT_NEAR((p - Eigen::Vector3f(cube.v.row(cube.f(h.face, 0)))).dot(cube.face_normal(h.face)), 0.0f, 1e-4f);
      EXPECT_LT(p.minCoeff(), 1.0f + 1e-4f);
      EXPECT_GT(p.maxCoeff(), -1e-4f);
    }
  }
  EXPECT_GT(hits, n / 4);  // the sampling really exercises hits and misses
  EXPECT_LT(hits, n);
}

TEST(RayCaster, InvalidMeshThrows) {
  const Cube cube;
  Faces bad = cube.f;
  bad(3, 1) = 8;
  EXPECT_THROW(RayCaster(cube.v, bad), Error);
  bad(3, 1) = -1;
  EXPECT_THROW(RayCaster(cube.v, bad), Error);
  EXPECT_THROW(RayCaster(Points(), Faces()), Error);
  EXPECT_THROW(RayCaster(cube.v, Faces()), Error);
  Points nan_vertex = cube.v;
  nan_vertex(2, 0) = std::nanf("");
  EXPECT_THROW(RayCaster(nan_vertex, cube.f), Error);
  Points origins(2, 3), directions(3, 3);
  EXPECT_THROW(RayCaster(cube.v, cube.f).cast_all(origins, directions), Error);
}

TEST(RayCaster, MovedCasterStillWorks) {
  const Cube cube;
  RayCaster a(cube.v, cube.f);
  RayCaster b = std::move(a);
  EXPECT_TRUE(b.cast({0.5f, 0.5f, -1.0f}, {0, 0, 1}).hit);
}
