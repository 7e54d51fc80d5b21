#include "infermod/recognize/point_pair_voting.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Indices of the first point in each occupied cell of a grid of the given spacing, in input
/// order (deterministic).
std::vector<std::int32_t> grid_sample(const std::vector<Eigen::Vector3d>& points, double spacing) {
  std::unordered_map<std::uint64_t, std::int32_t> cells;
  std::vector<std::int32_t> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d c = (points[i] / spacing).array().floor();
    const auto key = (static_cast<std::uint64_t>(static_cast<std::int64_t>(c.x()) & 0x1FFFFF) << 42) |
                     (static_cast<std::uint64_t>(static_cast<std::int64_t>(c.y()) & 0x1FFFFF) << 21) |
                     (static_cast<std::uint64_t>(static_cast<std::int64_t>(c.z()) & 0x1FFFFF));
    if (cells.emplace(key, static_cast<std::int32_t>(i)).second) out.push_back(static_cast<std::int32_t>(i));
  }
  return out;
}

/// The rotation taking a unit normal onto +x: the local frame of a reference point.
Eigen::Matrix3d frame_of(const Eigen::Vector3d& n) {
  return Eigen::Quaterniond::FromTwoVectors(n, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

/// The spin of q about the reference point's normal, in the reference's local frame.
double spin_of(const Eigen::Matrix3d& frame, const Eigen::Vector3d& reference, const Eigen::Vector3d& q) {
  const Eigen::Vector3d v = frame * (q - reference);
  return std::atan2(v.z(), v.y());
}

/// alpha - 2 pi floor(alpha / 2 pi), to the bit, without the floor call on the common path: the
/// difference of two spins lies in (-2 pi, 2 pi) but for float rounding at the ends.
inline double wrapped_spin(double alpha) {
  const double wrapped = alpha < 0.0 ? alpha + 2.0 * kPi : alpha;
  if (wrapped >= 0.0 && wrapped < 2.0 * kPi) return wrapped;
  return alpha - 2.0 * kPi * std::floor(alpha / (2.0 * kPi));
}

struct Quantizer {
  double distance_step, angle_step;
  std::uint32_t distance_bins, angle_bins;
  std::vector<double> cos_edges;  ///< cos(k angle_step), k = angle_bins - 1 .. 1 (ascending)

  Quantizer(double dstep, double astep, double diameter)
      : distance_step(dstep), angle_step(astep),
        distance_bins(static_cast<std::uint32_t>(diameter / dstep) + 2),
        angle_bins(static_cast<std::uint32_t>(kPi / astep) + 1) {
    for (std::uint32_t k = angle_bins - 1; k >= 1; --k) cos_edges.push_back(std::cos(k * astep));
  }

  std::uint32_t features() const { return distance_bins * angle_bins * angle_bins * angle_bins; }

  /// floor(acos(c) / angle_step) without the arc cosine: the number of bin edges at or above c.
  std::uint32_t angle_bin(double c) const {
    const auto below = static_cast<std::uint32_t>(std::lower_bound(cos_edges.begin(), cos_edges.end(), c) - cos_edges.begin());
    return static_cast<std::uint32_t>(cos_edges.size()) - below;
  }

  /// The quantized feature of an ordered pair, or false when the points coincide or lie
  /// farther apart than the distance bins reach.
  bool key(const Eigen::Vector3d& p1, const Eigen::Vector3d& n1, const Eigen::Vector3d& p2, const Eigen::Vector3d& n2,
           std::uint32_t& out) const {
    const Eigen::Vector3d d = p2 - p1;
    const double len = d.norm();
    if (len < 1e-12 * distance_step) return false;
    const auto db = static_cast<std::uint32_t>(len / distance_step);
    if (db >= distance_bins) return false;
    const Eigen::Vector3d u = d / len;
    out = ((db * angle_bins + angle_bin(n1.dot(u))) * angle_bins + angle_bin(n2.dot(u))) * angle_bins + angle_bin(n1.dot(n2));
    return true;
  }
};

void validate(const PointPairOptions& o) {
  INFERMOD_CHECK(o.distance_step_fraction > 0.0 && o.distance_step_fraction <= 0.5,
                 "point pairs: distance_step_fraction must be in (0, 0.5], got " << o.distance_step_fraction);
  INFERMOD_CHECK(o.angle_step_degrees >= 2.0 && o.angle_step_degrees <= 90.0,
                 "point pairs: angle_step_degrees must be in [2, 90], got " << o.angle_step_degrees);
  INFERMOD_CHECK(o.max_reference_points >= 1 && o.max_poses >= 1 && o.max_votes_per_pair >= 1,
                 "point pairs: max_reference_points, max_poses and max_votes_per_pair must be >= 1");
}

}  // namespace

PointPairModel build_point_pair_model(const PointsD& points, const PointsD& normals, double diameter,
                                      const PointPairOptions& o) {
  validate(o);
  INFERMOD_CHECK(points.rows() > 0, "point pairs: the template has no samples");
  INFERMOD_CHECK(points.rows() == normals.rows(), "point pairs: " << points.rows() << " samples but " << normals.rows() << " normals");
  INFERMOD_CHECK(diameter > 0.0 && std::isfinite(diameter), "point pairs: the template's diameter must be > 0, got " << diameter);
  PointPairModel m;
  m.diameter = diameter;
  m.distance_step = o.distance_step_fraction * diameter;
  m.angle_step = o.angle_step_degrees * kPi / 180.0;
  std::vector<Eigen::Vector3d> all(static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) all[static_cast<std::size_t>(i)] = points.row(i).transpose();
  const std::vector<std::int32_t> kept = grid_sample(all, m.distance_step);
  const auto n = static_cast<Eigen::Index>(kept.size());
  m.points.resize(n, 3);
  m.normals.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    m.points.row(i) = points.row(kept[static_cast<std::size_t>(i)]);
    m.normals.row(i) = normals.row(kept[static_cast<std::size_t>(i)]).normalized();
  }
  m.center = 0.5 * (points.colwise().minCoeff() + points.colwise().maxCoeff()).transpose();
  const Quantizer qz(m.distance_step, m.angle_step, diameter);
  // Per reference row, its pairs; rows are filled in parallel and concatenated in order.
  struct Entry {
    std::uint32_t key;
    std::int32_t reference;
    float spin;
  };
  std::vector<std::vector<Entry>> rows(static_cast<std::size_t>(n));
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index i = r.begin(); i < r.end(); ++i) {
      const Eigen::Vector3d pi = m.points.row(i).transpose(), ni = m.normals.row(i).transpose();
      const Eigen::Matrix3d f = frame_of(ni);
      auto& row = rows[static_cast<std::size_t>(i)];
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j == i) continue;
        const Eigen::Vector3d pj = m.points.row(j).transpose();
        std::uint32_t key = 0;
        if (!qz.key(pi, ni, pj, m.normals.row(j).transpose(), key)) continue;
        row.push_back({key, static_cast<std::int32_t>(i), static_cast<float>(spin_of(f, pi, pj))});
      }
    }
  });
  // Filed by feature, each feature's pairs in row order (a counting sort: the table below is
  // its bucket list).
  m.key_start.assign(static_cast<std::size_t>(qz.features()) + 1, 0);
  std::size_t total = 0;
  for (const auto& row : rows) {
    total += row.size();
    for (const Entry& e : row) ++m.key_start[static_cast<std::size_t>(e.key) + 1];
  }
  for (std::size_t f = 1; f < m.key_start.size(); ++f) m.key_start[f] += m.key_start[f - 1];
  m.keys.resize(total);
  m.reference.resize(total);
  m.spin.resize(total);
  std::vector<std::uint32_t> next(m.key_start.begin(), m.key_start.end() - 1);
  for (const auto& row : rows)
    for (const Entry& e : row) {
      const std::uint32_t at = next[e.key]++;
      m.keys[at] = e.key, m.reference[at] = e.reference, m.spin[at] = e.spin;
    }
  return m;
}

