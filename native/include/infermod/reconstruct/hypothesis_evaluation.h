#pragma once
// The structure stage of Reconstruct: a hypothesis (a root match of Algorithm 2, or a voted pose)
// is turned into a candidate object. Its root is fitted (Eq. 3.10, RefinePatchFitting), the
// whole template pulled onto the cloud and checked before the walk is paid for, the prior graph
// walked (Algorithm 3), one pose estimated for the object, and the candidate verified. Every
// function reads the scene (SceneView) and changes nothing, so hypotheses are tried in parallel.
#include <optional>

#include "infermod/recognize/hypothesis_search.h"
#include "infermod/recognize/icp_refine.h"
#include "infermod/recognize/point_pair_voting.h"
#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct SceneView;
struct ReconstructStats;

struct StructureStageOptions {
  int coarse_icp_iterations = 12;     ///< whole-template ICP from the root's alignment before the walk; 0 = none (the dissertation)
  int coarse_icp_samples = 300;       ///< ... on about this many template samples for a patch hypothesis
  int voted_icp_samples = 600;        ///< ... and this many for a voted pose
  double min_object_support = 0.15;   ///< pose support the coarse pose needs before the walk
  double root_support_fraction = 1.0; ///< the root's alignment needs this share of it first (loose test); 0 = no test
  double precheck_fraction = 0.9;     ///< the coarse pose must pass this share of the acceptance tests; 0 = no check
  int precheck_stride = 4;            ///< ... judged on every this-th cloud point
  double min_sample_fraction = 0.5;   ///< a node has data when its cloud patch holds this share of a fully seen one (Algorithm 3)
  double max_skew_distance = 0.05;    ///< skew limit of a node's data, unless calibrated
  double match_similarity = 0.3;      ///< a node with data matches at this similarity, unless calibrated
  double max_contradiction_fraction = 0.25;  ///< the object fails when more of its nodes with data contradict; 0 = at the first (the dissertation)
  int min_evidence_nodes = 4;         ///< ... counted once this many nodes had data
  int patch_icp_iterations = 3;       ///< ICP iterations per fitted patch during the walk
  int min_fitted_patches = 3;         ///< a patch hypothesis needs this many fitted patches
  double icp_distance_fraction = 0.2; ///< ICP ignores pairs farther than this fraction of delta (the dissertation: 20%)
  double icp_initial_fraction = 1.0;  ///< ... except in the first iterations from a root alignment
  int object_icp_iterations = 15;     ///< whole-template ICP after the patch-center fit; 0 = none
  bool estimate_scale = false;        ///< refine each object's scale (else the matched sphere's)
};

/// The whole-template ICP after the walk, for an instance of support radius delta.
IcpOptions object_icp_options(const SceneView& scene, double delta);

/// Where a hypothesis's walk would start: the root fit, the whole-template ICP and the checks
/// before the walk (ok false when one fails). quality is the quick verification's (-inf when
/// the check is off).
struct StartPose {
  bool ok = false;
  Similarity pose;
  double support = 0.0;
  double quality = -1e300;
};

enum class Outcome { Kept, StructureFailed, VerificationFailed, Duplicate };

struct Attempt {
  Outcome outcome = Outcome::VerificationFailed;
  std::optional<ReconstructedObject> object;  ///< when kept
};

/// Counts a failed attempt in stats by why it failed (nothing for a kept one).
void count_outcome(Outcome outcome, ReconstructStats& stats);

/// Marks "no rival to beat" for start_pose.
constexpr double kNoIncumbent = -1e301;

/// The start of the walk for h. A rival in the competition must also come within
/// (1 - precheck_fraction) of beat_quality.
StartPose start_pose(const SceneView& scene, const Hypothesis& h, double beat_quality = kNoIncumbent);
/// The walk (Algorithm 3), the object's pose and its verification from a start.
Attempt finish_hypothesis(const SceneView& scene, const Hypothesis& h, const StartPose& start);
/// start_pose then finish_hypothesis.
Attempt try_hypothesis(const SceneView& scene, const Hypothesis& h, double beat_quality = kNoIncumbent);

/// A voted pose of model m as a hypothesis, rooted at the prior nearest its winning reference
/// point.
Hypothesis voted_hypothesis(const SceneView& scene, std::int32_t m, const PoseVote& vote);

/// How rival candidates for one place rank: by Verification::quality, times coverage in a
/// noisy cloud when compete.rank_noisy_by_coverage (the widened fit distance lets a larger
/// template explain a smaller object's points, and coverage counts what it leaves unexplained).
double rank(const SceneView& scene, const Verification& v);
bool ranks_by_coverage(const SceneView& scene);

}  // namespace infermod
