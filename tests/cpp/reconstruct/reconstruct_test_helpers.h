#pragma once
// A scene as Reconstruct's verify, compete and remove stages read it (reconstruct/scene_view.h),
// put together by hand instead of by the scene loop: the templates, a cloud the test fills, the
// prepared cloud's density, noise allowance and floor set directly, and the kept and rejected
// objects.
#include <cmath>
#include <memory>
#include <vector>

#include "infermod/reconstruct/reconstruct_options.h"
#include "infermod/reconstruct/reconstructed_object.h"
#include "infermod/reconstruct/scene_view.h"
#include "recognize/recognize_test_helpers.h"

namespace infermod::test {

class HandScene {
 public:
  explicit HandScene(std::vector<TemplateModel> models = {box_model()}) : models_(std::move(models)) {}
  HandScene(const HandScene&) = delete;
  HandScene& operator=(const HandScene&) = delete;

  ReconstructOptions options;
  TestCloud cloud;
  /// Only its density, noise allowance and floor are read: the stages read the points through
  /// SceneView::cloud, which is `cloud`.
  PreparedCloud prepared;
  std::vector<ReconstructedObject> kept;
  std::vector<RejectedPlace> rejected;
  /// Whether the compete stage gets point-pair tables (built on the first view()).
  bool pair_tables = false;

  const TemplateModel& model(std::int32_t i = 0) const { return models_[static_cast<std::size_t>(i)]; }

  /// The scene as it stands (valid until the cloud changes). What is fixed once a scene is set
  /// up (RecognitionContext) is made from options and prepared.density on the first call, as
  /// the scene loop makes it.
  SceneView view() {
    if (!context_) {
      HypothesisOptions h = hypothesis_options(options);
      if (h.min_support_distance <= 0.0 && prepared.density > 0.0)
        h.min_support_distance = 1.0 / std::sqrt(prepared.density);
      h.min_support_distance = prepared.wide(h.min_support_distance);
      std::vector<double> expected;
      for (const auto& m : models_) expected.push_back(prepared.density * M_PI * m.priors.delta * m.priors.delta);
      std::vector<PointPairModel> tables;
      for (const auto& m : models_)
        if (pair_tables)
          tables.push_back(build_point_pair_model(m.dense, m.dense_normals, m.diameter, options.sweep.voting));
      context_ = std::make_unique<RecognitionContext>(
          RecognitionContext{models_, options, h,
                             SignatureComparator(models_.front().priors.options.omega, options.search.kappa,
                                                 options.search.sign_flips, options.search.normal_weight),
                             std::move(expected), std::move(tables), smallest_delta(models_)});
    }
    return SceneView{*context_, prepared, cloud.view(), kept, rejected};
  }

 private:
  std::vector<TemplateModel> models_;
  std::unique_ptr<RecognitionContext> context_;
};

}  // namespace infermod::test
