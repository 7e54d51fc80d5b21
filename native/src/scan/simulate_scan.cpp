#include "infermod/scan/simulate_scan.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/base/error.h"
#include "infermod/spatial/ray_caster.h"
#include "infermod/base/random.h"
#include "scan/detail/gaussian.h"

namespace infermod {

namespace {

constexpr double kPi = 3.14159265358979323846;

void check_options(const ScanOptions& o, std::size_t objects) {
  INFERMOD_CHECK(objects > 0, "scan: the scene has no objects");
  INFERMOD_CHECK(o.viewpoints.empty() ? o.views >= 1 : true, "scan: views must be >= 1, got " << o.views);
  INFERMOD_CHECK(o.targets.empty() || o.targets.size() == o.viewpoints.size(),
                 "scan: " << o.targets.size() << " targets for " << o.viewpoints.size() << " viewpoints");
  INFERMOD_CHECK(o.distance > 1 && std::isfinite(o.distance), "scan: distance must be > 1 bounding radius, got " << o.distance);
  INFERMOD_CHECK(o.resolution >= 1 && o.resolution <= 16384, "scan: resolution must be in [1, 16384], got " << o.resolution);
  INFERMOD_CHECK(o.field_of_view_degrees >= 0 && o.field_of_view_degrees < 179,
                 "scan: field of view must be in [0, 179) degrees, got " << o.field_of_view_degrees);
  INFERMOD_CHECK(o.noise >= 0 && std::isfinite(o.noise), "scan: noise must be >= 0, got " << o.noise);
  INFERMOD_CHECK(o.sensor.kind == Sensor::Ideal || o.noise == 0,
                 "scan: noise is the ideal sensor's; the " << to_string(o.sensor.kind) << " brings its own (give noise 0)");
  INFERMOD_CHECK(o.keep > 0 && o.keep <= 1, "scan: keep must be in (0, 1], got " << o.keep);
  INFERMOD_CHECK(o.normal_k >= 3, "scan: normal_k must be >= 3, got " << o.normal_k);
  INFERMOD_CHECK(o.ground_margin >= 0 && std::isfinite(o.ground_margin) && std::isfinite(o.ground_z),
                 "scan: ground_margin must be >= 0 and ground_z finite");
}

using detail::Gaussian;

// The largest side of the box along the vertices' principal axes: the object's own largest
// dimension, independent of how the pile happened to rotate it (an axis-aligned box is not).
double principal_size(const Points& v) {
  const Eigen::RowVector3d mean = v.cast<double>().colwise().mean();
  const Eigen::MatrixX3d c = v.cast<double>().rowwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c.transpose() * c);
  const Eigen::MatrixX3d local = c * eig.eigenvectors();
  return (local.colwise().maxCoeff() - local.colwise().minCoeff()).maxCoeff();
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}


// A device sensor's views: each is the device's pinhole camera, its exact depth image degraded
// by apply_sensor_model; the returned pixels go to pos/nrm/labels in view and pixel order.
void scan_with_sensor(const ScanOptions& o, const RayCaster& caster, const std::vector<Eigen::Index>& first_face,
                      std::size_t objects, const std::vector<Eigen::Vector3f>& targets, ScanResult& result,
                      std::vector<Eigen::Vector3f>& pos, std::vector<Eigen::Vector3f>& nrm, Progress& progress) {
  const SensorModel& m = o.sensor;
  const SensorCamera& c = m.camera;
  INFERMOD_CHECK(c.width >= 1 && c.height >= 1 && c.width <= 16384 && c.height <= 16384,
                 "scan: the " << to_string(m.kind) << " image must be 1..16384 px each way, got " << c.width << "x" << c.height);
  INFERMOD_CHECK(c.horizontal_fov_degrees > 0 && c.horizontal_fov_degrees < 179,
                 "scan: the " << to_string(m.kind) << " field of view must be in (0, 179) degrees, got " << c.horizontal_fov_degrees);
  const int width = c.width, height = c.height;
  const Eigen::Index n = static_cast<Eigen::Index>(width) * height;
  const double focal = 0.5 * width / std::tan(c.horizontal_fov_degrees * kPi / 360);
  const double lateral = m.kind == Sensor::Kinect ? m.kinect.lateral_px : 0;
  std::size_t exact_hits = 0;
  for (std::size_t v = 0; v < result.viewpoints.size(); ++v) {
    progress.step(0.8 * v / result.viewpoints.size(), "scan: casting rays");
    const Eigen::Vector3f eye = result.viewpoints[v];
    INFERMOD_CHECK(eye.allFinite() && targets[v].allFinite(), "scan: viewpoint " << v << " is not finite");
    INFERMOD_CHECK((targets[v] - eye).norm() > 0, "scan: viewpoint " << v << " coincides with its target");
    const Eigen::Vector3f forward = (targets[v] - eye).normalized();
    Eigen::Vector3f up = std::abs(forward.z()) > 0.99f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitZ();
    const Eigen::Vector3f right = forward.cross(up).normalized();
    up = right.cross(forward);

    // The reported pixel is nominal; the depth it reports comes from a laterally jittered ray.
    Gaussian jitter(derive_seed(o.seed, 100 + v));
    Points origins(n, 3), directions(n, 3), nominal(n, 3);
    for (int iy = 0; iy < height; ++iy)
      for (int ix = 0; ix < width; ++ix) {
        const Eigen::Index k = static_cast<Eigen::Index>(iy) * width + ix;
        const double x = ix + 0.5 - 0.5 * width, y = iy + 0.5 - 0.5 * height;
        const double jx = lateral > 0 ? lateral * jitter() : 0, jy = lateral > 0 ? lateral * jitter() : 0;
        nominal.row(k) = (forward + static_cast<float>(x / focal) * right - static_cast<float>(y / focal) * up).transpose();
        directions.row(k) = (forward + static_cast<float>((x + jx) / focal) * right - static_cast<float>((y + jy) / focal) * up)
                                .normalized().transpose();
        origins.row(k) = eye.transpose();
      }
    const RayHits hits = caster.cast_all(origins, directions);
    result.rays += static_cast<std::size_t>(n);

    DepthImage im;
    im.width = width, im.height = height, im.focal_px = focal;
    im.depth.assign(n, std::numeric_limits<float>::quiet_NaN());
    im.cos_incidence.assign(n, 0.0f);
    im.lit.assign(n, 0);
    std::vector<std::int32_t> instance(n, -2);
    Points normal = Points::Zero(n, 3), shadow_origin(n, 3), shadow_direction(n, 3);
    Eigen::VectorXf shadow_length = Eigen::VectorXf::Zero(n);
    const Eigen::Vector3f projector = eye + static_cast<float>(c.projector_baseline) * right;
    for (Eigen::Index k = 0; k < n; ++k) {
      shadow_origin.row(k) = projector.transpose();
      shadow_direction.row(k) = forward.transpose();
      if (hits.face(k) < 0) continue;
      ++exact_hits;
      const Eigen::Vector3f d = directions.row(k).transpose(), p = eye + hits.distance(k) * d;
      Eigen::Vector3f nk = hits.normal.row(k).transpose();
      if (nk.dot(d) > 0) nk = -nk;
      normal.row(k) = nk.transpose();
      // Lateral noise shows at edges (Nguyen et al. measure it there); on a smooth surface the
      // nominal ray's depth stands, so the jittered hit's plane is followed back to it rather
      // than adding a slope-dependent depth error on top of the measured axial sigma.
      const Eigen::Vector3f q = nominal.row(k).transpose();
      const float along = nk.dot(q);
      im.depth[k] = lateral > 0 && std::abs(along) > 1e-3f ? nk.dot(p - eye) / along : hits.distance(k) * d.dot(forward);
      im.cos_incidence[k] = std::abs(nk.dot(q.normalized()));
      const auto it = std::upper_bound(first_face.begin(), first_face.end(), static_cast<Eigen::Index>(hits.face(k)));
      const auto obj = static_cast<std::int32_t>(it - first_face.begin()) - 1;
      instance[k] = obj < static_cast<std::int32_t>(objects) ? obj : -1;
      const Eigen::Vector3f to_p = p - projector;
      shadow_length(k) = to_p.norm();
      // The projector must face the surface too; a surface seen from behind is in its shadow.
      if (c.projector_baseline == 0) im.lit[k] = 1;
      else if (nk.dot(-to_p) > 0 && shadow_length(k) > 0) shadow_direction.row(k) = (to_p / shadow_length(k)).transpose(), im.lit[k] = 2;
    }
    if (c.projector_baseline != 0) {
      const RayHits shadow = caster.cast_all(shadow_origin, shadow_direction);
      for (Eigen::Index k = 0; k < n; ++k)
        if (im.lit[k] == 2) im.lit[k] = shadow.distance(k) >= shadow_length(k) * (1 - 1e-4f) - 1e-6f;
    }

    const std::vector<float> z = apply_sensor_model(m, im, derive_seed(o.seed, 200 + v));
    OrganizedView view;
    view.width = width, view.height = height, view.focal_px = focal, view.viewpoint = eye;
    view.rotation.col(0) = right, view.rotation.col(1) = -up, view.rotation.col(2) = forward;
    view.positions = Points::Constant(n, 3, std::numeric_limits<float>::quiet_NaN());
    view.instance.assign(n, -2);
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!std::isfinite(z[k])) continue;
      // nominal has unit length along the optical axis, so z scales it to the point.
      const Eigen::Vector3f p = eye + z[k] * Eigen::Vector3f(nominal.row(k).transpose());
      view.positions.row(k) = p.transpose();
      view.instance[k] = instance[k];
      pos.push_back(p);
      nrm.push_back(normal.row(k).transpose());
      result.instance.push_back(instance[k]);
      result.view.push_back(static_cast<std::int32_t>(v));
    }
    result.images.push_back(std::move(view));
  }
  result.hits = exact_hits;
  INFERMOD_CHECK(exact_hits > 0, "scan: no ray hit anything (" << result.rays << " rays); check the viewpoints and targets");
  INFERMOD_CHECK(!pos.empty(), "scan: the " << to_string(m.kind) << " returned nothing although " << exact_hits << " rays hit the scene: "
                 "is the scene in meters and within the sensor's range of " << c.min_range << " to " << c.max_range << " m?");
}

}  // namespace

