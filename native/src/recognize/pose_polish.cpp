#include "infermod/recognize/pose_polish.h"

namespace infermod {

PolishedPose polish_pose(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                         const VerificationOptions& vo, const PosePolishOptions& o) {
  PolishedPose best{pose, verify_object(cloud, model, pose, vo), 0};
  for (const double step : o.steps) {
    for (int move = 0; move < o.max_moves; ++move) {
      PolishedPose next = best;
      for (int axis = 0; axis < 3; ++axis)
        for (const double sign : {1.0, -1.0}) {
          Similarity t = best.pose;
          t.translation += sign * step * best.pose.rotation.col(axis);
          const Verification v = verify_object(cloud, model, t, vo);
          if (v.quality() > next.verification.quality()) next.pose = t, next.verification = v;
        }
      if (next.verification.quality() <= best.verification.quality()) break;
      best = next;
      ++best.moves;
    }
  }
  return best;
}

}  // namespace infermod
