#include <cmath>

#include "infermod/core/error.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/occlusion_weight.h"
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

TEST(OcclusionWeight, OpenPlaneSeesItsHalfSpace) {
  // A single large square: a point on it sees the half of the sphere it faces, and rays to the
  // other half pass through the square: w = sqrt(1/2).
  Points v(4, 3);
  v << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  Faces f(2, 3);
  f << 0, 1, 2, 0, 2, 3;
  const SurfaceMesh mesh = build_surface_mesh(v, f);
  const RayCaster caster(v, f);
  PointsD pos(1, 3), nrm(1, 3);
  pos << 0, 0, 0;
  nrm << 0, 0, 1;
  OcclusionOptions o;
  o.rays = 400;
  const Eigen::VectorXd w = occlusion_weights(caster, mesh, pos, nrm, o);
  // The sphere (radius half the diagonal, sqrt(2)) reaches below the square's rim, so a few rays
  // below the plane pass beside it: at least half visible, not much more.
  EXPECT_GE(w[0], std::sqrt(0.5) - 1e-9);
  EXPECT_LT(w[0], std::sqrt(0.8));
  o.rays = 0;
  EXPECT_THROW(occlusion_weights(caster, mesh, pos, nrm, o), Error);
  o.rays = 8;
  o.tau_scale = 0.5;
  EXPECT_THROW(occlusion_weights(caster, mesh, pos, nrm, o), Error);
}
