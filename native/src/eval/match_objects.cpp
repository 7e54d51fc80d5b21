#include "infermod/eval/match_objects.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "eval/detail/surface_points.h"
#include "infermod/base/error.h"
#include "infermod/eval/pose_error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

const char* to_string(TruthOutcome o) {
  switch (o) {
    case TruthOutcome::Correct: return "correct";
    case TruthOutcome::WrongTemplate: return "wrong template";
    case TruthOutcome::WrongOrientation: return "wrong orientation";
    case TruthOutcome::Missed: return "missed";
  }
  return "?";
}

const char* to_string(FoundOutcome o) {
  switch (o) {
    case FoundOutcome::Correct: return "correct";
    case FoundOutcome::WrongTemplate: return "wrong template";
    case FoundOutcome::WrongOrientation: return "wrong orientation";
    case FoundOutcome::Duplicate: return "duplicate";
    case FoundOutcome::Spurious: return "spurious";
  }
  return "?";
}

const char* to_string(PoseMetric m) { return m == PoseMetric::Strict ? "strict" : "add-s"; }

PoseMetric parse_pose_metric(const std::string& name) {
  if (name == "strict") return PoseMetric::Strict;
  if (name == "add-s") return PoseMetric::AddS;
  throw Error("pose metric \"" + name + "\" is unknown: use strict (ADD over the template's symmetries) or add-s");
}

int TemplateSet::index(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

double mesh_diameter(const Mesh& mesh) {
  const Eigen::Index n = mesh.vertices.rows();
  INFERMOD_CHECK(n > 0, "mesh_diameter: the mesh has no vertices");
  std::vector<Eigen::Index> pick;
  const Eigen::Index cap = 3000;
  if (n <= cap) {
    pick.resize(n);
    std::iota(pick.begin(), pick.end(), 0);
  } else {
    for (Eigen::Index i = 0; i < cap; ++i) pick.push_back(i * n / cap);
    for (int c = 0; c < 3; ++c) {
      Eigen::Index lo, hi;
      mesh.vertices.col(c).minCoeff(&lo);
      mesh.vertices.col(c).maxCoeff(&hi);
      pick.push_back(lo), pick.push_back(hi);
    }
  }
  std::vector<double> best(pick.size(), 0.0);
  tbb::parallel_for(std::size_t(0), pick.size(), [&](std::size_t i) {
    const Eigen::Vector3d a = mesh.vertices.row(pick[i]).transpose().cast<double>();
    for (std::size_t j = i + 1; j < pick.size(); ++j)
      best[i] = std::max(best[i], (a - mesh.vertices.row(pick[j]).transpose().cast<double>()).squaredNorm());
  });
  return std::sqrt(*std::max_element(best.begin(), best.end()));
}

namespace {

struct TemplateGeometry {
  Points model, reference;   // samples in template coordinates
  PointsD model_d, vertices; // the model samples and the mesh vertices in double, for ADD and MSSD
  Eigen::Vector3d center;    // bounding-box center
  double diameter = 0;
  Symmetries symmetries;
};

struct PairError {
  double add_s = -1, add = -1, mssd = -1;  // lengths
  double mspd = -1;                        // pixels
};

struct PosedTruth {
  int tmpl = -1;
  PoseParts parts;
  Eigen::Vector3d center;
  double diameter = 0;
  std::unique_ptr<KdTree> tree;
};

double add_s(const Points& model, const Pose& pose, const KdTree& reference) {
  const Points q = apply_pose(pose, model);
  std::vector<double> d(q.rows());
  tbb::parallel_for(Eigen::Index(0), q.rows(), [&](Eigen::Index i) {
    Indices idx;
    std::vector<float> sq;
    reference.knn(q.row(i).transpose(), 1, idx, sq);
    d[i] = std::sqrt(static_cast<double>(sq[0]));
  });
  return std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
}

double rotation_angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a * b.transpose()).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / 3.14159265358979323846;
}

Eigen::Vector3d posed_point(const Pose& p, const Eigen::Vector3d& x) {
  return p.topLeftCorner<3, 3>() * x + p.topRightCorner<3, 1>();
}

}  // namespace

