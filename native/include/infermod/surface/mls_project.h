#pragma once
// Projection onto the moving-least-squares surface of oriented samples (Amenta and Kil 2004,
// as the dissertation's Appendix B describes it, Eqs. B.7-B.10).
#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct MlsOptions {
  float h = 0.0f;              ///< Gaussian kernel width of Eq. B.8 (a length); 0 = h_factor x sample spacing
  float h_factor = 2.0f;       ///< used when h == 0: h = h_factor * sample_spacing(samples)
  float c = 0.1f;              ///< Eq. B.9 weight of the tangential distance; 0 = plane distance only, 1 = Euclidean
  float support = 2.0f;        ///< samples farther than support * h from a point are left out (weight < e^-support^2 = 1.8%); >= 1
  int max_neighbors = 256;    ///< cap on the samples entering Eqs. B.7-B.10 at a point (the nearest are kept); >= 3
  int max_iterations = 10;     ///< projection steps per point (each a line minimization); >= 1
  float tolerance = 1e-3f;     ///< converged when a step moves less than tolerance * h; > 0
  float bracket = 2.0f;        ///< Brent's method searches the line over [-bracket h, +bracket h]; > 0
};

struct MlsResult {
  Points points;               ///< projected positions, one row per query
  Points normals;              ///< unit n(x) of Eq. B.7 at each projected position (oriented like the samples)
  float h = 0.0f;              ///< kernel width used
  float spacing = 0.0f;        ///< sample spacing measured (0 when h was given)
  double mean_iterations = 0;  ///< average number of line minimizations per point
  std::size_t not_converged = 0;  ///< points that used max_iterations without meeting tolerance
  double mean_evaluations = 0;  ///< average evaluations of Eq. B.10 per point (the cost driver)
  double seconds = 0;          ///< wall time of the whole call
};

/// Projects every sample onto the MLS surface of all samples (smoothing them: noise across the
/// surface is averaged away within about h).
///
/// samples: #P by 3 positions; normals: #P by 3 oriented normals (any non-zero length; they are
/// normalized). For a point x: n(x) is the normalized sum of the sample normals a_i weighted by
/// theta_N (Eqs. B.7, B.8); e(x, n(x)) of Eq. B.10 (with the Mahalanobis-like distance of Eq.
/// B.9) is minimized along the line x + t n(x) by Brent's method on [-bracket h, bracket h];
/// x moves to the minimum and the step repeats until it is shorter than tolerance * h.
/// Threaded (TBB); the result does not depend on the number of threads.
/// Throws Error for fewer than 10 samples, mismatched arrays, NaN or infinite values, a zero
/// normal, samples that all lie on one line, or options out of range; Cancelled via progress.
MlsResult mls_project(const Points& samples, const Points& normals, const MlsOptions& options = {},
                      Progress& progress = no_progress());

/// Same, projecting arbitrary query points (#Q by 3) onto the MLS surface of the samples.
MlsResult mls_project(const Points& samples, const Points& normals, const Points& queries,
                      const MlsOptions& options, Progress& progress = no_progress());

}  // namespace infermod
