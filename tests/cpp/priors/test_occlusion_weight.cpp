#include <cmath>

#include "infermod/base/error.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/occlusion_weight.h"
#include "infermod/sampling/hammersley_sphere.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

TEST(OcclusionWeight, TubeInnerWallLowerThanOuterWall) {
  const auto tube = test::tube_mesh(1.0, 0.7, 8.0);
  TemplateAnalysisOptions o;
  o.delta = 0.4;
  o.sample_count = 400;
  o.subsample_count = 20;
  o.subsample_iterations = 2;
  o.occlusion_rays = 128;
  const TemplatePriors p = analyze_template(tube.vertices, tube.faces, o);
  double inner_max = 0, outer_min = 1;
  int inner = 0, outer = 0;
  for (int i = 0; i < p.size(); ++i) {
    const double r = std::hypot(p.samples(i, 0), p.samples(i, 1)), z = p.samples(i, 2);
    if (z < 1.0 || z > 7.0) continue;  // away from the open ends
    // Chords of the 48-gon sit slightly inside the circle.
    if (std::abs(r - 0.7) < 0.01) ++inner, inner_max = std::max(inner_max, p.occlusion_weights[i]);
    if (std::abs(r - 1.0) < 0.01) ++outer, outer_min = std::min(outer_min, p.occlusion_weights[i]);
  }
  ASSERT_GT(inner, 20);
  ASSERT_GT(outer, 20);
  EXPECT_LT(inner_max, outer_min);
  // The outer wall sees about the half-space in front of it; deep inside, only the openings.
  EXPECT_GT(outer_min, 0.5);
  EXPECT_LT(inner_max, 0.5);
}

TEST(OcclusionWeight, ClosedCubeSeesHalfOpenSheetSeesAll) {
  // The center of a closed cube's top face sees exactly the points of the bounding sphere
  // (center (0.5, 0.5, 0.5), radius tau = sqrt(3)/2) above the face's plane, whichever way the
  // faces are wound. A lone square is seen from both sides: w = 1.
  const auto cube = test::cube_mesh(1);
  PointsD pos(1, 3);
  pos << 0.5, 0.5, 1.0;
  OcclusionOptions o;
  o.rays = 400;
  const Points dirs = hammersley_sphere(o.rays);
  const double tau = std::sqrt(3.0) / 2;
  int above = 0;
  for (int k = 0; k < o.rays; ++k) above += 0.5 + tau * dirs(k, 2) > 1.0;
  const double want = std::sqrt(static_cast<double>(above) / o.rays);
  {
    const SurfaceMesh mesh = build_surface_mesh(cube.vertices, cube.faces);
    const RayCaster caster(cube.vertices, cube.faces);
    EXPECT_NEAR(occlusion_weights(caster, mesh, pos, o)[0], want, 1e-12);
    const Faces flipped = cube.faces.rowwise().reverse();
    const RayCaster caster_flipped(cube.vertices, flipped);
    EXPECT_NEAR(occlusion_weights(caster_flipped, build_surface_mesh(cube.vertices, flipped), pos, o)[0], want, 1e-12);
  }
  Points v(4, 3);
  v << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  Faces f(2, 3);
  f << 0, 1, 2, 0, 2, 3;
  const SurfaceMesh mesh = build_surface_mesh(v, f);
  const RayCaster caster(v, f);
  pos << 0.1, 0.2, 0.0;
  EXPECT_EQ(occlusion_weights(caster, mesh, pos, o)[0], 1.0);
  o.rays = 0;
  EXPECT_THROW(occlusion_weights(caster, mesh, pos, o), Error);
  o.rays = 8;
  o.tau_scale = 0.5;
  EXPECT_THROW(occlusion_weights(caster, mesh, pos, o), Error);
}
