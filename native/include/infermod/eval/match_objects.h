#pragma once
// Matching found objects to the true ones (BOP-style ADD-S, Hodan et al. 2018) and counting the
// dissertation's error kinds (Table 2: wrong object, wrong orientation, not recognized).
#include <cstdint>
#include <vector>

#include "infermod/eval/result_json.h"

namespace infermod {

struct MatchOptions {
  double threshold = 0.1;          ///< correct when ADD-S < threshold * diameter of the true object (BOP: 0.1)
  double location = 0.5;           ///< a wrong object "is at" a true one when their centers are closer than location * diameter
  int model_points = 1000;         ///< samples of the found template whose distances are averaged; >= 10
  int reference_points = 20000;    ///< samples of the true posed template standing in for its surface; >= 100
  std::uint64_t seed = 1;
};

enum class TruthOutcome { Correct, WrongTemplate, WrongOrientation, Missed };
enum class FoundOutcome { Correct, WrongTemplate, WrongOrientation, Duplicate, Spurious };

const char* to_string(TruthOutcome o);
const char* to_string(FoundOutcome o);

struct TruthMatch {
  TruthOutcome outcome = TruthOutcome::Missed;
  int found = -1;                  ///< the found object explaining it (correct or wrong), -1 when missed
  double add_s = -1;               ///< ADD-S of that found object, as a fraction of the diameter (-1 when missed)
  double rotation_error_deg = -1;  ///< angle of R_found R_true^T (not symmetry-aware), -1 when missed
  double translation_error = -1;   ///< distance between the posed template centers (a length), -1 when missed
  double diameter = 0;             ///< diameter of the true posed template
};

struct FoundMatch {
  FoundOutcome outcome = FoundOutcome::Spurious;
  int truth = -1;                  ///< the true object it matched or sits at, -1 when spurious
  double add_s = -1;               ///< against that true object, as a fraction of its diameter
};

struct MatchResult {
  std::vector<TruthMatch> truth;   ///< one per true object
  std::vector<FoundMatch> found;   ///< one per found object
  int correct = 0, wrong_template = 0, wrong_orientation = 0, missed = 0;  ///< true objects by outcome
  int duplicates = 0, spurious = 0;  ///< found objects explaining nothing new
  double precision = 0, recall = 0, f1 = 0;  ///< correct / found, correct / true, harmonic mean (0 when undefined)
  double mean_rotation_error_deg = 0;        ///< over correct objects (0 when none)
  double mean_translation_error = 0;         ///< over correct objects, as a fraction of the diameter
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

/// Matches found to truth. Found objects are visited by decreasing score (then in order); each
/// takes the unmatched true object of the same template with the smallest ADD-S, the mean over
/// model_points samples of the found posed template of the distance to the closest of
/// reference_points samples of the true posed template (symmetry-aware by construction), when it
/// is below threshold * diameter (the true template's diameter times its pose scale): correct.
/// A found object that matches nothing and whose center is within location * diameter of a true
/// object not yet explained gives that object the outcome wrong template (other template) or
/// wrong orientation (same template); one near an explained object is a duplicate, the rest are
/// spurious. True objects left are missed.
/// Note: closest-point ADD-S at 10% of the diameter forgives about 15-25 degrees of rotation about
/// the center for compact shapes (BOP's convention); rotation errors are reported separately.
/// Throws Error when a template name is unknown or a pose is not a similarity.
MatchResult match_objects(const std::vector<SceneObject>& truth, const std::vector<FoundObject>& found,
                          const TemplateSet& templates, const MatchOptions& options = {});

}  // namespace infermod
