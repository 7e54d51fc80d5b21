#pragma once
// RESULT.json: what a recognition / reconstruction run found (docs/formats.md). The reconstruct
// pipeline writes it; peers in bench/ write it too; `infermod eval` compares it with SCENE.json.
#include <optional>
#include <string>
#include <vector>

#include "infermod/scan/scene.h"

namespace infermod {

struct FoundObject {
  std::string template_name;      ///< a template of the truth scene or of the result's own list
  Pose pose = Pose::Identity();   ///< template -> scene, as in SCENE.json
  std::string mesh;               ///< reconstructed mesh file ("" = none); relative to the result file's folder
  std::optional<double> score;    ///< confidence (higher is better); orders the matching
};

struct RecognitionResult {
  std::vector<SceneTemplate> templates;  ///< optional extra templates (names not in the truth scene)
  std::vector<FoundObject> objects;
  std::string scene_mesh;                ///< optional whole-scene surface (e.g. a peer's Poisson mesh), "" = none
  std::string method;                    ///< free text naming what produced the result
  std::optional<double> seconds;         ///< optional run time of the method
};

/// Parses RESULT.json text; throws Error naming the key (e.g. "objects[1].pose: expected 16
/// numbers, got 9", "objects[0]: missing key \"template\"").
RecognitionResult parse_result_json(const std::string& text, const std::string& what = "RESULT.json");
RecognitionResult read_result(const std::string& path);
std::string result_to_json(const RecognitionResult& result);
void write_result(const std::string& path, const RecognitionResult& result);

}  // namespace infermod
