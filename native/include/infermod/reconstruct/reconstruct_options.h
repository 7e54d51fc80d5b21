#pragma once
// Every option of Reconstruct, grouped by the pipeline stage that reads it, and the named
// presets. option_table.h lists each one by name ("search.ring") with its type, range and
// meaning; docs/options.md is that table. Lengths given as 0 derive from each template's
// support radius delta (TemplatePriors::delta, 5% of its diagonal by default) times the
// instance's scale.
#include <string>
#include <vector>

#include "infermod/recognize/template_model.h"
#include "infermod/reconstruct/build_solids.h"
#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/cloud_preparation.h"
#include "infermod/reconstruct/hypothesis_evaluation.h"
#include "infermod/reconstruct/point_pair_sweep.h"
#include "infermod/reconstruct/rival_challenge.h"
#include "infermod/reconstruct/seed_search.h"
#include "infermod/reconstruct/tolerance_calibration.h"

namespace infermod {

struct ReconstructOptions {
  TemplateModelOptions templates;    ///< analysis (Algorithm 1: delta, alpha, omega, priors) and dense samples
  PrepareStageOptions prepare;       ///< normals, thinning, noise, sparse normals, floor, single view
  CalibrateStageOptions calibrate;   ///< the tolerances from each template's synthetic scan
  SearchStageOptions search;         ///< seeds, root and ring matching, the tolerance schedule (Algorithm 2)
  StructureStageOptions structure;   ///< the start of the walk and the walk (Algorithm 3), the object's pose
  VerifyStageOptions verify;         ///< the tests a candidate must pass, the polish
  CompeteStageOptions compete;       ///< rival templates at each candidate's place
  SweepStageOptions sweep;           ///< point-pair voting over leftover clusters
  RemoveStageOptions remove;         ///< the points a kept object takes (Algorithm 4, lines 7-8)
  SolidStageOptions solid;           ///< one closed mesh per object (Algorithm 4, lines 1-3)
  std::uint64_t seed = 1;            ///< every random choice; the same inputs and seed give the same result on any thread count
  std::string preset = "default";    ///< the preset these options started from (reports list what differs from it)
};

/// The named presets: "default" (infermod's choices, every one measured in BENCHMARKS.md and
/// docs/reconstruct.md) and "dissertation" (the dissertation's choices wherever it made one).
std::vector<std::string> preset_names();
/// One line on what a preset is for.
std::string preset_description(const std::string& name);
/// A preset's options. Throws Error naming the known presets for an unknown name.
ReconstructOptions reconstruct_preset(const std::string& name);

/// Throws Error naming the first option out of its range (option_table.h).
void check_options(const ReconstructOptions& options);

}  // namespace infermod
