#include "infermod/generate/carry_faces.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "infermod/base/error.h"
#include "infermod/geometry/weld_seams.h"

namespace infermod {

namespace {

/// Weld and on-plane tolerance in units of the object's largest coordinate: well above double
/// round-off of the two frames that meet at a joint, and above float32 resolution (1.2e-7) of
/// the output, so two vertices kept apart here stay apart once written as float.
constexpr double kRelativeTolerance = 1e-6;
/// Tilt differences below this (radians) count as no twist.
constexpr double kTiltEpsilon = 1e-9;

constexpr double kPi = 3.14159265358979323846;

TriangleMeshD mesh_d(const Points& v, const Faces& f) {
  TriangleMeshD m;
  m.vertices.reserve(static_cast<std::size_t>(v.rows()));
  for (Eigen::Index i = 0; i < v.rows(); ++i) m.vertices.push_back(v.row(i).transpose().cast<double>());
  m.faces.reserve(static_cast<std::size_t>(f.rows()));
  for (Eigen::Index i = 0; i < f.rows(); ++i) m.faces.push_back(f.row(i).transpose());
  return m;
}

/// Appends the faces of src (a subset by index, or all) to dst with src's vertices mapped by
/// map_vertex, each vertex mapped once.
template <typename Map>
void append_mapped(TriangleMeshD& dst, const TriangleMeshD& src, const std::vector<std::size_t>& face_ids, Map map_vertex) {
  std::vector<int> to(src.vertices.size(), -1);
  for (const std::size_t fi : face_ids) {
    Eigen::Vector3i g;
    for (int k = 0; k < 3; ++k) {
      int& t = to[static_cast<std::size_t>(src.faces[fi][k])];
      if (t < 0) {
        t = static_cast<int>(dst.vertices.size());
        dst.vertices.push_back(map_vertex(src.vertices[static_cast<std::size_t>(src.faces[fi][k])]));
      }
      g[k] = t;
    }
    dst.faces.push_back(g);
  }
}

/// Step 1: the template's copies laid out in straightened (u, y, z), u the arc length on the
/// curve (Algorithm 6's layout, Algorithm 8's offsets).
TriangleMeshD straightened_copies(const Points& vertices, const Faces& faces, const ResolvedAnnotations& ra,
                                  const RepetitionPlan& plan, const AxisLayout& l, double tol, CarriedFaces& out) {
  TriangleMeshD t = mesh_d(vertices, faces);
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  axis[ra.axis] = 1.0;
  if (ra.has_repeat) {
    out.cut_triangles += cut_by_plane(t, axis, ra.repeat_min, tol);
    out.cut_triangles += cut_by_plane(t, axis, ra.repeat_max, tol);
  }
  std::vector<std::size_t> head, repeat, tail;
  for (std::size_t fi = 0; fi < t.faces.size(); ++fi) {
    const double c = (t.vertices[static_cast<std::size_t>(t.faces[fi][0])][ra.axis] +
                      t.vertices[static_cast<std::size_t>(t.faces[fi][1])][ra.axis] +
                      t.vertices[static_cast<std::size_t>(t.faces[fi][2])][ra.axis]) / 3.0;
    if (!ra.has_repeat || c < ra.repeat_min) head.push_back(fi);
    else if (c < ra.repeat_max) repeat.push_back(fi);
    else tail.push_back(fi);
  }
  TriangleMeshD s;
  auto lay = [&](const std::vector<std::size_t>& ids, double offset) {
    if (ids.empty()) return;
    ++out.copies;
    append_mapped(s, t, ids, [&](const Eigen::Vector3d& p) {
      return Eigen::Vector3d(l.stretch * (p[l.axis] - l.axis_min + offset), p[l.axis_b] - l.center.x(),
                             p[l.axis_c] - l.center.y());
    });
  };
  lay(head, plan.offset(AxisRegion::Head, -1));
  for (int r = 0; r < plan.count; ++r) lay(repeat, plan.offset(AxisRegion::Repeat, r));
  lay(tail, plan.offset(AxisRegion::Tail, -1));
  return s;
}

/// Where the result is open or pinched: the curve point nearest the first bad edge.
void check_closed(const TriangleMeshD& m, const Parameterization& curve) {
  std::unordered_set<std::uint64_t> directed;
  std::size_t repeated = 0, open = 0;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
  auto note = [&](const Eigen::Vector3i& f, int k) {
    if (open + repeated == 1)
      where = 0.5 * (m.vertices[static_cast<std::size_t>(f[k])] + m.vertices[static_cast<std::size_t>(f[(k + 1) % 3])]);
  };
  for (const Eigen::Vector3i& f : m.faces)
    for (int k = 0; k < 3; ++k)
      if (!directed.insert(key(f[k], f[(k + 1) % 3])).second) ++repeated, note(f, k);
  for (const Eigen::Vector3i& f : m.faces)
    for (int k = 0; k < 3; ++k)
      if (!directed.count(key(f[(k + 1) % 3], f[k]))) ++open, note(f, k);
  if (open == 0 && repeated == 0) return;
  Eigen::Index nearest = 0;
  (curve.points.rowwise() - where.transpose()).rowwise().squaredNorm().minCoeff(&nearest);
  INFERMOD_CHECK(false, "generate: the faces solid is not closed (" << open << " open and " << repeated
                            << " doubled edges, the first near curve point " << nearest
                            << "): the template's cross-sections on the two sides of a joint or of the repeat "
                               "slab's ends differ (a non-prismatic template, or a feature crossing a joint); "
                               "use the samples solid");
}

}  // namespace

void check_carry_faces(const ResolvedAnnotations& ra, const Parameterization& curve) {
  INFERMOD_CHECK(ra.set_names.empty(),
                 "generate: the faces solid does not carry interchange parts (the template has "
                     << ra.set_names.size() << " interchange set(s), the first '" << (ra.set_names.empty() ? "" : ra.set_names[0])
                     << "'); use the samples solid or remove the interchange annotations");
  INFERMOD_CHECK(curve.segment_count() >= 1, "generate: the curve has no segment");
  for (std::int32_t s = 0; s < curve.segment_count(); ++s) {
    const double a = curve.tilt[static_cast<std::size_t>(s)], b = curve.tilt[static_cast<std::size_t>(s) + 1];
    INFERMOD_CHECK(std::abs(a - b) <= kTiltEpsilon,
                   "generate: the faces solid needs a curve without twist, but the tilt changes from "
                       << a * 180 / kPi << " to " << b * 180 / kPi << " degrees between curve points " << s << " and "
                       << s + 1 << "; use the samples solid or a constant tilt");
  }
}

CarriedFaces carry_faces(const Points& vertices, const Faces& faces, const ResolvedAnnotations& ra,
                         const RepetitionPlan& plan, const AxisLayout& layout, const Parameterization& curve) {
  INFERMOD_CHECK(vertices.rows() > 0 && faces.rows() > 0, "generate: the template mesh is empty");
  check_carry_faces(ra, curve);
  const std::int32_t segs = curve.segment_count();
  CarriedFaces out;
  const double scale = std::max(
      {1.0, curve.points.cwiseAbs().maxCoeff(), static_cast<double>(vertices.cwiseAbs().maxCoeff())});
  const double tol = kRelativeTolerance * scale;
  const TriangleMeshD s = straightened_copies(vertices, faces, ra, plan, layout, tol, out);

  // The bisection planes' reach along the axis on either side of a joint: r tan(theta / 2).
  double r = 0;
  for (const auto& p : s.vertices) r = std::max(r, std::hypot(p.y(), p.z()));
  std::vector<double> lo(s.faces.size()), hi(s.faces.size());
  for (std::size_t fi = 0; fi < s.faces.size(); ++fi) {
    lo[fi] = std::numeric_limits<double>::infinity();
    hi[fi] = -lo[fi];
    for (int k = 0; k < 3; ++k) {
      const double u = s.vertices[static_cast<std::size_t>(s.faces[fi][k])].x();
      lo[fi] = std::min(lo[fi], u);
      hi[fi] = std::max(hi[fi], u);
    }
  }
  auto reach = [&](std::int32_t j) { return r * std::tan(0.5 * curve.turn_angles[static_cast<std::size_t>(j)]) + tol; };

  // Runs between bending joints (Algorithm 7's joints): a collinear vertex (a straight Bezier
  // piece given as many points) does not cut, since the inner overlap of a neighboring bend
  // may reach past it; inside a run each vertex follows its own segment's frame, which agree
  // there up to kJointAngle.
  std::vector<std::int32_t> cuts{0};
  for (std::int32_t j = 1; j < segs; ++j)
    if (curve.turn_angles[static_cast<std::size_t>(j)] >= kJointAngle) cuts.push_back(j);
  cuts.push_back(segs);
  TriangleMeshD all;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const std::int32_t first = cuts[k], last = cuts[k + 1] - 1;  // the run's segments; its end vertices first, last + 1
    const bool cut_start = first > 0, cut_end = last + 1 < segs;
    const double from = cut_start ? curve.arc[static_cast<std::size_t>(first)] - reach(first)
                                  : -std::numeric_limits<double>::infinity();
    const double to = cut_end ? curve.arc[static_cast<std::size_t>(last) + 1] + reach(last + 1)
                              : std::numeric_limits<double>::infinity();
    std::vector<std::size_t> ids;
    for (std::size_t fi = 0; fi < s.faces.size(); ++fi)
      if (hi[fi] >= from && lo[fi] <= to) ids.push_back(fi);
    if (ids.empty()) continue;
    // Step 3: the run's frames, extended past its ends (frame_at extends a segment's line).
    TriangleMeshD piece;
    append_mapped(piece, s, ids, [&](const Eigen::Vector3d& p) {
      const std::int32_t seg = std::clamp(curve.segment_at(p.x()), first, last);
      Eigen::Vector3d origin;
      Eigen::Matrix3d frame;
      frame_at(curve, seg, p.x(), origin, frame);
      return Eigen::Vector3d(origin + p.y() * frame.col(1) + p.z() * frame.col(2));
    });
    if (cut_start) {
      const Eigen::Vector3d n = -curve.joint_normals.row(first).transpose();
      const double d = n.dot(curve.points.row(first).transpose());
      out.cut_triangles += cut_by_plane(piece, n, d, tol);
      keep_below_plane(piece, n, d, tol);
    }
    if (cut_end) {
      const Eigen::Vector3d n = curve.joint_normals.row(last + 1).transpose();
      const double d = n.dot(curve.points.row(last + 1).transpose());
      out.cut_triangles += cut_by_plane(piece, n, d, tol);
      keep_below_plane(piece, n, d, tol);
    }
    if (piece.faces.empty()) continue;
    ++out.pieces;
    std::vector<std::size_t> every(piece.faces.size());
    for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
    append_mapped(all, piece, every, [](const Eigen::Vector3d& p) { return p; });
  }

  // Step 4: one mesh.
  const WeldSeamsResult w = weld_seams(all, tol);
  out.welded_vertices = w.welded;
  out.split_edges = w.split_edges;
  check_closed(all, curve);
  out.mesh.vertices.resize(static_cast<Eigen::Index>(all.vertices.size()), 3);
  for (std::size_t i = 0; i < all.vertices.size(); ++i)
    out.mesh.vertices.row(static_cast<Eigen::Index>(i)) = all.vertices[i].cast<float>().transpose();
  out.mesh.faces.resize(static_cast<Eigen::Index>(all.faces.size()), 3);
  for (std::size_t i = 0; i < all.faces.size(); ++i) out.mesh.faces.row(static_cast<Eigen::Index>(i)) = all.faces[i].transpose();
  return out;
}

}  // namespace infermod
