#pragma once
// Everything `infermod eval` reports: recognition (match_objects), the reconstructed meshes of
// found objects (topology, self-intersections, Chamfer distance, volume ratio, interpenetration)
// and an optional whole-scene surface (scene_surface_metrics).
#include <optional>

#include "infermod/base/progress.h"
#include "infermod/eval/chamfer_distance.h"
#include "infermod/eval/interpenetration_volume.h"
#include "infermod/eval/match_objects.h"
#include "infermod/eval/scene_surface_metrics.h"

namespace infermod {

struct EvaluationOptions {
  MatchOptions match;
  int chamfer_samples = 20000;       ///< samples per surface for Chamfer distances; >= 10
  double overlap_cell = 0.01;        ///< interpenetration column size, fraction of the smaller diagonal
  bool self_intersections = true;    ///< count self-intersections of each object mesh
  SceneSurfaceOptions scene_surface;
};

struct ObjectMeshMetrics {
  int found = -1;                    ///< index into the result's objects
  int truth = -1;                    ///< the true object compared with (matched, or nearest center), -1 none
  MeshTopology topology;
  std::size_t self_intersections = 0;
  double chamfer_percent = -1;       ///< Chamfer distance to the true posed template, % of its diameter
  double volume_ratio = -1;          ///< enclosed volume / true volume; -1 unless both are watertight
};

struct EvaluationReport {
  MatchResult match;
  std::vector<ObjectMeshMetrics> meshes;   ///< found objects that carry a mesh
  InterpenetrationResult interpenetration; ///< between the object meshes
  double interpenetration_fraction = 0;    ///< total / summed true volume of the objects with meshes
  std::optional<SceneSurfaceMetrics> scene_surface;
};

/// Evaluates result against truth. Template paths of truth resolve against truth_dir, mesh and
/// template paths of result against result_dir. Throws Error for unreadable files, unknown
/// template names or invalid poses; Cancelled via progress.
EvaluationReport evaluate_result(const Scene& truth, const std::string& truth_dir, const RecognitionResult& result,
                                 const std::string& result_dir, const EvaluationOptions& options = {},
                                 Progress& progress = no_progress());

}  // namespace infermod
