#include "infermod/priors/symmetry_detection.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "infermod/base/error.h"
#include "infermod/sampling/area_weighted_sampling.h"
#include "infermod/sampling/surface_walk.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d turn(const Eigen::Vector3d& axis, double radians) {
  return Eigen::AngleAxisd(radians, axis.normalized()).toRotationMatrix();
}

double rotation_gap_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a * b.transpose()).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / kPi;
}

// Any unit vector perpendicular to a.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d t = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(t).normalized();
}

// How far a rotation about the center moves the surface onto itself. Distances go to the exact
// closest point on the faces of the nearest reference samples, so the score of a true symmetry
// is not floored by the spacing of the samples.
class SurfaceMatch {
 public:
  SurfaceMatch(const SurfaceMesh& mesh, const SymmetryOptions& o, const Eigen::Vector3d& center, double extent)
      : mesh_(mesh), center_(center), extent_(extent), mean_tol_(o.mean_tolerance), tail_tol_(o.tail_tolerance) {
    samples_ = sample_area_weighted(mesh, o.samples, o.seed).positions;
    const SurfaceSamples ref = sample_area_weighted(mesh, o.reference_samples, o.seed + 1);
    ref_faces_ = ref.faces;
    tree_ = std::make_unique<KdTree>(ref.positions.cast<float>());
  }

  SymmetryTest test(const Eigen::Vector3d& axis, double angle_deg) const {
    SymmetryTest t;
    t.axis = axis.normalized();
    t.angle_deg = angle_deg;
    const Eigen::Matrix3d r = turn(t.axis, angle_deg * kPi / 180.0);
    // A quick look at a tenth of the samples rejects most non-symmetries at a tenth of the cost.
    const Eigen::Index n = samples_.rows(), probe = probe_count();
    std::vector<double> quick = distances(r, 0, probe);
    if (mean_of(quick) > 3 * mean_tol_ * extent_) {
      t.mean = mean_of(quick) / extent_;
      t.tail = percentile90(quick) / extent_;
      return t;
    }
    std::vector<double> rest = distances(r, probe, n);
    quick.insert(quick.end(), rest.begin(), rest.end());
    t.mean = mean_of(quick) / extent_;
    t.tail = percentile90(quick) / extent_;
    t.passed = t.mean < mean_tol_ && t.tail < tail_tol_;
    return t;
  }

  // The mean distance over the first tenth of the samples: enough to rank candidates in a search.
  double probe(const Eigen::Vector3d& axis, double angle_deg) const {
    const std::vector<double> d = distances(turn(axis.normalized(), angle_deg * kPi / 180.0), 0, probe_count());
    return mean_of(d) / extent_;
  }

  bool passes(const Eigen::Matrix3d& r, std::vector<SymmetryTest>& log) const {
    const Eigen::AngleAxisd aa(r);
    log.push_back(test(aa.axis(), aa.angle() * 180.0 / kPi));
    return log.back().passed;
  }

 private:
  Eigen::Index probe_count() const { return std::max<Eigen::Index>(50, samples_.rows() / 10); }

  std::vector<double> distances(const Eigen::Matrix3d& r, Eigen::Index begin, Eigen::Index end) const {
    std::vector<double> d(static_cast<std::size_t>(end - begin));
    tbb::parallel_for(begin, end, [&](Eigen::Index i) {
      const Eigen::Vector3d q = center_ + r * (samples_.row(i).transpose() - center_);
      Indices idx;
      std::vector<float> sq;
      tree_->knn(q.cast<float>(), 8, idx, sq);
      double best = HUGE_VAL;
      for (const std::int32_t k : idx)
        best = std::min(best, (closest_point_on_face(mesh_, ref_faces_[k], q) - q).norm());
      d[static_cast<std::size_t>(i - begin)] = best;
    });
    return d;
  }
  static double mean_of(const std::vector<double>& d) { return std::accumulate(d.begin(), d.end(), 0.0) / d.size(); }
  static double percentile90(std::vector<double> d) {
    const auto k = static_cast<std::size_t>(0.9 * (d.size() - 1));
    std::nth_element(d.begin(), d.begin() + k, d.end());
    return d[k];
  }

  const SurfaceMesh& mesh_;
  Eigen::Vector3d center_;
  double extent_, mean_tol_, tail_tol_;
  PointsD samples_;
  std::vector<std::int32_t> ref_faces_;
  std::unique_ptr<KdTree> tree_;
};

