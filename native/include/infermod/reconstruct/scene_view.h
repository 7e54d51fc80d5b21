#pragma once
// What the stages after the search read while they try hypotheses: the templates and what was
// derived from them once (RecognitionContext), and the scene as it stands (SceneView). Both
// are read only while a batch of hypotheses is tried in parallel.
#include <vector>

#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/patch_similarity.h"
#include "infermod/recognize/point_pair_voting.h"
#include "infermod/reconstruct/cloud_preparation.h"
#include "infermod/reconstruct/reconstruct_options.h"

namespace infermod {

/// Fixed once a scene is set up.
struct RecognitionContext {
  const std::vector<TemplateModel>& models;
  const ReconstructOptions& options;
  HypothesisOptions hypothesis;             ///< the search's, with the support distance floor resolved
  SignatureComparator comparator;
  std::vector<double> expected;             ///< per template: points a fully seen patch holds at unit scale
  std::vector<PointPairModel> pair_models;  ///< per template, when the compete or sweep stage votes
  double min_delta = 0.0;                   ///< the smallest support radius
};

/// The scene as it stands.
struct SceneView {
  const RecognitionContext& context;
  const PreparedCloud& prepared;
  CloudView cloud;                          ///< positions, normals, trees, active points, visibility
  const std::vector<ReconstructedObject>& kept;
  const std::vector<RejectedPlace>& rejected;

  const ReconstructOptions& options() const { return context.options; }
  const std::vector<TemplateModel>& models() const { return context.models; }
  const TemplateModel& model(std::int32_t i) const { return context.models[static_cast<std::size_t>(i)]; }
  /// A distance test's length, never below what the noise allows for.
  double wide(double length) const { return prepared.wide(length); }
  /// Whether the cloud has position noise the tests allow for.
  bool noisy() const { return prepared.noise_allowed > 0.0; }
};

}  // namespace infermod