MatchResult match_objects(const std::vector<SceneObject>& truth, const std::vector<FoundObject>& found,
                          const TemplateSet& templates, const MatchOptions& o) {
  INFERMOD_CHECK(o.threshold > 0 && std::isfinite(o.threshold), "match: threshold must be > 0, got " << o.threshold);
  INFERMOD_CHECK(o.location > 0 && std::isfinite(o.location), "match: location must be > 0, got " << o.location);
  INFERMOD_CHECK(o.model_points >= 10, "match: model_points must be >= 10, got " << o.model_points);
  INFERMOD_CHECK(o.reference_points >= 100, "match: reference_points must be >= 100, got " << o.reference_points);
  INFERMOD_CHECK(templates.names.size() == templates.meshes.size(), "match: template names and meshes differ in number");

  // Template geometry, computed only for the templates in use.
  std::vector<std::unique_ptr<TemplateGeometry>> geo(templates.meshes.size());
  const auto geometry = [&](const std::string& name, const std::string& what) -> int {
    const int t = templates.index(name);
    INFERMOD_CHECK(t >= 0, what << ": template \"" << name << "\" is unknown (not in the truth scene or the result's templates)");
    if (!geo[t]) {
      auto g = std::make_unique<TemplateGeometry>();
      const Mesh& m = templates.meshes[t];
      g->model = detail::surface_points(m, o.model_points, o.seed + 2 * t);
      g->reference = detail::surface_points(m, o.reference_points, o.seed + 2 * t + 1);
      const Eigen::Vector3d lo = m.vertices.colwise().minCoeff().transpose().cast<double>();
      const Eigen::Vector3d hi = m.vertices.colwise().maxCoeff().transpose().cast<double>();
      g->center = 0.5 * (lo + hi);
      g->diameter = mesh_diameter(m);
      g->model_d = g->model.cast<double>();
      g->vertices = m.vertices.cast<double>();
      g->symmetries = detect_symmetries(m.vertices, m.faces, o.symmetry);
      geo[t] = std::move(g);
    }
    return t;
  };

  std::vector<PosedTruth> tr(truth.size());
  for (std::size_t j = 0; j < truth.size(); ++j) {
    const std::string what = "truth objects[" + std::to_string(j) + "]";
    tr[j].tmpl = geometry(truth[j].template_name, what);
    tr[j].parts = decompose_pose(truth[j].pose, what + ".pose");
    const TemplateGeometry& g = *geo[tr[j].tmpl];
    tr[j].center = posed_point(truth[j].pose, g.center);
    tr[j].diameter = tr[j].parts.scale * g.diameter;
    tr[j].tree = std::make_unique<KdTree>(apply_pose(truth[j].pose, g.reference));
  }
  std::vector<int> ft(found.size());
  std::vector<PoseParts> fp(found.size());
  std::vector<Eigen::Vector3d> fc(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    const std::string what = "result objects[" + std::to_string(i) + "]";
    ft[i] = geometry(found[i].template_name, what);
    fp[i] = decompose_pose(found[i].pose, what + ".pose");
    fc[i] = posed_point(found[i].pose, geo[ft[i]]->center);
  }

  const PoseErrorOptions pe{o.angle_steps};
  std::map<std::pair<std::size_t, std::size_t>, PairError> cache;
  const auto errors = [&](std::size_t i, std::size_t j) -> const PairError& {
    auto it = cache.find({i, j});
    if (it != cache.end()) return it->second;
    const TemplateGeometry& g = *geo[ft[i]];
    PairError e;
    e.add_s = add_s(g.model, found[i].pose, *tr[j].tree);
    if (ft[i] == tr[j].tmpl) {  // corresponding points only exist for the same template
      e.add = symmetric_add(g.model_d, found[i].pose, truth[j].pose, g.symmetries, pe);
      e.mssd = mssd(g.vertices, found[i].pose, truth[j].pose, g.symmetries, pe);
      if (o.camera) e.mspd = mspd(g.vertices, found[i].pose, truth[j].pose, g.symmetries, *o.camera, pe);
    }
    return cache.emplace(std::make_pair(i, j), e).first->second;
  };
  const auto metric_error = [&](const PairError& e) { return o.metric == PoseMetric::Strict ? e.add : e.add_s; };
  const auto fraction = [](double v, double d) { return v < 0 ? -1.0 : v / d; };

  MatchResult r;
  for (std::size_t t = 0; t < geo.size(); ++t)
    if (geo[t]) r.symmetries[templates.names[t]] = geo[t]->symmetries;
  r.truth.resize(truth.size());
  r.found.resize(found.size());
  for (std::size_t j = 0; j < truth.size(); ++j) r.truth[j].diameter = tr[j].diameter;

  std::vector<std::size_t> order(found.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double sa = found[a].score.value_or(-HUGE_VAL), sb = found[b].score.value_or(-HUGE_VAL);
    return sa > sb;
  });
  const auto record = [&](std::size_t j, std::size_t i, const PairError& e, TruthOutcome outcome) {
    TruthMatch& m = r.truth[j];
    m.outcome = outcome;
    m.found = static_cast<int>(i);
    m.add_s = fraction(e.add_s, tr[j].diameter);
    m.add = fraction(e.add, tr[j].diameter);
    m.mssd = fraction(e.mssd, tr[j].diameter);
    m.mspd = e.mspd;
    m.rotation_error_deg = rotation_angle_deg(fp[i].rotation, tr[j].parts.rotation);
    m.translation_error = (fc[i] - tr[j].center).norm();
  };

  // Pass 1: correct matches, by decreasing score.
  std::vector<char> explained(truth.size(), 0);
  for (std::size_t i : order) {
    int best = -1;
    double best_err = HUGE_VAL;
    for (std::size_t j = 0; j < truth.size(); ++j) {
      if (explained[j] || tr[j].tmpl != ft[i]) continue;
      if ((fc[i] - tr[j].center).norm() > 2 * tr[j].diameter) continue;  // no error could be below threshold
      const double d = metric_error(errors(i, j));
      if (d < best_err) best_err = d, best = static_cast<int>(j);
    }
    if (best >= 0 && best_err < o.threshold * tr[best].diameter) {
      explained[best] = 1;
      const PairError& e = errors(i, best);
      record(best, i, e, TruthOutcome::Correct);
      const double d = tr[best].diameter;
      r.found[i] = {FoundOutcome::Correct, best, fraction(e.add_s, d), fraction(e.add, d), fraction(e.mssd, d), e.mspd};
    }
  }
  // Pass 2: the remaining found objects explain the true object they sit at, as errors.
  for (std::size_t i : order) {
    if (r.found[i].outcome == FoundOutcome::Correct) continue;
    int near = -1;
    double nd = HUGE_VAL;
    for (std::size_t j = 0; j < truth.size(); ++j) {
      const double d = (fc[i] - tr[j].center).norm() / tr[j].diameter;
      if (d < nd) nd = d, near = static_cast<int>(j);
    }
    if (near < 0 || nd >= o.location) {
      r.found[i] = {FoundOutcome::Spurious, -1, -1, -1, -1, -1};
      continue;
    }
    const PairError& e = errors(i, static_cast<std::size_t>(near));
    const double d = tr[near].diameter;
    const bool same = ft[i] == tr[near].tmpl;
    if (explained[near]) {
      r.found[i] = {FoundOutcome::Duplicate, near, fraction(e.add_s, d), fraction(e.add, d), fraction(e.mssd, d), e.mspd};
      continue;
    }
    explained[near] = 1;
    record(near, i, e, same ? TruthOutcome::WrongOrientation : TruthOutcome::WrongTemplate);
    r.found[i] = {same ? FoundOutcome::WrongOrientation : FoundOutcome::WrongTemplate, near, fraction(e.add_s, d),
                  fraction(e.add, d), fraction(e.mssd, d), e.mspd};
  }

  // BOP's average recalls: a matching of their own per threshold, blind to the metric above.
  // error(i, j) is the pair's error in the threshold's units, or < 0 where it has none.
  const auto recall_at = [&](double tau, const auto& error) {
    std::vector<char> taken(truth.size(), 0);
    int matched = 0;
    for (std::size_t i : order) {
      int best = -1;
      double best_err = HUGE_VAL;
      for (std::size_t j = 0; j < truth.size(); ++j) {
        if (taken[j] || tr[j].tmpl != ft[i] || (fc[i] - tr[j].center).norm() > 2 * tr[j].diameter) continue;
        const double e = error(i, j);
        if (e >= 0 && e < tau && e < best_err) best_err = e, best = static_cast<int>(j);
      }
      if (best >= 0) taken[best] = 1, ++matched;
    }
    return truth.empty() ? 0.0 : static_cast<double>(matched) / truth.size();
  };
  for (int k = 0; k < kRecallThresholds; ++k)
    r.recall_mssd[k] = recall_at(0.05 * (k + 1), [&](std::size_t i, std::size_t j) { return errors(i, j).mssd / tr[j].diameter; });
  // Summed first: ten additions of tenths would leave 1.0 at 0.9999999999999999.
  r.average_recall = std::accumulate(r.recall_mssd.begin(), r.recall_mssd.end(), 0.0) / kRecallThresholds;
  if (o.camera) {
    for (int k = 0; k < kRecallThresholds; ++k)
      r.recall_mspd.push_back(recall_at(5.0 * (k + 1) * o.camera->width / 640.0,
                                        [&](std::size_t i, std::size_t j) { return errors(i, j).mspd; }));
    r.average_recall_mspd = std::accumulate(r.recall_mspd.begin(), r.recall_mspd.end(), 0.0) / kRecallThresholds;
  }

  double rot = 0, trans = 0;
  for (const auto& m : r.truth) {
    switch (m.outcome) {
      case TruthOutcome::Correct:
        ++r.correct, rot += m.rotation_error_deg, trans += m.translation_error / m.diameter;
        break;
      case TruthOutcome::WrongTemplate: ++r.wrong_template; break;
      case TruthOutcome::WrongOrientation: ++r.wrong_orientation; break;
      case TruthOutcome::Missed: ++r.missed; break;
    }
  }
  for (const auto& m : r.found) {
    if (m.outcome == FoundOutcome::Duplicate) ++r.duplicates;
    if (m.outcome == FoundOutcome::Spurious) ++r.spurious;
  }
  r.precision = found.empty() ? 0 : static_cast<double>(r.correct) / found.size();
  r.recall = truth.empty() ? 0 : static_cast<double>(r.correct) / truth.size();
  r.f1 = r.precision + r.recall > 0 ? 2 * r.precision * r.recall / (r.precision + r.recall) : 0;
  if (r.correct) r.mean_rotation_error_deg = rot / r.correct, r.mean_translation_error = trans / r.correct;
  return r;
}

}  // namespace infermod
