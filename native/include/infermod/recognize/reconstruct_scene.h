#pragma once
// The Reconstruct pipeline (dissertation Ch. III B.2-B.3, Algorithms 2-4): recognize instances
// of analyzed templates in a scene cloud one object at a time, remove the points each object
// explains, relax the tolerances when the evidence runs out, and build one closed solid per
// object. SceneReconstructor exposes the loop one object at a time (the semi-automatic mode:
// a user accepts or rejects each candidate); reconstruct_scene runs it to the end.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "infermod/recognize/dominant_plane.h"
#include "infermod/recognize/hypothesis_search.h"
#include "infermod/recognize/object_pose.h"
#include "infermod/recognize/object_solid.h"
#include "infermod/recognize/object_verification.h"
#include "infermod/recognize/point_pair_voting.h"
#include "infermod/recognize/point_removal.h"
#include "infermod/recognize/structure_recognition.h"
#include "infermod/recognize/visibility_map.h"

namespace infermod {

enum class GroundRemoval {
  Off,   ///< the dissertation: no plane is taken out
  Auto,  ///< the dominant plane is removed when it holds at least ground_min_fraction of the points
  On,    ///< the dominant plane is always removed
};

/// When the sweep's objects go through the competition of rival templates as well.
enum class SweepChallenge {
  Never,
  Noisy,   ///< when the cloud has position noise (scene_noise > 0)
  Always,
};

/// Every setting of the pipeline. Lengths given as 0 derive from each template's support radius
/// delta (TemplatePriors::delta, 5% of its diagonal by default) times the instance's scale.
struct ReconstructOptions {
  HypothesisOptions hypothesis;      ///< alpha, r_max, seed patch minimum, scales (Example 13)
  double kappa = 0.01;               ///< s(p, c) = exp(-d / kappa) (Eqs. 3.4, 3.7, 3.9); > 0
  bool sign_flips = true;            ///< compare signatures under the 4 proper axis flips (false = the dissertation's single frame)
  double normal_weight = 2.0;        ///< weight of the normal moments in the descriptor distance (patch_descriptor.h); 0 = the dissertation's signature
  double tol_root = 0.0;             ///< starting tol_root for every template; 0 = each template's calibrated value
  double tol_ring = 0.0;             ///< starting tol_ring; 0 = calibrated
  double tolerance_step = 0.05;      ///< tolerances drop by this fraction per step (the dissertation: 5%)
  double tried_fraction = 0.5;       ///< a step happens when this fraction of the active points was tried without a match
  double tried_radius_fraction = 0.5;  ///< points within this fraction of the smallest delta of a seed count as tried with it
  double tolerance_floor = 0.8;      ///< stop when the tolerances fall below this fraction of their start (the point-pair sweep finds the rest; measured on the quick harness: 0.5 gave no more objects and took 1.4-1.8x longer)
  /// Calibration of structure recognition's node test: the match threshold is this quantile of
  /// the similarities of the template's own patches on its synthetic scan at the true pose (so
  /// that fraction of true nodes would count as contradicting), the skew limit the (1 - q) quantile.
  double node_quantile = 0.1;
  /// Beyond the dissertation: a cloud denser than this many points per support sphere of the
  /// smallest template (times 1.5) is thinned on a voxel grid before recognition; the indices
  /// in the result are still the input's. Measured on the quick harness: 1.5-3 points per
  /// sphere still found every object. 0 = use every point.
  double max_patch_points = 6.0;
  std::int32_t min_active_points = 0;  ///< stop when fewer points remain; 0 = a tenth of the smallest template's surface at the cloud's density (with a viewpoint: min_visible_share x min_visible_coverage of it)
  std::int32_t max_objects = 0;      ///< stop after this many objects; 0 = no limit
  std::int32_t seeds_per_batch = 128; ///< seeds searched in parallel before their hypotheses are tried in order
  StructureOptions structure;        ///< Algorithm 3 (min sample fraction, skew, match, contradictions, patch ICP)
  double icp_distance_fraction = 0.2;    ///< ICP ignores pairs farther than this fraction of delta (the dissertation: 20%)
  double icp_initial_fraction = 1.0;     ///< ... except in the first iterations from a root alignment
  bool estimate_scale = false;       ///< refine each object's scale (else it is the matched sphere's)
  int object_icp_iterations = 15;    ///< whole-template ICP after the patch-center fit; 0 = none
  int coarse_icp_iterations = 12;    ///< whole-template ICP from the root alignment before the walk; 0 = none (the dissertation)
  /// ... on about this many of the template's dense samples for a patch hypothesis, and
  /// voted_icp_samples for a voted pose (coarser: 12-degree quanta). Measured: 300 for patch
  /// hypotheses found the same objects as 600 on the quick harness with 10-25% less CPU; 300
  /// for voted poses lost an object on each 24-object scene. >= 1.
  int coarse_icp_samples = 300;
  int voted_icp_samples = 600;
  double min_object_support = 0.15;  ///< pose_support the coarse pose needs before the walk
  /// ... and this fraction of it the root's alignment needs (60 samples, twice the support
  /// distance) before the whole-template ICP runs; 0 = no test. Measured on the quick harness:
  /// 10-15% less CPU, the same objects.
  double root_support_fraction = 1.0;
  /// The coarse pose must reach this fraction of min_coverage and min_purity (and, for a rival
  /// in the competition, of the incumbent's quality) before the walk; 0 = no check (the
  /// dissertation). Measured: 0.9 instead of 0.8 found the same objects on the quick harness and
  /// the sizes scenes, and fewer wrong ones on the noisy development clouds (docs/reconstruct.md).
  double precheck_fraction = 0.9;
  int precheck_stride = 4;
  /// Beyond the dissertation: a patch hypothesis whose starting pose lies within this fraction
  /// of its template's diameter (and repeat_angle_degrees) of one that already failed since the
  /// last object was kept is not tried again: the seeds of later rounds and tolerance steps
  /// find the same matches. 0 = try every hypothesis (the dissertation).
  double repeat_distance_fraction = 0.05;
  double repeat_angle_degrees = 10.0;           ///< the check looks at every this-th cloud point near the pose (VerificationOptions::stride)
  int patch_icp_iterations = 3;      ///< ICP iterations per fitted patch during the walk
  int min_fitted_patches = 3;        ///< an object needs at least this many fitted patches
  double min_coverage = 0.08;        ///< ... this fraction of its template surface explained by cloud points
  double min_purity = 0.75;          ///< ... and at least this fraction of the points in its box explained (Verification::purity; measured: right objects 0.82-0.99, wrong templates 0.2-0.7)
  double max_violation_ratio = 0.15; ///< ... and at most this many points inside it per explained point
  /// Beyond the dissertation: for a cloud from one viewpoint (PointCloud::viewpoint), what the
  /// scanner could have seen of a candidate (visibility_map.h) decides too. It passes the
  /// coverage test also by covering min_visible_coverage of its samples the scanner could have
  /// seen, when those are at least min_visible_share of all its samples, and it fails when the
  /// scanner looked through more than max_seen_through of them. Pose support counts visible
  /// samples only. Measured on the harness's single view at the true poses: visible coverage
  /// 0.85-0.99 and looked through 0.01-0.15 on 11 objects (a can with 30 points: 0.50 and 0.50),
  /// against 0.27-0.60 and 0.40-0.73 for wrong poses of the banana. On eight development single
  /// views (docs/reconstruct.md) 0.6 and 0.02 found 70 of the 96 objects and one wrong one;
  /// 0.7 and 0.04 66 and none; 0.5 and 0.02 73 and six wrong; the limit of 0.2 or 0.4 on the
  /// looked-through share changed at most one object.
  bool use_viewpoint = true;
  double min_visible_coverage = 0.6;
  double min_visible_share = 0.02;
  double max_seen_through = 0.3;
  VisibilityMapOptions visibility;  ///< the map of what the one scanner saw
  double verify_distance_fraction = 0.25;  ///< explained within this fraction of delta of the surface
  double inside_depth_fraction = 0.5;      ///< a violation is deeper inside than this fraction of delta
  double purity_shell_fraction = 1.0;      ///< purity counts the box's points within this fraction of delta of the surface, or inside (0 = the whole box)
  /// Beyond the dissertation: slide each verified object along its template's axes by these
  /// fractions of delta while it accounts for its region better (pose_polish.h). Empty = no polish.
  std::vector<double> polish_steps = {0.5, 0.25};
  double duplicate_fraction = 0.3;   ///< a candidate whose center is this fraction of its diameter from a kept or rejected object of the same template is skipped
  int challenge_seeds = 8;           ///< seeds over a candidate's points for the rival templates (0 = no local competition, the dissertation)
  int challenge_reference_points = 50;  ///< cloud points that vote for each rival (PointPairOptions::max_reference_points; measured: 100 found the same objects on the quick harness and both sizes scenes, competition took about 25% longer)
  int challenge_point_pairs = 3;     ///< ... and voted poses per rival template among the points around it (point_pair_voting.h; 0 = none)
  double max_overlap_fraction = 0.1; ///< a candidate with more of its surface inside a kept object is skipped
  /// Beyond the dissertation: once the patch search has run out (tolerance floor or too few
  /// points), each remaining cluster of active points is searched for every template by
  /// point-pair voting (point_pair_voting.h); the voted poses go through the same refinement,
  /// structure walk and verification as patch hypotheses, and the best-verified one is kept.
  /// This finds objects scanned too sparsely for the patch signatures. false = the dissertation.
  bool sweep = true;
  PointPairOptions point_pairs;      ///< the sweep's voting
  /// Of a voting pass's poses that pass the checks before the walk, only this many per place
  /// (centers within 20% of the larger diameter), the best by the quick verification, go on to
  /// the walk; 0 = all of them. Measured: 2 found the same objects as all on the quick harness
  /// and the 24-object scenes (the 50k-point one's sweep 2.7 -> 2.4 s); 1 lost one on scene 2
  /// and one on the 50k-point scene.
  int sweep_per_place = 2;
  /// The competition (challenge_seeds, challenge_point_pairs) for the sweep's objects too.
  /// Measured: on the noisy clouds, where verification alone tells templates apart badly, F1
  /// 0.87 -> 0.92 on the quick harness's scene 3 and 0.32 -> 0.67 on 3b; on the clean quick
  /// harness and sizes scenes the same objects, but the 50k-point scene's sweep took 1.4 s longer.
  SweepChallenge sweep_challenge = SweepChallenge::Noisy;
  /// In a noisy cloud, rival candidates for one place (the sweep's passes and the competition)
  /// are ranked by quality times coverage rather than by quality alone: the widened fit distance
  /// lets a larger template explain a smaller object's points and its neighbors' edges, and
  /// coverage, a share of the template's own surface, counts what it leaves unexplained. A
  /// rival then replaces the candidate when it ranks 10% higher (by quality alone it must also
  /// explain more points in its box). Measured on scene 3 with seeds 1-5: F1 0.92/0.83/0.78/
  /// 0.87/0.96 -> 1.00/0.87/0.96/0.96/0.96 (docs/reconstruct.md).
  bool rank_noisy_by_coverage = true;
  /// A cluster with fewer active points than this gets sweep_small_cluster_poses voted poses
  /// per template instead of point_pairs.max_poses. Measured on the 12.5%-density scan with
  /// seeds 1, 2 and 3: 18 poses found 12, 11 and 11 of its 12 objects, 6 found 10, 11 and 11,
  /// 12 found 10 (seed 1) and 24 put a wrong template at one (seed 3); the quick harness's
  /// other scenes and the 24-object scene found the same objects (docs/reconstruct.md).
  std::int32_t sweep_small_cluster_points = 200;
  std::int32_t sweep_small_cluster_poses = 18;
  double sweep_link_spacings = 3.0;  ///< a cluster links points closer than this many mean point spacings (1 / sqrt(density))
  /// After the last cluster, one more pass votes over every leftover point at once, for an
  /// object that an occluder split into pieces too far apart to link (on the single view, a
  /// banana seen as two pieces 8.7 cm apart). It keeps only objects that explain at least
  /// sweep_pool_share of their points in each of two or more of the pieces; a candidate inside
  /// one piece was that piece's to find.
  bool sweep_pool = true;
  double sweep_pool_share = 0.1;
  RemovalOptions removal;            ///< mode; margin and distance 0 = removal_fraction x delta
  double removal_fraction = 0.5;
  GroundRemoval ground = GroundRemoval::Auto;
  double ground_min_fraction = 0.3;  ///< Auto: the plane must hold this share of the points (scan floors hold 50-80%; a flat side of one object, e.g. the real bunny's base, about 20%)
  /// A candidate fails when more than max_below_ground of its template's samples lie deeper
  /// than below_ground_depth_fraction x delta below the removed ground plane: a floor or table
  /// is solid, and one view cannot see under an object, so nothing else contradicts a pose sunk
  /// into it. A whole delta, because a box resting on the floor has a sixth of its samples on
  /// the plane and a pose a few millimeters low would sink them all. 1 = no test.
  double max_below_ground = 0.1;
  double below_ground_depth_fraction = 1.0;
  double ground_distance_fraction = 0.3;  ///< plane inlier distance, fraction of the smallest delta
  /// Beyond the dissertation, which took the noise as known (Example 3): the sigma of the
  /// points' position noise (length). < 0 = measured on the cloud (scene_noise); 0 = none.
  /// With noise, every distance test (ICP gates, pose support, verification, removal, the
  /// ground) is at least noise_distance_sigmas sigmas, the normals are re-estimated over
  /// noise_normal_sigmas sigmas, and calibration scans the templates with the same noise.
  double noise = -1.0;
  double noise_floor_fraction = 0.1;   ///< a measured sigma below this fraction of the smallest delta counts as none (noise-free harness scans measure under 0.01)
  double noise_distance_sigmas = 2.5;
  double noise_normal_sigmas = 3.0;
  /// With noise, the points are first projected onto their local planes over this many sigmas
  /// (project_to_local_planes; 0 = they stay), after which the tests allow for
  /// noise_after_smoothing of the measured sigma. Measured on five noisy clouds (docs/reconstruct.md).
  double noise_smoothing_sigmas = 3.0;
  double noise_after_smoothing = 0.5;
  /// Beyond the dissertation: a cloud with fewer points than this per disc of the smallest
  /// delta (at its own density) gets new normals from adaptive neighborhoods
  /// (estimate_adaptive_normals), signed like the given ones; the 16 nearest points of a
  /// point on a small object there reach onto its neighbors. Calibration gives the templates'
  /// scans the same normals. 0 = the given normals always; noisy clouds are re-estimated anyway
  /// (prepare_noisy_cloud). The harness scans hold about 10 points per such disc at full
  /// density and 1.4 at 12.5% (docs/reconstruct.md, "Sparse clouds").
  double sparse_normal_points = 3.0;
  bool build_solids = true;          ///< run Algorithm 4's MLS + contouring per object
  ObjectSolidOptions solid;
  std::uint64_t seed = 1;            ///< seed rounds and RANSAC; the same inputs and seed give the same result on any thread count
};

/// Stage wall times (seconds) of a run.
struct ReconstructTimings {
  double prepare = 0, ground = 0, search = 0, structure = 0, challenge = 0, sweep = 0, solids = 0, total = 0;
};

/// One recognized object.
struct ReconstructedObject {
  std::int32_t model = -1;          ///< template index
  std::string template_name;
  std::string found_by = "patches"; ///< "patches" (Algorithm 2's seed search) or "point pairs" (the sweep)
  Similarity pose;                  ///< template -> cloud
  double score = 0.0;               ///< mean s(p, c) of the fitted patches times (1 - contradicted share); in [0, 1]
  double root_score = 0.0, ring_score = 0.0;
  std::int32_t patches_fitted = 0, patches_inferred = 0, patches_contradicted = 0;
  Verification verification;
  Indices removed_points;           ///< cloud indices this object explained (removed when kept)
  StructureResult structure;
  std::optional<ObjectSolid> solid; ///< when built
};

struct ReconstructStats {
  std::size_t seeds = 0;               ///< seed patches searched
  std::size_t hypotheses = 0;          ///< seeds whose root and ring tests passed
  std::size_t structure_failures = 0;  ///< objects rejected by contradicting data (Algorithm 3)
  std::size_t verification_failures = 0;
  std::size_t duplicates = 0;
  std::size_t repeats = 0;             ///< hypotheses skipped because one starting at the same pose had failed (repeat_distance_fraction)
  std::size_t rejected = 0;            ///< rejected by the caller (step mode)
  std::size_t sweep_clusters = 0;      ///< voting passes of the sweep over clusters of leftover points (a cluster that yields objects is voted on again)
  std::size_t sweep_objects = 0;       ///< objects the sweep found
  int tolerance_steps = 0;
  double final_tolerance_factor = 1.0;
  std::size_t ground_points = 0;       ///< removed as the dominant plane
  std::size_t recognition_points = 0;  ///< points recognition ran on (fewer than the input's when max_patch_points thinned it)
  double noise = 0.0;                  ///< sigma of the cloud's position noise, measured or given (ReconstructOptions::noise)
  double noise_allowed = 0.0;          ///< the sigma the distance tests allowed for, after prepare_noisy_cloud
  bool viewpoint = false;               ///< a viewpoint was known and used (ReconstructOptions::use_viewpoint)
  bool sparse_normals = false;         ///< the normals were re-estimated for a sparse cloud (ReconstructOptions::sparse_normal_points)
  std::string stop_reason;
};

struct ReconstructResult {
  std::vector<ReconstructedObject> objects;
  Indices leftover;                 ///< active points no object explained (not the ground)
  Indices ground;                   ///< the removed plane's points
  std::vector<Tolerances> start_tolerances;  ///< per template
  double cloud_density = 0.0;       ///< points per unit area measured on the cloud
  ReconstructStats stats;
  ReconstructTimings timings;
};

/// The loop of Algorithms 2-4 over one cloud, one object at a time. The cloud must have unit
/// normals pointing out of the objects (towards the scanner). The models must outlive it.
class SceneReconstructor {
 public:
  /// Throws Error for an empty cloud, a cloud without normals, NaN values, no templates, a
  /// template larger than 100 times the cloud's extent, or bad options.
  SceneReconstructor(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& options,
                     Progress& progress = no_progress());
  ~SceneReconstructor();

