#pragma once
// Beyond the dissertation: a pose polish that slides the posed template along its own axes
// while that makes it account for its region better (Verification::quality). Point-to-plane
// ICP is blind to a box slid along the faces it sees (the residuals stay zero), so a partly
// seen box can settle a centimeter or two off and leave a strip of its own points behind,
// which a later, wrong candidate then explains.
#include "infermod/recognize/object_verification.h"

namespace infermod {

struct PosePolishOptions {
  /// Slide lengths tried, longest first (length, cloud units); each is tried along the
  /// template's three axes both ways until no move improves the quality. Empty = no polish.
  std::vector<double> steps;
  int max_moves = 8;  ///< per step length; >= 0
};

struct PolishedPose {
  Similarity pose;
  Verification verification;  ///< of pose
  int moves = 0;              ///< slides taken
};

/// Polishes pose against the active cloud as described above. Thread-safe.
PolishedPose polish_pose(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                         const VerificationOptions& verification, const PosePolishOptions& options);

}  // namespace infermod
