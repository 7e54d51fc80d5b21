#include "infermod/generate/annotations.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"

namespace infermod {

using nlohmann::json;

namespace {

std::vector<std::int32_t> id_list(const json& j, const std::string& where) {
  INFERMOD_CHECK(j.is_array(), where << " must be a list of vertex ids");
  std::vector<std::int32_t> ids;
  ids.reserve(j.size());
  for (const auto& v : j) {
    INFERMOD_CHECK(v.is_number_integer(), where << " must hold integer vertex ids, found " << v.dump());
    const auto id = v.get<std::int64_t>();
    INFERMOD_CHECK(id >= 0 && id < (std::int64_t{1} << 31), where << ": vertex id " << id << " is out of range");
    ids.push_back(static_cast<std::int32_t>(id));
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace

Annotations parse_annotations(const std::string& text, const std::string& what) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // A number beyond double range is out_of_range, not parse_error (found by fuzz_annotations).
    // The parser quotes the bytes it stopped at, which need not be UTF-8 (found by fuzz_annotations).
    INFERMOD_CHECK(false, what << ": not valid JSON (" << printable(e.what(), 200) << ")");
  }
  INFERMOD_CHECK(j.is_object(), what << ": expected a JSON object with axis, repeat, interchange");
  Annotations a;
  if (j.contains("axis") && !j["axis"].is_null()) {
    INFERMOD_CHECK(j["axis"].is_string(), what << ": axis must be \"x\", \"y\", \"z\" or null");
    const std::string s = j["axis"].get<std::string>();
    INFERMOD_CHECK(s == "x" || s == "y" || s == "z", what << ": axis must be \"x\", \"y\", \"z\" or null, got \"" << s << "\"");
    a.axis = s[0] - 'x';
  }
  if (j.contains("repeat") && !j["repeat"].is_null()) a.repeat = id_list(j["repeat"], what + ": repeat");
  if (j.contains("interchange") && !j["interchange"].is_null()) {
    INFERMOD_CHECK(j["interchange"].is_object(), what << ": interchange must map set names to lists of parts");
    for (const auto& [name, parts] : j["interchange"].items()) {
      const std::string where = what + ": interchange set \"" + name + "\"";
      INFERMOD_CHECK(parts.is_array(), where << " must be a list of parts (lists of vertex ids)");
      INFERMOD_CHECK(parts.size() >= 2, where << " has " << parts.size() << " part(s); interchanging needs at least 2");
      InterchangeSet set;
      set.name = name;
      for (std::size_t k = 0; k < parts.size(); ++k)
        set.parts.push_back(id_list(parts[k], where + " part " + std::to_string(k)));
      a.interchange.push_back(std::move(set));
    }
  }
  for (const auto& [key, value] : j.items()) {
    (void)value;
    INFERMOD_CHECK(key == "axis" || key == "repeat" || key == "interchange",
                   what << ": unknown key \"" << key << "\" (expected axis, repeat, interchange)");
  }
  return a;
}

Annotations read_annotations(const std::string& path) {
  std::ifstream in(path);
  INFERMOD_CHECK(in.good(), "cannot read annotations file " << path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_annotations(ss.str(), path);
}

std::string annotations_to_json(const Annotations& a) {
  json j;
  j["axis"] = a.axis < 0 ? json(nullptr) : json(std::string(1, static_cast<char>('x' + a.axis)));
  j["repeat"] = a.repeat;
  json sets = json::object();
  for (const auto& s : a.interchange) sets[s.name] = s.parts;
  j["interchange"] = sets;
  return j.dump(1);
}

ResolvedAnnotations resolve_annotations(const Points& vertices, const Faces& faces, const Annotations& a) {
  const auto nv = static_cast<std::int64_t>(vertices.rows());
  INFERMOD_CHECK(nv > 0 && faces.rows() > 0, "template: the mesh is empty");
  INFERMOD_CHECK(a.axis >= -1 && a.axis <= 2, "annotations: axis must be 0, 1, 2 or -1, got " << a.axis);
  auto check_ids = [&](const std::vector<std::int32_t>& ids, const std::string& where) {
    for (const auto id : ids)
      INFERMOD_CHECK(id >= 0 && id < nv, "annotations: " << where << " names vertex " << id << " but the template has "
                                                         << nv << " vertices");
  };
  ResolvedAnnotations r;
  const Eigen::Vector3d lo = vertices.colwise().minCoeff().cast<double>().transpose();
  const Eigen::Vector3d hi = vertices.colwise().maxCoeff().cast<double>().transpose();
  const Eigen::Vector3d ext = hi - lo;
  if (a.axis >= 0) {
    r.axis = a.axis;
  } else {
    r.axis = 0;
    for (int k = 1; k < 3; ++k)
      if (ext[k] > ext[r.axis]) r.axis = k;
  }
  r.axis_b = (r.axis + 1) % 3;
  r.axis_c = (r.axis + 2) % 3;
  r.axis_min = lo[r.axis];
  r.axis_max = hi[r.axis];
  INFERMOD_CHECK(r.axis_max > r.axis_min, "template: it has no extent along its primary axis");
  r.center = Eigen::Vector2d(0.5 * (lo[r.axis_b] + hi[r.axis_b]), 0.5 * (lo[r.axis_c] + hi[r.axis_c]));

  const auto nf = static_cast<std::size_t>(faces.rows());
  auto whole_faces = [&](const std::vector<std::int32_t>& ids) {
    std::vector<char> in(static_cast<std::size_t>(nv), 0);
    for (const auto id : ids) in[id] = 1;
    std::vector<std::uint8_t> f(nf, 0);
    for (std::size_t i = 0; i < nf; ++i) {
      bool all = true;
      for (int c = 0; c < 3; ++c) {
        const auto v = faces(static_cast<Eigen::Index>(i), c);
        INFERMOD_CHECK(v >= 0 && v < nv, "template: face " << i << " names vertex " << v << " of " << nv);
        all = all && in[v];
      }
      f[i] = all ? 1 : 0;
    }
    return f;
  };

  r.face_repeat.assign(nf, 0);
  if (!a.repeat.empty()) {
    check_ids(a.repeat, "repeat");
    r.face_repeat = whole_faces(a.repeat);
    INFERMOD_CHECK(std::any_of(r.face_repeat.begin(), r.face_repeat.end(), [](std::uint8_t x) { return x != 0; }),
                   "annotations: the repeat group covers no whole face of the template");
    r.has_repeat = true;
    r.repeat_min = r.axis_max;
    r.repeat_max = r.axis_min;
    for (const auto id : a.repeat) {
      r.repeat_min = std::min(r.repeat_min, static_cast<double>(vertices(id, r.axis)));
      r.repeat_max = std::max(r.repeat_max, static_cast<double>(vertices(id, r.axis)));
    }
    const double len = r.axis_max - r.axis_min;
    INFERMOD_CHECK(r.repeat_max - r.repeat_min > 1e-6 * len,
                   "annotations: the repeat region has no extent along the primary axis");
    INFERMOD_CHECK(r.repeat_min > r.axis_min + 1e-6 * len || r.repeat_max < r.axis_max - 1e-6 * len,
                   "template has no anchor samples: the repeat region spans the whole template along its primary "
                   "axis; leave at least one end unannotated");
  }
  r.face_set.assign(nf, -1);
  r.face_part.assign(nf, -1);
  for (std::size_t s = 0; s < a.interchange.size(); ++s) {
    const auto& set = a.interchange[s];
    INFERMOD_CHECK(set.parts.size() >= 2, "annotations: interchange set \"" << set.name << "\" needs at least 2 parts");
    r.set_names.push_back(set.name);
    r.part_counts.push_back(static_cast<int>(set.parts.size()));
    r.part_centers.emplace_back();
    std::vector<int> owner(static_cast<std::size_t>(nv), -1);
    for (std::size_t k = 0; k < set.parts.size(); ++k) {
      const std::string where = "interchange set \"" + set.name + "\" part " + std::to_string(k);
      check_ids(set.parts[k], where);
      INFERMOD_CHECK(!set.parts[k].empty(), "annotations: " << where << " is empty");
      Eigen::Vector3d plo = Eigen::Vector3d::Constant(1e300), phi = Eigen::Vector3d::Constant(-1e300);
      for (const auto id : set.parts[k]) {
        INFERMOD_CHECK(owner[id] < 0, "annotations: vertex " << id << " is in parts " << owner[id] << " and " << k
                                                              << " of interchange set \"" << set.name << "\"");
        owner[id] = static_cast<int>(k);
        const Eigen::Vector3d p = vertices.row(id).cast<double>().transpose();
        plo = plo.cwiseMin(p);
        phi = phi.cwiseMax(p);
      }
      const auto f = whole_faces(set.parts[k]);
      // The part's place is the center of its rim: the part vertices on faces outside the part,
      // where it meets the rest of the template (interchangeable parts share that interface;
      // their own shapes differ, e.g. a peg stands higher than a flat patch).
      std::vector<char> in_part(static_cast<std::size_t>(nv), 0), rim(static_cast<std::size_t>(nv), 0);
      for (const auto id : set.parts[k]) in_part[id] = 1;
      bool any_rim = false;
      for (std::size_t i = 0; i < nf; ++i) {
        if (f[i]) continue;
        for (int c = 0; c < 3; ++c) {
          const auto vtx = faces(static_cast<Eigen::Index>(i), c);
          if (in_part[vtx]) rim[vtx] = 1, any_rim = true;
        }
      }
      if (any_rim) {
        plo = Eigen::Vector3d::Constant(1e300);
        phi = Eigen::Vector3d::Constant(-1e300);
        for (Eigen::Index vtx = 0; vtx < nv; ++vtx)
          if (rim[vtx]) {
            const Eigen::Vector3d p = vertices.row(vtx).cast<double>().transpose();
            plo = plo.cwiseMin(p);
            phi = phi.cwiseMax(p);
          }
      }
      r.part_centers.back().push_back(0.5 * (plo + phi));
      std::size_t covered = 0;
      for (std::size_t i = 0; i < nf; ++i)
        if (f[i]) {
          INFERMOD_CHECK(r.face_set[i] < 0, "annotations: face " << i << " is in two interchange sets");
          r.face_set[i] = static_cast<std::int32_t>(s);
          r.face_part[i] = static_cast<std::int32_t>(k);
          ++covered;
        }
      INFERMOD_CHECK(covered > 0, "annotations: " << where << " covers no whole face of the template");
    }
  }
  return r;
}

SampleLabels label_samples(const ResolvedAnnotations& r, const PointsD& positions, const std::vector<std::int32_t>& faces) {
  const auto n = static_cast<std::size_t>(positions.rows());
  INFERMOD_CHECK(faces.size() == n, "label_samples: " << faces.size() << " faces for " << n << " samples");
  SampleLabels l;
  l.region.resize(n);
  l.set.assign(n, -1);
  l.part.assign(n, -1);
  l.annotated.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = positions(static_cast<Eigen::Index>(i), r.axis);
    AxisRegion reg = AxisRegion::Head;
    if (r.has_repeat) reg = t < r.repeat_min ? AxisRegion::Head : (t < r.repeat_max ? AxisRegion::Repeat : AxisRegion::Tail);
    l.region[i] = reg;
    const auto f = static_cast<std::size_t>(faces[i]);
    INFERMOD_CHECK(f < r.face_set.size(), "label_samples: sample " << i << " names face " << faces[i]);
    l.set[i] = r.face_set[f];
    l.part[i] = r.face_part[f];
    l.annotated[i] = (reg == AxisRegion::Repeat || l.set[i] >= 0) ? 1 : 0;
    if (!l.annotated[i]) ++l.anchor_count;
  }
  return l;
}

std::vector<std::uint8_t> mark_boundary_edges(const SampleLabels& l, const std::vector<std::array<std::int32_t, 2>>& edges) {
  std::vector<std::uint8_t> m(edges.size(), 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto a = edges[e][0], b = edges[e][1];
    m[e] = (l.region[a] != l.region[b] || l.set[a] != l.set[b] || l.part[a] != l.part[b]) ? 1 : 0;
  }
  return m;
}

}  // namespace infermod
