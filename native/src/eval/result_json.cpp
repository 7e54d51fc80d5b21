#include "infermod/eval/result_json.h"

#include <cmath>

#include "base/detail/json_access.h"

namespace infermod {

using nlohmann::json;

namespace {

constexpr const char* kFormat = "infermod-result";
constexpr std::int64_t kVersion = 1;

json value_json(const ResultValue& v) {
  return std::visit([](const auto& x) { return json(x); }, v);
}

json fields_json(const ResultFields& fields) {
  json j = json::object();
  for (const auto& [name, value] : fields) j[name] = value_json(value);
  return j;
}

/// Scalars are kept; null, arrays and objects are not method fields.
bool as_value(const json& v, ResultValue& out) {
  if (v.is_boolean()) out = v.get<bool>();
  else if (v.is_number_integer()) out = v.get<std::int64_t>();
  else if (v.is_number()) out = v.get<double>();
  else if (v.is_string()) out = v.get<std::string>();
  else return false;
  return true;
}

/// The scalar members of obj whose names are not in standard, in order.
ResultFields other_fields(const json& obj, std::initializer_list<const char*> standard) {
  ResultFields out;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    for (const char* k : standard) known = known || it.key() == k;
    ResultValue v;
    if (!known && as_value(it.value(), v)) out.emplace_back(it.key(), std::move(v));
  }
  return out;
}

void check_format(const json& j, const std::string& what) {
  if (auto f = j.find("format"); f != j.end())
    INFERMOD_CHECK(f->is_string() && f->get<std::string>() == kFormat,
                   what << ": format: expected \"" << kFormat << "\", got " << f->dump());
  if (auto v = j.find("version"); v != j.end())
    INFERMOD_CHECK(v->is_number_integer() && v->get<std::int64_t>() >= 1 && v->get<std::int64_t>() <= kVersion,
                   what << ": version " << v->dump() << " is not one this build reads (1.." << kVersion << ")");
}

ResultTemplate parse_template(const json& t, const std::string& where) {
  return {detail::require_string(t, "name", where), detail::require_string(t, "path", where), other_fields(t, {"name", "path"})};
}

FoundObject parse_object(const json& o, const std::string& where) {
  FoundObject f;
  f.template_name = detail::require_string(o, "template", where);
  f.pose = detail::parse_pose(detail::require_key(o, "pose", where), where + ".pose");
  if (auto m = o.find("mesh"); m != o.end() && !m->is_null()) {
    INFERMOD_CHECK(m->is_string(), where << ".mesh: expected a string, got " << m->type_name());
    f.mesh = m->get<std::string>();
  }
  if (auto s = o.find("score"); s != o.end() && !s->is_null()) {
    INFERMOD_CHECK(s->is_number() && std::isfinite(s->get<double>()), where << ".score: expected a finite number");
    f.score = s->get<double>();
  }
  f.details = other_fields(o, {"template", "pose", "mesh", "score"});
  return f;
}

}  // namespace

const ResultValue* find_field(const ResultFields& fields, const std::string& name) {
  for (const auto& [n, v] : fields)
    if (n == name) return &v;
  return nullptr;
}

RecognitionResult parse_result_json(const std::string& text, const std::string& what) {
  const json j = detail::parse_json_text(text, what);
  INFERMOD_CHECK(j.is_object(), what << ": expected a JSON object at the top level, got " << j.type_name());
  check_format(j, what);
  RecognitionResult r;
  if (auto t = j.find("templates"); t != j.end()) {
    INFERMOD_CHECK(t->is_array(), what << ": templates: expected an array, got " << t->type_name());
    for (std::size_t i = 0; i < t->size(); ++i) r.templates.push_back(parse_template((*t)[i], what + ": templates[" + std::to_string(i) + "]"));
  }
  const json& objects = detail::require_key(j, "objects", what);
  INFERMOD_CHECK(objects.is_array(), what << ": objects: expected an array, got " << objects.type_name());
  for (std::size_t i = 0; i < objects.size(); ++i) r.objects.push_back(parse_object(objects[i], what + ": objects[" + std::to_string(i) + "]"));
  if (auto m = j.find("scene_mesh"); m != j.end() && !m->is_null()) {
    INFERMOD_CHECK(m->is_string(), what << ": scene_mesh: expected a string, got " << m->type_name());
    r.scene_mesh = m->get<std::string>();
  }
  if (auto m = j.find("method"); m != j.end() && m->is_string()) r.method = m->get<std::string>();
  if (auto c = j.find("cloud"); c != j.end() && c->is_string()) r.cloud = c->get<std::string>();
  if (auto s = j.find("seconds"); s != j.end() && !s->is_null()) {
    INFERMOD_CHECK(s->is_number(), what << ": seconds: expected a number, got " << s->type_name());
    r.seconds = s->get<double>();
  }
  const std::initializer_list<const char*> standard = {"format", "version", "templates", "objects", "scene_mesh", "method", "cloud", "seconds"};
  r.summary = other_fields(j, standard);
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.value().is_object()) r.sections.emplace_back(it.key(), other_fields(it.value(), {}));
  return r;
}

RecognitionResult read_result(const std::string& path) { return parse_result_json(detail::read_text_file(path), path); }

std::string result_to_json(const RecognitionResult& r) {
  json j = fields_json(r.summary);
  for (const auto& [name, fields] : r.sections) j[name] = fields_json(fields);
  j["format"] = kFormat;
  j["version"] = kVersion;
  if (!r.method.empty()) j["method"] = r.method;
  if (!r.cloud.empty()) j["cloud"] = r.cloud;
  if (r.seconds) j["seconds"] = *r.seconds;
  if (!r.templates.empty()) {
    j["templates"] = json::array();
    for (const auto& t : r.templates) {
      json e = fields_json(t.details);
      e["name"] = t.name, e["path"] = t.path;
      j["templates"].push_back(std::move(e));
    }
  }
  j["objects"] = json::array();
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const auto& o = r.objects[i];
    decompose_pose(o.pose, "objects[" + std::to_string(i) + "].pose");
    json e = fields_json(o.details);
    e["template"] = o.template_name, e["pose"] = detail::pose_json(o.pose);
    if (!o.mesh.empty()) e["mesh"] = o.mesh;
    if (o.score) e["score"] = *o.score;
    j["objects"].push_back(std::move(e));
  }
  if (!r.scene_mesh.empty()) j["scene_mesh"] = r.scene_mesh;
  return j.dump(1) + "\n";
}

void write_result(const std::string& path, const RecognitionResult& r) { detail::write_text_file(path, result_to_json(r)); }

}  // namespace infermod
