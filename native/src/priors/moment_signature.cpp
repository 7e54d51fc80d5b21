#include "infermod/priors/moment_signature.h"

#include "infermod/base/error.h"

namespace infermod {

int moment_count(int omega) { return (omega + 1) * (omega + 2) * (omega + 3) / 6 - 1; }

std::vector<std::array<int, 3>> moment_exponents(int omega) {
  std::vector<std::array<int, 3>> out;
  for (int order = 1; order <= omega; ++order)
    for (int p = order; p >= 0; --p)
      for (int q = order - p; q >= 0; --q) out.push_back({p, q, order - p - q});
  return out;
}

Eigen::VectorXd moment_signature(const PointsD& normalized, int omega) {
  INFERMOD_CHECK(omega >= 1 && omega <= 16, "moment order omega must be within [1, 16], got " << omega);
  INFERMOD_CHECK(normalized.rows() > 0, "moment signature of an empty point set");
  const auto exps = moment_exponents(omega);
  Eigen::VectorXd sig = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(exps.size()));
  // Powers 0..omega of each coordinate, then one product per moment (Eq. 3.2).
  Eigen::Matrix<double, 3, Eigen::Dynamic> pw(3, omega + 1);
  for (Eigen::Index i = 0; i < normalized.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      pw(c, 0) = 1.0;
      for (int k = 1; k <= omega; ++k) pw(c, k) = pw(c, k - 1) * normalized(i, c);
    }
    for (std::size_t m = 0; m < exps.size(); ++m)
      sig[static_cast<Eigen::Index>(m)] += pw(0, exps[m][0]) * pw(1, exps[m][1]) * pw(2, exps[m][2]);
  }
  return sig / static_cast<double>(normalized.rows());
}

double signature_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  INFERMOD_CHECK(a.size() == b.size(), "signatures of different lengths (" << a.size() << " and " << b.size() << ")");
  return (a - b).squaredNorm();
}

}  // namespace infermod
