#pragma once
// Phase I, setup (Algorithm 1; Ch. III B.1, Ch. IV B.1): a template mesh analyzed into priors:
// evenly spread samples, one patch per sample with its sub-samples, canonical frame, moment
// signature, feature and occlusion weights, and the neighbor graph.
#include <cstdint>
#include <string>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/priors/canonical_frame.h"
#include "infermod/priors/neighbor_graph.h"
#include "infermod/priors/symmetry_detection.h"

namespace infermod {

/// Parameters of the template analysis; lengths of 0 take the default fraction of the template's
/// bounding-box diagonal. The defaults are the dissertation's where it gives one.
struct TemplateAnalysisOptions {
  double delta = 0.0;             ///< support radius delta (length); 0 = delta_fraction * diagonal
  double delta_fraction = 0.05;   ///< delta as a fraction of the bounding-box diagonal when delta is 0
  double alpha_degrees = 95.0;    ///< support angle alpha of Eq. 3.1 (degrees)
  int omega = 5;                  ///< moment order: moments with 1 <= p+q+r <= omega (Eq. 3.3), 55 numbers
  std::int32_t sample_count = 0;  ///< number of priors; 0 = from sample_spacing
  double sample_spacing = 0.0;    ///< target sample spacing (length) when sample_count is 0; 0 = delta
  int sample_iterations = 20;     ///< App. A relaxation passes for the samples (0 = random placement)
  std::int32_t subsample_count = 100;  ///< sub-samples per patch (N of Eq. 3.2)
  int subsample_iterations = 10;       ///< App. A relaxation passes for the sub-samples
  double feature_angle_degrees = 45.0;  ///< dihedral angle above which an edge is a feature (Eq. 3.5)
  int occlusion_rays = 256;        ///< Hammersley directions per sample (Eq. 3.6)
  double tau_scale = 1.0;          ///< tau in units of half the diagonal (the bounding sphere; >= 1)
  int max_ring = 2;                ///< ring sizes stored in the graph (Eq. 3.9 uses 0..2)
  std::uint64_t seed = 1;          ///< every random choice derives from this seed
};

/// Wall-clock seconds per stage of analyze_template.
struct AnalysisTimings {
  double prepare = 0.0;     ///< mesh adjacency, ray-casting structure
  double sampling = 0.0;    ///< UniformSampleModel (placement + relaxation)
  double patches = 0.0;     ///< ConstructShapePrior (Eq. 3.1)
  double subsampling = 0.0; ///< UniformSubsamplePatch
  double signatures = 0.0;  ///< NormalizePatch + BuildSignature (Eqs. 3.2-3.3)
  double features = 0.0;    ///< feature-density weights (Eq. 3.5)
  double occlusion = 0.0;   ///< ambient-occlusion weights (Eq. 3.6)
  double graph = 0.0;       ///< BuildNeighborGraph
  double symmetry = 0.0;    ///< detect_symmetries (not part of Algorithm 1)
  double total = 0.0;
};

/// The analyzed template: one prior per sample (Fig. 18).
struct TemplatePriors {
  TemplateAnalysisOptions options;  ///< as given
  double delta = 0.0;               ///< the support radius used (length)
  double diagonal = 0.0;            ///< bounding-box diagonal of the template
  double area = 0.0;                ///< surface area of the template
  /// True when delta was larger than the diagonal and was reduced to it: a sphere of radius
  /// diagonal around any surface point already holds the whole template, so patches and graph
  /// are the same, only the recorded delta differs.
  bool delta_clamped = false;

  PointsD samples;                   ///< #S by 3 sample positions mu
  PointsD sample_normals;            ///< #S by 3 unit normals n_mu (of the face each sample lies on)
  std::vector<std::int32_t> sample_faces;  ///< #S faces the samples lie on
  /// Patch faces (Eq. 3.1), concatenated: patch i is patch_faces[patch_offsets[i] .. patch_offsets[i+1]).
  std::vector<std::int64_t> patch_offsets;
  std::vector<std::int32_t> patch_faces;
  /// Sub-samples (template coordinates), concatenated the same way.
  std::vector<std::int64_t> subsample_offsets;
  PointsD subsamples;
  PointsD subsample_normals;           ///< unit normals of the faces the sub-samples lie on (rows as subsamples)
  std::vector<CanonicalFrame> frames;  ///< T_p->n per prior
  Eigen::MatrixXd signatures;          ///< #S by moment_count(omega), Eq. 3.3
  Eigen::VectorXd feature_lengths;     ///< summed feature-edge length in each patch
  Eigen::VectorXd feature_weights;     ///< w_feat, Eq. 3.5
  Eigen::VectorXd occlusion_weights;   ///< w_occl, Eq. 3.6
  NeighborGraph graph;
  Symmetries symmetries;               ///< rotations mapping the template onto itself (detect_symmetries, default options; tests not kept)
  AnalysisTimings timings;

  std::int32_t size() const { return static_cast<std::int32_t>(samples.rows()); }
};

/// Validates options (Error naming the bad field).
void validate_analysis_options(const TemplateAnalysisOptions& options);

/// Runs Algorithm 1 on one template: uniform samples (App. A), and per sample its patch
/// (Eq. 3.1), sub-samples inside the support sphere, canonical frame, moment signature
/// (Eqs. 3.2-3.3), feature-density weight (Eq. 3.5) and ambient-occlusion weight (Eq. 3.6); then
/// the neighbor graph; then the template's symmetries (detect_symmetries). Work is spread over threads (TBB); the result depends only on the inputs
/// and options.seed, never on the thread count. Progress is reported per stage.
/// Degenerate input: zero-area faces are ignored (never sampled, never in a patch); vertices at
/// identical positions are welded for adjacency; samples do not walk across non-manifold edges
/// (which count as feature edges); a delta larger than the template is clamped (delta_clamped).
/// Throws Error for an empty mesh, a mesh without area, invalid indices or coordinates, or bad
/// options; Cancelled when progress asks.
TemplatePriors analyze_template(const Points& vertices, const Faces& faces, const TemplateAnalysisOptions& options = {},
                                Progress& progress = no_progress());

}  // namespace infermod
