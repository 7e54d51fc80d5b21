#include "infermod/reconstruct/tolerance_calibration.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "infermod/base/error.h"
#include "infermod/base/random.h"
#include "infermod/recognize/icp_refine.h"
#include "infermod/recognize/seed_octree.h"
#include "infermod/reconstruct/reconstruct_options.h"
#include "infermod/scan/simulate_scan.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Salt of the draws that thin the calibration scan (independent of the scan's own noise).
constexpr std::uint64_t kDrawSalt = 0xCA1Bull;
/// The scan is thinned only when it is more than this many times denser than the target ...
constexpr double kThinAbove = 1.2;
/// ... and never below this many points.
constexpr std::int32_t kMinScanPoints = 50;
/// Template samples that judge whether a fit lies on the template.
constexpr Eigen::Index kAlignmentSamples = 200;
/// The node test is calibrated only from at least this many priors with data.
constexpr std::int32_t kMinNodeSamples = 10;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

/// Mean distance (template units) of a subset of the dense samples mapped by t to the template's
/// own dense samples: small when t is the identity or a symmetry of the template.
double symmetric_alignment_error(const TemplateModel& m, const Similarity& t) {
  double sum = 0.0;
  int count = 0;
  Indices nn;
  std::vector<float> d2;
  const Eigen::Index step = std::max<Eigen::Index>(1, m.dense.rows() / kAlignmentSamples);
  for (Eigen::Index i = 0; i < m.dense.rows(); i += step) {
    const Eigen::Vector3d y = t.apply(m.dense.row(i).transpose());
    m.dense_tree->knn(y.cast<float>(), 1, nn, d2);
    sum += std::sqrt(static_cast<double>(d2[0]));
    ++count;
  }
  return sum / std::max(count, 1);
}

/// The template scanned alone and made to look like the scene's cloud: its normals estimated at
/// the scene's own density (as the scene's were), then thinned to the density recognition runs
/// at, given the scene's noise and its noisy or sparse normals. Sets allowed to the noise the
/// distance tests allow for.
PointCloud scene_like_scan(const TemplateModel& m, const std::vector<TemplateModel>& models, double cloud_density,
                           const ReconstructOptions& o, double& allowed) {
  ScanOptions so;
  so.views = o.calibrate.views;
  so.resolution = o.calibrate.resolution;
  so.ground = false;
  // Normals are estimated after the thinning below (PCA over the full-resolution scan was most
  // of the calibration's time).
  so.normals = ScanNormals::Mesh;
  so.seed = o.seed;
  // With noise (an absolute sigma, as measured on the scene), the template's scan gets the same.
  const double noise = std::max(0.0, o.prepare.noise);
  if (noise > 0.0) so.noise = noise / (m.mesh.vertices.colwise().maxCoeff() - m.mesh.vertices.colwise().minCoeff()).maxCoeff();
  ScanResult scan = simulate_scan({m.mesh}, so);
  KdTree full_tree(scan.cloud.positions);
  const double own = measure_cloud_density(scan.cloud.positions, full_tree, o.seed);
  // Thinned twice with one draw per point, so the second set lies inside the first.
  std::vector<double> draw(scan.cloud.size());
  Rng rng(o.seed ^ kDrawSalt);
  for (auto& d : draw) d = rng.uniform();
  // The rows of from (indices into the scan) whose draw keeps them at density.
  const auto kept_rows = [&](const Indices& from, double density) {
    Indices rows(from.size());
    std::iota(rows.begin(), rows.end(), 0);
    if (density <= 0.0 || own <= kThinAbove * density) return rows;
    Indices kept;
    for (const std::int32_t r : rows)
      if (draw[static_cast<std::size_t>(from[static_cast<std::size_t>(r)])] < density / own) kept.push_back(r);
    return static_cast<std::int32_t>(kept.size()) >= kMinScanPoints ? kept : rows;
  };
  Indices all(scan.cloud.size());
  std::iota(all.begin(), all.end(), 0);
  const Indices at_scene = kept_rows(all, cloud_density);
  std::vector<std::int32_t> view;
  for (const std::int32_t i : at_scene) view.push_back(scan.view[static_cast<std::size_t>(i)]);
  PointCloud scene_like = select_points(scan.cloud, at_scene);
  scene_like.normals = estimate_scan_normals(scene_like.positions, view, scan.viewpoints, so.normal_k);
  PointCloud cloud = select_points(scene_like, kept_rows(at_scene, recognition_density(cloud_density, models, o.prepare)));
  // The scene's wider normals, but not its plane projection (so the gates allow for the whole
  // sigma): projecting the template scans as well found fewer objects on four of five noisy
  // development clouds and as many on the fifth (docs/reconstruct.md).
  PrepareStageOptions raw = o.prepare;
  raw.noise_smoothing_sigmas = 0.0;
  allowed = noise > 0.0 ? prepare_noisy_cloud(cloud, noise, raw) : 0.0;
  if (noise <= 0.0) renormal_sparse_cloud(cloud, cloud_density, models, o.prepare);
  return cloud;
}

