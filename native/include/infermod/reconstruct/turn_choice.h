#pragma once
// The compete stage's last step (beyond the dissertation): a template that a half turn about one
// of its principal axes carries almost, but not quite, onto itself (a potted-meat can turned end
// over end, its key side and its plain side swapped) fits one view nearly as well either way,
// and the ICP residual cannot tell the two apart. What can is the side the scanner saw: with a
// viewpoint, the candidate is turned half-way about each such axis, refined, and the turn whose
// camera-facing, unhidden surface the scan covers best is kept. Off by default: on real
// depth-camera frames that measure is too noisy to decide differences this small
// (docs/reconstruct.md, "Near-symmetric turns").
#include <vector>

#include <Eigen/Core>

#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct SceneView;
struct TemplateModel;

/// Half turns about the template's principal axes (about its symmetry center, template
/// coordinates) that are not in its symmetry set: the turns worth trying. Empty for a
/// spherical template.
std::vector<Eigen::Matrix3d> asymmetric_half_turns(const TemplateModel& model);

/// The candidate, or its best turn (as described above) when that covers more of what the
/// scanner could see by compete.turn_margin and passes every acceptance test. Needs a
/// viewpoint; without one, or with compete.half_turns off, the candidate is returned unchanged.
ReconstructedObject choose_turn(const SceneView& scene, ReconstructedObject candidate);

}  // namespace infermod
