#include "infermod/surface/mls_project.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/spatial/spatial_order.h"
#include "surface/detail/brent_minimize.h"
#include "surface/detail/check_samples.h"
#include "surface/detail/spacing.h"

namespace infermod {

namespace {

constexpr std::size_t kChunk = 32768;
constexpr std::size_t kGroup = 32;
constexpr int kMaxBrentEvaluations = 40;
constexpr std::size_t kLanes = 8;  // neighbors per SIMD block in the sums of Eqs. B.7-B.10
using Lanes = Eigen::Array<float, static_cast<int>(kLanes), 1>;
const char* const kStage = "MLS projection";

// The samples nearest to a point, stored relative to a center c so that the sums below work on
// small numbers: u_i = c - p_i and the sample normal a_i.
struct Neighborhood {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> u, a;
};

// Samples near a group of consecutive (Morton-ordered, hence nearby) queries, found by one
// radius search for the whole group; each query then picks its own neighbors from them.
struct Candidates {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  float reach = 0.0f;  // every sample within reach of center is listed
  std::vector<Eigen::Vector3f> p, a;
  std::vector<float> ahead;  // running maximum of |p_j - center| (the list is nearest first)
};

class Projector {
 public:
  Projector(const KdTree& tree, const Points& samples, const Points& normals, const MlsOptions& o, float h)
      : tree_(tree), samples_(samples), normals_(normals), o_(o), h_(h), inv_h2_(1.0f / (h * h)),
        support_(o.support * h) {}

  void collect(const Eigen::Vector3f& center, float reach, Candidates& c) const {
    const Indices found = tree_.radius(center, reach);
    c.center = center;
    c.reach = reach;
    c.p.resize(found.size());
    c.a.resize(found.size());
    c.ahead.resize(found.size());
    float ahead = 0.0f;
    for (std::size_t j = 0; j < found.size(); ++j) {
      c.p[j] = samples_.row(found[j]).transpose();
      c.a[j] = normals_.row(found[j]).transpose();
      ahead = std::max(ahead, (c.p[j] - center).norm());
      c.ahead[j] = ahead;
    }
  }

