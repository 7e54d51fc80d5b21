#pragma once
// One object Reconstruct found, as the scene loop proposes it and a caller keeps it.
#include <optional>
#include <string>

#include "infermod/recognize/object_solid.h"
#include "infermod/recognize/object_verification.h"
#include "infermod/recognize/similarity.h"
#include "infermod/recognize/structure_recognition.h"

namespace infermod {

struct ReconstructedObject {
  std::int32_t model = -1;          ///< template index
  std::string template_name;
  std::string found_by = "patches"; ///< "patches" (Algorithm 2's seed search) or "point pairs" (the sweep)
  double tolerance_factor = 1.0;    ///< the search's tolerance factor when it was found (1 = the calibrated start; Algorithm 1's relaxation)
  Similarity pose;                  ///< template -> cloud
  double score = 0.0;               ///< mean s(p, c) of the fitted patches times (1 - contradicted share); in [0, 1]
  double root_score = 0.0, ring_score = 0.0;
  std::int32_t patches_fitted = 0, patches_inferred = 0, patches_contradicted = 0;
  Verification verification;
  double fit_rms = 0.0;             ///< RMS distance of its explained points to its posed surface (length; fit_rms in object_verification.h)
  bool turned = false;              ///< a half turn of the first pose fit the side the scanner saw better (turn_choice.h)
  Indices removed_points;           ///< cloud indices this object explained (removed when kept)
  StructureResult structure;
  std::optional<ObjectSolid> solid; ///< when built
  std::string solid_error;          ///< why the solid could not be built ("" when it was, or was not asked for)
};

/// Where a caller rejected an object: the same template is not proposed there again.
struct RejectedPlace {
  std::int32_t model = -1;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< the posed template's box center
};

/// The center of model's bounding box carried by pose: where an object is.
inline Eigen::Vector3d box_center(const TemplateModel& model, const Similarity& pose) {
  return pose.apply(0.5 * (model.box_min + model.box_max));
}

}  // namespace infermod
