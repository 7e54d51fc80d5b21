#include "infermod/surface/mls_project.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <vector>

#include "infermod/core/error.h"
#include "infermod/spatial/kd_tree.h"
#include "spatial/detail/spatial_order.h"
#include "surface/detail/brent_minimize.h"
#include "surface/detail/check_samples.h"
#include "surface/detail/spacing.h"

namespace infermod {

namespace {

constexpr std::size_t kChunk = 32768;
constexpr std::size_t kGroup = 32;
constexpr int kMaxBrentEvaluations = 40;
const char* const kStage = "MLS projection";

// The samples nearest to a point, stored relative to a centre c so that the sums below work on
// small numbers: u_i = c - p_i and the sample normal a_i.
struct Neighbourhood {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> u, a;
};

// Samples near a group of consecutive (Morton-ordered, hence nearby) queries, found by one
// radius search for the whole group; each query then picks its own neighbours from them.
struct Candidates {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float reach = 0.0f;  // every sample within reach of centre is listed
  std::vector<Eigen::Vector3f> p, a;
};

class Projector {
 public:
  Projector(const KdTree& tree, const Points& samples, const Points& normals, const MlsOptions& o, float h)
      : tree_(tree), samples_(samples), normals_(normals), o_(o), h_(h), inv_h2_(1.0f / (h * h)),
        support_(o.support * h) {}

  void collect(const Eigen::Vector3f& centre, float reach, Candidates& c) const {
    const Indices found = tree_.radius(centre, reach);
    c.centre = centre;
    c.reach = reach;
    c.p.resize(found.size());
    c.a.resize(found.size());
    for (std::size_t j = 0; j < found.size(); ++j) {
      c.p[j] = samples_.row(found[j]).transpose();
      c.a[j] = normals_.row(found[j]).transpose();
    }
  }

  // Projects q; returns the number of line minimisations used (negative when not converged).
  int project(const Eigen::Vector3f& q, const Candidates& group, Eigen::Vector3f& out_point, Eigen::Vector3f& out_normal) {
    group_ = &group;
    gather(q);
    Eigen::Vector3f x = q;
    Eigen::Vector3f n;
    int it = 0;
    bool converged = false;
    while (it < o_.max_iterations) {
      if ((x - hood_.centre).squaredNorm() > 0.25f * h_ * h_) gather(x);  // moved > h/2: refresh
      if (!direction(x, n)) break;
      line_terms(x, n);
      ++it;
      const double tol = 0.5 * o_.tolerance * h_;
      const double reach = o_.bracket * h_;
      const auto best = detail::brent_minimize([this](double t) { return energy(static_cast<float>(t)); },
                                               -reach, reach, 0.0, tol, kMaxBrentEvaluations);
      const float t = static_cast<float>(best.t);
      x += t * n;
      if (std::fabs(t) < o_.tolerance * h_) {
        converged = true;
        break;
      }
    }
    if ((x - hood_.centre).squaredNorm() > 0.25f * h_ * h_) gather(x);
    if (!direction(x, n)) n = Eigen::Vector3f::Zero();
    out_point = x;
    out_normal = n;
    return converged ? it : -std::max(it, 1);
  }

 private:
  // The samples within support * h of c (at most max_neighbours, the nearest), taken from the
  // group's candidates when they cover that ball, else from a search of their own. A point with
  // fewer than 3 samples in its support (far from all of them) uses its 16 nearest instead.
  void gather(const Eigen::Vector3f& c) {
    const Candidates* from = group_;
    if ((c - group_->centre).norm() + support_ > group_->reach) {
      collect(c, support_, own_);
      from = &own_;
    }
    const float r2 = support_ * support_;
    hood_.centre = c;
    hood_.u.clear();
    hood_.a.clear();
    for (std::size_t j = 0; j < from->p.size(); ++j) {
      const Eigen::Vector3f u = c - from->p[j];
      if (u.squaredNorm() <= r2) {
        hood_.u.push_back(u);
        hood_.a.push_back(from->a[j]);
      }
    }
    if (hood_.u.size() < 3) {
      tree_.knn(c, 16, idx_, sq_);
      hood_.u.clear();
      hood_.a.clear();
      for (const std::int32_t i : idx_) {
        hood_.u.push_back(c - samples_.row(i).transpose());
        hood_.a.push_back(normals_.row(i).transpose());
      }
    }
    const auto cap = static_cast<std::size_t>(o_.max_neighbours);
    if (hood_.u.size() > cap) keep_nearest(cap);
    to_arrays();
  }

