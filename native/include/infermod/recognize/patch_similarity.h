#pragma once
// Comparing a cloud patch's moment signature with a prior's: the similarity s(p, c) of Eqs. 3.7
// and 3.9 and the skew test of Algorithm 3, with the sign ambiguity of canonical frames
// handled explicitly.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace infermod {

struct SignatureMatch {
  double distance = 0.0;       ///< d(sig_p, sig_c) of Eq. 3.4 for the best sign choice
  double similarity = 0.0;     ///< s(p, c) = exp(-distance / kappa), in (0, 1]
  double skew_distance = 0.0;  ///< squared difference of the third-order (central) moments, same sign choice
  int flip = 0;                ///< the sign choice used (index into SignatureComparator::flip_matrix)
};

/// Compares signatures of the same omega. Why the flips: the canonical frame's axis signs come
/// from the skew of a patch's points (canonical_frame), and the skew of a sparse or noisy cloud
/// patch can come out with the other sign than the prior's even when the surfaces agree; the
/// moments of a frame with flipped axes are the same moments with signs (-1)^(p+q+r terms), so
/// the four proper flips (det +1) can be tried without recomputing anything. With flips off,
/// only the frame as canonical_frame defines it is used (the dissertation's comparison).
class SignatureComparator {
 public:
  /// kappa: the distance at which the similarity falls to 1/e (> 0). Descriptors are the
  /// omega-order signature followed by kNormalMomentCount normal moments (patch_descriptor.h),
  /// whose squared differences count normal_weight times (0 = the dissertation's Eq. 3.4).
  SignatureComparator(int omega, double kappa, bool try_flips, double normal_weight = 0.0);

  /// Compares two descriptors (patch_descriptor.h) of the same length.
  SignatureMatch compare(const Eigen::VectorXd& prior, const Eigen::VectorXd& cloud) const;
  int descriptor_length() const { return static_cast<int>(weights_.size()); }
  /// diag(sx, sy, sx*sy) of flip f: the cloud frame's rotation becomes flip_matrix(f) * R.
  const Eigen::Matrix3d& flip_matrix(int flip) const { return flip_matrices_[static_cast<std::size_t>(flip)]; }
  double kappa() const { return kappa_; }
  int flip_count() const { return flips_; }

 private:
  std::array<Eigen::VectorXd, 4> signs_;
  std::array<Eigen::Matrix3d, 4> flip_matrices_;
  Eigen::VectorXd order3_;  // 1 for the third-order moments
  Eigen::VectorXd weights_; // per descriptor entry
  double kappa_;
  int flips_;
};

/// Eq. 3.7: score_root = w_feat(p) * w_occl(p) * s(p, c).
inline double root_score(double feature_weight, double occlusion_weight, double similarity) {
  return feature_weight * occlusion_weight * similarity;
}

}  // namespace infermod
