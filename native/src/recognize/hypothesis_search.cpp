#include "infermod/recognize/hypothesis_search.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

namespace infermod {

Similarity align_frames(const CanonicalFrame& prior, const CanonicalFrame& cloud, const Eigen::Matrix3d& flip, double scale) {
  Similarity t;
  t.scale = scale;
  t.rotation = (flip * cloud.rotation).transpose() * prior.rotation;
  t.translation = cloud.center - scale * (t.rotation * prior.center);
  return t;
}

namespace {

struct RootCandidate {
  double ratio;  // score over the template's tolerance: comparable across templates
  double score;
  std::int32_t model, prior;
  int flip;
  std::size_t patch;  // index into the per-radius cloud patches
  double scale;
};

}  // namespace

std::vector<Hypothesis> search_hypotheses(const CloudView& cloud, const std::vector<TemplateModel>& models,
                                            const std::vector<Tolerances>& tol, std::int32_t seed,
                                            const std::vector<double>& expected, const SignatureComparator& comparator,
                                            const HypothesisOptions& o) {
  const Eigen::Vector3d x = cloud.positions.row(seed).cast<double>().transpose();
  const Eigen::Vector3d n = cloud.normals.row(seed).cast<double>().transpose();
  std::vector<CloudPatch> patches;
  std::vector<double> radii;
  std::vector<RootCandidate> cands;
  for (std::size_t m = 0; m < models.size(); ++m) {
    const TemplateModel& model = models[m];
    const TemplatePriors& p = model.priors;
    for (const double s : o.scales) {
      const double radius = p.delta * s;
      // Templates with the same support radius share the cloud patch.
      std::size_t k = 0;
      while (k < radii.size() && std::abs(radii[k] - radius) > 1e-9 * radius) ++k;
      if (k == radii.size()) {
        radii.push_back(radius);
        patches.push_back(construct_cloud_patch(cloud, x, n, radius, o.alpha_degrees, p.options.omega, o.min_points));
      }
      const CloudPatch& c = patches[k];
      const double need = o.min_point_fraction * std::min<double>(p.options.subsample_count, expected[m] * s * s);
      if (!c.has_signature() || static_cast<double>(c.points.size()) < need) continue;
      for (const std::int32_t i : model.root_candidates) {
        const double w = p.feature_weights[i] * p.occlusion_weights[i];
        if (w < tol[m].root) break;  // candidates are sorted by w, and the score is at most w
        const SignatureMatch sm = comparator.compare(model.descriptors.row(i).transpose(), c.signature);
        const double score = root_score(p.feature_weights[i], p.occlusion_weights[i], sm.similarity);
        if (score >= tol[m].root) cands.push_back({score / tol[m].root, score, static_cast<std::int32_t>(m), i, sm.flip, k, s});
      }
    }
  }
  std::vector<Hypothesis> out;
  if (cands.empty()) return out;
  // Best root per template first, ranked by how far each clears its own template's tolerance
  // (templates' calibrated tolerances differ by orders of magnitude, so raw scores would let
  // one template's generic patches crowd out every other template).
  std::sort(cands.begin(), cands.end(), [](const RootCandidate& a, const RootCandidate& b) {
    if (a.model != b.model) return a.model < b.model;
    if (a.ratio != b.ratio) return a.ratio > b.ratio;
    return a.prior < b.prior;
  });
  std::vector<RootCandidate> best_per_model;
  for (std::size_t k = 0; k < cands.size(); ++k)
    if (k == 0 || cands[k].model != cands[k - 1].model) best_per_model.push_back(cands[k]);
  cands = std::move(best_per_model);
  std::sort(cands.begin(), cands.end(), [](const RootCandidate& a, const RootCandidate& b) {
    if (a.ratio != b.ratio) return a.ratio > b.ratio;
    return a.model < b.model;
  });
  const std::size_t keep = std::min<std::size_t>(cands.size(), static_cast<std::size_t>(std::max(1, o.roots_per_seed)));
  for (std::size_t k = 0; k < keep; ++k) {
    const RootCandidate& rc = cands[k];
    const TemplateModel& model = models[static_cast<std::size_t>(rc.model)];
    const CloudPatch& c = patches[rc.patch];
    Hypothesis h;
    h.seed = seed, h.model = rc.model, h.root = rc.prior, h.scale = rc.scale, h.root_score = rc.score;
    const CanonicalFrame& pf = model.priors.frames[static_cast<std::size_t>(rc.prior)];
    h.root_to_cloud = align_frames(pf, c.frame, comparator.flip_matrix(rc.flip), rc.scale);
    if (o.search_alignments) {
      const double dist = o.support_distance(model.priors.delta * rc.scale);
      const bool spin = c.frame.variances[1] > o.spin_ratio * c.frame.variances[0];
      const int spins = spin ? std::max(1, o.spin_steps) : 1;
      double best = -1.0;
      for (int f = 0; f < 4; ++f)
        for (int r = 0; r < spins; ++r) {
          CanonicalFrame cf = c.frame;
          if (r > 0) {
            const Eigen::Matrix3d spin_m = Eigen::AngleAxisd(2.0 * 3.14159265358979323846 * r / spins, Eigen::Vector3d::UnitZ()).toRotationMatrix();
            cf.rotation = spin_m * cf.rotation;
          }
          const Similarity t = align_frames(pf, cf, comparator.flip_matrix(f), rc.scale);
          const double sup = pose_support(cloud, model, t, dist, o.coarse_support_samples).fraction();
          if (sup > best) best = sup, h.root_to_cloud = t;
        }
      h.support = pose_support(cloud, model, h.root_to_cloud, dist).fraction();
      if (h.support < o.min_support) continue;
    }
    if (o.ring <= 0) {
      h.ring_score = rc.score;
      out.push_back(h);
      continue;
    }
    PatchQuery q;
    q.radius = model.priors.delta * rc.scale;
    q.alpha_degrees = o.alpha_degrees;
    q.min_points = std::max(o.min_points, static_cast<int>(std::ceil(o.min_point_fraction * std::min<double>(model.priors.options.subsample_count, expected[static_cast<std::size_t>(rc.model)] * rc.scale * rc.scale))));
    const RingScore r = ring_score(cloud, model, rc.prior, h.root_to_cloud, o.ring, q, comparator);
    h.ring_score = r.score;
    if (r.nodes_with_data > 0 && r.score >= tol[static_cast<std::size_t>(rc.model)].ring) out.push_back(h);
  }
  return out;
}

}  // namespace infermod
