#include "infermod/eval/result_json.h"

#include <cmath>

#include "base/detail/json_access.h"

namespace infermod {

using nlohmann::json;

RecognitionResult parse_result_json(const std::string& text, const std::string& what) {
  const json j = detail::parse_json_text(text, what);
  INFERMOD_CHECK(j.is_object(), what << ": expected a JSON object at the top level, got " << j.type_name());
  RecognitionResult r;
  if (auto t = j.find("templates"); t != j.end()) {
    INFERMOD_CHECK(t->is_array(), what << ": templates: expected an array, got " << t->type_name());
    for (std::size_t i = 0; i < t->size(); ++i) {
      const std::string where = what + ": templates[" + std::to_string(i) + "]";
      r.templates.push_back({detail::require_string((*t)[i], "name", where), detail::require_string((*t)[i], "path", where)});
    }
  }
  const json& objects = detail::require_key(j, "objects", what);
  INFERMOD_CHECK(objects.is_array(), what << ": objects: expected an array, got " << objects.type_name());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string where = what + ": objects[" + std::to_string(i) + "]";
    FoundObject o;
    o.template_name = detail::require_string(objects[i], "template", where);
    o.pose = detail::parse_pose(detail::require_key(objects[i], "pose", where), where + ".pose");
    if (auto m = objects[i].find("mesh"); m != objects[i].end() && !m->is_null()) {
      INFERMOD_CHECK(m->is_string(), where << ".mesh: expected a string, got " << m->type_name());
      o.mesh = m->get<std::string>();
    }
    if (auto s = objects[i].find("score"); s != objects[i].end() && !s->is_null()) {
      INFERMOD_CHECK(s->is_number() && std::isfinite(s->get<double>()), where << ".score: expected a finite number");
      o.score = s->get<double>();
    }
    r.objects.push_back(std::move(o));
  }
  if (auto m = j.find("scene_mesh"); m != j.end() && !m->is_null()) {
    INFERMOD_CHECK(m->is_string(), what << ": scene_mesh: expected a string, got " << m->type_name());
    r.scene_mesh = m->get<std::string>();
  }
  if (auto m = j.find("method"); m != j.end() && m->is_string()) r.method = m->get<std::string>();
  if (auto s = j.find("seconds"); s != j.end() && !s->is_null()) {
    INFERMOD_CHECK(s->is_number(), what << ": seconds: expected a number, got " << s->type_name());
    r.seconds = s->get<double>();
  }
  return r;
}

RecognitionResult read_result(const std::string& path) { return parse_result_json(detail::read_text_file(path), path); }

std::string result_to_json(const RecognitionResult& r) {
  json j;
  j["format"] = "infermod-result";
  j["version"] = 1;
  if (!r.method.empty()) j["method"] = r.method;
  if (r.seconds) j["seconds"] = *r.seconds;
  if (!r.templates.empty()) {
    j["templates"] = json::array();
    for (const auto& t : r.templates) j["templates"].push_back({{"name", t.name}, {"path", t.path}});
  }
  j["objects"] = json::array();
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const auto& o = r.objects[i];
    decompose_pose(o.pose, "objects[" + std::to_string(i) + "].pose");
    json e = {{"template", o.template_name}, {"pose", detail::pose_json(o.pose)}};
    if (!o.mesh.empty()) e["mesh"] = o.mesh;
    if (o.score) e["score"] = *o.score;
    j["objects"].push_back(std::move(e));
  }
  if (!r.scene_mesh.empty()) j["scene_mesh"] = r.scene_mesh;
  return j.dump(1) + "\n";
}

void write_result(const std::string& path, const RecognitionResult& r) { detail::write_text_file(path, result_to_json(r)); }

}  // namespace infermod
