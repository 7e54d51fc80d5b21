#include "infermod/recognize/patch_similarity.h"

#include <cmath>
#include <limits>

#include "infermod/base/error.h"
#include "infermod/recognize/patch_descriptor.h"
#include "infermod/priors/moment_signature.h"

namespace infermod {

SignatureComparator::SignatureComparator(int omega, double kappa, bool try_flips, double normal_weight)
    : kappa_(kappa), flips_(try_flips ? 4 : 1) {
  INFERMOD_CHECK(kappa > 0.0, "signature kappa must be > 0, got " << kappa);
  INFERMOD_CHECK(normal_weight >= 0.0, "normal weight must be >= 0, got " << normal_weight);
  auto exps = moment_exponents(omega);
  const int moments = static_cast<int>(exps.size());
  // The normal moments flip like position moments of the same exponents.
  for (const std::array<int, 3> e : {std::array<int, 3>{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2},
                                     {1, 1, 0}, {1, 0, 1}, {0, 1, 1}})
    exps.push_back(e);
  const int n = static_cast<int>(exps.size());
  weights_ = Eigen::VectorXd::Ones(n);
  weights_.tail(n - moments).setConstant(normal_weight);
  order3_ = Eigen::VectorXd::Zero(n);
  for (int f = 0; f < 4; ++f) {
    const double sx = (f & 1) ? -1.0 : 1.0, sy = (f & 2) ? -1.0 : 1.0, sz = sx * sy;
    flip_matrices_[static_cast<std::size_t>(f)] = Eigen::Vector3d(sx, sy, sz).asDiagonal();
    Eigen::VectorXd s(n);
    for (int k = 0; k < n; ++k) {
      const auto& e = exps[static_cast<std::size_t>(k)];
      s[k] = std::pow(sx, e[0]) * std::pow(sy, e[1]) * std::pow(sz, e[2]);
      if (f == 0 && k < moments && e[0] + e[1] + e[2] == 3) order3_[k] = 1.0;
    }
    signs_[static_cast<std::size_t>(f)] = s;
  }
}

SignatureMatch SignatureComparator::compare(const Eigen::VectorXd& prior, const Eigen::VectorXd& cloud) const {
  INFERMOD_CHECK(prior.size() == cloud.size() && prior.size() == signs_[0].size(),
                 "signature lengths differ: " << prior.size() << " and " << cloud.size());
  SignatureMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int f = 0; f < flips_; ++f) {
    const Eigen::VectorXd diff = prior - signs_[static_cast<std::size_t>(f)].cwiseProduct(cloud);
    const double d = diff.cwiseAbs2().dot(weights_);
    if (d < best.distance) {
      best.distance = d;
      best.flip = f;
      best.skew_distance = diff.cwiseProduct(order3_).squaredNorm();
    }
  }
  best.similarity = std::exp(-best.distance / kappa_);
  return best;
}

}  // namespace infermod
