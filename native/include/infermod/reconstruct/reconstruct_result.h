#pragma once
// What a Reconstruct run found, left, counted and timed. The same names serve RESULT.json, the
// Python binding and the CLI's summary (stat_fields, timing_fields).
#include <memory>
#include <string>
#include <vector>

#include "infermod/eval/result_json.h"
#include "infermod/priors/symmetry_detection.h"
#include "infermod/recognize/hypothesis_search.h"
#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct ReconstructStats {
  std::size_t seeds = 0;               ///< seed patches searched
  std::size_t hypotheses = 0;          ///< seeds whose root and ring tests passed
  std::size_t structure_failures = 0;  ///< objects rejected by contradicting data (Algorithm 3)
  std::size_t verification_failures = 0;
  std::size_t duplicates = 0;
  std::size_t repeats = 0;             ///< hypotheses skipped: one starting at the same pose had failed
  std::size_t turns = 0;               ///< objects kept half-turned from their first pose (turn_choice.h)
  std::size_t rejected = 0;            ///< rejected by the caller (step mode)
  std::size_t sweep_clusters = 0;      ///< voting passes of the sweep over clusters of leftover points
  std::size_t sweep_objects = 0;       ///< objects the sweep found
  int tolerance_steps = 0;
  double final_tolerance_factor = 1.0;
  std::size_t ground_points = 0;       ///< input points removed as the dominant plane
  std::size_t recognition_points = 0;  ///< points recognition ran on (fewer than the input's when thinned)
  double noise = 0.0;                  ///< sigma of the position noise, measured or given
  double noise_allowed = 0.0;          ///< the sigma the distance tests allowed for
  double ground_spread = 0.0;          ///< robust sigma of the removed floor about its plane; 0 without one
  bool viewpoint = false;              ///< a single view was judged from its scanner position
  bool sparse_normals = false;         ///< the normals were estimated again for a sparse cloud
  bool normals_estimated = false;      ///< the cloud had no normals: they were estimated
  std::string normal_orientation;      ///< then: "viewpoint" or "propagation"
  std::string stop_reason;
};

/// Wall seconds by stage.
struct ReconstructTimings {
  double normals = 0, analysis = 0, calibration = 0;  ///< setup (Reconstruction only)
  /// Of analysis and calibration: the templates analyzed because the prior cache lacked them
  /// (paid once per template and options) and calibrated because the calibration cache did
  /// (once per template set, cloud density and noise, and options); RESULT.json also gives
  /// warm_total = total - first_run.
  double first_run = 0;
  double prepare = 0, ground = 0, search = 0, structure = 0, challenge = 0, sweep = 0, solids = 0, total = 0;
};

/// A template as a run used it.
struct TemplateSummary {
  std::string name;
  std::string source;                 ///< the file it was read from ("" = given as arrays)
  Tolerances start;                   ///< the tolerances the search started from
  double calibrated_tol_root = 0.0, calibrated_tol_ring = 0.0;
  std::int32_t calibration_seeds = 0, calibration_matches = 0;
  bool calibration_cached = false;    ///< from the calibration cache beside the prior cache
  std::int32_t priors = 0;
  bool priors_reused = false;         ///< from the prior cache
  bool winding_flipped = false;       ///< its faces were wound inward
  int holes_filled = 0;
  double delta = 0.0, diameter = 0.0, analysis_seconds = 0.0;  ///< delta and diameter in the cloud's units
  double unit_scale = 1.0;            ///< file units -> cloud units (template_units.h)
  std::string units;                  ///< how that was decided: "given", "same" or "size"
  std::size_t from_points = 0;        ///< > 0: a point-cloud template of this many points, meshed
  std::shared_ptr<const Mesh> point_mesh;  ///< that mesh, in the file's units (for RESULT.json and eval)
  Symmetries symmetries;              ///< of its priors (detect_symmetries)
};

struct ReconstructResult {
  std::vector<ReconstructedObject> objects;  ///< kept, in the order found
  Indices leftover;                 ///< active input points no object explained (not the ground)
  Indices ground;                   ///< input points of the removed plane
  std::vector<TemplateSummary> templates;
  double cloud_density = 0.0;       ///< points per unit area of the cloud recognition ran on
  std::string cloud_source;         ///< the file the cloud was read from ("" = given as arrays)
  std::string cache_problem;        ///< why an existing prior cache was not used ("" = fine or none)
  std::vector<std::string> notes;   ///< what the run decided for the user or gave up on (a unit factor, a calibration fallback), one line each
  std::string preset;               ///< the options' preset ...
  std::vector<std::pair<std::string, std::string>> changed_options;  ///< ... and the options set otherwise (key, value as text)
  ReconstructStats stats;
  ReconstructTimings timings;
};

/// The stats by name, in declaration order.
ResultFields stat_fields(const ReconstructStats& stats);
/// The timings by name, in declaration order.
ResultFields timing_fields(const ReconstructTimings& timings);

}  // namespace infermod
