#include "infermod/priors/analyze_template.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/priors/feature_weight.h"
#include "infermod/priors/moment_signature.h"
#include "infermod/priors/occlusion_weight.h"
#include "infermod/priors/patch_extraction.h"
#include "infermod/priors/patch_subsampling.h"
#include "infermod/sampling/uniform_sampling.h"
#include "infermod/spatial/ray_caster.h"
#include "infermod/base/random.h"

namespace infermod {
namespace {

class Clock {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// fn(i) for i in [0, n) on all threads, in blocks; progress (fraction lo..hi) between blocks.
template <typename Fn>
void parallel_blocks(std::int32_t n, Progress& progress, double lo, double hi, const char* message, Fn&& fn) {
  const std::int32_t block = 256;
  for (std::int32_t start = 0; start < n; start += block) {
    progress.step(lo + (hi - lo) * start / std::max(n, 1), message);
    const std::int32_t end = std::min(n, start + block);
    tbb::parallel_for(tbb::blocked_range<std::int32_t>(start, end, 1), [&](const tbb::blocked_range<std::int32_t>& r) {
      for (std::int32_t i = r.begin(); i != r.end(); ++i) fn(i);
    });
  }
}

template <typename T>
void flatten(const std::vector<std::vector<T>>& parts, std::vector<std::int64_t>& offsets, std::vector<T>& out) {
  offsets.assign(parts.size() + 1, 0);
  for (std::size_t i = 0; i < parts.size(); ++i) offsets[i + 1] = offsets[i] + static_cast<std::int64_t>(parts[i].size());
  out.clear();
  out.reserve(static_cast<std::size_t>(offsets.back()));
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
}

}  // namespace

void validate_analysis_options(const TemplateAnalysisOptions& o) {
  INFERMOD_CHECK(std::isfinite(o.delta) && o.delta >= 0.0, "delta must be >= 0 (0 = a fraction of the diagonal), got " << o.delta);
  INFERMOD_CHECK(std::isfinite(o.delta_fraction) && o.delta_fraction > 0.0,
                 "delta_fraction must be > 0, got " << o.delta_fraction);
  INFERMOD_CHECK(std::isfinite(o.alpha_degrees) && o.alpha_degrees > 0.0 && o.alpha_degrees <= 180.0,
                 "alpha must be within (0, 180] degrees, got " << o.alpha_degrees);
  INFERMOD_CHECK(o.omega >= 1 && o.omega <= 16, "omega must be within [1, 16], got " << o.omega);
  INFERMOD_CHECK(o.sample_count >= 0, "sample count must be >= 0 (0 = from the spacing), got " << o.sample_count);
  INFERMOD_CHECK(std::isfinite(o.sample_spacing) && o.sample_spacing >= 0.0,
                 "sample spacing must be >= 0 (0 = delta), got " << o.sample_spacing);
  INFERMOD_CHECK(o.sample_iterations >= 0, "sample relaxation iterations must be >= 0, got " << o.sample_iterations);
  INFERMOD_CHECK(o.subsample_count >= 1, "sub-sample count must be >= 1, got " << o.subsample_count);
  INFERMOD_CHECK(o.subsample_iterations >= 0, "sub-sample relaxation iterations must be >= 0, got " << o.subsample_iterations);
  INFERMOD_CHECK(std::isfinite(o.feature_angle_degrees) && o.feature_angle_degrees >= 0.0 && o.feature_angle_degrees <= 180.0,
                 "feature angle must be within [0, 180] degrees, got " << o.feature_angle_degrees);
  INFERMOD_CHECK(o.occlusion_rays >= 1, "occlusion rays must be >= 1, got " << o.occlusion_rays);
  INFERMOD_CHECK(std::isfinite(o.tau_scale) && o.tau_scale >= 1.0, "tau_scale must be >= 1, got " << o.tau_scale);
  INFERMOD_CHECK(o.max_ring >= 0 && o.max_ring <= 8, "ring size must be within [0, 8], got " << o.max_ring);
}

TemplatePriors analyze_template(const Points& vertices, const Faces& faces, const TemplateAnalysisOptions& options,
                                Progress& progress) {
  validate_analysis_options(options);
  Clock clock, total;
  TemplatePriors out;
  out.options = options;
  progress.step(0.0, "preparing the template");
  const SurfaceMesh mesh = build_surface_mesh(vertices, faces);
  INFERMOD_CHECK(mesh.diagonal > 0.0, "the template mesh has no extent (all vertices coincide)");
  out.diagonal = mesh.diagonal;
  out.area = mesh.total_area;
  out.delta = options.delta > 0.0 ? options.delta : options.delta_fraction * mesh.diagonal;
  if (out.delta > mesh.diagonal) out.delta = mesh.diagonal, out.delta_clamped = true;
  const RayCaster caster(vertices, faces);
  out.timings.prepare = clock.lap();

  // Algorithm 1, line 2: UniformSampleModel.
  UniformSamplingOptions sampling;
  sampling.count = options.sample_count;
  sampling.spacing = options.sample_spacing > 0.0 ? options.sample_spacing : out.delta;
  sampling.seed = options.seed;
  sampling.relaxation.iterations = options.sample_iterations;
  struct Sub : Progress {  // maps the relaxation's fraction into 0.02..0.2 of the whole
    Progress& outer;
    explicit Sub(Progress& o) : outer(o) {}
    void report(double f, const std::string& m) override { outer.report(0.02 + 0.18 * f, m); }
    bool cancelled() override { return outer.cancelled(); }
  } sub(progress);
  SurfaceSamples samples = uniform_sample_mesh(mesh, sampling, sub);
  const std::int32_t n = samples.size();
  out.samples = samples.positions;
  out.sample_faces = samples.faces;
  out.sample_normals.resize(n, 3);
  for (std::int32_t i = 0; i < n; ++i) out.sample_normals.row(i) = mesh.face_normals.row(samples.faces[static_cast<std::size_t>(i)]);
  out.timings.sampling = clock.lap();

  // Line 5: ConstructShapePrior (Eq. 3.1).
  const PatchExtractor extractor(mesh, out.delta, options.alpha_degrees);
  std::vector<std::vector<std::int32_t>> patches(static_cast<std::size_t>(n));
  parallel_blocks(n, progress, 0.2, 0.35, "extracting patches", [&](std::int32_t i) {
    patches[static_cast<std::size_t>(i)] = extractor.extract(out.samples.row(i).transpose(), out.sample_normals.row(i).transpose());
  });
  out.timings.patches = clock.lap();

  // Line 6: UniformSubsamplePatch (inside the support sphere).
  PatchSubsamplingOptions subopt;
  subopt.count = options.subsample_count;
  subopt.iterations = options.subsample_iterations;
  std::vector<PointsD> subs(static_cast<std::size_t>(n));
  std::vector<PointsD> sub_normals(static_cast<std::size_t>(n));
  parallel_blocks(n, progress, 0.35, 0.7, "sub-sampling patches", [&](std::int32_t i) {
    SurfaceSamples s = subsample_patch(mesh, patches[static_cast<std::size_t>(i)], out.samples.row(i).transpose(),
                                       samples.faces[static_cast<std::size_t>(i)], out.delta, subopt,
                                       derive_seed(options.seed, static_cast<std::uint64_t>(i)));
    PointsD& normals = sub_normals[static_cast<std::size_t>(i)];
    normals.resize(s.size(), 3);
    for (std::int32_t k = 0; k < s.size(); ++k) normals.row(k) = mesh.face_normals.row(s.faces[static_cast<std::size_t>(k)]);
    subs[static_cast<std::size_t>(i)] = std::move(s.positions);
  });
  out.timings.subsampling = clock.lap();

  // Lines 7-8: NormalizePatch, BuildSignature.
  out.frames.resize(static_cast<std::size_t>(n));
  out.signatures.resize(n, moment_count(options.omega));
  parallel_blocks(n, progress, 0.7, 0.75, "moment signatures", [&](std::int32_t i) {
    const PointsD& s = subs[static_cast<std::size_t>(i)];
    out.frames[static_cast<std::size_t>(i)] = canonical_frame(s);
    out.signatures.row(i) = moment_signature(apply_frame(out.frames[static_cast<std::size_t>(i)], s), options.omega).transpose();
  });
  out.subsample_offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::int32_t i = 0; i < n; ++i)
    out.subsample_offsets[static_cast<std::size_t>(i) + 1] = out.subsample_offsets[static_cast<std::size_t>(i)] + subs[static_cast<std::size_t>(i)].rows();
  out.subsamples.resize(out.subsample_offsets.back(), 3);
  out.subsample_normals.resize(out.subsample_offsets.back(), 3);
  for (std::int32_t i = 0; i < n; ++i) {
    const auto at = out.subsample_offsets[static_cast<std::size_t>(i)];
    const auto rows = subs[static_cast<std::size_t>(i)].rows();
    out.subsamples.middleRows(at, rows) = subs[static_cast<std::size_t>(i)];
    out.subsample_normals.middleRows(at, rows) = sub_normals[static_cast<std::size_t>(i)];
  }
  out.timings.signatures = clock.lap();