Points estimate_scan_normals(const Points& positions, const std::vector<std::int32_t>& view,
                             const std::vector<Eigen::Vector3f>& viewpoints, int k, Progress& progress) {
  const Eigen::Index m = positions.rows();
  INFERMOD_CHECK(m >= 3, "scan: " << m << " points are too few to estimate normals");
  INFERMOD_CHECK(static_cast<Eigen::Index>(view.size()) == m, "scan normals: " << view.size() << " view labels for " << m << " points");
  NormalEstimationOptions ne;
  ne.k = k;
  const Points est = estimate_normals(positions, ne, progress);
  Points normals = est;
  // Orient each view's points towards its own scanner.
  for (std::size_t v = 0; v < viewpoints.size(); ++v) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < m; ++i)
      if (view[static_cast<std::size_t>(i)] == static_cast<std::int32_t>(v)) rows.push_back(i);
    if (rows.empty()) continue;
    Points p(rows.size(), 3), n(rows.size(), 3);
    for (std::size_t j = 0; j < rows.size(); ++j) p.row(j) = positions.row(rows[j]), n.row(j) = est.row(rows[j]);
    const Points oriented = orient_normals_towards(p, n, viewpoints[v]);
    for (std::size_t j = 0; j < rows.size(); ++j) normals.row(rows[j]) = oriented.row(j);
  }
  return normals;
}

