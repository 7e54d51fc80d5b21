#pragma once
// The solid stage of Reconstruct (Algorithm 4, lines 1-3): one closed mesh per kept object.
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/recognize/object_solid.h"
#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct SolidStageOptions {
  bool build = true;          ///< build each object's closed mesh (false: poses only)
  ObjectSolidOptions object;  ///< the solid of one object
};

/// Builds every object's solid, objects in parallel. An object whose surface cannot be built
/// keeps no solid and says why in solid_error; a cancellation ends the stage (Cancelled).
void build_solids(std::vector<ReconstructedObject>& objects, const std::vector<TemplateModel>& models,
                  const ObjectSolidOptions& options, Progress& progress = no_progress());

}  // namespace infermod