/// Root and ring scores of the seeds whose best hypothesis is correct: after the root
/// patch's ICP (as the scene loop does it) the posed template lies on itself within
/// correct_fraction of its diameter.
void correct_seed_scores(const TemplateModel& m, const CloudView& cv, double expected, const SignatureComparator& comparator,
                         const ReconstructOptions& o, double least_distance, std::vector<double>& roots,
                         std::vector<double>& rings, std::int32_t& seeds_tried) {
  const auto wide = [&](double length) { return std::max(length, least_distance); };
  SeedOctreeOptions oo;
  oo.leaf_size = m.priors.delta;
  SeedOctree octree(cv.positions, oo);
  Indices seeds;
  for (const std::int32_t i : octree.next_round(o.seed))
    if (static_cast<std::int32_t>(seeds.size()) < o.calibrate.max_seeds) seeds.push_back(i);
  IcpOptions icp;
  icp.max_distance = wide(o.structure.icp_distance_fraction * m.priors.delta);
  icp.initial_max_distance = wide(o.structure.icp_initial_fraction * m.priors.delta);
  std::vector<double> root(seeds.size(), -1.0), ring(seeds.size(), -1.0);
  const std::vector<TemplateModel> one{m};
  const std::vector<Tolerances> zero{{1e-9, 0.0}};
  const std::vector<double> expected_v{expected};
  HypothesisOptions ho = hypothesis_options(o);
  ho.min_support_distance = wide(ho.min_support_distance);
  tbb::parallel_for(std::size_t{0}, seeds.size(), [&](std::size_t k) {
    const auto hs = search_hypotheses(cv, one, zero, seeds[k], expected_v, comparator, ho);
    if (hs.empty()) return;
    const Hypothesis* h = &hs.front();
    const auto a = m.priors.subsample_offsets[static_cast<std::size_t>(h->root)];
    const auto b = m.priors.subsample_offsets[static_cast<std::size_t>(h->root) + 1];
    const IcpResult fit = icp_refine(cv, m.priors.subsamples.middleRows(a, b - a), m.priors.subsample_normals.middleRows(a, b - a),
                                     h->root_to_cloud, icp);
    if (symmetric_alignment_error(m, fit.transform) > o.calibrate.correct_fraction * m.diameter) return;
    root[k] = h->root_score;
    ring[k] = h->ring_score;
  });
  for (std::size_t k = 0; k < seeds.size(); ++k)
    if (root[k] >= 0.0) roots.push_back(root[k]), rings.push_back(ring[k]);
  seeds_tried = static_cast<std::int32_t>(seeds.size());
}

