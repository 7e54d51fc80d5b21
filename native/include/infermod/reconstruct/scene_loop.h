#pragma once
// The scene loop of Reconstruct (Algorithms 2-4, B.3.b "Incremental Recognition"): objects are
// recognized one at a time, the points each kept object explains leave the cloud, and the
// tolerances relax when the evidence runs out; then the point-pair sweep looks at what is left.
// One object at a time is also the dissertation's semi-automatic mode: a caller accepts or
// rejects each candidate.
#include <memory>
#include <optional>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/reconstruct/reconstruct_options.h"
#include "infermod/reconstruct/reconstruct_result.h"

namespace infermod {

/// The loop over one cloud with prepared and calibrated templates (reconstruction.h does that
/// setup from meshes). The cloud needs normals pointing out of the objects (towards the
/// scanner); the models must outlive the loop.
class SceneLoop {
 public:
  /// Prepares the cloud (cloud_preparation.h). Throws Error for an empty cloud, one without
  /// normals, NaN values, no templates, templates analyzed with different omega, a template
  /// without tolerances, or bad options.
  SceneLoop(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& options,
            Progress& progress = no_progress());
  ~SceneLoop();

  /// The next object the search finds (not yet kept: its points are still in the cloud), or
  /// none when the evidence has run out (stats().stop_reason says why). Cancelled via progress.
  std::optional<ReconstructedObject> next(Progress& progress = no_progress());
  /// Keeps the object: its points leave the cloud and it joins kept().
  void accept(ReconstructedObject object);
  /// Discards it: its points stay; the same template is not proposed near the same place again.
  void reject(const ReconstructedObject& object);

  const std::vector<ReconstructedObject>& kept() const;
  const ReconstructStats& stats() const;
  /// The kept objects, leftover points, start tolerances, stats and timings so far.
  ReconstructResult result() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Runs a loop to the end, keeping every object, and builds the solids when options.solid.build.
ReconstructResult run_scene_loop(const PointCloud& cloud, const std::vector<TemplateModel>& models,
                                 const ReconstructOptions& options, Progress& progress = no_progress());

}  // namespace infermod