std::vector<PoseVote> vote_poses(const PointPairModel& model, const Points& positions, const Points& normals,
                                 const Indices& points, const PointPairOptions& o) {
  validate(o);
  INFERMOD_CHECK(positions.rows() == normals.rows(), "point pairs: " << positions.rows() << " points but " << normals.rows() << " normals");
  std::vector<Eigen::Vector3d> given;
  given.reserve(points.size());
  for (const std::int32_t i : points) {
    INFERMOD_CHECK(i >= 0 && i < positions.rows(), "point pairs: point index " << i << " is out of range");
    given.push_back(positions.row(i).cast<double>().transpose());
  }
  const std::vector<std::int32_t> sampled = grid_sample(given, model.distance_step);
  const auto n = static_cast<std::int32_t>(sampled.size());
  if (n < 3 || model.points.rows() == 0) return {};
  std::vector<Eigen::Vector3d> sp(static_cast<std::size_t>(n)), sn(static_cast<std::size_t>(n));
  for (std::int32_t k = 0; k < n; ++k) {
    const std::int32_t i = points[static_cast<std::size_t>(sampled[static_cast<std::size_t>(k)])];
    sp[static_cast<std::size_t>(k)] = positions.row(i).cast<double>().transpose();
    sn[static_cast<std::size_t>(k)] = normals.row(i).cast<double>().transpose().normalized();
  }
  const Quantizer qz(model.distance_step, model.angle_step, model.diameter);
  INFERMOD_CHECK(model.key_start.size() == static_cast<std::size_t>(qz.features()) + 1, "point pairs: the model's feature table does not match its quanta");
  // A reference pairs only with the points its template's size can reach.
  Points sampled_positions(n, 3);
  for (std::int32_t k = 0; k < n; ++k) sampled_positions.row(k) = sp[static_cast<std::size_t>(k)].cast<float>().transpose();
  const KdTree reach_tree(sampled_positions);
  const auto reach = static_cast<float>(qz.distance_bins * model.distance_step);
  const auto spin_bins = static_cast<std::int32_t>(std::ceil(2.0 * kPi / model.angle_step));
  const auto model_points = static_cast<std::int32_t>(model.points.rows());
  const std::int32_t refs = std::min(n, o.max_reference_points);
  const double stride = static_cast<double>(n) / refs;
  std::vector<PoseVote> best(static_cast<std::size_t>(refs));
  tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, refs), [&](const tbb::blocked_range<std::int32_t>& r) {
    std::vector<std::int32_t> acc(static_cast<std::size_t>(model_points) * static_cast<std::size_t>(spin_bins));
    Indices reached;  // the votes are counts, so the order the neighbors come in does not matter
    for (std::int32_t k = r.begin(); k < r.end(); ++k) {
      const auto ref = static_cast<std::size_t>(k * stride);
      const Eigen::Vector3d& pr = sp[ref];
      const Eigen::Vector3d& nr = sn[ref];
      const Eigen::Matrix3d f = frame_of(nr);
      std::fill(acc.begin(), acc.end(), 0);
      reach_tree.radius_unordered(pr.cast<float>(), reach, reached);
      for (const std::int32_t j : reached) {
        if (static_cast<std::size_t>(j) == ref) continue;
        std::uint32_t key = 0;
        if (!qz.key(pr, nr, sp[static_cast<std::size_t>(j)], sn[static_cast<std::size_t>(j)], key)) continue;
        const auto range = std::make_pair(model.keys.begin() + model.key_start[key], model.keys.begin() + model.key_start[key + 1]);
        if (range.first == range.second) continue;
        const double a_s = spin_of(f, pr, sp[static_cast<std::size_t>(j)]);
        // A feature shared by very many template pairs (two points on one flat face) says
        // little about where the pair sits; it casts at most max_votes_per_pair votes, taken
        // evenly from its entries.
        const auto count = static_cast<std::size_t>(range.second - range.first);
        const std::size_t stride = std::max<std::size_t>(1, count / static_cast<std::size_t>(o.max_votes_per_pair));
        for (auto it = range.first; it < range.second; it += static_cast<std::ptrdiff_t>(stride)) {
          const auto e = static_cast<std::size_t>(it - model.keys.begin());
          const double alpha = wrapped_spin(a_s - model.spin[e]);
          const auto bin = std::min(spin_bins - 1, static_cast<std::int32_t>(alpha / model.angle_step));
          ++acc[static_cast<std::size_t>(model.reference[e]) * static_cast<std::size_t>(spin_bins) + static_cast<std::size_t>(bin)];
        }
      }
      const auto top = std::max_element(acc.begin(), acc.end());
      PoseVote& v = best[static_cast<std::size_t>(k)];
      v.votes = *top;
      if (*top == 0) continue;
      const auto cell = static_cast<std::int32_t>(top - acc.begin());
      const std::int32_t mr = cell / spin_bins;
      const double alpha = (cell % spin_bins + 0.5) * model.angle_step;
      const Eigen::Vector3d pm = model.points.row(mr).transpose();
      const Eigen::Matrix3d fm = frame_of(model.normals.row(mr).transpose());
      v.pose.rotation = f.transpose() * Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()).toRotationMatrix() * fm;
      v.pose.translation = pr - v.pose.rotation * pm;
      v.reference = points[static_cast<std::size_t>(sampled[ref])];
    }
  });
  // Pool poses that agree, the most voted first (ties: the earlier reference).
  std::vector<std::size_t> order(best.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return best[a].votes > best[b].votes; });
  std::vector<PoseVote> pools;
  const double pool_distance = o.pool_distance_fraction * model.diameter;
  for (const std::size_t k : order) {
    const PoseVote& v = best[k];
    if (v.votes <= 0.0) break;
    const Eigen::Vector3d c = v.pose.apply(model.center);
    bool joined = false;
    for (PoseVote& p : pools)
      if ((p.pose.apply(model.center) - c).norm() < pool_distance &&
          rotation_angle_degrees(p.pose.rotation, v.pose.rotation) < o.pool_angle_degrees) {
        p.votes += v.votes, joined = true;
        break;
      }
    if (!joined) pools.push_back(v);
  }
  std::stable_sort(pools.begin(), pools.end(), [](const PoseVote& a, const PoseVote& b) { return a.votes > b.votes; });
  if (static_cast<std::int32_t>(pools.size()) > o.max_poses) pools.resize(static_cast<std::size_t>(o.max_poses));
  return pools;
}

}  // namespace infermod
