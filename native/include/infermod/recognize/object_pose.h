#pragma once
// One similarity pose per recognized object: least squares over the fitted patch centers
// (where each fitted patch says its prior's sample lies in the cloud), then ICP of the whole
// template's dense samples against the cloud.
#include "infermod/recognize/structure_recognition.h"

namespace infermod {

struct ObjectPoseOptions {
  bool estimate_scale = false;  ///< fit the scale too (instances at another scale than the template)
  IcpOptions icp;               ///< whole-object refinement; iterations 0 skips it
};

struct ObjectPose {
  Similarity pose;      ///< template -> cloud
  double rms = 0.0;     ///< point-to-plane RMS of the final ICP pairs
  int pairs = 0;        ///< pairs of the final ICP iteration
};

/// Umeyama over (mu_j, T_j(mu_j)) of the fitted priors, scale fixed at `scale` unless
/// options.estimate_scale, then whole-template ICP. With fewer than 3 fitted priors the
/// lowest-numbered fitted prior's transform is used (none fitted: the identity), at `scale`;
/// the scene loop keeps its coarse pose when the cloud supports that better.
ObjectPose estimate_object_pose(const CloudView& cloud, const TemplateModel& model, const StructureResult& structure,
                                double scale, const ObjectPoseOptions& options);

}  // namespace infermod
