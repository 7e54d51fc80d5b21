#pragma once
// A quick check of a whole-object pose from a local alignment: how many of a fixed subset of
// the template's surface samples land on cloud points with agreeing normals. It picks among
// the alignments a canonical frame leaves open (axis signs; the spin about the normal when a
// patch spreads equally in two directions, like a flat disc or a cube corner) and lets a wrong
// root alignment fail before the breadth-first walk is paid for.
#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/similarity.h"
#include "infermod/recognize/template_model.h"

namespace infermod {

struct PoseSupport {
  int tested = 0;
  int supported = 0;
  double fraction() const { return tested ? static_cast<double>(supported) / tested : 0.0; }
};

/// Tests every (dense_count / samples)-th dense sample of model: mapped by pose, supported when
/// an active cloud point lies within distance of it and its normal is within 60 degrees.
/// With a viewpoint (CloudView::visibility) only the samples the scanner could have seen
/// (facing it, not hidden behind observed points) are tested.
PoseSupport pose_support(const CloudView& cloud, const TemplateModel& model, const Similarity& pose, double distance,
                         int samples = 120);

}  // namespace infermod
