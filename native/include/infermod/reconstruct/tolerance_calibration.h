#pragma once
// The calibrate stage of Reconstruct. The dissertation set tol_root and tol_ring by hand, from
// scores a user accepted (B.3.b); here each template is scanned alone by the synthetic scanner,
// made to look like the scene's cloud (its density, noise and normals), and the scores of the
// seeds that match it correctly decide.
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/recognize/template_model.h"

namespace infermod {

struct ReconstructOptions;

struct CalibrateStageOptions {
  int views = 5;                  ///< views of the template's synthetic scan
  int resolution = 160;           ///< rays per side of each view
  std::int32_t max_seeds = 400;   ///< seeds scored on the scan
  std::int32_t min_matches = 5;   ///< fewer correct seeds: the tolerances fall to fallback_tolerance
  double correct_fraction = 0.1;  ///< a seed is correct when its root fit lies on the template within this fraction of the diameter (ADD-S)
  double fallback_tolerance = 1e-3;  ///< tol_root and tol_ring without enough correct seeds (a sphere's patches fit anywhere)
  double node_quantile = 0.1;     ///< Algorithm 3's node test matches at this quantile of the priors' own similarities at the true pose
};

/// Sets each model's starting tolerances from scores on a synthetic scan of the model alone:
/// its normals estimated at the scene's density (cloud_density, measured on the input), then
/// thinned to the density recognition runs at. tol_root is the median root score (Eq. 3.7) of
/// seeds whose best root alignment is correct, tol_ring the median ring score (Eq. 3.9) of
/// those; the node test's threshold and skew limit come from the priors' own patches.
/// options.prepare.noise (>= 0, as measured) gives the scan the scene's noise. Models whose
/// tolerances are both > 0 already, and those whose calibration came from the calibration cache
/// (calibration_cached), are left alone.
void calibrate_tolerances(std::vector<TemplateModel>& models, double cloud_density, const ReconstructOptions& options,
                          Progress& progress = no_progress());

}  // namespace infermod
