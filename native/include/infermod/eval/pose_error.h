#pragma once
// Pose errors between a found and a true pose of one template, minimized over the template's
// symmetries (BOP's symmetry-aware errors, Hodan et al. 2018 and 2020): ADD (Hinterstoisser et
// al. 2012), MSSD and, for a camera frame, MSPD. Unlike closest-point ADD-S, they compare corresponding points, so a
// template turned about its center is wrong unless the turn is one of its symmetries.
#include "infermod/priors/symmetry_detection.h"
#include "infermod/sampling/surface_mesh.h"
#include "infermod/scan/scene.h"

namespace infermod {

struct PoseErrorOptions {
  int angle_steps = 360;   ///< samples of a continuous axis before the refinement; >= 8
};

/// A pinhole camera at the origin looking along +z (the frame of a depth camera's cloud):
/// pixel = (fx x / z + cx, fy y / z + cy). width is the image's, in pixels (BOP scales the MSPD
/// thresholds by width / 640).
struct PinholeCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 640;
};

/// Symmetry-aware ADD: min over symmetries S of the mean over points x of
/// |found(c + S (x - c)) - truth(x)|, a length in scene units. points: #P by 3 in template
/// coordinates (surface samples). A continuous axis is sampled every 360 / angle_steps degrees,
/// then refined by golden-section search about the best sample; a spherical template takes the
/// rotation that aligns the two orientations (the error is then the distance of the centers
/// when the scales agree). With symmetries.none() this is plain ADD. Throws Error for no points.
double symmetric_add(const PointsD& points, const Pose& found, const Pose& truth, const Symmetries& symmetries,
                     const PoseErrorOptions& options = {});

/// BOP's MSSD: min over symmetries of the largest |found(c + S (x - c)) - truth(x)| over the
/// vertices x (#V by 3, template coordinates), a length; continuous axes as in symmetric_add.
double mssd(const PointsD& vertices, const Pose& found, const Pose& truth, const Symmetries& symmetries,
            const PoseErrorOptions& options = {});

/// BOP's MSPD: min over symmetries of the largest image distance, in pixels, between the
/// projections of found(c + S (x - c)) and truth(x) over the vertices x; continuous axes as in
/// symmetric_add. Throws Error for a camera without focal lengths or a vertex at or behind the
/// camera (z <= 0) in either pose.
double mspd(const PointsD& vertices, const Pose& found, const Pose& truth, const Symmetries& symmetries,
            const PinholeCamera& camera, const PoseErrorOptions& options = {});

}  // namespace infermod
