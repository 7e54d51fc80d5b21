// The option table's contents: every Reconstruct option, stage by stage, with its field, range
// and one line of meaning. The fields' own comments (the stages' headers) say the same.
#include "reconstruct/detail/option_entry.h"

namespace infermod::detail {
namespace {

#define FIELD(path) [](auto& o) -> auto& { return o.path; }

std::vector<Entry> template_entries() {
  return {
      real("templates.delta", FIELD(templates.analysis.delta), at_least(0), "support radius delta (length); 0 = delta_fraction x each template's diagonal"),
      real("templates.delta_fraction", FIELD(templates.analysis.delta_fraction), half_open(0, 1), "delta as a fraction of each template's bounding-box diagonal"),
      real("templates.alpha", FIELD(templates.analysis.alpha_degrees), half_open(0, 180), "support angle of Eq. 3.1 in degrees, for template and cloud patches"),
      integer("templates.omega", FIELD(templates.analysis.omega), closed(1, 8), "moment order of the signatures (Eq. 3.3)"),
      integer("templates.priors", FIELD(templates.analysis.sample_count), at_least(0), "priors per template (Algorithm 1's samples); 0 = from sample_spacing"),
      real("templates.sample_spacing", FIELD(templates.analysis.sample_spacing), at_least(0), "spacing of the priors when priors is 0 (length); 0 = delta"),
      integer("templates.sample_iterations", FIELD(templates.analysis.sample_iterations), at_least(0), "relaxation passes of the priors' samples (App. A)"),
      integer("templates.subsamples", FIELD(templates.analysis.subsample_count), at_least(1), "sub-samples per patch (N of Eq. 3.2)"),
      integer("templates.subsample_iterations", FIELD(templates.analysis.subsample_iterations), at_least(0), "relaxation passes of the sub-samples"),
      real("templates.feature_angle", FIELD(templates.analysis.feature_angle_degrees), closed(0, 180), "dihedral angle above which an edge is a feature (Eq. 3.5), degrees"),
      integer("templates.occlusion_rays", FIELD(templates.analysis.occlusion_rays), at_least(1), "directions per sample of the occlusion weight (Eq. 3.6)"),
      real("templates.tau_scale", FIELD(templates.analysis.tau_scale), at_least(1), "tau of Eq. 3.6 in units of half the diagonal"),
      integer("templates.max_ring", FIELD(templates.analysis.max_ring), closed(0, 8), "ring sizes stored in the prior graph (search.ring uses up to 2)"),
      integer("templates.dense_samples", FIELD(templates.dense_samples), at_least(100), "oriented surface samples for ICP, verification and removal"),
      real("templates.min_root_weight", FIELD(templates.min_root_weight), closed(0, 1), "priors whose w_feat x w_occl is below this share of the largest never start a match"),
      flag("templates.fill_holes", FIELD(templates.fill_holes), "cap the template's holes so that every solid comes out closed"),
      real("templates.min_patch_points", FIELD(templates.min_patch_points), at_least(0), "grow delta until a fully seen patch holds this many cloud points; 0 = keep delta"),
      real("templates.max_delta_fraction", FIELD(templates.max_delta_fraction), half_open(0, 1), "... but to at most this fraction of the diagonal"),
  };
}

std::vector<Entry> prepare_entries() {
  return {
      integer("prepare.normal_neighbors", FIELD(prepare.normal_neighbors), closed(3, 1000), "k of the PCA normals estimated for a cloud that has none"),
      point("prepare.viewpoint", FIELD(prepare.viewpoint), "scanner position of a single-view cloud; none = the cloud's own (PCD VIEWPOINT)"),
      flag("prepare.use_viewpoint", FIELD(prepare.use_viewpoint), "judge a single view by what its scanner could see (false: as several views)"),
      real("prepare.visibility_cell_spacings", FIELD(prepare.visibility.cell_spacings), above(0), "single view: depth-map cell side in mean point spacings"),
      real("prepare.max_incidence_degrees", FIELD(prepare.max_incidence_degrees), half_open(0, 90), "single view: points seen more obliquely (mixed pixels at depth edges) are not recognized from; 90 = all"),
      real("prepare.visibility_max_off_axis", FIELD(prepare.visibility.max_off_axis_degrees), half_open(0, 85), "single view: directions farther off the view axis are not mapped (degrees)"),
      integer("prepare.empty_gap_cells", FIELD(prepare.visibility.empty_gap_cells), at_least(-1), "single view: a direction with no return this many cells around was looked through; -1 = unknown"),
      real("prepare.max_patch_points", FIELD(prepare.max_patch_points), at_least(0), "thin a denser cloud to about this many points per support disc of the smallest template; 0 = every point"),
      real("prepare.thin_above", FIELD(prepare.thin_above), at_least(1), "... when it is more than this many times denser than that"),
      real("prepare.noise", FIELD(prepare.noise), any(), "sigma of the position noise (length); < 0 = measured, 0 = none"),
      real("prepare.noise_floor_fraction", FIELD(prepare.noise_floor_fraction), at_least(0), "a measured sigma below this fraction of the smallest delta counts as none"),
      real("prepare.noise_distance_sigmas", FIELD(prepare.noise_distance_sigmas), at_least(0), "with noise, every distance test is at least this many sigmas"),
      real("prepare.noise_normal_sigmas", FIELD(prepare.noise_normal_sigmas), above(0), "with noise, normals are estimated over this many sigmas"),
      real("prepare.noise_smoothing_sigmas", FIELD(prepare.noise_smoothing_sigmas), at_least(0), "... and points projected onto their local planes over this many; 0 = not projected"),
      real("prepare.noise_after_smoothing", FIELD(prepare.noise_after_smoothing), half_open(0, 1), "share of the sigma the tests allow for after that projection"),
      real("prepare.sparse_normal_points", FIELD(prepare.sparse_normal_points), at_least(0), "fewer points than this per disc of the smallest delta: adaptive-neighborhood normals; 0 = never"),
      choice<GroundRemoval>("prepare.ground", FIELD(prepare.ground), {{"auto", GroundRemoval::Auto}, {"on", GroundRemoval::On}, {"off", GroundRemoval::Off}},
                            "remove the dominant plane (the floor or table): auto = when it holds ground_min_fraction of the points"),
      real("prepare.ground_min_fraction", FIELD(prepare.ground_min_fraction), closed(0, 1), "auto removes the plane when it holds this share of the points"),
      real("prepare.ground_distance_fraction", FIELD(prepare.ground_distance_fraction), above(0), "plane inlier distance, fraction of the smallest delta"),
  };
}

std::vector<Entry> calibrate_entries() {
  return {
      integer("calibrate.views", FIELD(calibrate.views), at_least(1), "views of each template's synthetic scan"),
      integer("calibrate.resolution", FIELD(calibrate.resolution), at_least(8), "rays per side of each view"),
      integer("calibrate.max_seeds", FIELD(calibrate.max_seeds), at_least(1), "seeds scored on the scan"),
      integer("calibrate.min_matches", FIELD(calibrate.min_matches), at_least(1), "fewer correct seeds: the tolerances fall to fallback_tolerance"),
      real("calibrate.correct_fraction", FIELD(calibrate.correct_fraction), above(0), "a seed is correct when its root fit lies on the template within this fraction of the diameter"),
      real("calibrate.fallback_tolerance", FIELD(calibrate.fallback_tolerance), half_open(0, 1), "tol_root and tol_ring without enough correct seeds"),
      real("calibrate.node_quantile", FIELD(calibrate.node_quantile), closed(0, 1), "Algorithm 3's node test matches at this quantile of the priors' own similarities"),
  };
}

std::vector<Entry> search_entries() {
  return {
      integer("search.ring", FIELD(search.ring), closed(0, 2), "r_max of Eq. 3.9; 0 = the root alone decides"),
      integer("search.min_points", FIELD(search.min_points), at_least(3), "a seed patch needs at least this many points"),
      real("search.min_point_fraction", FIELD(search.min_point_fraction), closed(0, 1), "... and this share of what a fully seen patch holds"),
      integer("search.roots_per_seed", FIELD(search.roots_per_seed), at_least(1), "templates per seed whose best root gets an alignment and a ring test"),
      flag("search.search_alignments", FIELD(search.search_alignments), "try the axis flips and spins a canonical frame leaves open (false: Eq. 3.10's one alignment)"),
      real("search.spin_ratio", FIELD(search.spin_ratio), closed(0, 1), "spin a patch whose second variance exceeds this share of its first"),
      integer("search.spin_steps", FIELD(search.spin_steps), at_least(1), "... in this many steps"),
      real("search.support_distance_fraction", FIELD(search.support_distance_fraction), above(0), "pose support distance, fraction of delta"),
      real("search.min_support_distance", FIELD(search.min_support_distance), at_least(0), "... but at least this (length); 0 = one mean point spacing"),
      integer("search.coarse_support_samples", FIELD(search.coarse_support_samples), at_least(1), "template samples scoring each alignment while choosing"),
      real("search.min_support", FIELD(search.min_support), closed(0, 1), "a hypothesis needs this pose support"),
      real_list("search.scales", FIELD(search.scales), above(0), false, "instance scales searched (concentric spheres, Example 13)"),
      real("search.kappa", FIELD(search.kappa), above(0), "similarity s(p, c) = exp(-d / kappa) (Eqs. 3.4, 3.7, 3.9)"),
      flag("search.sign_flips", FIELD(search.sign_flips), "compare descriptors under the 4 proper axis flips (false: the one canonical frame)"),
      real("search.normal_weight", FIELD(search.normal_weight), at_least(0), "weight of the normal moments in the descriptor distance; 0 = the moment signature alone"),
      real("search.tol_root", FIELD(search.tol_root), at_least(0), "starting tol_root of every template; 0 = each template's calibrated value"),
      real("search.tol_ring", FIELD(search.tol_ring), at_least(0), "starting tol_ring; 0 = calibrated"),
      real("search.tolerance_step", FIELD(search.tolerance_step), open(0, 1), "tolerances drop by this share per step"),
      real("search.tried_fraction", FIELD(search.tried_fraction), half_open(0, 1), "a step comes when this share of the active points was tried without a match"),
      real("search.tried_radius_fraction", FIELD(search.tried_radius_fraction), at_least(0), "points within this fraction of the smallest delta of a seed count as tried with it"),
      real("search.tolerance_floor", FIELD(search.tolerance_floor), half_open(0, 1), "the search stops when the tolerances fall below this share of their start"),
      integer("search.idle_steps", FIELD(search.idle_steps), at_least(0), "... or after this many tolerance steps in a row that found nothing; 0 = only at the floor (as with structure.estimate_scale)"),
      integer("search.seeds_per_batch", FIELD(search.seeds_per_batch), at_least(1), "seeds searched in parallel before their hypotheses are tried in order"),
      integer("search.min_active_points", FIELD(search.min_active_points), at_least(0), "stop with fewer points left; 0 = what the smallest template would show"),
      integer("search.max_objects", FIELD(search.max_objects), at_least(0), "stop after this many objects; 0 = no limit"),
      real("search.repeat_distance_fraction", FIELD(search.repeat_distance_fraction), at_least(0), "a hypothesis starting this near (fraction of the diameter) a failed one is skipped; 0 = try all"),
      real("search.repeat_angle_degrees", FIELD(search.repeat_angle_degrees), at_least(0), "... and turned less than this from it"),
      real("search.octree_leaf_deltas", FIELD(search.octree_leaf_deltas), above(0), "seed octree leaves span this many smallest deltas (Fig. 19)"),
  };
}

std::vector<Entry> structure_entries() {
  return {
      integer("structure.coarse_icp_iterations", FIELD(structure.coarse_icp_iterations), at_least(0), "whole-template ICP from the root's alignment before the walk; 0 = none"),
      integer("structure.coarse_icp_samples", FIELD(structure.coarse_icp_samples), at_least(1), "... on about this many template samples for a patch hypothesis"),
      integer("structure.voted_icp_samples", FIELD(structure.voted_icp_samples), at_least(1), "... and this many for a voted pose"),
      real("structure.min_object_support", FIELD(structure.min_object_support), closed(0, 1), "pose support the coarse pose needs before the walk"),
      real("structure.root_support_fraction", FIELD(structure.root_support_fraction), at_least(0), "the root's alignment needs this share of it first (loose test); 0 = no test"),
      real("structure.precheck_fraction", FIELD(structure.precheck_fraction), closed(0, 1), "the coarse pose must pass this share of the acceptance tests; 0 = no check"),
      integer("structure.precheck_stride", FIELD(structure.precheck_stride), at_least(1), "... judged on every this-th cloud point"),
      real("structure.min_sample_fraction", FIELD(structure.min_sample_fraction), half_open(0, 1), "a node has data when its cloud patch holds this share of a fully seen one (Algorithm 3)"),
      real("structure.max_skew_distance", FIELD(structure.max_skew_distance), above(0), "skew limit of a node's data, unless calibrated"),
      real("structure.match_similarity", FIELD(structure.match_similarity), closed(0, 1), "a node with data matches at this similarity, unless calibrated"),
      real("structure.max_contradiction_fraction", FIELD(structure.max_contradiction_fraction), closed(0, 1), "the object fails when more of its nodes with data contradict; 0 = at the first"),
      integer("structure.min_evidence_nodes", FIELD(structure.min_evidence_nodes), at_least(0), "... counted once this many nodes had data"),
      integer("structure.patch_icp_iterations", FIELD(structure.patch_icp_iterations), at_least(1), "ICP iterations per fitted patch during the walk"),
      integer("structure.min_fitted_patches", FIELD(structure.min_fitted_patches), at_least(0), "a patch hypothesis needs this many fitted patches"),
      real("structure.icp_distance_fraction", FIELD(structure.icp_distance_fraction), above(0), "ICP ignores pairs farther than this fraction of delta (the dissertation: 20%)"),
      real("structure.icp_initial_fraction", FIELD(structure.icp_initial_fraction), above(0), "... except in the first iterations from a root alignment"),
      integer("structure.object_icp_iterations", FIELD(structure.object_icp_iterations), at_least(0), "whole-template ICP after the patch-center fit; 0 = none"),
      flag("structure.estimate_scale", FIELD(structure.estimate_scale), "refine each object's scale (else the matched sphere's)"),
  };
}

std::vector<Entry> verify_entries() {
  return {
      real("verify.min_coverage", FIELD(verify.min_coverage), closed(0, 1), "share of the template's surface its explained points must cover"),
      real("verify.min_purity", FIELD(verify.min_purity), closed(0, 1), "share of the points in its box near its surface it must explain"),
      real("verify.max_violation_ratio", FIELD(verify.max_violation_ratio), at_least(0), "observed points deep inside it, at most this many per explained point"),
      real("verify.fit_distance_fraction", FIELD(verify.fit_distance_fraction), above(0), "a point is explained within this fraction of delta of the posed surface"),
      real("verify.fit_ground_sigmas", FIELD(verify.fit_ground_sigmas), at_least(0), "... or within this many of the removed floor's spread sigmas, if farther; 0 = not"),
      real("verify.inside_depth_fraction", FIELD(verify.inside_depth_fraction), above(0), "a point deeper inside than this fraction of delta is a violation"),
      real("verify.purity_shell_fraction", FIELD(verify.purity_shell_fraction), at_least(0), "purity counts the box's points within this fraction of delta of the surface, or inside; 0 = the whole box"),
      real("verify.min_visible_coverage", FIELD(verify.min_visible_coverage), closed(0, 1), "single view: or cover this share of what its scanner could see of it ..."),
      real("verify.min_visible_share", FIELD(verify.min_visible_share), closed(0, 1), "... when that is at least this share of the template"),
      real("verify.max_seen_through", FIELD(verify.max_seen_through), closed(0, 1), "single view: fails when the scanner looked through more than this share of what it could see"),
      real("verify.duplicate_fraction", FIELD(verify.duplicate_fraction), at_least(0), "skipped when this fraction of its diameter from a kept or rejected object of its template"),
      real("verify.max_overlap_fraction", FIELD(verify.max_overlap_fraction), closed(0, 1), "skipped when more of its surface lies inside a kept object"),
      real("verify.max_below_ground", FIELD(verify.max_below_ground), closed(0, 1), "fails when more of its template lies deeper than below_ground_depth_fraction under the floor; 1 = no test"),
      real("verify.below_ground_depth_fraction", FIELD(verify.below_ground_depth_fraction), at_least(0), "... x delta"),
      real_list("verify.polish_steps", FIELD(verify.polish_steps), above(0), true, "slides along its axes (fractions of delta) while it explains its region better; empty = no polish"),
  };
}

std::vector<Entry> compete_entries() {
  return {
      integer("compete.seeds", FIELD(compete.seeds), at_least(0), "seeds over a candidate's points for the rival templates; 0 = none"),
      integer("compete.reference_points", FIELD(compete.reference_points), at_least(1), "cloud points that vote for each rival's poses"),
      integer("compete.point_pairs", FIELD(compete.point_pairs), at_least(0), "voted poses per template around the candidate; 0 = none"),
      flag("compete.rank_noisy_by_coverage", FIELD(compete.rank_noisy_by_coverage), "in a noisy cloud, rank rivals by quality times coverage (false: quality alone)"),
      real("compete.same_place_fraction", FIELD(compete.same_place_fraction), above(0), "two candidates share a place when their centers lie within this fraction of the larger diameter"),
      real("compete.shared_points_fraction", FIELD(compete.shared_points_fraction), closed(0, 1), "... or when one takes this share of the other's points"),
      real("compete.better_factor", FIELD(compete.better_factor), at_least(1), "a rival replaces the candidate when it ranks this many times higher"),
      flag("compete.half_turns", FIELD(compete.half_turns), "with a viewpoint, try the candidate's half turns about its template's axes (turn_choice.h; off: docs/reconstruct.md)"),
      real("compete.turn_margin", FIELD(compete.turn_margin), closed(0, 1), "... and keep one that covers this much more of what the scanner could see"),
  };
}

std::vector<Entry> sweep_entries() {
  return {
      flag("sweep.enabled", FIELD(sweep.enabled), "search leftover clusters by point-pair voting after the patch search"),
      real("sweep.distance_step_fraction", FIELD(sweep.voting.distance_step_fraction), half_open(0, 0.5), "point-pair distance quantum and sampling spacing, fraction of the diameter"),
      real("sweep.angle_step_degrees", FIELD(sweep.voting.angle_step_degrees), closed(2, 90), "quantum of the feature angles and the spin"),
      integer("sweep.max_reference_points", FIELD(sweep.voting.max_reference_points), at_least(1), "cloud points that cast votes"),
      integer("sweep.max_votes_per_pair", FIELD(sweep.voting.max_votes_per_pair), at_least(1), "template pairs a cloud pair votes for at most"),
      integer("sweep.max_poses", FIELD(sweep.voting.max_poses), at_least(1), "voted poses per template, the most voted first"),
      real("sweep.pool_angle_degrees", FIELD(sweep.voting.pool_angle_degrees), above(0), "poses pool their votes when turned less than this apart ..."),
      real("sweep.pool_distance_fraction", FIELD(sweep.voting.pool_distance_fraction), above(0), "... and centered within this fraction of the diameter"),
      integer("sweep.per_place", FIELD(sweep.per_place), at_least(0), "voted poses per place that go on to the walk, the best by the quick check; 0 = all"),
      choice<SweepChallenge>("sweep.challenge", FIELD(sweep.challenge), {{"never", SweepChallenge::Never}, {"noisy", SweepChallenge::Noisy}, {"always", SweepChallenge::Always}},
                             "the sweep's objects face the compete stage: never, in a noisy cloud, always"),
      integer("sweep.small_cluster_points", FIELD(sweep.small_cluster_points), at_least(0), "a cluster with fewer points ..."),
      integer("sweep.small_cluster_poses", FIELD(sweep.small_cluster_poses), at_least(1), "... gets this many voted poses per template"),
      real("sweep.link_spacings", FIELD(sweep.link_spacings), above(0), "a cluster links points closer than this many mean point spacings"),
      flag("sweep.pool", FIELD(sweep.pool), "a last pass votes over every leftover point at once (objects an occluder split into pieces)"),
      real("sweep.pool_share", FIELD(sweep.pool_share), closed(0, 1), "... and keeps an object explaining this share of its points in each of two or more pieces"),
  };
}

std::vector<Entry> remove_and_solid_entries() {
  return {
      choice<RemovalMode>("remove.mode", FIELD(remove.mode), {{"surface", RemovalMode::Surface}, {"box", RemovalMode::BoundingBox}},
                          "which points a kept object takes: near its surface, or all in its box (the dissertation's fast mode)"),
      real("remove.fraction", FIELD(remove.fraction), above(0), "margin and surface distance, fraction of delta"),
      real("remove.margin", FIELD(remove.margin), at_least(0), "the box grows by this on every side (length); 0 = fraction x delta"),
      real("remove.distance", FIELD(remove.distance), at_least(0), "surface distance (length); 0 = fraction x delta"),
      flag("solid.build", FIELD(solid.build), "build each object's closed mesh (false: poses only)"),
      choice<SolidMesh>("solid.mesh", FIELD(solid.object.mesh), {{"samples", SolidMesh::Samples}, {"faces", SolidMesh::Faces}},
                        "samples = Algorithm 4's contoured patch sub-samples (rounded edges); faces = the template's own faces at the pose (sharp)"),
      flag("solid.mls", FIELD(solid.object.surface.project), "project the merged sub-samples onto their MLS surface first (Algorithm 4; they lie on the template already)"),
      real("solid.voxel_fraction", FIELD(solid.object.voxel_fraction), above(0), "voxel edge, fraction of the object's support radius"),
      real("solid.thin_fraction", FIELD(solid.object.thin_fraction), at_least(0), "merged sub-samples thinned to one per cell of this fraction of delta; 0 = all"),
      real("solid.max_patch_offset_fraction", FIELD(solid.object.max_patch_offset_fraction), at_least(0), "a fitted patch keeps its own transform within this fraction of delta of the object's pose"),
      flag("solid.template_fallback", FIELD(solid.object.template_fallback), "an open patch-built surface is replaced by the posed template's closed mesh"),
      integer("seed", FIELD(seed), at_least(0), "every random choice; the same inputs and seed give the same result on any thread count"),
  };
}

#undef FIELD

}  // namespace

const std::vector<Entry>& option_entries() {
  static const std::vector<Entry> all = [] {
    std::vector<Entry> e;
    for (auto part : {template_entries(), prepare_entries(), calibrate_entries(), search_entries(), structure_entries(), verify_entries(),
                      compete_entries(), sweep_entries(), remove_and_solid_entries()})
      for (auto& x : part) e.push_back(std::move(x));
    return e;
  }();
  return all;
}

}  // namespace infermod::detail
