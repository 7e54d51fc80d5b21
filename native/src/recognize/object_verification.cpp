#include "infermod/recognize/object_verification.h"

#include <cmath>

#include "infermod/base/error.h"
#include "infermod/recognize/visibility_map.h"

namespace infermod {
namespace {

/// Calls f(i, q) for the points i inside the posed bounding box grown by margin (only the active
/// ones unless all_points), with q the point in template coordinates. Points outside it are
/// neither on the surface nor inside.
template <class F>
void for_points_in_posed_box(const CloudView& cloud, const TemplateModel& model, const Similarity& pose, double margin, F&& f,
                             bool all_points = false, int stride = 1) {
  const Eigen::Vector3d center = pose.apply(0.5 * (model.box_min + model.box_max));
  const double radius = 0.5 * model.diameter * pose.scale + margin;
  const Similarity inv = pose.inverse();
  const Eigen::Array3d lo = model.box_min.array() - margin / pose.scale, hi = model.box_max.array() + margin / pose.scale;
  const Indices near = cloud.tree.radius(center.cast<float>(), static_cast<float>(radius));
  for (std::size_t k = 0; k < near.size(); k += static_cast<std::size_t>(stride)) {
    const std::int32_t i = near[k];
    if (!all_points && !cloud.active[static_cast<std::size_t>(i)]) continue;
    const Eigen::Vector3d q = inv.apply(cloud.positions.row(i).cast<double>().transpose());
    if ((q.array() < lo).any() || (q.array() > hi).any()) continue;
    f(i, q);
  }
}

/// Distance from q to the surface near dense sample s: to its tangent plane while q is within
/// a sample spacing of it sideways (the samples are sparser than the tolerances), else to the
/// sample itself. Template units.
double surface_distance(const TemplateModel& model, const Eigen::Vector3d& diff, const Eigen::Vector3d& n) {
  const double along = diff.dot(n);
  const double side2 = diff.squaredNorm() - along * along;
  const double s = model.dense_spacing;
  return side2 <= s * s ? std::abs(along) : std::sqrt(side2 - s * s + along * along);
}

/// The Verification's visibility counts: the posed template's samples as the scanner saw them.
void tally_visibility(const VisibilityMap& map, const TemplateModel& model, const Similarity& pose,
                      const std::vector<std::uint8_t>& covered, const VerificationOptions& o, Verification& v) {
  const auto step = static_cast<Eigen::Index>(std::max(1, o.visibility_stride));
  for (Eigen::Index j = 0; j < model.dense.rows(); j += step) {
    ++v.visibility_tested;
    const Visibility seen = map.classify_surface(pose.apply(model.dense.row(j).transpose()),
                                                 pose.apply_normal(model.dense_normals.row(j).transpose()), o.inside_depth, o.min_facing_cosine);
    if (seen == Visibility::Unknown || seen == Visibility::Hidden) continue;
    ++v.visible;
    if (covered[static_cast<std::size_t>(j)]) ++v.visible_covered;
    if (seen == Visibility::Behind) ++v.seen_through;
  }
}

}  // namespace

Verification verify_object(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                           const VerificationOptions& o) {
  INFERMOD_CHECK(o.fit_distance > 0.0 && o.inside_depth > 0.0, "verification distances must be > 0");
  INFERMOD_CHECK(o.stride >= 1, "verification stride must be >= 1, got " << o.stride);
  const double cover_radius = o.cover_radius * std::sqrt(static_cast<double>(o.stride));
  const double cos_n = std::cos(o.normal_angle_degrees * 3.14159265358979323846 / 180.0);
  const Similarity inv = pose.inverse();
  Verification v;
  std::vector<std::uint8_t> supported(static_cast<std::size_t>(model.dense.rows()), 0);
  Indices nn;
  std::vector<float> d2;
  const Eigen::Array3d lo = model.box_min.array(), hi = model.box_max.array();
  // Every observed point counts against a pose that puts it deep inside the solid (the floor,
  // points of objects already kept): the scanner saw something there. Only active points count
  // as explained.
  for_points_in_posed_box(cloud, model, pose, o.fit_distance, [&](std::int32_t i, const Eigen::Vector3d& q) {
    const bool active = cloud.active[static_cast<std::size_t>(i)] != 0;
    model.dense_tree->knn(q.cast<float>(), 1, nn, d2);
    const std::int32_t s = nn[0];
    const Eigen::Vector3d diff = q - model.dense.row(s).transpose();
    const Eigen::Vector3d n = model.dense_normals.row(s).transpose();
    const double dist = surface_distance(model, diff, n) * pose.scale;
    const bool in_shell = o.shell_distance <= 0.0 || dist <= o.shell_distance || diff.dot(n) < 0.0;
    const bool inside_box = (q.array() >= lo).all() && (q.array() <= hi).all() && in_shell;
    if (active && inside_box) ++v.in_box;
    if (dist <= o.fit_distance) {
      if (!active) return;
      const Eigen::Vector3d cn = inv.apply_normal(cloud.normals.row(i).cast<double>().transpose());
      if (cn.dot(n) >= cos_n) {
        ++v.explained;
        v.explained_in_box += inside_box;
        supported[static_cast<std::size_t>(s)] = 1;
        if (cover_radius > 0.0)
          for (const std::int32_t j : model.dense_tree->radius(q.cast<float>(), static_cast<float>(cover_radius / pose.scale)))
            supported[static_cast<std::size_t>(j)] = 1;
      }
    } else if (diff.dot(n) * pose.scale < -o.inside_depth) {
      ++v.violations;
    }
  }, true, o.stride);
  v.explained *= o.stride, v.violations *= o.stride, v.in_box *= o.stride, v.explained_in_box *= o.stride;
  if (cloud.visibility) tally_visibility(*cloud.visibility, model, pose, supported, o, v);
  std::size_t covered = 0;
  for (const auto c : supported) covered += c;
  v.coverage = model.dense.rows() ? static_cast<double>(covered) / static_cast<double>(model.dense.rows()) : 0.0;
  return v;
}

double fit_rms(const CloudView& cloud, const TemplateModel& model, const Similarity& pose, const Indices& points) {
  if (points.empty()) return 0.0;
  const Similarity inv = pose.inverse();
  Indices nn;
  std::vector<float> d2;
  double sum = 0.0;
  for (const std::int32_t i : points) {
    const Eigen::Vector3d q = inv.apply(cloud.positions.row(i).cast<double>().transpose());
    model.dense_tree->knn(q.cast<float>(), 1, nn, d2);
    const double d = surface_distance(model, q - model.dense.row(nn[0]).transpose(), model.dense_normals.row(nn[0]).transpose()) * pose.scale;
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

Indices points_near_posed_template(const CloudView& cloud, const TemplateModel& model, const Similarity& pose,
                                   double distance, double cos_normal) {
  const Similarity inv = pose.inverse();
  Indices out, nn;
  std::vector<float> d2;
  for_points_in_posed_box(cloud, model, pose, distance, [&](std::int32_t i, const Eigen::Vector3d& q) {
    model.dense_tree->knn(q.cast<float>(), 1, nn, d2);
    const Eigen::Vector3d diff = q - model.dense.row(nn[0]).transpose();
    if (surface_distance(model, diff, model.dense_normals.row(nn[0]).transpose()) * pose.scale > distance) return;
    if (cos_normal > -1.0) {
      const Eigen::Vector3d cn = inv.apply_normal(cloud.normals.row(i).cast<double>().transpose());
      if (cn.dot(model.dense_normals.row(nn[0]).transpose()) < cos_normal) return;
    }
    out.push_back(i);
  });
  return out;
}

}  // namespace infermod
