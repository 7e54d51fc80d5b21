#include <gtest/gtest.h>

#include <cmath>

#include "infermod/base/error.h"
#include "infermod/scan/scene.h"
#include "infermod/scan/scene_json.h"
#include "infermod/scan/sensor_model.h"
#include "infermod/scan/simulate_scan.h"
#include "shapes.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A 4 m x 4 m table top at z = 0 (a thin box; its sides are out of view), seen straight down
// from height z0: every pixel's true depth is z0.
std::vector<float> depths_of_plane_below(Sensor sensor, double z0, std::uint64_t seed = 7) {
  ScanOptions o;
  o.sensor = default_sensor_model(sensor);
  o.ground = false;
  o.viewpoints = {Eigen::Vector3f(0, 0, static_cast<float>(z0))};
  o.targets = {Eigen::Vector3f::Zero()};
  o.seed = seed;
  const ScanResult r = simulate_scan({test::box_mesh(Eigen::Vector3f(-2, -2, -0.02f), Eigen::Vector3f(2, 2, 0))}, o);
  std::vector<float> z;
  for (Eigen::Index i = 0; i < r.cloud.positions.rows(); ++i) z.push_back(static_cast<float>(z0) - r.cloud.positions(i, 2));
  return z;
}

double rms_about(const std::vector<float>& z, double truth) {
  double s = 0;
  for (float v : z) s += (v - truth) * (v - truth);
  return std::sqrt(s / z.size());
}

TEST(SensorModel, KinectAxialSigmaFollowsNguyenAndDepthsLieOnDisparityLayers) {
  const KinectNoise k;
  for (double z0 : {1.0, 2.0}) {
    const std::vector<float> z = depths_of_plane_below(Sensor::Kinect, z0);
    ASSERT_GT(z.size(), 250000u) << "a plane filling the view returns nearly every pixel";
    const double expected = kinect_axial_sigma(k, z0, 0);  // the rays meet the plane within 35 degrees of its normal
    EXPECT_NEAR(rms_about(z, z0) / expected, 1.0, 0.15) << "z " << z0 << ": expected sigma " << expected;
    // Khoshelham and Oude Elberink: disparity in steps of 1/8 px, so f b / z is a multiple of 1/8.
    const double fb = k.focal_px * k.baseline;
    for (std::size_t i = 0; i < z.size(); i += 97) {
      const double steps = fb / z[i] / k.disparity_step_px;
      ASSERT_NEAR(steps, std::round(steps), 0.02) << "depth " << z[i] << " is off the disparity layers";
    }
  }
  EXPECT_NEAR(kinect_layer_spacing(k, 1.0), 1.0 / (580 * 0.075 * 8), 1e-12);
}

TEST(SensorModel, RealSenseRmsFollowsTheStereoFormula) {
  const RealSenseNoise r;
  const double focal = 424 / std::tan(43.5 * kPi / 180);  // 848 px across 87 degrees
  for (double z0 : {1.0, 2.0}) {
    const std::vector<float> z = depths_of_plane_below(Sensor::RealSense, z0);
    const double expected = z0 * z0 * 0.08 / (focal * 0.05);
    EXPECT_NEAR(realsense_depth_rms(r, z0, focal), expected, 1e-12);
    EXPECT_NEAR(rms_about(z, z0) / expected, 1.0, 0.15) << "z " << z0 << ": expected RMS " << expected;
  }
}

TEST(SensorModel, LaserNoiseIsSubMillimeter) {
  const std::vector<float> z = depths_of_plane_below(Sensor::Laser, 1.0);
  EXPECT_NEAR(rms_about(z, 1.0) / LaserNoise().sigma, 1.0, 0.15);
  EXPECT_LT(rms_about(z, 1.0), 0.001);
}