  // Line 9: FindFeatureDensityProperty (Eq. 3.5).
  std::vector<char> is_feature(mesh.edges.size(), 0);
  for (const std::int32_t e : feature_edges(mesh, options.feature_angle_degrees)) is_feature[static_cast<std::size_t>(e)] = 1;
  out.feature_lengths.resize(n);
  parallel_blocks(n, progress, 0.75, 0.8, "feature weights", [&](std::int32_t i) {
    out.feature_lengths[i] = patch_feature_length(mesh, is_feature, patches[static_cast<std::size_t>(i)], out.samples.row(i).transpose(), out.delta);
  });
  out.feature_weights = feature_density_weights(out.feature_lengths);
  flatten(patches, out.patch_offsets, out.patch_faces);
  out.timings.features = clock.lap();

  // Line 10: FindAmbientOcclusionProperty (Eq. 3.6).
  OcclusionOptions occ;
  occ.rays = options.occlusion_rays;
  occ.tau_scale = options.tau_scale;
  struct OccProgress : Progress {
    Progress& outer;
    explicit OccProgress(Progress& o) : outer(o) {}
    void report(double f, const std::string& m) override { outer.report(0.8 + 0.15 * f, m); }
    bool cancelled() override { return outer.cancelled(); }
  } occ_progress(progress);
  out.occlusion_weights = occlusion_weights(caster, mesh, out.samples, occ, occ_progress);
  out.timings.occlusion = clock.lap();

  // Line 13: BuildNeighborGraph.
  progress.step(0.95, "neighbor graph");
  out.graph = build_neighbor_graph(out.samples, out.frames, out.delta, options.max_ring);
  out.timings.graph = clock.lap();

  // Not in Algorithm 1: the symmetries under which poses of this template are equal (issue 18).
  progress.step(0.97, "symmetries");
  out.symmetries = detect_symmetries(vertices, faces);
  out.timings.symmetry = clock.lap();
  out.timings.total = total.lap();
  progress.step(1.0, "template analyzed");
  return out;
}

}  // namespace infermod
