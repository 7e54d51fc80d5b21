#include "infermod/priors/patch_subsampling.h"

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/base/random.h"

namespace infermod {

SurfaceSamples subsample_patch(const SurfaceMesh& mesh, const std::vector<std::int32_t>& patch_faces,
                               const Eigen::Vector3d& mu, std::int32_t mu_face, double delta,
                               const PatchSubsamplingOptions& options, std::uint64_t seed) {
  INFERMOD_CHECK(options.count >= 1, "sub-sample count must be >= 1, got " << options.count);
  INFERMOD_CHECK(!patch_faces.empty(), "cannot sub-sample a patch without faces");
  INFERMOD_CHECK(options.max_attempts >= 1, "sub-sampling max_attempts must be >= 1, got " << options.max_attempts);
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double delta_sq = delta * delta;

  // Each face's proposal region: the triangle, or the disk of the sphere in its plane when that
  // is smaller. Drawing a region by its area and a point uniformly in it, then keeping points in
  // both triangle and sphere, gives a density that is the same constant everywhere on the part
  // of the patch inside the sphere.
  struct Proposal {
    bool disk;
    Eigen::Vector3d center, u, v;  // disk: center and in-plane axes
    double rho;                    // disk radius
  };
  std::vector<Proposal> proposal(patch_faces.size());
  std::vector<double> partial(patch_faces.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < patch_faces.size(); ++k) {
    const std::int32_t f = patch_faces[k];
    const Eigen::Vector3d n = mesh.face_normals.row(f).transpose();
    const double h = (mu - mesh.corner(f, 0)).dot(n);
    const double rho = std::sqrt(std::max(0.0, delta_sq - h * h));
    const double disk_area = M_PI * rho * rho, face_area = mesh.face_areas[static_cast<std::size_t>(f)];
    Proposal& p = proposal[k];
    p.disk = disk_area < face_area;
    p.center = mu - h * n;
    p.u = (mesh.corner(f, 1) - mesh.corner(f, 0)).normalized();
    p.v = n.cross(p.u);
    p.rho = rho;
    partial[k] = (sum += std::min(disk_area, face_area));
  }

  Rng rng(seed);
  SurfaceSamples out;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::int32_t> faces;
  points.reserve(static_cast<std::size_t>(options.count));
  std::int64_t attempts = 0, accepted_attempts = 0;
  const std::int64_t max_attempts = static_cast<std::int64_t>(options.max_attempts) * options.count;
  while (static_cast<std::int32_t>(points.size()) < options.count && attempts < max_attempts && sum > 0.0) {
    ++attempts;
    auto it = std::upper_bound(partial.begin(), partial.end(), rng.uniform() * sum);
    if (it == partial.end()) --it;
    const auto k = static_cast<std::size_t>(it - partial.begin());
    const std::int32_t f = patch_faces[k];
    const Proposal& p = proposal[k];
    Eigen::Vector3d x;
    const double r1 = rng.uniform(), r2 = rng.uniform();
    if (p.disk) {
      const double rad = p.rho * std::sqrt(r1), ang = kTwoPi * r2;
      x = p.center + rad * (std::cos(ang) * p.u + std::sin(ang) * p.v);
      // Inside the triangle: on the inner side of each edge.
      const Eigen::Vector3d n = mesh.face_normals.row(f).transpose();
      bool inside = true;
      for (int e = 0; e < 3 && inside; ++e) {
        const Eigen::Vector3d a = mesh.corner(f, e), b = mesh.corner(f, (e + 1) % 3);
        if ((b - a).cross(x - a).dot(n) < 0.0) inside = false;
      }
      if (!inside) continue;
    } else {
      const double s = std::sqrt(r1);
      x = (1.0 - s) * mesh.corner(f, 0) + s * (1.0 - r2) * mesh.corner(f, 1) + s * r2 * mesh.corner(f, 2);
      if ((x - mu).squaredNorm() > delta_sq) continue;
    }
    ++accepted_attempts;
    points.push_back(x);
    faces.push_back(f);
  }
  if (points.empty()) {  // a sliver patch: fall back to the sample itself
    points.push_back(mu);
    faces.push_back(mu_face);
  }
  out.positions.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) out.positions.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  out.faces = std::move(faces);

  if (options.iterations > 0 && out.size() > 1) {
    RelaxationOptions relax;
    relax.iterations = options.iterations;
    relax.step = options.step;
    // The area inside the sphere, estimated from the acceptance rate, sets r (Eq. A.1).
    relax.region_area = sum * static_cast<double>(std::max<std::int64_t>(accepted_attempts, 1)) /
                        static_cast<double>(std::max<std::int64_t>(attempts, 1));
    RelaxationRegion region;
    region.faces = &patch_faces;
    region.sphere_center = mu;
    region.sphere_radius = delta;
    relax_samples(mesh, out, relax, region);
  }
  return out;
}

}  // namespace infermod
