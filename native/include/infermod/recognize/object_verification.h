#pragma once
// Checks a posed template against the cloud before it is kept: how much of the cloud near it
// the template explains, how much of the template the cloud supports, and how many cloud points
// lie deep inside the posed solid, where nothing could have been seen. The last is the "third
// test" the dissertation describes but did not perform (samples where they should not be).
#include <algorithm>

#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/similarity.h"
#include "infermod/recognize/template_model.h"

namespace infermod {

struct VerificationOptions {
  double fit_distance = 0.0;       ///< a cloud point is explained within this distance of the posed surface (length); > 0
  double normal_angle_degrees = 60.0;  ///< ... and with normals agreeing this well
  double inside_depth = 0.0;       ///< a point deeper than this inside the posed solid is a violation (length); > 0
  /// An explained point covers the template's dense samples within this distance of it
  /// (length, cloud units), so that coverage measures seen area rather than point count: in a
  /// sparse scan one point stands for more surface than one dense sample. 0 = only the
  /// nearest dense sample.
  double cover_radius = 0.0;
  /// Points in the posed box count against purity only within this distance of the posed
  /// surface, or inside it (length); farther ones are other objects sitting in the box's empty
  /// corners (an L-shaped drill's box holds a banana). 0 = every point in the box.
  double shell_distance = 0.0;
  /// Look at every stride-th cloud point only and scale the counts back up (an estimate, for
  /// quick checks of many poses); >= 1.
  int stride = 1;
  /// With a viewpoint (CloudView::visibility): every visibility_stride-th dense template sample
  /// is looked at from it (VisibilityMap::classify_surface, with min_facing_cosine).
  int visibility_stride = 2;
  double min_facing_cosine = 0.2;
};

struct Verification {
  std::int32_t explained = 0;   ///< active cloud points on the posed surface
  std::int32_t violations = 0;  ///< active cloud points deep inside the posed solid
  double coverage = 0.0;        ///< fraction of the template's dense samples with an explained cloud point near them
  std::int32_t in_box = 0;      ///< active cloud points inside the posed bounding box
  std::int32_t explained_in_box = 0;  ///< of those, explained
  /// With a viewpoint only (else all 0): template samples looked at from it, those of them
  /// facing it and not hidden behind observed points (visible), of those the covered ones and
  /// the ones the scanner looked through (it observed a surface behind them).
  std::int32_t visibility_tested = 0, visible = 0, visible_covered = 0, seen_through = 0;
  double visible_coverage() const { return visible ? static_cast<double>(visible_covered) / visible : 0.0; }
  /// The share of what the scanner could see of the posed template that the cloud supports:
  /// visible_coverage with a viewpoint, coverage of the whole surface without one.
  double supported_share() const { return visibility_tested > 0 ? visible_coverage() : coverage; }
  /// explained / in_box, at most 1 (explained also counts points just outside the box, within
  /// the fit distance): a wrong template laid over part of another object leaves most of the
  /// points around it unexplained.
  double purity() const { return in_box ? std::min(1.0, static_cast<double>(explained) / in_box) : 0.0; }
  /// How well the pose accounts for its region: explained minus unexplained points in the box,
  /// minus twice the points it would hide inside itself. Ranks rival candidates for one place.
  double quality() const { return 2.0 * explained_in_box - in_box - 2.0 * violations; }
};

/// Evaluates pose (template -> cloud) of model against the active cloud points within the
/// posed bounding sphere. Inside/outside comes from the nearest dense template sample and its
/// outward normal. Thread-safe.
Verification verify_object(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                           const VerificationOptions& options);

/// RMS distance of the cloud points (indices) to the posed template's surface, measured as the
/// verification measures it (nearest dense sample and its tangent plane); length. 0 for no points.
double fit_rms(const CloudView& cloud, const TemplateModel& model, const Similarity& pose, const Indices& points);

/// Active cloud points within `distance` of the posed template surface (nearest dense sample),
/// optionally also requiring agreeing normals (cos_normal > -1).
Indices points_near_posed_template(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                                   double distance, double cos_normal = -2.0);

}  // namespace infermod