  // Projects q; returns the number of line minimizations used (negative when not converged).
  int project(const Eigen::Vector3f& q, const Candidates& group, Eigen::Vector3f& out_point, Eigen::Vector3f& out_normal) {
    group_ = &group;
    gather(q);
    Eigen::Vector3f x = q;
    Eigen::Vector3f n;
    int it = 0;
    bool converged = false;
    while (it < o_.max_iterations) {
      if ((x - hood_.center).squaredNorm() > 0.25f * h_ * h_) gather(x);  // moved > h/2: refresh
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
    if ((x - hood_.center).squaredNorm() > 0.25f * h_ * h_) gather(x);
    if (!direction(x, n)) n = Eigen::Vector3f::Zero();
    out_point = x;
    out_normal = n;
    return converged ? it : -std::max(it, 1);
  }

 private:
  // The samples within support * h of c (at most max_neighbors, the nearest), taken from the
  // group's candidates when they cover that ball, else from a search of their own. A point with
  // fewer than 3 samples in its support (far from all of them) uses its 16 nearest instead.
  void gather(const Eigen::Vector3f& c) {
    const Candidates* from = group_;
    if ((c - group_->center).norm() + support_ > group_->reach) {
      collect(c, support_, own_);
      from = &own_;
    }
    const float r2 = support_ * support_;
    hood_.center = c;
    hood_.u.clear();
    hood_.a.clear();
    // Samples within support of c lie within |c - center| + support of the list's center, so
    // only that prefix of the distance-sorted list is scanned (the slack covers rounding; the
    // neighbors found are the same as from a scan of the whole list).
    const float limit = ((c - from->center).norm() + support_) * (1.0f + 1e-4f);
    const auto stop = static_cast<std::size_t>(std::upper_bound(from->ahead.begin(), from->ahead.end(), limit) - from->ahead.begin());
    for (std::size_t j = 0; j < stop; ++j) {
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
    const auto cap = static_cast<std::size_t>(o_.max_neighbors);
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

  // Copies the gathered neighborhood into structure-of-arrays form, padded to a multiple of
  // kLanes with samples so far away that their weight is exactly 0, so that the loops below run
  // over whole blocks of kLanes floats (fixed-size Eigen arrays, i.e. SIMD registers).
  void to_arrays() {
    const std::size_t k = hood_.u.size();
    const std::size_t padded = (k + kLanes - 1) / kLanes * kLanes;
    float far = 0.0f;
    for (const auto& u : hood_.u) far = std::max(far, u.cwiseAbs().maxCoeff());
    far = std::min(1e3f * (far + support_ + o_.bracket * h_), 1e18f);  // 3 far^2 stays finite
    for (auto* arr : {&ux_, &uy_, &uz_, &ax_, &ay_, &az_, &dd_, &dn_, &da_, &na_, &d2_}) arr->resize(padded);
    for (std::size_t j = 0; j < padded; ++j) {
      const bool real = j < k;
      ux_[j] = real ? hood_.u[j].x() : far; uy_[j] = real ? hood_.u[j].y() : far; uz_[j] = real ? hood_.u[j].z() : far;
      ax_[j] = real ? hood_.a[j].x() : 0.0f; ay_[j] = real ? hood_.a[j].y() : 0.0f; az_[j] = real ? hood_.a[j].z() : 0.0f;
    }
  }

  static Lanes load(const std::vector<float>& v, std::size_t j) { return Eigen::Map<const Lanes>(v.data() + j); }
  static void store(std::vector<float>& v, std::size_t j, const Lanes& x) { Eigen::Map<Lanes>(v.data() + j) = x; }
  std::size_t blocks() const { return ux_.size(); }

  // Eq. B.7 with the normalized Gaussian weights of Eq. B.8: n(x) = sum_i a_i theta_N(x, p_i),
  // scaled to unit length (only its direction defines the line). False when the normals cancel.
  bool direction(const Eigen::Vector3f& x, Eigen::Vector3f& n) {
    const Eigen::Vector3f s = x - hood_.center;  // x - p_i = u_i + s
    Lanes lo = Lanes::Constant(std::numeric_limits<float>::max());
    for (std::size_t j = 0; j < blocks(); j += kLanes) {
      const Lanes d2 = (load(ux_, j) + s.x()).square() + (load(uy_, j) + s.y()).square() + (load(uz_, j) + s.z()).square();
      store(d2_, j, d2);
      lo = lo.min(d2);
    }
    // The common factor exp(-nearest / h^2) cancels in the normalization of Eq. B.8; removing
    // it keeps the weights representable far from the samples.
    const float nearest = lo.minCoeff();
    Lanes sx = Lanes::Zero(), sy = Lanes::Zero(), sz = Lanes::Zero();
    for (std::size_t j = 0; j < blocks(); j += kLanes) {
      const Lanes w = ((nearest - load(d2_, j)) * inv_h2_).exp();
      sx += w * load(ax_, j);
      sy += w * load(ay_, j);
      sz += w * load(az_, j);
    }
    const Eigen::Vector3f sum(sx.sum(), sy.sum(), sz.sum());
    const float len = sum.norm();
    if (!(len > 1e-12f)) return false;
    n = sum / len;
    return true;
  }

  // Per-neighbor terms of the line y(t) = x + t n, with d_i = x - p_i:
  //   |y - p_i|^2 = dd_i + 2 t dn_i + t^2,   <y - p_i, a_i> = da_i + t na_i.
  void line_terms(const Eigen::Vector3f& x, const Eigen::Vector3f& n) {
    const Eigen::Vector3f s = x - hood_.center;
    Lanes lo = Lanes::Constant(std::numeric_limits<float>::max());
    for (std::size_t j = 0; j < blocks(); j += kLanes) {
      const Lanes dx = load(ux_, j) + s.x(), dy = load(uy_, j) + s.y(), dz = load(uz_, j) + s.z();
      const Lanes ax = load(ax_, j), ay = load(ay_, j), az = load(az_, j);
      const Lanes dd = dx.square() + dy.square() + dz.square();
      store(dd_, j, dd);
      store(dn_, j, dx * n.x() + dy * n.y() + dz * n.z());
      store(da_, j, dx * ax + dy * ay + dz * az);
      store(na_, j, n.x() * ax + n.y() * ay + n.z() * az);
      lo = lo.min(dd);
    }
    // Weights are taken relative to exp(-offset / h^2), a factor that cancels in Eq. B.8. The
    // nearest squared distance at t = 0 serves for every t unless the point is so far from the
    // samples that moving along the line could overflow the relative weights.
    offset_ = lo.minCoeff();
    exact_offset_ = offset_ * inv_h2_ > 40.0f;
  }

  // Eq. B.10 at y = x + t n: e = sum_i d_M(p_i, a_i, y) theta_N(y, p_i), with the
  // Mahalanobis-like distance of Eq. B.9, d_M = <y - p_i, a_i>^2 + c |tangential part|^2,
  // where |tangential part|^2 = |y - p_i|^2 - <y - p_i, a_i>^2. One pass over the neighbors.
  double energy(float t) {
    ++evaluations_;
    float offset = offset_;
    if (exact_offset_) {
      Lanes lo = Lanes::Constant(std::numeric_limits<float>::max());
      for (std::size_t j = 0; j < blocks(); j += kLanes) lo = lo.min(load(dd_, j) + t * (2.0f * load(dn_, j) + t));
      offset = lo.minCoeff();
    }
    const float c = o_.c;
    Lanes weighted = Lanes::Zero(), total = Lanes::Zero();
    for (std::size_t j = 0; j < blocks(); j += kLanes) {
      const Lanes d2 = load(dd_, j) + t * (2.0f * load(dn_, j) + t);
      const Lanes q2 = (load(da_, j) + t * load(na_, j)).square();
      const Lanes w = ((offset - d2) * inv_h2_).exp();
      weighted += w * (q2 + c * (d2 - q2).max(0.0f));
      total += w;
    }
    return static_cast<double>(weighted.sum()) / static_cast<double>(total.sum());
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
  Neighborhood hood_;
  Indices idx_;
  std::vector<float> sq_;
  std::vector<float> ux_, uy_, uz_, ax_, ay_, az_, dd_, dn_, da_, na_, d2_;
  float offset_ = 0.0f;
  bool exact_offset_ = false;
};

void check_options(const MlsOptions& o) {
  INFERMOD_CHECK(std::isfinite(o.h) && o.h >= 0.0f, "mls_project: h must be >= 0 (0 = from the sample spacing), got " << o.h);
  INFERMOD_CHECK(std::isfinite(o.h_factor) && o.h_factor > 0.0f, "mls_project: h_factor must be > 0, got " << o.h_factor);
  INFERMOD_CHECK(std::isfinite(o.c) && o.c >= 0.0f, "mls_project: c must be >= 0, got " << o.c);
  INFERMOD_CHECK(std::isfinite(o.support) && o.support >= 1.0f, "mls_project: support must be >= 1 (in units of h), got " << o.support);
  INFERMOD_CHECK(o.max_neighbors >= 3, "mls_project: max_neighbors must be >= 3, got " << o.max_neighbors);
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
  const Indices order = spatial_order(queries);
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
        Eigen::Vector3f center = Eigen::Vector3f::Zero();
        for (std::size_t s = first; s < last; ++s) center += queries.row(order[s]).transpose();
        center /= static_cast<float>(last - first);
        float radius = 0.0f;
        for (std::size_t s = first; s < last; ++s) radius = std::max(radius, (queries.row(order[s]).transpose() - center).norm());
        // Slack of h/2 lets a point move that far before it needs a search of its own.
        projector.collect(center, radius + (options.support + 0.5f) * result.h, candidates);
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