ScanResult simulate_scan(const std::vector<Mesh>& objects, const ScanOptions& o, Progress& progress) {
  check_options(o, objects.size());

  // One mesh for the caster: every object, then the ground quad; first_face[i] is where object i starts.
  std::vector<Eigen::Index> first_face;
  Eigen::Index nv = 0, nf = 0;
  Eigen::Vector3f mn = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), mx = -mn;
  ScanResult result;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    validate_mesh(objects[i], ("scan object " + std::to_string(i)).c_str());
    INFERMOD_CHECK(objects[i].faces.rows() > 0, "scan: object " << i << " has no faces");
    const Eigen::Vector3f a = objects[i].vertices.colwise().minCoeff(), b = objects[i].vertices.colwise().maxCoeff();
    mn = mn.cwiseMin(a), mx = mx.cwiseMax(b);
    result.object_size = std::max(result.object_size, static_cast<double>((b - a).maxCoeff()));
    result.object_sizes.push_back(principal_size(objects[i].vertices));
    first_face.push_back(nf);
    nv += objects[i].vertices.rows(), nf += objects[i].faces.rows();
  }
  first_face.push_back(nf);
  Points vertices(nv + (o.ground ? 4 : 0), 3);
  Faces faces(nf + (o.ground ? 2 : 0), 3);
  for (std::size_t i = 0, v0 = 0; i < objects.size(); ++i) {
    vertices.middleRows(v0, objects[i].vertices.rows()) = objects[i].vertices;
    faces.middleRows(first_face[i], objects[i].faces.rows()) = objects[i].faces.array() + static_cast<std::int32_t>(v0);
    v0 += objects[i].vertices.rows();
  }
  if (o.ground) {
    const float margin = static_cast<float>(o.ground_margin) * (mx - mn).head<2>().norm();
    const float z = static_cast<float>(o.ground_z);
    const float x0 = mn.x() - margin, x1 = mx.x() + margin, y0 = mn.y() - margin, y1 = mx.y() + margin;
    vertices.bottomRows(4) << x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z;
    const auto b = static_cast<std::int32_t>(nv);
    faces.bottomRows(2) << b, b + 1, b + 2, b, b + 2, b + 3;
  }
  const RayCaster caster(vertices, faces);

  const Eigen::Vector3f center = 0.5f * (mn + mx);
  const float radius = std::max(0.5f * (mx - mn).norm(), 1e-12f);
  std::vector<Eigen::Vector3f> targets;
  if (o.viewpoints.empty()) {
    const double el = o.elevation_degrees * kPi / 180;
    for (int i = 0; i < o.views; ++i) {
      const double az = (o.azimuth_degrees + 360.0 * i / o.views) * kPi / 180;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      result.viewpoints.push_back(center + (o.distance * radius * d).cast<float>());
      targets.push_back(center);
    }
  } else {
    result.viewpoints = o.viewpoints;
    targets = o.targets.empty() ? std::vector<Eigen::Vector3f>(o.viewpoints.size(), center) : o.targets;
  }

  std::vector<Eigen::Vector3f> pos, nrm;
  if (o.sensor.kind != Sensor::Ideal) {
    scan_with_sensor(o, caster, first_face, objects.size(), targets, result, pos, nrm, progress);
  } else {
    // Cast every view; hits keep view-major, pixel order so the result is deterministic.
    const int r = o.resolution;
    for (std::size_t v = 0; v < result.viewpoints.size(); ++v) {
      progress.step(0.8 * v / result.viewpoints.size(), "scan: casting rays");
      const Eigen::Vector3f eye = result.viewpoints[v];
      INFERMOD_CHECK(eye.allFinite() && targets[v].allFinite(), "scan: viewpoint " << v << " is not finite");
      const Eigen::Vector3f forward = (targets[v] - eye).normalized();
      INFERMOD_CHECK((targets[v] - eye).norm() > 0, "scan: viewpoint " << v << " coincides with its target");
      Eigen::Vector3f up = std::abs(forward.z()) > 0.99f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitZ();
      const Eigen::Vector3f right = forward.cross(up).normalized();
      up = right.cross(forward);
      double half = o.field_of_view_degrees * kPi / 360;
      if (half == 0) {
        const double dist = (center - eye).norm();
        half = dist > radius ? 1.05 * std::asin(radius / dist) : 1.2;
      }
      const float extent = static_cast<float>(std::tan(half));
      Points origins(static_cast<Eigen::Index>(r) * r, 3), directions(static_cast<Eigen::Index>(r) * r, 3);
      for (int iy = 0; iy < r; ++iy)
        for (int ix = 0; ix < r; ++ix) {
          const float u = ((ix + 0.5f) / r * 2 - 1) * extent, w = (1 - (iy + 0.5f) / r * 2) * extent;
          const Eigen::Index k = static_cast<Eigen::Index>(iy) * r + ix;
          origins.row(k) = eye.transpose();
          directions.row(k) = (forward + u * right + w * up).normalized().transpose();
        }
      const RayHits hits = caster.cast_all(origins, directions);
      result.rays += static_cast<std::size_t>(r) * r;
      for (Eigen::Index k = 0; k < hits.face.rows(); ++k) {
        if (hits.face(k) < 0) continue;
        const Eigen::Vector3f d = directions.row(k).transpose();
        pos.push_back(eye + hits.distance(k) * d);
        Eigen::Vector3f n = hits.normal.row(k).transpose();
        if (n.dot(d) > 0) n = -n;
        nrm.push_back(n);
        const auto it = std::upper_bound(first_face.begin(), first_face.end(), static_cast<Eigen::Index>(hits.face(k)));
        const auto obj = static_cast<std::int32_t>(it - first_face.begin()) - 1;
        result.instance.push_back(obj < static_cast<std::int32_t>(objects.size()) ? obj : -1);
        result.view.push_back(static_cast<std::int32_t>(v));
      }
    }
    result.hits = pos.size();
    INFERMOD_CHECK(!pos.empty(),
                   "scan: no ray hit anything (" << result.rays << " rays); check the viewpoints and targets");
  }

  // Noise, then thinning, each from its own seeded stream.
  result.noise_sigma = o.noise * result.object_size;
  if (result.noise_sigma > 0) {
    const double ground_size = median(result.object_sizes);
    Gaussian g(derive_seed(o.seed, 1));
    for (std::size_t i = 0; i < pos.size(); ++i) {
      const std::int32_t obj = result.instance[i];
      const double sigma = o.noise_scale == ScanNoiseScale::Largest ? result.noise_sigma
                           : o.noise * (obj >= 0 ? result.object_sizes[obj] : ground_size);
      for (int c = 0; c < 3; ++c) pos[i][c] += static_cast<float>(sigma * g());
    }
  }
  std::vector<std::size_t> kept(pos.size());
  for (std::size_t i = 0; i < kept.size(); ++i) kept[i] = i;
  if (o.keep < 1) {
    const auto n = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(o.keep * pos.size())));
    Rng rng(derive_seed(o.seed, 2));
    for (std::size_t i = 0; i < n; ++i) std::swap(kept[i], kept[i + rng.next() % (kept.size() - i)]);
    kept.resize(n);
    std::sort(kept.begin(), kept.end());
  }
  const auto m = static_cast<Eigen::Index>(kept.size());
  result.cloud.positions.resize(m, 3);
  result.cloud.normals.resize(m, 3);
  std::vector<std::int32_t> instance(m), view(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    result.cloud.positions.row(i) = pos[kept[i]].transpose();
    result.cloud.normals.row(i) = nrm[kept[i]].transpose();
    instance[i] = result.instance[kept[i]];
    view[i] = result.view[kept[i]];
  }
  result.instance = std::move(instance);
  result.view = std::move(view);

  if (o.normals == ScanNormals::Estimated) {
    progress.step(0.85, "scan: estimating normals");
    result.cloud.normals = estimate_scan_normals(result.cloud.positions, result.view, result.viewpoints, o.normal_k, progress);
  }
  result.cloud.viewpoint = result.viewpoints.size() == 1 ? std::optional<Eigen::Vector3f>(result.viewpoints[0]) : std::nullopt;
  progress.report(1.0, "scan: done");
  return result;
}

}  // namespace infermod
