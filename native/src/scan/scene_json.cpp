#include "infermod/scan/scene_json.h"

#include <filesystem>

#include "base/detail/json_access.h"

namespace infermod {

using nlohmann::json;

Scene parse_scene_json(const std::string& text, const std::string& what) {
  const json j = detail::parse_json_text(text, what);
  INFERMOD_CHECK(j.is_object(), what << ": expected a JSON object at the top level, got " << j.type_name());
  Scene scene;
  const json& templates = detail::require_key(j, "templates", what);
  INFERMOD_CHECK(templates.is_array(), what << ": templates: expected an array, got " << templates.type_name());
  for (std::size_t i = 0; i < templates.size(); ++i) {
    const std::string where = what + ": templates[" + std::to_string(i) + "]";
    SceneTemplate t;
    t.name = detail::require_string(templates[i], "name", where);
    t.path = detail::require_string(templates[i], "path", where);
    if (auto d = templates[i].find("distractor"); d != templates[i].end()) {
      INFERMOD_CHECK(d->is_boolean(), where << ".distractor: expected true or false, got " << d->type_name());
      t.distractor = d->get<bool>();
    }
    scene.templates.push_back(std::move(t));
  }
  const json& objects = detail::require_key(j, "objects", what);
  INFERMOD_CHECK(objects.is_array(), what << ": objects: expected an array, got " << objects.type_name());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string where = what + ": objects[" + std::to_string(i) + "]";
    SceneObject o;
    o.template_name = detail::require_string(objects[i], "template", where);
    o.pose = detail::parse_pose(detail::require_key(objects[i], "pose", where), where + ".pose");
    scene.objects.push_back(std::move(o));
  }
  if (auto g = j.find("ground"); g != j.end()) {
    if (g->is_null()) {
      scene.ground = false;
    } else {
      INFERMOD_CHECK(g->is_object(), what << ": ground: expected an object {\"z\": number} or null, got " << g->type_name());
      const json& z = detail::require_key(*g, "z", what + ": ground");
      INFERMOD_CHECK(z.is_number(), what << ": ground.z: expected a number, got " << z.type_name());
      scene.ground_z = z.get<double>();
    }
  }
  try {
    validate_scene(scene);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  return scene;
}

Scene read_scene(const std::string& path) { return parse_scene_json(detail::read_text_file(path), path); }

std::string scene_to_json(const Scene& scene) {
  validate_scene(scene);
  json j;
  j["format"] = "infermod-scene";
  j["version"] = 1;
  j["templates"] = json::array();
  for (const auto& t : scene.templates) {
    json tj = {{"name", t.name}, {"path", t.path}};
    if (t.distractor) tj["distractor"] = true;
    j["templates"].push_back(tj);
  }
  j["objects"] = json::array();
  for (const auto& o : scene.objects) j["objects"].push_back({{"template", o.template_name}, {"pose", detail::pose_json(o.pose)}});
  j["ground"] = scene.ground ? json{{"z", scene.ground_z}} : json(nullptr);
  return j.dump(1) + "\n";
}

void write_scene(const std::string& path, const Scene& scene) { detail::write_text_file(path, scene_to_json(scene)); }

std::string scene_base_dir(const std::string& scene_path) {
  const auto parent = std::filesystem::path(scene_path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace infermod
