#pragma once
// First-hit ray casting against a triangle mesh. Wraps Embree behind a PImpl.
#include <limits>
#include <memory>

#include "infermod/geometry/mesh.h"

namespace infermod {

struct RayHit {
  bool hit = false;
  float distance = std::numeric_limits<float>::infinity();  ///< along the (normalized) direction
  std::int32_t face = -1;                                   ///< index into the mesh's faces
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();         ///< unit geometric normal of the hit face
};

/// Batch results: one row per ray.
struct RayHits {
  Eigen::VectorXf distance;                ///< +inf where the ray missed
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 1> face;  ///< -1 where the ray missed
  Points normal;                           ///< zero rows' entries where the ray missed
};

class RayCaster {
 public:
  /// Builds the acceleration structure over a copy of the mesh. Throws Error for an empty or
  /// invalid mesh, or when Embree fails to initialize.
  RayCaster(const Points& vertices, const Faces& faces);
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;

  /// Nearest hit along origin + t * direction for t in [t_near, t_far]; direction need not be unit.
  RayHit cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
              float t_near = 0.0f, float t_far = std::numeric_limits<float>::infinity()) const;

  /// Casts one ray per row in parallel (rows of origins and directions must match).
  RayHits cast_all(const Points& origins, const Points& directions, float t_near = 0.0f,
                   float t_far = std::numeric_limits<float>::infinity()) const;

  /// True when the segment from origin to origin + direction * t_far hits anything (faster than cast).
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near,
                float t_far) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace infermod