  void keep_nearest(std::size_t cap) {
    order_.resize(hood_.u.size());
    for (std::size_t j = 0; j < order_.size(); ++j) order_[j] = static_cast<std::int32_t>(j);
    // Ties broken by position in the (distance-sorted, deterministic) candidate list.
    std::nth_element(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(cap), order_.end(), [&](std::int32_t a, std::int32_t b) {
      const float da = hood_.u[a].squaredNorm(), db = hood_.u[b].squaredNorm();
      return da != db ? da < db : a < b;
    });
    order_.resize(cap);
    std::sort(order_.begin(), order_.end());
    for (std::size_t j = 0; j < cap; ++j) {
      hood_.u[j] = hood_.u[order_[j]];
      hood_.a[j] = hood_.a[order_[j]];
    }
    hood_.u.resize(cap);
    hood_.a.resize(cap);
  }

  // Copies the gathered neighbourhood into structure-of-arrays form for the Eigen array
  // expressions below, which vectorise (including exp) on every SIMD width Eigen supports.
  void to_arrays() {
    const auto k = static_cast<Eigen::Index>(hood_.u.size());
    for (auto* arr : {&ux_, &uy_, &uz_, &ax_, &ay_, &az_}) arr->resize(k);
    for (Eigen::Index j = 0; j < k; ++j) {
      ux_[j] = hood_.u[j].x(); uy_[j] = hood_.u[j].y(); uz_[j] = hood_.u[j].z();
      ax_[j] = hood_.a[j].x(); ay_[j] = hood_.a[j].y(); az_[j] = hood_.a[j].z();
    }
  }

  // Eq. B.7 with the normalised Gaussian weights of Eq. B.8: n(x) = sum_i a_i theta_N(x, p_i),
  // scaled to unit length (only its direction defines the line). False when the normals cancel.
  bool direction(const Eigen::Vector3f& x, Eigen::Vector3f& n) {
    const Eigen::Vector3f s = x - hood_.centre;  // x - p_i = u_i + s
    d2_ = (ux_ + s.x()).square() + (uy_ + s.y()).square() + (uz_ + s.z()).square();
    // The common factor exp(-nearest / h^2) cancels in the normalisation of Eq. B.8; removing
    // it keeps the weights representable far from the samples.
    const float nearest = d2_.minCoeff();
    w_ = ((nearest - d2_) * inv_h2_).exp();
    const Eigen::Vector3f sum((w_ * ax_).sum(), (w_ * ay_).sum(), (w_ * az_).sum());
    const float len = sum.norm();
    if (!(len > 1e-12f)) return false;
    n = sum / len;
    return true;
  }

  // Per-neighbour terms of the line y(t) = x + t n, with d_i = x - p_i:
  //   |y - p_i|^2 = dd_i + 2 t dn_i + t^2,   <y - p_i, a_i> = da_i + t na_i.
  void line_terms(const Eigen::Vector3f& x, const Eigen::Vector3f& n) {
    const Eigen::Vector3f s = x - hood_.centre;
    dx_ = ux_ + s.x();
    dy_ = uy_ + s.y();
    dz_ = uz_ + s.z();
    dd_ = dx_.square() + dy_.square() + dz_.square();
    dn_ = dx_ * n.x() + dy_ * n.y() + dz_ * n.z();
    da_ = dx_ * ax_ + dy_ * ay_ + dz_ * az_;
    na_ = n.x() * ax_ + n.y() * ay_ + n.z() * az_;
    // Weights are taken relative to exp(-offset / h^2), a factor that cancels in Eq. B.8. The
    // nearest squared distance at t = 0 serves for every t unless the point is so far from the
    // samples that moving along the line could overflow the relative weights.
    offset_ = dd_.minCoeff();
    exact_offset_ = offset_ * inv_h2_ > 40.0f;
  }

  // Eq. B.10 at y = x + t n: e = sum_i d_M(p_i, a_i, y) theta_N(y, p_i), with the
  // Mahalanobis-like distance of Eq. B.9, d_M = <y - p_i, a_i>^2 + c |tangential part|^2,
  // where |tangential part|^2 = |y - p_i|^2 - <y - p_i, a_i>^2.
  double energy(float t) {
    ++evaluations_;
    d2_ = dd_ + t * (2.0f * dn_ + t);
    const float offset = exact_offset_ ? d2_.minCoeff() : offset_;
    q2_ = (da_ + t * na_).square();
    w_ = ((offset - d2_) * inv_h2_).exp();
    const float weighted = (w_ * (q2_ + o_.c * (d2_ - q2_).max(0.0f))).sum();
    return static_cast<double>(weighted) / static_cast<double>(w_.sum());
  }

 public:
  std::size_t evaluations_ = 0;

