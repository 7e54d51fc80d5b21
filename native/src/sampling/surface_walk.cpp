#include "infermod/sampling/surface_walk.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace infermod {

using Vec3 = Eigen::Vector3d;

bool face_allowed(const std::vector<std::int32_t>* allowed, std::int32_t f) {
  return allowed == nullptr || std::binary_search(allowed->begin(), allowed->end(), f);
}

namespace {

Vec3 normal_of(const SurfaceMesh& m, std::int32_t f) { return m.face_normals.row(f).transpose(); }

/// Unit outward normal (in the face's plane) of edge e of face f.
Vec3 edge_outward(const SurfaceMesh& m, std::int32_t f, int e) { return m.edge_outwards.row(3 * f + e).transpose(); }

Vec3 edge_direction(const SurfaceMesh& m, std::int32_t f, int e) { return m.edge_directions.row(3 * f + e).transpose(); }

/// Unfolds point q about the line of edge e of face f into f's plane, on the outer side.
Vec3 unfold_about_edge(const SurfaceMesh& m, std::int32_t f, int e, const Vec3& q) {
  const Vec3 a = m.corner(f, e);
  const Vec3 u = edge_direction(m, f, e);
  const Vec3 rel = q - a;
  const double along = rel.dot(u);
  const double off = (rel - along * u).norm();
  return a + along * u + off * edge_outward(m, f, e);
}

}  // namespace

void walk_on_surface(const SurfaceMesh& m, std::int32_t& face, Vec3& p, Vec3 d, const std::vector<std::int32_t>* allowed,
                     int max_crossings) {
  int entry_edge = -1;  // the edge just crossed into face: never exited through again at once
  for (int step = 0; step <= max_crossings; ++step) {
    const Vec3 n = normal_of(m, face);
    d -= d.dot(n) * n;  // stay in the face's plane
    double t_exit = 1.0;
    int exit_edge = -1;
    for (int e = 0; e < 3; ++e) {
      if (e == entry_edge) continue;
      const Vec3 out = edge_outward(m, face, e);
      const double rate = d.dot(out);
      if (rate <= 0.0) continue;
      const double dist = std::max(0.0, -(p - m.corner(face, e)).dot(out));  // >= 0 inside
      const double t = dist / rate;
      if (t < t_exit) t_exit = t, exit_edge = e;
    }
    if (exit_edge < 0) {
      p += d;
      return;
    }
    // Move to the edge, then rotate the remaining displacement about it into the next face.
    const Vec3 a = m.corner(face, exit_edge), b = m.corner(face, (exit_edge + 1) % 3);
    const Vec3 u = edge_direction(m, face, exit_edge);
    Vec3 hit = p + t_exit * d;
    hit = a + std::clamp((hit - a).dot(u), 0.0, (b - a).norm()) * u;  // exactly on the edge segment
    const Vec3 rest = (1.0 - t_exit) * d;
    const std::int32_t next = m.across(face, exit_edge);
    if (next < 0 || !face_allowed(allowed, next) || step == max_crossings) {
      p = hit;  // boundary: the point stops on the face, at the edge it reached
      return;
    }
    // Find the same edge in next, and the direction from it into next's interior.
    int next_edge = 0;
    for (int e = 0; e < 3; ++e)
      if (m.across(next, e) == face) next_edge = e;
    const Vec3 inward = -edge_outward(m, next, next_edge);
    const double along = rest.dot(u);
    const double away = std::max(0.0, rest.dot(edge_outward(m, face, exit_edge)));
    d = along * u + away * inward;
    p = hit;
    face = next;
    entry_edge = next_edge;
  }
}

Vec3 map_onto_face_plane(const SurfaceMesh& m, std::int32_t a, std::int32_t gamma_face, const Vec3& gamma) {
  if (gamma_face == a) return gamma;
  for (int e = 0; e < 3; ++e)
    if (m.across(a, e) == gamma_face) return unfold_about_edge(m, a, e, gamma);
  // A remote face: the nearest edge is the one gamma lies farthest beyond, measured in a's
  // plane along the edges' outward normals (three dot products; for a point outside the
  // triangle this is the edge whose outer side holds it).
  int best = 0;
  double best_d = -std::numeric_limits<double>::infinity();
  for (int e = 0; e < 3; ++e) {
    const double d = (gamma - m.corner(a, e)).dot(edge_outward(m, a, e));
    if (d > best_d) best_d = d, best = e;
  }
  return unfold_about_edge(m, a, best, gamma);
}

Vec3 closest_point_on_face(const SurfaceMesh& m, std::int32_t face, const Vec3& q) {
  // Inside the triangle's prism the answer is the projection onto its plane; otherwise it lies
  // on the boundary, at the nearest of the three edges' nearest points.
  const Vec3 n = normal_of(m, face);
  const Vec3 on_plane = q - (q - m.corner(face, 0)).dot(n) * n;
  bool inside = n.squaredNorm() > 0.0;
  for (int e = 0; e < 3 && inside; ++e)
    if ((on_plane - m.corner(face, e)).dot(edge_outward(m, face, e)) > 0.0) inside = false;
  if (inside) return on_plane;
  Vec3 best = m.corner(face, 0);
  double best_d = std::numeric_limits<double>::infinity();
  for (int e = 0; e < 3; ++e) {
    const Vec3 a = m.corner(face, e), b = m.corner(face, (e + 1) % 3), ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    const Vec3 c = a + t * ab;
    if ((c - q).squaredNorm() < best_d) best_d = (c - q).squaredNorm(), best = c;
  }
  return best;
}

}  // namespace infermod
