// calibrate_tolerances (declared in reconstruct_scene.h): the dissertation set tol_root and
// tol_ring by hand, from scores a user accepted; here a template is scanned alone by the
// synthetic scanner at the scene's density and the scores of correct matches decide.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "infermod/base/random.h"
#include "infermod/base/error.h"
#include "infermod/recognize/reconstruct_scene.h"
#include "infermod/recognize/seed_octree.h"
#include "infermod/scan/simulate_scan.h"

namespace infermod {
namespace {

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
  const Eigen::Index step = std::max<Eigen::Index>(1, m.dense.rows() / 200);
  for (Eigen::Index i = 0; i < m.dense.rows(); i += step) {
    const Eigen::Vector3d y = t.apply(m.dense.row(i).transpose());
    m.dense_tree->knn(y.cast<float>(), 1, nn, d2);
    sum += std::sqrt(static_cast<double>(d2[0]));
    ++count;
  }
  return sum / std::max(count, 1);
}

}  // namespace

void calibrate_tolerances(std::vector<TemplateModel>& models, double cloud_density, const ReconstructOptions& o, Progress& progress) {
  const SignatureComparator comparator(models.empty() ? 5 : models.front().priors.options.omega, o.kappa, o.sign_flips, o.normal_weight);
  // Templates in parallel (each one's scan and seeds are only partly threaded); progress is
  // reported from this thread only, so once, before they start.
  progress.step(0.0, "calibrating the tolerances of " + std::to_string(models.size()) + " templates");
  const double recognition = recognition_density(cloud_density, models, o);
  tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t mi) {
    TemplateModel& m = models[mi];
    if (m.tol_root > 0.0 && m.tol_ring > 0.0) return;
    ScanOptions so;
    so.views = 5;
    so.resolution = 160;
    so.ground = false;
    // Normals are estimated after the thinning below, as a scene's are at its own density
    // (and PCA over the full-resolution scan was most of the calibration's time).
    so.normals = ScanNormals::Mesh;
    so.seed = o.seed;
    // With noise (options.noise, an absolute sigma), the template's scan gets the same noise.
    const double noise = std::max(0.0, o.noise);
    if (noise > 0.0) so.noise = noise / (m.mesh.vertices.colwise().maxCoeff() - m.mesh.vertices.colwise().minCoeff()).maxCoeff();
    ScanResult scan = simulate_scan({m.mesh}, so);
    KdTree full_tree(scan.cloud.positions);
    const double own = measure_cloud_density(scan.cloud.positions, full_tree, o.seed);
    // Thinned twice with one draw per point, so the second set lies inside the first: to the
    // scene's own density, where its normals are estimated as the scene's were, then to the
    // density recognition works at, so the patches hold as many points as the scene's will.
    std::vector<double> draw(scan.cloud.size());
    Rng rng(o.seed ^ 0xCA1Bull);
    for (auto& d : draw) d = rng.uniform();
    // The rows of from (indices into the scan) whose draw keeps them at density.
    const auto kept_rows = [&](const Indices& from, double density) {
      Indices rows(from.size());
      std::iota(rows.begin(), rows.end(), 0);
      if (density <= 0.0 || own <= 1.2 * density) return rows;
      Indices kept;
      for (const std::int32_t r : rows)
        if (draw[static_cast<std::size_t>(from[static_cast<std::size_t>(r)])] < density / own) kept.push_back(r);
      return kept.size() >= 50 ? kept : rows;
    };
    Indices all(scan.cloud.size());
    std::iota(all.begin(), all.end(), 0);
    const Indices at_scene = kept_rows(all, cloud_density);
    std::vector<std::int32_t> view;
    for (const std::int32_t i : at_scene) view.push_back(scan.view[static_cast<std::size_t>(i)]);
    PointCloud scene_like = select_points(scan.cloud, at_scene);
    scene_like.normals = estimate_scan_normals(scene_like.positions, view, scan.viewpoints, so.normal_k);
    PointCloud cloud = select_points(scene_like, kept_rows(at_scene, recognition));
    // The scene's wider normals, but not its plane projection (so the gates allow for the whole
    // sigma): projecting the template scans as well found fewer objects on four of five noisy
    // development clouds and as many on the fifth (docs/reconstruct.md).
    ReconstructOptions raw = o;
    raw.noise_smoothing_sigmas = 0.0;
    const double allowed = noise > 0.0 ? prepare_noisy_cloud(cloud, noise, raw) : 0.0;
    if (noise <= 0.0) renormal_sparse_cloud(cloud, cloud_density, models, o);
    const auto wide = [&](double length) { return std::max(length, o.noise_distance_sigmas * allowed); };
    KdTree tree(cloud.positions);
    std::vector<std::uint8_t> active(cloud.size(), 1);
    const CloudView cv{cloud.positions, cloud.normals, tree, active};
    const double density = measure_cloud_density(cloud.positions, tree, o.seed);
    const double expected = density * 3.14159265358979323846 * m.priors.delta * m.priors.delta;
    SeedOctreeOptions oo;
    oo.leaf_size = m.priors.delta;
    SeedOctree octree(cloud.positions, oo);
    Indices seeds;
    for (const std::int32_t i : octree.next_round(o.seed))
      if (seeds.size() < 400) seeds.push_back(i);
    IcpOptions icp;
    icp.max_distance = wide(o.icp_distance_fraction * m.priors.delta);
    icp.initial_max_distance = wide(o.icp_initial_fraction * m.priors.delta);
    std::vector<double> roots(seeds.size(), -1.0), rings(seeds.size(), -1.0);
    const std::vector<TemplateModel> one{m};
    const std::vector<Tolerances> zero{{1e-9, 0.0}};
    const std::vector<double> expected_v{expected};
    HypothesisOptions ho = o.hypothesis;
    ho.min_support_distance = wide(ho.min_support_distance);
    tbb::parallel_for(std::size_t{0}, seeds.size(), [&](std::size_t k) {
      const auto hs = search_hypotheses(cv, one, zero, seeds[k], expected_v, comparator, ho);
      if (hs.empty()) return;
      const Hypothesis* h = &hs.front();
      // Correct when, after the root patch's ICP (as the scene loop does it), the posed
      // template lies on itself within the benchmark's ADD-S limit (10% of the diameter).
      const auto a = m.priors.subsample_offsets[static_cast<std::size_t>(h->root)];
      const auto b = m.priors.subsample_offsets[static_cast<std::size_t>(h->root) + 1];
      const IcpResult fit = icp_refine(cv, m.priors.subsamples.middleRows(a, b - a), m.priors.subsample_normals.middleRows(a, b - a),
                                       h->root_to_cloud, icp);
      if (symmetric_alignment_error(m, fit.transform) > 0.1 * m.diameter) return;
      roots[k] = h->root_score;
      rings[k] = h->ring_score;
    });
    std::vector<double> good_roots, good_rings;
    for (std::size_t k = 0; k < seeds.size(); ++k)
      if (roots[k] >= 0.0) good_roots.push_back(roots[k]), good_rings.push_back(rings[k]);
    // Structure recognition's node test: the priors' own patches in the scan, at the true pose.
    std::vector<double> node_sim(static_cast<std::size_t>(m.priors.size()), -1.0), node_skew(node_sim.size(), -1.0);
    const int node_min = std::max(o.hypothesis.min_points, static_cast<int>(std::ceil(o.structure.min_sample_fraction * std::min<double>(m.priors.options.subsample_count, expected))));
    tbb::parallel_for(std::int32_t{0}, m.priors.size(), [&](std::int32_t j) {
      const CloudPatch c = construct_cloud_patch(cv, m.priors.samples.row(j).transpose(), m.priors.sample_normals.row(j).transpose(),
                                                 m.priors.delta, o.hypothesis.alpha_degrees, m.priors.options.omega, node_min);
      if (!c.has_signature()) return;
      const SignatureMatch sm = comparator.compare(m.descriptors.row(j).transpose(), c.signature);
      node_sim[static_cast<std::size_t>(j)] = sm.similarity;
      node_skew[static_cast<std::size_t>(j)] = sm.skew_distance;
    });
    std::vector<double> sims, skews;
    for (std::size_t j = 0; j < node_sim.size(); ++j)
      if (node_sim[j] >= 0.0) sims.push_back(node_sim[j]), skews.push_back(node_skew[j]);
    if (sims.size() >= 10) {
      m.tol_node = quantile(sims, o.node_quantile);
      m.max_skew = quantile(skews, 1.0 - o.node_quantile);
    }
    m.calibration_seeds = static_cast<std::int32_t>(seeds.size());
    m.calibration_matches = static_cast<std::int32_t>(good_roots.size());
    if (good_roots.size() >= 5) {
      m.tol_root = median(good_roots);
      m.tol_ring = median(good_rings);
    } else {
      // Too few correct matches even on a clean scan (e.g. a sphere, whose every patch fits
      // anywhere): accept what any root gives and let structure recognition decide.
      m.tol_root = 1e-3;
      m.tol_ring = 1e-3;
    }
  });
  progress.step(1.0, "tolerances calibrated");
}

}  // namespace infermod
