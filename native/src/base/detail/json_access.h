#pragma once
// Shared pieces of the JSON readers (SCENE.json, RESULT.json): typed access that throws
// infermod::Error naming the key path. Only .cpp files include this (nlohmann stays private).
#include <nlohmann/json.hpp>
#include <string>

#include "infermod/base/error.h"
#include "infermod/scan/scene.h"

namespace infermod::detail {

inline const char* json_type(const nlohmann::json& j) { return j.type_name(); }

inline const nlohmann::json& require_key(const nlohmann::json& obj, const char* key, const std::string& where) {
  INFERMOD_CHECK(obj.is_object(), where << ": expected an object, got " << json_type(obj));
  auto it = obj.find(key);
  INFERMOD_CHECK(it != obj.end(), where << ": missing key \"" << key << "\"");
  return *it;
}

inline std::string require_string(const nlohmann::json& obj, const char* key, const std::string& where) {
  const auto& v = require_key(obj, key, where);
  INFERMOD_CHECK(v.is_string(), where << "." << key << ": expected a string, got " << json_type(v));
  return v.get<std::string>();
}

/// A pose: 16 numbers, row-major.
inline Pose parse_pose(const nlohmann::json& v, const std::string& where) {
  INFERMOD_CHECK(v.is_array(), where << ": expected an array of 16 numbers (row-major 4x4), got " << json_type(v));
  INFERMOD_CHECK(v.size() == 16, where << ": expected 16 numbers (row-major 4x4), got " << v.size());
  Pose p;
  for (int i = 0; i < 16; ++i) {
    INFERMOD_CHECK(v[i].is_number(), where << "[" << i << "]: expected a number, got " << json_type(v[i]));
    p(i / 4, i % 4) = v[i].get<double>();
  }
  decompose_pose(p, where);
  return p;
}

inline nlohmann::json pose_json(const Pose& p) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 16; ++i) a.push_back(p(i / 4, i % 4));
  return a;
}

inline std::string read_text_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  INFERMOD_CHECK(f, path << ": cannot open the file for reading");
  std::string s;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

inline void write_text_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  INFERMOD_CHECK(f, path << ": cannot open the file for writing");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  INFERMOD_CHECK(ok && closed, path << ": writing failed (disk full?)");
}

inline nlohmann::json parse_json_text(const std::string& text, const std::string& what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(what + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::out_of_range&) {
    // nlohmann reports a number beyond double range (1e400) this way, not as a parse error.
    throw Error(what + ": not valid JSON (a number beyond the range of a double)");
  }
}

}  // namespace infermod::detail
