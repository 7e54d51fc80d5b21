#pragma once
// SCENE.json reading and writing (the format is documented in docs/formats.md).
#include <string>

#include "infermod/scan/scene.h"

namespace infermod {

/// Parses SCENE.json text. what names the source in messages (a file name). Throws Error naming
/// the key for malformed input: e.g. "scene.json: objects[2].pose: expected 16 numbers, got 12",
/// "scene.json: templates[0]: missing key \"path\"", or an object naming an unknown template.
Scene parse_scene_json(const std::string& text, const std::string& what = "SCENE.json");
/// Reads and parses a SCENE.json file; throws Error when it cannot be read or is malformed.
Scene read_scene(const std::string& path);
/// The JSON text of scene (pretty-printed, poses as 16 numbers row-major under "pose").
std::string scene_to_json(const Scene& scene);
/// Writes scene_to_json(scene) to path; throws Error when the file cannot be written.
void write_scene(const std::string& path, const Scene& scene);

/// The folder of a scene file (for resolving relative template paths), "." when it has none.
std::string scene_base_dir(const std::string& scene_path);

}  // namespace infermod
