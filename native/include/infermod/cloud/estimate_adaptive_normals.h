#pragma once
// Unoriented normals for sparse clouds, each from the neighborhood size that looks most like a
// plane. Beyond the dissertation, which estimated normals over a fixed neighborhood: in a
// sparse scan (a point or two per support sphere) the 16 nearest points of a point on a small
// object reach onto the floor and its neighbors, and the fitted plane is theirs.
#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct AdaptiveNormalOptions {
  /// Neighborhood sizes tried (the point itself included), each >= 3. The one with the least
  /// surface variation l0 / (l0 + l1 + l2) of its covariance eigenvalues gives the normal.
  /// (docs/reconstruct.md, "Why the defaults", has the comparison with fixed k.)
  std::vector<int> sizes = {5, 6, 8, 11, 16};
  /// A neighborhood whose middle eigenvalue is below this fraction of the largest one lies
  /// along a line (a scan row) and fixes no plane: it is not chosen. In [0, 1).
  double min_line_ratio = 0.05;
};

/// For each point, the smallest-eigenvalue eigenvector of the covariance of the neighborhood
/// size (options.sizes) with the least surface variation; the largest size when every one is
/// line-like. Unit length, sign arbitrary. Threaded (TBB). Throws Error for fewer than 3
/// points, NaN coordinates or bad options; Cancelled via progress.
Points estimate_adaptive_normals(const Points& positions, const AdaptiveNormalOptions& options = {},
                                 Progress& progress = no_progress());

}  // namespace infermod
