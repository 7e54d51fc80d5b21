#pragma once
// Template annotations for generation (Ch. IV B.1, Fig. 39): a region that may be repeated
// along the curve and sets of interchangeable parts, given as vertex groups (Blender) or a JSON
// sidecar (CLI, docs/formats.md), resolved against the template into per-sample labels.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "infermod/geometry/point_cloud.h"
#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// One set of interchangeable parts: every part is a vertex group; at generation one part is
/// placed at each part's location (Algorithm 9).
struct InterchangeSet {
  std::string name;
  std::vector<std::vector<std::int32_t>> parts;  ///< vertex ids per part (>= 2 parts)
};

/// The annotations as the user gives them.
struct Annotations {
  int axis = -1;                          ///< primary axis 0/1/2 (x/y/z); -1 = the longest bounding-box axis
  std::vector<std::int32_t> repeat;       ///< vertex ids of the repeatable region (empty: no repetition)
  std::vector<InterchangeSet> interchange;
};

/// Parses the sidecar {"axis": "x"|"y"|"z"|null, "repeat": [ids], "interchange": {"set": [[ids], ...]}}
/// (every key optional). what names the source in messages. Throws Error for malformed JSON, a
/// wrong type, a negative id or an interchange set with fewer than two parts.
Annotations parse_annotations(const std::string& json_text, const std::string& what = "annotations");
/// Reads and parses a sidecar file (Error naming the file when it cannot be read).
Annotations read_annotations(const std::string& path);
/// The sidecar text for annotations (round-trips through parse_annotations).
std::string annotations_to_json(const Annotations& annotations);

/// Where along the primary axis a sample lies relative to the repeatable region.
enum class AxisRegion : std::uint8_t { Head = 0, Repeat = 1, Tail = 2 };

/// Annotations resolved against a template mesh.
struct ResolvedAnnotations {
  int axis = 0;                    ///< primary axis used
  int axis_b = 1, axis_c = 2;      ///< the cross-section axes, (axis, b, c) cyclic
  double axis_min = 0, axis_max = 0;   ///< template extent along the axis
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< bounding-box center of the cross-section (b, c)
  bool has_repeat = false;
  /// The repeatable region acts as the slab [repeat_min, repeat_max] along the axis spanned by
  /// its vertices: repetition tiles the object along the axis, so the whole cross-section
  /// between those values repeats.
  double repeat_min = 0, repeat_max = 0;
  /// Per face: interchange set and part it belongs to (-1: none). A face belongs to a part when
  /// all three of its vertices are in the part's group.
  std::vector<std::int32_t> face_set, face_part;
  std::vector<std::uint8_t> face_repeat;  ///< 1 when all three vertices are in the repeat group
  std::vector<std::string> set_names;
  std::vector<int> part_counts;           ///< parts per set
  /// Per part, the bounding-box center of its rim (part vertices on faces outside the part; all
  /// its vertices when it has no rim): where a part is placed when it replaces another.
  std::vector<std::vector<Eigen::Vector3d>> part_centers;
};

/// Resolves annotations on a template (vertices #V by 3, faces #F by 3). Throws Error when an
/// id names a missing vertex ("repeat names vertex 812 but the template has 800 vertices"),
/// when a group covers no whole face, when a vertex is in two parts of one set, or when the
/// repeat region spans the whole template along the axis (nothing left to anchor the ends).
ResolvedAnnotations resolve_annotations(const Points& vertices, const Faces& faces, const Annotations& annotations);

/// Per-sample labels (Ch. IV B.1): annotated samples lie in the repeat slab or on a part's
/// faces; the rest are anchor samples.
struct SampleLabels {
  std::vector<AxisRegion> region;     ///< by axial position
  std::vector<std::int32_t> set, part;  ///< interchange membership (-1: none)
  std::vector<std::uint8_t> annotated;  ///< 1 for annotated samples, 0 for anchors
  std::int32_t anchor_count = 0;
};
/// Labels samples given their positions (#S by 3) and the faces they lie on.
SampleLabels label_samples(const ResolvedAnnotations& resolved, const PointsD& positions,
                           const std::vector<std::int32_t>& faces);

/// Marks graph edges whose two nodes carry different labels (they cross a region boundary).
std::vector<std::uint8_t> mark_boundary_edges(const SampleLabels& labels,
                                              const std::vector<std::array<std::int32_t, 2>>& edges);

}  // namespace infermod