/// Algorithm 3's node test from the priors' own patches in the scan, at the true pose: the
/// match threshold is the node_quantile of their similarities (that share of true nodes would
/// count as contradicting), the skew limit the (1 - node_quantile) quantile of their skews.
void calibrate_node_test(TemplateModel& m, const CloudView& cv, double expected, const SignatureComparator& comparator,
                         const ReconstructOptions& o) {
  std::vector<double> node_sim(static_cast<std::size_t>(m.priors.size()), -1.0), node_skew(node_sim.size(), -1.0);
  const int node_min = std::max(o.search.min_points, static_cast<int>(std::ceil(o.structure.min_sample_fraction *
                                                                                 std::min<double>(m.priors.options.subsample_count, expected))));
  const double alpha = o.templates.analysis.alpha_degrees;
  tbb::parallel_for(std::int32_t{0}, m.priors.size(), [&](std::int32_t j) {
    const CloudPatch c = construct_cloud_patch(cv, m.priors.samples.row(j).transpose(), m.priors.sample_normals.row(j).transpose(),
                                               m.priors.delta, alpha, m.priors.options.omega, node_min);
    if (!c.has_signature()) return;
    const SignatureMatch sm = comparator.compare(m.descriptors.row(j).transpose(), c.signature);
    node_sim[static_cast<std::size_t>(j)] = sm.similarity;
    node_skew[static_cast<std::size_t>(j)] = sm.skew_distance;
  });
  std::vector<double> sims, skews;
  for (std::size_t j = 0; j < node_sim.size(); ++j)
    if (node_sim[j] >= 0.0) sims.push_back(node_sim[j]), skews.push_back(node_skew[j]);
  if (static_cast<std::int32_t>(sims.size()) < kMinNodeSamples) return;
  m.tol_node = quantile(sims, o.calibrate.node_quantile);
  m.max_skew = quantile(skews, 1.0 - o.calibrate.node_quantile);
}

void calibrate_one(TemplateModel& m, const std::vector<TemplateModel>& models, double cloud_density, const ReconstructOptions& o,
                   const SignatureComparator& comparator) {
  if (m.tol_root > 0.0 && m.tol_ring > 0.0) return;
  double allowed = 0.0;
  const PointCloud cloud = scene_like_scan(m, models, cloud_density, o, allowed);
  KdTree tree(cloud.positions);
  std::vector<std::uint8_t> active(cloud.size(), 1);
  const CloudView cv{cloud.positions, cloud.normals, tree, active};
  const double density = measure_cloud_density(cloud.positions, tree, o.seed);
  const double expected = density * kPi * m.priors.delta * m.priors.delta;
  const double least_distance = o.prepare.noise_distance_sigmas * allowed;
  std::vector<double> roots, rings;
  correct_seed_scores(m, cv, expected, comparator, o, least_distance, roots, rings, m.calibration_seeds);
  calibrate_node_test(m, cv, expected, comparator, o);
  m.calibration_matches = static_cast<std::int32_t>(roots.size());
  if (m.calibration_matches >= o.calibrate.min_matches) {
    m.tol_root = median(roots);
    m.tol_ring = median(rings);
  } else {
    // Too few correct matches even on a clean scan (a sphere, whose every patch fits
    // anywhere): accept what any root gives and let structure recognition decide.
    m.tol_root = o.calibrate.fallback_tolerance;
    m.tol_ring = o.calibrate.fallback_tolerance;
  }
}

}  // namespace

void calibrate_tolerances(std::vector<TemplateModel>& models, double cloud_density, const ReconstructOptions& o, Progress& progress) {
  const SignatureComparator comparator(models.empty() ? 5 : models.front().priors.options.omega, o.search.kappa, o.search.sign_flips,
                                       o.search.normal_weight);
  // Templates in parallel (each one's scan and seeds are only partly threaded); progress is
  // reported from this thread only, so once, before they start.
  progress.step(0.0, "calibrating the tolerances of " + std::to_string(models.size()) + " templates");
  tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t mi) {
    if (!models[mi].calibration_cached) calibrate_one(models[mi], models, cloud_density, o, comparator);
  });
  progress.step(1.0, "tolerances calibrated");
}

}  // namespace infermod