// A floor seen from 0.5 m up, looking 18 degrees down: the upper rows meet it ever more obliquely.
TEST(SensorModel, NoReturnBeyondTheGrazingAngle) {
  const Mesh floor = test::box_mesh(Eigen::Vector3f(-10, -10, -0.02f), Eigen::Vector3f(10, 10, 0));
  ScanOptions o;
  o.ground = false;
  o.viewpoints = {Eigen::Vector3f(0, 0, 0.5f)};
  o.targets = {Eigen::Vector3f(1.5f, 0, 0)};
  auto max_incidence = [&](const ScanResult& r) {
    double worst = 0;
    for (Eigen::Index i = 0; i < r.cloud.positions.rows(); ++i) {
      const Eigen::Vector3d d = (r.cloud.positions.row(i).transpose() - o.viewpoints[0]).cast<double>().normalized();
      worst = std::max(worst, std::acos(std::abs(d.z())) * 180 / kPi);
    }
    return worst;
  };
  o.resolution = 200;
  o.field_of_view_degrees = 45;
  EXPECT_GT(max_incidence(simulate_scan({floor}, o)), 80) << "the ideal scanner sees the floor at grazing angles";
  for (Sensor s : {Sensor::Kinect, Sensor::RealSense, Sensor::Laser}) {
    o.sensor = default_sensor_model(s);
    EXPECT_LT(max_incidence(simulate_scan({floor}, o)), o.sensor.camera.max_incidence_degrees + 0.5) << to_string(s);
  }
}

// A 30 cm cube on a table seen from 1.3 m: flying pixels are points neither on the cube nor on
// the table but between them.
std::size_t points_between_surfaces(const ScanResult& r) {
  std::size_t between = 0;
  for (Eigen::Index i = 0; i < r.cloud.positions.rows(); ++i) {
    const Eigen::Vector3f p = r.cloud.positions.row(i).transpose();
    const Eigen::Vector3f lo(-0.15f, -0.15f, 0), hi(0.15f, 0.15f, 0.3f);
    const float outside = (p.cwiseMax(lo) - p).cwiseMax(p - p.cwiseMin(hi)).norm();  // distance outside the cube
    between += outside > 0.02f && p.z() > 0.02f;
  }
  return between;
}

TEST(SensorModel, FlyingPixelsAtDepthEdgesForDepthCamerasOnly) {
  const std::vector<Mesh> scene = {test::box_mesh(Eigen::Vector3f(-0.15f, -0.15f, 0), Eigen::Vector3f(0.15f, 0.15f, 0.3f)),
                                   test::box_mesh(Eigen::Vector3f(-1.5f, -1, -0.02f), Eigen::Vector3f(1.5f, 2, 0))};
  ScanOptions o;
  o.ground = false;
  o.viewpoints = {Eigen::Vector3f(0, -1.2f, 0.6f)};
  o.targets = {Eigen::Vector3f(0, 0, 0.15f)};
  o.resolution = 400;
  o.field_of_view_degrees = 50;
  EXPECT_EQ(points_between_surfaces(simulate_scan(scene, o)), 0u);
  for (Sensor s : {Sensor::Kinect, Sensor::RealSense}) {
    o.sensor = default_sensor_model(s);
    const ScanResult r = simulate_scan(scene, o);
    EXPECT_GT(points_between_surfaces(r), 50u) << to_string(s);
    EXPECT_LT(points_between_surfaces(r), r.cloud.size() / 20) << to_string(s) << ": only edge pixels fly";
  }
}

TEST(SensorModel, ThinPartsVanishForTheKinect) {
  // A pole 4 mm across, 1.5 m away: under 2 px wide in a 640 px image of 58 degrees.
  const std::vector<Mesh> scene = {test::cylinder_mesh(0.002f, 0.5f, 16),
                                   test::box_mesh(Eigen::Vector3f(-3, 2, -0.5f), Eigen::Vector3f(3, 2.1f, 2))};
  ScanOptions o;
  o.ground = false;
  o.viewpoints = {Eigen::Vector3f(0, -1.5f, 0.25f)};
  o.targets = {Eigen::Vector3f(0, 0, 0.25f)};
  auto pole_points = [&](const ScanResult& r) {
    std::size_t n = 0;
    for (auto i : r.instance) n += i == 0;
    return n;
  };
  o.resolution = 640;
  o.field_of_view_degrees = 2 * std::atan(320.0 / 580.0) * 180 / kPi;
  EXPECT_GT(pole_points(simulate_scan(scene, o)), 150u);
  o.sensor = default_sensor_model(Sensor::Kinect);
  EXPECT_LT(pole_points(simulate_scan(scene, o)), 20u);
}

