#pragma once
// ConstructCloudPatch, NormalizePatch and BuildSignature of Algorithm 2 on the scene cloud: the
// points near a location whose normals agree with it, their canonical frame and moment
// signature (the cloud points themselves stand in for sub-samples).
#include <Eigen/Core>
#include <vector>

#include "infermod/geometry/point_cloud.h"
#include "infermod/priors/canonical_frame.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

class VisibilityMap;

/// The scene cloud as recognition reads it: positions, unit normals, a kd-tree over all points
/// and which points are still active (not taken by an object).
struct CloudView {
  const Points& positions;
  const Points& normals;
  const KdTree& tree;
  const std::vector<std::uint8_t>& active;  ///< 1 = active
  /// Optional: a tree over the points that were active when it was built (a superset of the
  /// active ones), active_ids[k] = cloud index of its k-th point. Queries that only want active
  /// points read it and so skip the removed ground and objects (most of a scan near an object).
  const KdTree* active_tree = nullptr;
  const Indices* active_ids = nullptr;
  /// Optional: what the scanner saw from its one viewpoint (visibility_map.h). Pose support and
  /// verification then judge a pose by the part of the template the scanner could have seen.
  const VisibilityMap* visibility = nullptr;

  /// Cloud indices of the points within radius of center, nearest first: every active one,
  /// and possibly some inactive ones (callers test active).
  Indices candidates_within(const Eigen::Vector3f& center, float radius) const;
  /// Cloud indices (and squared distances) of the up to k nearest candidates within
  /// max_distance of q, nearest first (callers test active).
  void knn_candidates(const Eigen::Vector3f& q, int k, float max_distance, Indices& indices, std::vector<float>& d2) const;
  /// The nearest active point within max_distance of q (its squared distance in d2), or -1
  /// when none of the k nearest candidates is active.
  std::int32_t nearest_active(const Eigen::Vector3f& q, float max_distance, float& d2, int k = 8) const;
};

struct CloudPatch {
  Indices points;                ///< active points within the radius whose normals pass the angle test
  CanonicalFrame frame;          ///< T_{c->n}
  Eigen::VectorXd signature;     ///< sig(c) followed by the normal moments (patch_descriptor.h); empty when the patch has too few points
  bool has_signature() const { return signature.size() > 0; }
};

/// The active points within radius of center whose normals differ from normal by at most
/// alpha_degrees (Eq. 3.1 applied to the cloud), with their canonical frame and omega-order
/// moment signature when there are at least min_points of them.
CloudPatch construct_cloud_patch(const CloudView& cloud, const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                                 double radius, double alpha_degrees, int omega, int min_points);

/// The active points within radius of center whose normals pass the angle test (no signature).
Indices cloud_patch_points(const CloudView& cloud, const Eigen::Vector3d& center, const Eigen::Vector3d& normal,
                           double radius, double alpha_degrees);

}  // namespace infermod
