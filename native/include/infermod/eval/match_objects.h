#pragma once
// Matching found objects to the true ones (BOP-style symmetry-aware ADD, or the old closest-point
// ADD-S; Hodan et al. 2018) and counting the dissertation's error kinds (Table 2: wrong object,
// wrong orientation, not recognized), with BOP's average recall of MSSD beside them.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "infermod/eval/pose_error.h"
#include "infermod/eval/result_json.h"
#include "infermod/priors/symmetry_detection.h"

namespace infermod {

/// What decides "correct": strict is ADD for a template without symmetry and the minimum of ADD
/// over its symmetries otherwise; add_s is the closest-point ADD-S the figures in git before
/// issue 18 used (lenient: see match_objects).
enum class PoseMetric { Strict, AddS };
const char* to_string(PoseMetric m);
/// "strict" or "add-s"; throws Error naming the accepted values otherwise.
PoseMetric parse_pose_metric(const std::string& name);

struct MatchOptions {
  PoseMetric metric = PoseMetric::Strict;  ///< the pose error that decides correct
  double threshold = 0.1;          ///< correct when the metric's error < threshold * diameter of the true object (BOP: 0.1)
  double location = 0.5;           ///< a wrong object "is at" a true one when their centers are closer than location * diameter
  int model_points = 1000;         ///< samples of the found template whose distances are averaged; >= 10
  int reference_points = 20000;    ///< samples of the true posed template standing in for its surface; >= 100
  int angle_steps = 360;           ///< samples of a continuous symmetry axis before refinement (pose_error.h)
  SymmetryOptions symmetry;        ///< how each template's symmetries are found
  std::optional<PinholeCamera> camera;  ///< the cloud's camera, when it is one depth frame: MSPD too
  std::uint64_t seed = 1;
};

/// The thresholds of BOP's average recall, as fractions of the diameter: 0.05, 0.10, ... 0.50.
constexpr int kRecallThresholds = 10;

enum class TruthOutcome { Correct, WrongTemplate, WrongOrientation, Missed };
enum class FoundOutcome { Correct, WrongTemplate, WrongOrientation, Duplicate, Spurious };

const char* to_string(TruthOutcome o);
const char* to_string(FoundOutcome o);

struct TruthMatch {
  TruthOutcome outcome = TruthOutcome::Missed;
  int found = -1;                  ///< the found object explaining it (correct or wrong), -1 when missed
  double add_s = -1;               ///< closest-point ADD-S of that found object, fraction of the diameter (-1 when missed)
  double add = -1;                 ///< ADD minimized over the template's symmetries, fraction of the diameter (-1 when missed)
  double mssd = -1;                ///< BOP's MSSD (largest vertex distance, min over symmetries), fraction of the diameter
  double mspd = -1;                ///< BOP's MSPD in pixels, with a camera (-1 without one, or when missed)
  double rotation_error_deg = -1;  ///< angle of R_found R_true^T (not symmetry-aware), -1 when missed
  double translation_error = -1;   ///< distance between the posed template centers (a length), -1 when missed
  double diameter = 0;             ///< diameter of the true posed template
};

struct FoundMatch {
  FoundOutcome outcome = FoundOutcome::Spurious;
  int truth = -1;                  ///< the true object it matched or sits at, -1 when spurious
  double add_s = -1;               ///< against that true object, as a fraction of its diameter
  double add = -1;                 ///< symmetry-aware ADD against it, fraction of its diameter
  double mssd = -1;                ///< MSSD against it, fraction of its diameter
  double mspd = -1;                ///< MSPD against it in pixels, with a camera
};

struct MatchResult {
  std::vector<TruthMatch> truth;   ///< one per true object
  std::vector<FoundMatch> found;   ///< one per found object
  int correct = 0, wrong_template = 0, wrong_orientation = 0, missed = 0;  ///< true objects by outcome
  int duplicates = 0, spurious = 0;  ///< found objects explaining nothing new
  double precision = 0, recall = 0, f1 = 0;  ///< correct / found, correct / true, harmonic mean (0 when undefined)
  double mean_rotation_error_deg = 0;        ///< over correct objects (0 when none)
  double mean_translation_error = 0;         ///< over correct objects, as a fraction of the diameter
  /// BOP-style recall of MSSD at each threshold 0.05 k (k = 1..10) of the diameter: found
  /// objects by decreasing score each take the unmatched true object of their template with
  /// the smallest MSSD below the threshold; matched / true objects.
  std::array<double, kRecallThresholds> recall_mssd{};
  double average_recall = 0;                 ///< mean of recall_mssd (BOP's AR_MSSD)
  /// With a camera: the same recall of MSPD at thresholds 5 k pixels x width / 640 (k = 1..10),
  /// and its mean (BOP's AR_MSPD); empty and -1 without one.
  std::vector<double> recall_mspd;
  double average_recall_mspd = -1;
  std::map<std::string, Symmetries> symmetries;  ///< of every template in use, by name
  int errors() const { return wrong_template + wrong_orientation + missed; }
};

/// Template geometry shared by the truth and the found objects: names[i] is meshes[i]'s name.
struct TemplateSet {
  std::vector<std::string> names;
  std::vector<Mesh> meshes;
  int index(const std::string& name) const;
};

/// Diameter of a mesh: the largest distance between two of its vertices (exact up to 3000
/// vertices, else over 3000 evenly strided ones plus the extreme vertices per axis).
double mesh_diameter(const Mesh& mesh);

/// Matches found to truth. Each template's symmetries are detected (detect_symmetries). Found
/// objects are visited by decreasing score (then in order); each takes the unmatched true object
/// of the same template with the smallest error under options.metric, when it is below
/// threshold * diameter (the true template's diameter times its pose scale): correct. The strict
/// error is symmetric_add over model_points surface samples (plain ADD for a template without
/// symmetry); add_s is the mean over those samples of the distance to the closest of
/// reference_points samples of the true posed template.
/// A found object that matches nothing and whose center is within location * diameter of a true
/// object not yet explained gives that object the outcome wrong template (other template) or
/// wrong orientation (same template); one near an explained object is a duplicate, the rest are
/// spurious. True objects left are missed.
/// Note: closest-point ADD-S at 10% of the diameter forgives a compact template turned by 20-45
/// degrees about its center (it only asks that the turned surface lie near the true one), which
/// is why it is no longer the default; the strict error forgives only the template's symmetries.
/// ADD, ADD-S and MSSD are reported for every matched pair whatever the metric.
/// Throws Error when a template name is unknown or a pose is not a similarity.
MatchResult match_objects(const std::vector<SceneObject>& truth, const std::vector<FoundObject>& found,
                          const TemplateSet& templates, const MatchOptions& options = {});

}  // namespace infermod