  /// The next object the search finds (not yet kept: its points are still in the cloud), or
  /// none when the evidence has run out (stats().stop_reason says why). Cancelled via progress.
  std::optional<ReconstructedObject> next(Progress& progress = no_progress());
  /// Keeps the object: its points leave the cloud and it joins kept().
  void accept(ReconstructedObject object);
  /// Discards it: its points stay; the same template near the same place is not proposed again.
  void reject(const ReconstructedObject& object);
  /// Builds the closed mesh of an object (Algorithm 4, lines 1-3).
  ObjectSolid build_solid(const ReconstructedObject& object, Progress& progress = no_progress()) const;

  const std::vector<ReconstructedObject>& kept() const;
  /// The result so far: kept objects, leftover points, stats, timings.
  ReconstructResult result() const;
  const ReconstructStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs the whole loop, keeping every object found, and (options.build_solids) builds the
/// solids in parallel at the end. Progress: search fraction by points explained and tolerance.
ReconstructResult reconstruct_scene(const PointCloud& cloud, const std::vector<TemplateModel>& models,
                                    const ReconstructOptions& options = {}, Progress& progress = no_progress());

/// Sets each model's starting tolerances from scores on a synthetic scan of the model alone
/// (simulate_scan, five views): its normals are estimated at the scene cloud's density
/// (cloud_density, as measured on the input), and it is then thinned to the density
/// recognition runs at (recognition_density). tol_root is the median root score (Eq. 3.7) of
/// seeds whose best root alignment is correct, tol_ring the median ring score (Eq. 3.9) of
/// those. Models whose tol_root is already > 0 are left alone.
void calibrate_tolerances(std::vector<TemplateModel>& models, double cloud_density, const ReconstructOptions& options,
                          Progress& progress = no_progress());

/// The density recognition works at: cloud_density, or the thinning target when
/// ReconstructOptions::max_patch_points thins the cloud.
double recognition_density(double cloud_density, const std::vector<TemplateModel>& models, const ReconstructOptions& options);
/// The position noise recognition assumes: options.noise when >= 0, otherwise estimate_noise on
/// the cloud (first radius: the smallest delta), 0 when that is below noise_floor_fraction of
/// the smallest delta.
double scene_noise(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& options);
/// Beyond the dissertation: readies a cloud with position noise sigma for recognition. Normals
/// are re-estimated over noise_normal_sigmas sigmas (signed like the given ones), the points are
/// projected onto their local planes over noise_smoothing_sigmas sigmas, and the normals are
/// estimated again. Returns the sigma the distance tests then allow for. Calibration treats
/// the templates' noisy scans the same way.
double prepare_noisy_cloud(PointCloud& cloud, double sigma, const ReconstructOptions& options);
/// Re-estimates the normals of a sparse cloud (ReconstructOptions::sparse_normal_points) at
/// cloud_density, its density as measured, signed like the given ones. Returns whether it did.
bool renormal_sparse_cloud(PointCloud& cloud, double cloud_density, const std::vector<TemplateModel>& models,
                           const ReconstructOptions& options);
/// Points per unit area of a cloud: the median over up to 2000 points of k / (pi r_k^2), r_k
/// the distance to the k-th neighbor (k = 8).
double measure_cloud_density(const Points& positions, const KdTree& tree, std::uint64_t seed = 1);

}  // namespace infermod
