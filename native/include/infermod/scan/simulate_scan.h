#pragma once
// A synthetic range scanner: rays from viewpoints into a scene of posed meshes, first hit only,
// with the noise and thinning of the dissertation's experiments (Ch. III C, Example 3, Table 2).
#include <cstdint>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/geometry/mesh.h"
#include "infermod/scan/sensor_model.h"

namespace infermod {

enum class ScanNormals {
  Mesh,       ///< the geometric normal of the hit triangle, facing the scanner
  Estimated,  ///< estimate_normals (PCA, k = normal_k) on the final cloud, oriented towards each point's scanner
};

/// What the noise fraction is a fraction of.
enum class ScanNoiseScale {
  Largest,  ///< the largest object's size, for every point (stricter than the dissertation)
  Own,      ///< the size of the object each point lies on (the dissertation's Example 3); ground points
            ///< take the median object size
};

struct ScanOptions {
  int views = 4;                  ///< scanners on a ring around and above the scene (when viewpoints is empty); >= 1
  std::vector<Eigen::Vector3f> viewpoints;  ///< explicit scanner positions (overrides views)
  std::vector<Eigen::Vector3f> targets;     ///< what each explicit viewpoint looks at; empty = the scene center
  double elevation_degrees = 40;  ///< ring scanners' elevation above the horizontal, seen from the scene center
  double azimuth_degrees = 30;    ///< azimuth of the first ring scanner (the others are spaced evenly)
  double distance = 2.5;          ///< ring scanners' distance from the scene center, in bounding-sphere radii of the objects; > 1
  int resolution = 256;           ///< rays per view along each image axis (resolution^2 rays per view); >= 1
  double field_of_view_degrees = 0;  ///< full opening angle of each view; 0 = just covers the objects' bounding sphere
  double noise = 0;               ///< Gaussian noise per coordinate, sigma as a fraction of an object size (noise_scale); >= 0
  ScanNoiseScale noise_scale = ScanNoiseScale::Largest;
  double keep = 1;                ///< fraction of the hits kept by random thinning (exactly round(keep * hits)); (0, 1]
  ScanNormals normals = ScanNormals::Mesh;
  int normal_k = 16;              ///< neighbors for ScanNormals::Estimated
  bool ground = true;             ///< a ground plane at ground_z is scanned too (instance -1)
  double ground_z = 0;            ///< height of the ground plane
  double ground_margin = 0.25;    ///< the ground quad extends this fraction of the objects' xy diagonal beyond them
  std::uint64_t seed = 1;         ///< noise and thinning; the same scene, options and seed give the same cloud
  /// The sensor (default_sensor_model): Ideal keeps resolution, field_of_view_degrees and noise;
  /// a device uses its own image size and field of view, its own noise (noise must be 0) and
  /// reads the scene in meters.
  SensorModel sensor;
};

/// One view of a device sensor as its image: one entry per pixel, row-major from the top left.
struct OrganizedView {
  int width = 0;
  int height = 0;
  double focal_px = 0;                 ///< fx = fy; the principal point is the image center
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();     ///< camera position in the scene
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  ///< camera to scene; columns: image x (right), image y (down), optical axis
  Points positions;                    ///< width * height rows in scene coordinates, NaN where nothing returned
  std::vector<std::int32_t> instance;  ///< per pixel: object, -1 ground, -2 no return
};

struct ScanResult {
  PointCloud cloud;                     ///< positions and unit normals
  std::vector<std::int32_t> instance;   ///< per point: index of the object hit, -1 for the ground
  std::vector<std::int32_t> view;       ///< per point: index of the view that saw it
  std::vector<Eigen::Vector3f> viewpoints;  ///< scanner positions used
  double object_size = 0;               ///< largest side of any object's axis-aligned bounding box
  std::vector<double> object_sizes;     ///< per object: the largest side of its principal-axes bounding box
  double noise_sigma = 0;               ///< the largest absolute sigma used (noise * object_size for Largest)
  std::size_t rays = 0;                 ///< rays cast
  std::size_t hits = 0;                 ///< exact ray hits (before the sensor model and thinning)
  std::vector<OrganizedView> images;    ///< per view, for a device sensor (empty for Ideal)
};

/// Scans objects (meshes already in scene coordinates, one per scene object) from each view: a
/// pinhole camera looking at its target casts resolution x resolution rays through a square
/// image and keeps each ray's first hit (Embree RayCaster), so a single view sees only what faces
/// it and what is not hidden behind other objects. Then adds Gaussian noise of sigma =
/// noise * (the largest or the point's own object size, options.noise_scale) to every coordinate, keeps a random round(keep * hits) of the points
/// (order preserved), and gives normals as options.normals says (computed after the noise, as
/// a real scan's would be; mesh normals are not perturbed). Threaded casting, deterministic.
/// With a device sensor (options.sensor), each view is the device's camera: rays jittered by its
/// lateral noise, the depth image degraded by apply_sensor_model (the projector's shadows cast
/// from its baseline), the cloud is the returned pixels in view and pixel order, and images
/// holds every view's organized grid.
/// Throws Error for no objects, invalid meshes, options out of range, or a scan with no hits;
/// Cancelled via progress.
ScanResult simulate_scan(const std::vector<Mesh>& objects, const ScanOptions& options = {},
                         Progress& progress = no_progress());

/// The normals ScanNormals::Estimated gives: estimate_normals (k neighbors) over all the
/// points, each turned towards the scanner of its view (view[i] indexes viewpoints). For a
/// scan thinned afterwards, so that the normals are those of the thinner cloud.
Points estimate_scan_normals(const Points& positions, const std::vector<std::int32_t>& view,
                             const std::vector<Eigen::Vector3f>& viewpoints, int k = 16, Progress& progress = no_progress());

}  // namespace infermod
