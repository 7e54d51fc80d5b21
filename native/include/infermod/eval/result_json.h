#pragma once
// RESULT.json: what a recognition / reconstruction run found (docs/formats.md). The reconstruct
// pipeline writes it; peers in bench/ write it too; `infermod eval` compares it with SCENE.json.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "infermod/scan/scene.h"

namespace infermod {

/// A number, flag or text among a result's method-specific fields.
using ResultValue = std::variant<bool, std::int64_t, double, std::string>;
/// Method-specific fields by name, in order (written after the standard keys, read back as
/// they were written; eval ignores them).
using ResultFields = std::vector<std::pair<std::string, ResultValue>>;

struct FoundObject {
  std::string template_name;      ///< a template of the truth scene or of the result's own list
  Pose pose = Pose::Identity();   ///< template -> scene, as in SCENE.json
  std::string mesh;               ///< reconstructed mesh file ("" = none); relative to the result file's folder
  std::optional<double> score;    ///< confidence (higher is better); orders the matching
  ResultFields details;           ///< e.g. infermod's found_by, patch counts, coverage
};

struct ResultTemplate {
  std::string name;
  std::string path;               ///< mesh file; relative paths are relative to the result file's folder
  ResultFields details;           ///< e.g. infermod's calibrated tolerances
};

struct RecognitionResult {
  std::vector<ResultTemplate> templates;  ///< templates used; eval loads those whose names are not in the truth scene
  std::vector<FoundObject> objects;
  std::string scene_mesh;                 ///< optional whole-scene surface (e.g. a peer's Poisson mesh), "" = none
  std::string method;                     ///< free text naming what produced the result
  std::optional<double> seconds;          ///< optional run time of the method
  std::string cloud;                      ///< optional: the cloud it ran on
  ResultFields summary;                   ///< method-specific top-level fields
  /// Method-specific groups of fields, each an object under its name (infermod: stats,
  /// timings_s, options).
  std::vector<std::pair<std::string, ResultFields>> sections;
};

/// The value of name in fields, or nullptr.
const ResultValue* find_field(const ResultFields& fields, const std::string& name);

/// Parses RESULT.json text; throws Error naming the key (e.g. "objects[1].pose: expected 16
/// numbers, got 9", "objects[0]: missing key \"template\"", a format or version this build
/// does not read). Keys it does not know become details, summary fields or sections.
RecognitionResult parse_result_json(const std::string& text, const std::string& what = "RESULT.json");
RecognitionResult read_result(const std::string& path);
std::string result_to_json(const RecognitionResult& result);
void write_result(const std::string& path, const RecognitionResult& result);

}  // namespace infermod
