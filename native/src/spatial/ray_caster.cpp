#include "infermod/spatial/ray_caster.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "infermod/base/error.h"

namespace infermod {
namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

void check_mesh(const Points& vertices, const Faces& faces) {
  const auto nv = vertices.rows();
  INFERMOD_CHECK(nv > 0 && faces.rows() > 0,
                 "RayCaster: the mesh is empty (" << nv << " vertices, " << faces.rows() << " faces)");
  for (Eigen::Index i = 0; i < nv; ++i)
    INFERMOD_CHECK(vertices.row(i).allFinite(), "RayCaster: vertex " << i << " has a NaN or infinite coordinate");
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const auto v = faces(f, c);
      INFERMOD_CHECK(v >= 0 && v < nv, "RayCaster: face " << f << " names vertex " << v << " but there are " << nv << " vertices");
    }
}

void check_ray(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near, float t_far) {
  INFERMOD_CHECK(origin.allFinite(), "RayCaster: ray origin is NaN or infinite");
  INFERMOD_CHECK(direction.allFinite() && direction.squaredNorm() > 0.0f,
                 "RayCaster: ray direction (" << direction.transpose() << ") is zero, NaN or infinite");
  INFERMOD_CHECK(t_near >= 0.0f && !(t_far < t_near),
                 "RayCaster: expected 0 <= t_near <= t_far, got t_near " << t_near << ", t_far " << t_far);
}

RTCRay make_ray(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near, float t_far) {
  RTCRay r;
  r.org_x = origin.x(), r.org_y = origin.y(), r.org_z = origin.z();
  r.dir_x = direction.x(), r.dir_y = direction.y(), r.dir_z = direction.z();
  r.tnear = t_near;
  r.tfar = t_far;
  r.time = 0.0f;
  // Debian's Embree is built with ray masks: a ray with mask 0 hits no geometry.
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
  return r;
}

}  // namespace

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string last_error;  // filled by Embree's error callback

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void check(const char* step) {
    const RTCError code = rtcGetDeviceError(device);
    INFERMOD_CHECK(code == RTC_ERROR_NONE, "RayCaster: Embree failed to " << step << ": " << error_name(code)
                                                                          << (last_error.empty() ? "" : " (" + last_error + ")"));
  }

  void build(const Points& vertices, const Faces& faces) {
    // One instruction set on every x86-64 CPU: Embree's AVX-512 kernels hit some edges and
    // grazing faces differently from its SSE and AVX2 ones, so the same scene scanned on two
    // machines gave different clouds and calibrated tolerances (docs/architecture.md).
    device = rtcNewDevice("isa=sse2");
    INFERMOD_CHECK(device != nullptr, "RayCaster: Embree failed to initialize: " << error_name(rtcGetDeviceError(nullptr)));
    rtcSetDeviceErrorFunction(
        device, [](void* self, RTCError, const char* message) { static_cast<Impl*>(self)->last_error = message ? message : ""; },
        this);
    scene = rtcNewScene(device);
    // Robust mode keeps rays that graze a shared edge from slipping between the two triangles.
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    check("create the triangle geometry");
    const auto nv = static_cast<std::size_t>(vertices.rows());
    const auto nf = static_cast<std::size_t>(faces.rows());
    // Embree reads the last float3 with a 16-byte load, so the buffer carries one float of padding.
    RTCBuffer vb = rtcNewBuffer(device, (3 * nv + 1) * sizeof(float));
    RTCBuffer ib = rtcNewBuffer(device, 3 * nf * sizeof(unsigned));
    check("allocate the mesh buffers");
    auto* v = static_cast<float*>(rtcGetBufferData(vb));
    for (std::size_t i = 0; i < 3 * nv; ++i) v[i] = vertices.data()[i];
    v[3 * nv] = 0.0f;
    auto* idx = static_cast<unsigned*>(rtcGetBufferData(ib));
    for (std::size_t i = 0; i < 3 * nf; ++i) idx[i] = static_cast<unsigned>(faces.data()[i]);
    rtcSetGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vb, 0, 3 * sizeof(float), nv);
    rtcSetGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, ib, 0, 3 * sizeof(unsigned), nf);
    rtcReleaseBuffer(vb);
    rtcReleaseBuffer(ib);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    check("build the acceleration structure");
  }

  RayHit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near, float t_far) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray = make_ray(origin, direction, t_near, t_far);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    RayHit out;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
    out.hit = true;
    out.distance = rh.ray.tfar * direction.norm();  // t is in units of the given direction
    out.face = static_cast<std::int32_t>(rh.hit.primID);
    // Embree's unnormalized Ng for triangle (v0, v1, v2) points along (v1 - v0) x (v2 - v0), the
    // outward normal of a counter-clockwise face, whichever side the ray arrives from
    // (RayCaster.HitsFromOutsideAlongEachAxis and RayFromInside... pin this down).
    out.normal = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
    return out;
  }
};

RayCaster::RayCaster(const Points& vertices, const Faces& faces) : impl_(std::make_unique<Impl>()) {
  check_mesh(vertices, faces);
  impl_->build(vertices, faces);
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

RayHit RayCaster::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near, float t_far) const {
  check_ray(origin, direction, t_near, t_far);
  return impl_->intersect(origin, direction, t_near, t_far);
}

RayHits RayCaster::cast_all(const Points& origins, const Points& directions, float t_near, float t_far) const {
  INFERMOD_CHECK(origins.rows() == directions.rows(),
                 "RayCaster: " << origins.rows() << " origins but " << directions.rows() << " directions");
  const Eigen::Index n = origins.rows();
  // Checked up front so that no exception has to cross TBB's worker threads.
  for (Eigen::Index i = 0; i < n; ++i) check_ray(origins.row(i).transpose(), directions.row(i).transpose(), t_near, t_far);
  RayHits hits;
  hits.distance.resize(n);
  hits.face.resize(n);
  hits.normal.resize(n, 3);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 256), [&](const tbb::blocked_range<Eigen::Index>& block) {
    for (Eigen::Index i = block.begin(); i != block.end(); ++i) {
      const RayHit h = impl_->intersect(origins.row(i).transpose(), directions.row(i).transpose(), t_near, t_far);
      hits.distance[i] = h.distance;
      hits.face[i] = h.face;
      hits.normal.row(i) = h.normal.transpose();
    }
  });
  return hits;
}

bool RayCaster::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near, float t_far) const {
  check_ray(origin, direction, t_near, t_far);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = make_ray(origin, direction, t_near, t_far);
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar == -std::numeric_limits<float>::infinity();  // Embree's mark for a blocked ray
}

}  // namespace infermod