// Directions up to sign that hold much of the surface's area (the sides of a box), strongest
// first.
std::vector<Eigen::Vector3d> dominant_normals(const SurfaceMesh& m) {
  std::vector<std::int32_t> order(m.face_count());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return m.face_areas[a] > m.face_areas[b]; });
  struct Cluster { Eigen::Vector3d sum; double weight; };
  std::vector<Cluster> clusters;
  const double close = std::cos(10.0 * kPi / 180.0);
  for (const std::int32_t f : order) {
    const double a = m.face_areas[f];
    if (a <= 0) continue;
    const Eigen::Vector3d n = m.face_normals.row(f).transpose();
    bool merged = false;
    for (auto& c : clusters) {
      const double d = c.sum.normalized().dot(n);
      if (std::abs(d) > close) {
        c.sum += (d > 0 ? a : -a) * n, c.weight += a, merged = true;
        break;
      }
    }
    if (!merged && clusters.size() < 400) clusters.push_back({a * n, a});
  }
  std::sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) { return a.weight > b.weight; });
  std::vector<Eigen::Vector3d> out;
  for (const auto& c : clusters)
    if (c.weight > 0.05 * m.total_area && out.size() < 6) out.push_back(c.sum.normalized());
  return out;
}

void add_axis(std::vector<Eigen::Vector3d>& axes, const Eigen::Vector3d& a) {
  for (const auto& b : axes)
    if (std::abs(a.dot(b)) > std::cos(2.0 * kPi / 180.0)) return;
  axes.push_back(a.normalized());
}

bool contains(const std::vector<Eigen::Matrix3d>& set, const Eigen::Matrix3d& r) {
  for (const auto& s : set)
    if (rotation_gap_deg(s, r) < 2.0) return true;
  return false;
}

// The half turn about a direction perpendicular to main that best maps the surface onto itself,
// found by a sweep of directions and a golden-section refinement about the best one.
std::vector<Eigen::Vector3d> perpendicular_flips(const SurfaceMatch& match, const Eigen::Vector3d& main,
                                                 const std::vector<Eigen::Vector3d>& hints, std::vector<SymmetryTest>& log) {
  const Eigen::Vector3d u = perpendicular(main), v = main.cross(u);
  const auto dir = [&](double deg) { return (std::cos(deg * kPi / 180) * u + std::sin(deg * kPi / 180) * v).normalized(); };
  const auto angle_of = [&](const Eigen::Vector3d& d) { return std::atan2(d.dot(v), d.dot(u)) * 180 / kPi; };
  std::vector<double> starts;
  for (const auto& h : hints) {
    const Eigen::Vector3d p = h - h.dot(main) * main;
    if (p.norm() > 0.99) starts.push_back(angle_of(p));
  }
  const int sweep = 72;
  std::vector<double> score(sweep);
  for (int i = 0; i < sweep; ++i) score[i] = match.probe(dir(180.0 * i / sweep), 180);
  std::vector<int> minima;
  for (int i = 0; i < sweep; ++i)
    if (score[i] <= score[(i + 1) % sweep] && score[i] <= score[(i + sweep - 1) % sweep]) minima.push_back(i);
  // Only the deepest few minima are refined: a box has two flips across its main axis, a
  // square's four (the hints from the candidate axes carry the rest).
  std::sort(minima.begin(), minima.end(), [&](int a, int b) { return score[a] < score[b]; });
  for (std::size_t k = 0; k < minima.size() && k < 4; ++k) starts.push_back(180.0 * minima[k] / sweep);
  std::vector<Eigen::Vector3d> found;
  for (double s : starts) {
    double lo = s - 2.5, hi = s + 2.5;  // the sweep's step
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int it = 0; it < 12; ++it) {
      const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
      if (match.probe(dir(a), 180) < match.probe(dir(b), 180)) hi = b; else lo = a;
    }
    const Eigen::Vector3d d = dir(0.5 * (lo + hi));
    log.push_back(match.test(d, 180));
    if (!log.back().passed) continue;
    bool known = false;
    for (const auto& f : found) known = known || std::abs(f.dot(d)) > std::cos(2.0 * kPi / 180);
    if (!known) found.push_back(d);
  }
  return found;
}

}  // namespace

Eigen::Matrix3d surface_principal_axes(const Points& vertices, const Faces& faces, const Eigen::Vector3d& center) {
  // The integral of x x^T over a triangle of area A is A / 12 (sum v v^T + (sum v)(sum v)^T).
  Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    Eigen::Vector3d v[3], sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 3; ++k) {
      v[k] = vertices.row(faces(f, k)).transpose().cast<double>() - center;
      sum += v[k], outer += v[k] * v[k].transpose();
    }
    const double area = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).norm();
    moment += area / 12.0 * (outer + sum * sum.transpose());
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(moment).eigenvectors();
}