 private:
  const KdTree& tree_;
  const Points& samples_;
  const Points& normals_;
  const MlsOptions& o_;
  float h_, inv_h2_, support_;
  const Candidates* group_ = nullptr;
  Candidates own_;
  std::vector<std::int32_t> order_;
  Neighbourhood hood_;
  Indices idx_;
  std::vector<float> sq_;
  Eigen::ArrayXf ux_, uy_, uz_, ax_, ay_, az_, dx_, dy_, dz_, dd_, dn_, da_, na_, d2_, q2_, w_;
  float offset_ = 0.0f;
  bool exact_offset_ = false;
};

void check_options(const MlsOptions& o) {
  INFERMOD_CHECK(std::isfinite(o.h) && o.h >= 0.0f, "mls_project: h must be >= 0 (0 = from the sample spacing), got " << o.h);
  INFERMOD_CHECK(std::isfinite(o.h_factor) && o.h_factor > 0.0f, "mls_project: h_factor must be > 0, got " << o.h_factor);
  INFERMOD_CHECK(std::isfinite(o.c) && o.c >= 0.0f, "mls_project: c must be >= 0, got " << o.c);
  INFERMOD_CHECK(std::isfinite(o.support) && o.support >= 1.0f, "mls_project: support must be >= 1 (in units of h), got " << o.support);
  INFERMOD_CHECK(o.max_neighbours >= 3, "mls_project: max_neighbours must be >= 3, got " << o.max_neighbours);
  INFERMOD_CHECK(o.max_iterations >= 1, "mls_project: max_iterations must be >= 1, got " << o.max_iterations);
  INFERMOD_CHECK(std::isfinite(o.tolerance) && o.tolerance > 0.0f, "mls_project: tolerance must be > 0, got " << o.tolerance);
  INFERMOD_CHECK(std::isfinite(o.bracket) && o.bracket > 0.0f, "mls_project: bracket must be > 0, got " << o.bracket);
}

}  // namespace

MlsResult mls_project(const Points& samples, const Points& normals, const Points& queries, const MlsOptions& options,
                      Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  check_options(options);
  const Points unit = detail::checked_unit_normals(samples, normals, "mls_project");
  if (!queries.allFinite())
    for (Eigen::Index i = 0; i < queries.rows(); ++i)
      INFERMOD_CHECK(queries.row(i).allFinite(), "mls_project: query " << i << " has a NaN or infinite coordinate");
  progress.step(0.0, kStage);

  const KdTree tree(samples);
  MlsResult result;
  result.h = options.h;
  if (result.h == 0.0f) {
    result.spacing = detail::sample_spacing(tree, samples);
    result.h = options.h_factor * result.spacing;
  }
  const Indices order = detail::spatial_order(queries);
  const std::size_t n = order.size();
  result.points.resize(queries.rows(), 3);
  result.normals.resize(queries.rows(), 3);
  std::vector<int> iterations(n);
  std::atomic<std::size_t> evaluations{0};
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    progress.step(0.05 + 0.95 * static_cast<double>(begin) / static_cast<double>(n), kStage);
    const std::size_t end = std::min(begin + kChunk, n);
    // Groups of kGroup consecutive queries share one radius search (see Candidates).
    const std::size_t groups = (end - begin + kGroup - 1) / kGroup;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, groups, 8), [&](const tbb::blocked_range<std::size_t>& r) {
      Projector projector(tree, samples, unit, options, result.h);
      Candidates candidates;
      Eigen::Vector3f p, nn;
      for (std::size_t g = r.begin(); g != r.end(); ++g) {
        const std::size_t first = begin + g * kGroup, last = std::min(first + kGroup, end);
        Eigen::Vector3f centre = Eigen::Vector3f::Zero();
        for (std::size_t s = first; s < last; ++s) centre += queries.row(order[s]).transpose();
        centre /= static_cast<float>(last - first);
        float radius = 0.0f;
        for (std::size_t s = first; s < last; ++s) radius = std::max(radius, (queries.row(order[s]).transpose() - centre).norm());
        // Slack of h/2 lets a point move that far before it needs a search of its own.
        projector.collect(centre, radius + (options.support + 0.5f) * result.h, candidates);
        for (std::size_t s = first; s < last; ++s) {
          const std::int32_t i = order[s];
          iterations[static_cast<std::size_t>(i)] = projector.project(queries.row(i).transpose(), candidates, p, nn);
          result.points.row(i) = p.transpose();
          result.normals.row(i) = nn.transpose();
        }
      }
      evaluations += projector.evaluations_;
    });
  }
  long long total = 0;
  for (const int it : iterations) {
    total += std::abs(it);
    if (it < 0) ++result.not_converged;
  }
  result.mean_iterations = n ? static_cast<double>(total) / static_cast<double>(n) : 0.0;
  result.mean_evaluations = n ? static_cast<double>(evaluations.load()) / static_cast<double>(n) : 0.0;
  progress.report(1.0, kStage);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

MlsResult mls_project(const Points& samples, const Points& normals, const MlsOptions& options, Progress& progress) {
  return mls_project(samples, normals, samples, options, progress);
}

}  // namespace infermod