TEST(SensorModel, OrganizedViewsMatchTheCloud) {
  ScanOptions o;
  o.sensor = default_sensor_model(Sensor::RealSense);
  o.views = 2;
  o.distance = 3;
  // A 20 cm box: 3 bounding radii put the sensors 0.5 m away.
  const ScanResult r = simulate_scan({test::box_mesh(Eigen::Vector3f(-0.1f, -0.1f, 0), Eigen::Vector3f(0.1f, 0.1f, 0.2f))}, o);
  ASSERT_EQ(r.images.size(), 2u);
  std::size_t returned = 0;
  for (const OrganizedView& v : r.images) {
    EXPECT_EQ(v.width, 848);
    EXPECT_EQ(v.height, 480);
    ASSERT_EQ(v.positions.rows(), 848 * 480);
    EXPECT_NEAR((v.rotation.transpose() * v.rotation - Eigen::Matrix3f::Identity()).norm(), 0, 1e-5);
    for (Eigen::Index k = 0; k < v.positions.rows(); ++k) {
      if (std::isnan(v.positions(k, 0))) {
        EXPECT_EQ(v.instance[k], -2);
        continue;
      }
      ++returned;
      // The point projects back onto its own pixel.
      const Eigen::Vector3f c = v.rotation.transpose() * (v.positions.row(k).transpose() - v.viewpoint);
      const double u = v.focal_px * c.x() / c.z() + 0.5 * v.width, w = v.focal_px * c.y() / c.z() + 0.5 * v.height;
      ASSERT_NEAR(u, k % v.width + 0.5, 1e-2);
      ASSERT_NEAR(w, k / v.width + 0.5, 1e-2);
    }
  }
  EXPECT_EQ(returned, r.cloud.size());
  EXPECT_GT(r.hits, returned) << "a real sensor loses some of the exact hits";
}

TEST(SensorModel, ErrorsNameTheProblem) {
  ScanOptions o;
  o.sensor = default_sensor_model(Sensor::Kinect);
  o.noise = 0.01;
  const std::vector<Mesh> box = {test::box_mesh()};
  EXPECT_THROW(simulate_scan(box, o), Error);
  o.noise = 0;
  o.viewpoints = {Eigen::Vector3f(0.5f, 0.5f, 1.2f)};  // 0.2 m above the box: nearer than the Kinect's 0.5 m
  o.targets = {Eigen::Vector3f(0.5f, 0.5f, 0)};
  try {
    simulate_scan(box, o);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_sensor("kinect2"), Error);
}

TEST(SceneDistractors, ScannedButNotInTheTruth) {
  const std::string text = R"({"templates": [{"name": "box", "path": "box.obj"},
                                             {"name": "bowl", "path": "bowl.obj", "distractor": true}],
                              "objects": [{"template": "box", "pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
                                          {"template": "bowl", "pose": [1,0,0,2, 0,1,0,0, 0,0,1,0, 0,0,0,1]}]})";
  const Scene s = parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.templates.size(), 2u);
  EXPECT_TRUE(s.templates[1].distractor);
  EXPECT_TRUE(parse_scene_json(scene_to_json(s), "again").templates[1].distractor);
  const Scene truth = truth_scene(s);
  ASSERT_EQ(truth.objects.size(), 1u);
  EXPECT_EQ(truth.objects[0].template_name, "box");
  EXPECT_EQ(truth.templates.size(), 1u);
  // The scanner sees both objects.
  const std::vector<Mesh> meshes = {test::box_mesh(), test::box_mesh(Eigen::Vector3f(2, 0, 0), Eigen::Vector3f(3, 1, 1))};
  ScanOptions o;
  o.resolution = 64;
  const ScanResult r = simulate_scan(meshes, o);
  std::size_t on_distractor = 0;
  for (auto i : r.instance) on_distractor += i == 1;
  EXPECT_GT(on_distractor, 100u);
  EXPECT_THROW(parse_scene_json(R"({"templates": [{"name": "b", "path": "b.obj", "distractor": "yes"}], "objects": []})", "s"),
               Error);
}

}  // namespace
}  // namespace infermod
