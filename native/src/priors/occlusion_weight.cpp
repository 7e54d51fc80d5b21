#include "infermod/priors/occlusion_weight.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/geometry/bounds.h"
#include "infermod/sampling/hammersley_sphere.h"

namespace infermod {

Eigen::VectorXd occlusion_weights(const RayCaster& caster, const SurfaceMesh& mesh, const PointsD& positions,
                                  const OcclusionOptions& options, Progress& progress) {
  INFERMOD_CHECK(options.rays >= 1, "occlusion rays must be >= 1, got " << options.rays);
  INFERMOD_CHECK(std::isfinite(options.tau_scale) && options.tau_scale >= 1.0,
                 "occlusion tau_scale must be >= 1 (the sphere must enclose the template), got " << options.tau_scale);
  INFERMOD_CHECK(std::isfinite(options.t_near) && options.t_near >= 0.0 && options.t_near < 0.5,
                 "occlusion t_near must be within [0, 0.5), got " << options.t_near);
  const AxisAlignedBox box = bounding_box(mesh.vertices);
  const Eigen::Vector3d center = 0.5 * (box.min + box.max).cast<double>();
  const double tau = options.tau_scale * 0.5 * mesh.diagonal;
  const Points dirs = hammersley_sphere(options.rays);
  const double t_near = options.t_near * mesh.diagonal;

  const Eigen::Index n = positions.rows();
  Eigen::VectorXd w(n);
  const Eigen::Index block = 64;
  for (Eigen::Index start = 0; start < n; start += block) {
    progress.step(static_cast<double>(start) / std::max<Eigen::Index>(n, 1), "ambient occlusion");
    const Eigen::Index end = std::min(n, start + block);
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(start, end, 1), [&](const tbb::blocked_range<Eigen::Index>& r) {
      for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
        const Eigen::Vector3d origin = positions.row(i).transpose();
        const Eigen::Vector3f o = origin.cast<float>();
        int visible = 0;
        for (Eigen::Index k = 0; k < dirs.rows(); ++k) {
          const Eigen::Vector3d target = center + tau * dirs.row(k).transpose().cast<double>();
          const Eigen::Vector3d d = target - origin;
          const double length = d.norm();
          // Unit direction, so that t_near and t_far are lengths.
          if (length <= t_near || !caster.occluded(o, (d / length).cast<float>(), static_cast<float>(t_near),
                                                   static_cast<float>(length)))
            ++visible;
        }
        w[i] = std::sqrt(static_cast<double>(visible) / static_cast<double>(dirs.rows()));  // Eq. 3.6
      }
    });
  }
  progress.step(1.0, "ambient occlusion");
  return w;
}

}  // namespace infermod
