#pragma once
// Algorithm 4, lines 7-8 (Fig. 22): the cloud points a kept object explains leave the cloud, so
// they do not disturb later recognitions.
#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/similarity.h"
#include "infermod/recognize/template_model.h"

namespace infermod {

enum class RemovalMode {
  BoundingBox,  ///< every active point inside the object's oriented bounding box (the dissertation's fast mode)
  Surface,      ///< inside the box and within `distance` of the posed surface or inside the solid (its accurate mode)
};

struct RemovalOptions {
  RemovalMode mode = RemovalMode::Surface;
  double margin = 0.0;    ///< the box grows by this on every side (length); >= 0
  double distance = 0.0;  ///< Surface mode: distance to the posed surface (length); > 0
};

/// Indices of the active points to remove for an object: model posed by pose (template ->
/// cloud). The oriented bounding box is the template's own axis-aligned box carried by the pose.
Indices points_to_remove(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                         const RemovalOptions& options);

}  // namespace infermod