Symmetries detect_symmetries(const Points& vertices, const Faces& faces, const SymmetryOptions& o) {
  INFERMOD_CHECK(vertices.rows() > 0 && faces.rows() > 0, "detect_symmetries: the mesh is empty");
  INFERMOD_CHECK(o.samples >= 100, "detect_symmetries: samples must be >= 100, got " << o.samples);
  INFERMOD_CHECK(o.reference_samples >= 1000, "detect_symmetries: reference_samples must be >= 1000, got " << o.reference_samples);
  INFERMOD_CHECK(o.mean_tolerance > 0 && o.tail_tolerance > 0, "detect_symmetries: the tolerances must be > 0");
  INFERMOD_CHECK(o.max_order >= 2, "detect_symmetries: max_order must be >= 2, got " << o.max_order);
  const SurfaceMesh mesh = build_surface_mesh(vertices, faces);
  INFERMOD_CHECK(mesh.total_area > 0, "detect_symmetries: the mesh has no area");

  // The center of the surface, exact per triangle.
  Symmetries s;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::int32_t f = 0; f < mesh.face_count(); ++f) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) sum += vertices.row(faces(f, k)).transpose().cast<double>();
    c += mesh.face_areas[f] * sum / 3.0;
  }
  s.center = c / mesh.total_area;
  double r = 0;
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) r = std::max(r, (vertices.row(i).transpose().cast<double>() - s.center).norm());
  s.extent = 2 * r;
  INFERMOD_CHECK(s.extent > 0, "detect_symmetries: all vertices coincide");

  const SurfaceMatch match(mesh, o, s.center, s.extent);
  std::vector<Eigen::Vector3d> axes;
  const Eigen::Matrix3d principal = surface_principal_axes(vertices, faces, s.center);
  for (int k = 0; k < 3; ++k) add_axis(axes, principal.col(k));
  for (const auto& n : dominant_normals(mesh)) add_axis(axes, n);

  // Continuous axes first: five unrelated angles all passing leave no discrete order <= 12.
  std::vector<Eigen::Vector3d> continuous;
  for (const auto& a : axes) {
    bool all = true;
    for (double deg : {5.0, 17.0, 45.0, 90.0, 133.0}) {
      s.tests.push_back(match.test(a, deg));
      if (!(all = s.tests.back().passed)) break;
    }
    if (all) continuous.push_back(a);
  }
  s.discrete = {Eigen::Matrix3d::Identity()};
  if (continuous.size() >= 2) {
    s.spherical = true;
    s.axis = continuous[0];
    return s;
  }
  if (continuous.size() == 1) {
    s.continuous = true;
    s.axis = continuous[0];
    const auto flips = perpendicular_flips(match, s.axis, axes, s.tests);
    if (!flips.empty()) s.discrete.push_back(turn(flips[0], kPi));  // with the continuous turns, one flip gives all
    return s;
  }

  // Discrete rotations about the candidate axes; the axis of the highest order is the main one.
  int best_order = 1;
  for (const auto& a : axes) {
    for (int k = o.max_order; k >= 2; --k) {
      s.tests.push_back(match.test(a, 360.0 / k));
      if (!s.tests.back().passed) continue;
      for (int m = 1; m < k; ++m)
        if (!contains(s.discrete, turn(a, 2 * kPi * m / k))) s.discrete.push_back(turn(a, 2 * kPi * m / k));
      if (k > best_order) best_order = k, s.axis = a;
      break;  // k passing implies its divisors
    }
  }
  if (best_order == 1) s.axis = principal.col(0);
  for (const auto& d : perpendicular_flips(match, s.axis, axes, s.tests))
    if (!contains(s.discrete, turn(d, kPi))) s.discrete.push_back(turn(d, kPi));

  // Close the set under composition (a cube's face turns give its body-diagonal turns); each new
  // product is checked, so a loose tolerance cannot snowball into a false group.
  const std::size_t cap = 60;  // the largest finite rotation group of a solid (the icosahedron's)
  for (bool grew = true; grew && s.discrete.size() < cap;) {
    grew = false;
    const std::size_t n = s.discrete.size();
    for (std::size_t i = 1; i < n && s.discrete.size() < cap; ++i)
      for (std::size_t j = 1; j < n && s.discrete.size() < cap; ++j) {
        const Eigen::Matrix3d p = s.discrete[i] * s.discrete[j];
        if (contains(s.discrete, p) || !match.passes(p, s.tests)) continue;
        s.discrete.push_back(p);
        grew = true;
      }
  }
  return s;
}

std::vector<Eigen::Matrix3d> symmetry_rotations(const Symmetries& s, int steps) {
  INFERMOD_CHECK(steps >= 1, "symmetry_rotations: steps must be >= 1, got " << steps);
  if (!s.continuous) return s.discrete;
  std::vector<Eigen::Matrix3d> out;
  for (const auto& d : s.discrete)
    for (int i = 0; i < steps; ++i) out.push_back(d * turn(s.axis, 2 * kPi * i / steps));
  return out;
}

}  // namespace infermod
