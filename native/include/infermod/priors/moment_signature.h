#pragma once
// BuildSignature of Algorithm 1: geometric moments of the normalized sub-samples (Eqs. 3.2-3.4).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// Number of moments m_pqr with 1 <= p + q + r <= omega: (omega+1)(omega+2)(omega+3)/6 - 1
/// (55 for the default omega = 5).
int moment_count(int omega);

/// The exponents (p, q, r) in signature order (Eq. 3.3): by total order 1..omega, and within an
/// order by decreasing p, then decreasing q: (1,0,0), (0,1,0), (0,0,1), (2,0,0), ..., (0,0,omega).
std::vector<std::array<int, 3>> moment_exponents(int omega);

/// sig(p) of Eq. 3.3: m_pqr = (1/N) sum_i x_i^p y_i^q z_i^r (Eq. 3.2) over the N rows of
/// normalized (points already mapped by their canonical frame), in moment_exponents order.
/// Throws Error when normalized is empty or omega is outside [1, 16].
Eigen::VectorXd moment_signature(const PointsD& normalized, int omega);

/// d(sig_a, sig_b) = ||sig_a - sig_b||^2 (Eq. 3.4). Throws Error when the lengths differ.
double signature_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

}  // namespace infermod
