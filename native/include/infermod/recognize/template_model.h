#pragma once
// A template made ready for recognition: outward-wound mesh, its priors (Algorithm 1), the
// priors that may start a match (Eq. 3.7 can only pass where w_feat * w_occl is high enough),
// and dense oriented samples for whole-object ICP, verification and point removal.
#include <memory>
#include <string>

#include "infermod/geometry/mesh.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/prior_library.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

struct TemplateModelOptions {
  TemplateAnalysisOptions analysis;  ///< Algorithm 1 (delta, alpha, omega, sample counts)
  std::int32_t dense_samples = 3000; ///< oriented surface samples for ICP and verification; >= 100
  /// Priors whose w_feat * w_occl is below this fraction of the template's largest are never
  /// tried as roots: Eq. 3.7 scales the similarity (at most 1) by that product, so they cannot
  /// pass a tolerance above it. In [0, 1].
  double min_root_weight = 0.05;
  /// Cap the template's holes (boundary loops, e.g. the Stanford bunny's base) with a fan around
  /// each loop's centroid and sample the caps, so that every reconstructed solid comes out
  /// closed. The caps are not analyzed (their creases would count as features).
  bool fill_holes = true;
  /// Beyond the dissertation: when the scene cloud's density is known, the support radius grows
  /// (never shrinks) until a fully seen patch holds this many cloud points, so that sparse scans
  /// still give patches with enough points to describe (at most max_delta_fraction of the
  /// diagonal). 0 keeps delta as analysis gives it.
  double min_patch_points = 0.0;
  double max_delta_fraction = 0.15;
};

struct TemplateModel {
  std::string name;
  Mesh mesh;                    ///< counter-clockwise seen from outside (flipped when the file was wound inward)
  bool winding_flipped = false; ///< true when the file's faces were wound inward (negative signed volume)
  int holes_filled = 0;         ///< boundary loops of the template closed for its solids (fill_boundary_loops)
  Mesh closed_mesh;             ///< mesh with those loops closed (the solids' fallback, object_solid.h)
  PointsD cap_samples;          ///< oriented samples on those caps (template coordinates), added to every solid
  PointsD cap_normals;
  TemplatePriors priors;
  bool priors_reused = false;   ///< priors came from the PriorLibrary cache
  Indices root_candidates;      ///< priors allowed as roots, by decreasing w_feat * w_occl
  Eigen::MatrixXd descriptors;  ///< per prior, its signature followed by its sub-samples' normal moments (patch_descriptor.h)
  std::vector<Indices> adjacency;  ///< per prior, its graph neighbors in increasing order
  PointsD dense;                ///< #D by 3 surface samples (template coordinates)
  PointsD dense_normals;        ///< their outward unit normals
  std::shared_ptr<const KdTree> dense_tree;  ///< over dense
  double dense_spacing = 0.0;   ///< typical distance between neighboring dense samples (sqrt(area / count))
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero(), box_max = Eigen::Vector3d::Zero();
  double diameter = 0.0;        ///< bounding-box diagonal
  double tol_root = 0.0;        ///< starting tolerances (calibrate_tolerances, or given)
  double tol_ring = 0.0;
  double tol_node = 0.0;        ///< structure recognition: a node with data matches when s(p, c) >= this (0 = StructureOptions')
  double max_skew = 0.0;        ///< structure recognition: skew limit (0 = StructureOptions')
  std::int32_t calibration_seeds = 0;    ///< seeds tried on the template's own synthetic scan
  std::int32_t calibration_matches = 0;  ///< of those, correct hypotheses (their scores set the tolerances)
  bool calibration_cached = false;       ///< the calibration came from the calibration cache (calibration_cache.h)
  double analysis_seconds = 0.0;
};

/// Flips every face when the signed volume of the mesh, with its boundary loops closed, is
/// negative (faces wound inward, as in the Stanford bunny's bun_zipper.ply), so that face
/// normals point out of the object; an open sheet counts as the solid its loops close. Returns
/// whether it flipped. Recognition compares cloud normals (pointing at the scanner, i.e. out
/// of objects) with template normals, so an inward template could never match.
bool orient_mesh_outward(Mesh& mesh);

/// Closes every simple boundary loop of mesh with a triangle fan around the loop's centroid,
/// wound to match the faces around it. Returns the number of loops closed.
int fill_boundary_loops(Mesh& mesh);

/// Prepares a template: validates the mesh, orients it outward, analyzes it (through library
/// when given: an unchanged template is not analyzed again) and samples it densely.
/// Throws Error for an empty name, an invalid or empty mesh, or bad options.
/// cloud_density (points per unit area, measure_cloud_density; 0 = unknown) sets the support
/// radius as TemplateModelOptions::min_patch_points says.
TemplateModel prepare_template(const std::string& name, Mesh mesh, const TemplateModelOptions& options,
                               PriorLibrary* library = nullptr, Progress& progress = no_progress(), double cloud_density = 0.0);

/// The support radius prepare_template analyzes with: the analysis options' delta (or
/// delta_fraction x diagonal), raised to sqrt(min_patch_points / (pi density)) when the cloud is
/// sparser than that, and capped at max_delta_fraction x diagonal.
double support_radius_for(const Mesh& mesh, const TemplateModelOptions& options, double cloud_density);

}  // namespace infermod
