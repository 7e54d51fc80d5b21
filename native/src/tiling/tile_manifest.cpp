#include "infermod/tiling/tile_manifest.h"

#include "base/detail/json_access.h"
#include "infermod/base/printable_text.h"

namespace infermod {
namespace {

constexpr const char* kFormat = "infermod tiles";
constexpr int kVersion = 1;

nlohmann::json box_json(const AxisAlignedBox& b) {
  return {{"min", {b.min.x(), b.min.y(), b.min.z()}}, {"max", {b.max.x(), b.max.y(), b.max.z()}}};
}

Eigen::Vector3f corner(const nlohmann::json& box, const char* key, const std::string& where) {
  const nlohmann::json& v = detail::require_key(box, key, where);
  INFERMOD_CHECK(v.is_array() && v.size() == 3, where << "." << key << ": expected 3 numbers");
  Eigen::Vector3f p;
  for (int i = 0; i < 3; ++i) {
    INFERMOD_CHECK(v[i].is_number(), where << "." << key << "[" << i << "]: expected a number, got " << detail::json_type(v[i]));
    p[i] = v[i].get<float>();
  }
  return p;
}

AxisAlignedBox parse_box(const nlohmann::json& obj, const char* key, const std::string& where) {
  const std::string at = where + "." + key;
  const nlohmann::json& b = detail::require_key(obj, key, where);
  AxisAlignedBox out{corner(b, "min", at), corner(b, "max", at)};
  INFERMOD_CHECK((out.min.array() <= out.max.array()).all(), at << ": min exceeds max");
  return out;
}

std::size_t count(const nlohmann::json& obj, const char* key, const std::string& where) {
  const nlohmann::json& v = detail::require_key(obj, key, where);
  INFERMOD_CHECK(v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0),
                 where << "." << key << ": expected a count, got " << v.dump());
  return v.get<std::size_t>();
}

double number(const nlohmann::json& obj, const char* key, const std::string& where) {
  const nlohmann::json& v = detail::require_key(obj, key, where);
  INFERMOD_CHECK(v.is_number(), where << "." << key << ": expected a number, got " << detail::json_type(v));
  return v.get<double>();
}

}  // namespace

std::string tile_manifest_json(const TileManifest& m) {
  nlohmann::json tiles = nlohmann::json::array();
  for (const TileEntry& t : m.tiles)
    tiles.push_back({{"cloud", t.cloud}, {"points", t.points}, {"core_points", t.core_points}, {"core", box_json(t.core)},
                     {"bounds", box_json(t.bounds)}});
  const nlohmann::json j = {{"format", kFormat}, {"version", kVersion}, {"cloud", m.cloud}, {"points", m.points},
                            {"box", box_json(m.box)}, {"overlap", m.overlap}, {"largest_diameter", m.largest_diameter},
                            {"tiles", tiles}};
  return j.dump(1) + "\n";
}

TileManifest parse_tile_manifest(const std::string& text, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // Also out_of_range (a number beyond double range). The parser quotes the bytes it stopped at, which need not be UTF-8.
    INFERMOD_CHECK(false, what << ": not JSON (" << printable(e.what(), 200) << ")");
  }
  INFERMOD_CHECK(detail::require_string(j, "format", what) == kFormat, what << ": not a tile manifest (format is not \"" << kFormat << "\")");
  const nlohmann::json& version = detail::require_key(j, "version", what);
  INFERMOD_CHECK(version.is_number_integer() && version.get<int>() == kVersion,
                 what << ": tile manifest version " << version.dump() << ", this build reads version " << kVersion);
  TileManifest m;
  m.cloud = detail::require_string(j, "cloud", what);
  m.points = count(j, "points", what);
  m.box = parse_box(j, "box", what);
  m.overlap = number(j, "overlap", what);
  m.largest_diameter = number(j, "largest_diameter", what);
  const nlohmann::json& tiles = detail::require_key(j, "tiles", what);
  INFERMOD_CHECK(tiles.is_array() && !tiles.empty(), what << ".tiles: expected a non-empty array");
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const std::string at = what + ".tiles[" + std::to_string(i) + "]";
    TileEntry t;
    t.cloud = detail::require_string(tiles[i], "cloud", at);
    t.points = count(tiles[i], "points", at);
    t.core_points = count(tiles[i], "core_points", at);
    t.core = parse_box(tiles[i], "core", at);
    t.bounds = parse_box(tiles[i], "bounds", at);
    m.tiles.push_back(std::move(t));
  }
  return m;
}

TileManifest read_tile_manifest(const std::string& path) { return parse_tile_manifest(detail::read_text_file(path), path); }

void write_tile_manifest(const std::string& path, const TileManifest& manifest) { detail::write_text_file(path, tile_manifest_json(manifest)); }

}  // namespace infermod
