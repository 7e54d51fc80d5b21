#pragma once
// Range-sensor models for the synthetic scanner: what a Kinect v1, a RealSense D4xx or a laser
// triangulation scanner does to an exact depth image (noise growing with depth, disparity
// quantization, ripple, missing returns at grazing incidence, on thin parts and in shadows,
// mixed pixels at depth edges). Figures from the published characterizations, see
// docs/sensor_models.md.
#include <cstdint>
#include <string>
#include <vector>

namespace infermod {

enum class Sensor {
  Ideal,      ///< the harness's exact ray hits (ScanOptions' noise and thinning only)
  Kinect,     ///< Kinect v1 structured light
  RealSense,  ///< RealSense D435 active stereo
  Laser,      ///< laser triangulation (a Minolta Vivid-like scanner)
};

/// "ideal", "kinect", "realsense" or "laser"; throws Error naming the word otherwise.
Sensor parse_sensor(const std::string& name);
const char* to_string(Sensor sensor);

/// The device's camera and the effects every depth sensor shares.
struct SensorCamera {
  int width = 640;                     ///< image columns (px)
  int height = 480;                    ///< image rows (px)
  double horizontal_fov_degrees = 57;  ///< full horizontal opening; square pixels give the vertical one
  double min_range = 0.5;              ///< nearer surfaces return nothing (m, along the optical axis)
  double max_range = 4.0;              ///< farther surfaces return nothing (m)
  double projector_baseline = 0.075;   ///< projector or second camera offset along the image x axis (m); a point it cannot see returns nothing
  double max_incidence_degrees = 75;   ///< no return where the ray meets the surface farther than this from its normal
  double edge_jump = 0.02;             ///< a depth step between neighbor pixels larger than this fraction of the depth is a depth edge
  double flying_fraction = 0.3;        ///< probability that a pixel beside a depth edge returns a depth between the two layers
  int support_radius = 3;              ///< half width of the matching window (px): a return needs its own surface in the window
  double support_fraction = 0.35;      ///< fraction of the window that must lie on the pixel's surface (drops thin parts)
  double dropout = 0.0;                ///< random fraction of the remaining returns lost
};

/// Nguyen, Izadi and Lovell 2012 (axial and lateral noise); Khoshelham and Oude Elberink 2012
/// (disparity quantization).
struct KinectNoise {
  double axial_a = 0.0012;        ///< sigma_z = a + b (z - z0)^2 + c / sqrt(z) * theta^2 / (pi/2 - theta)^2 (m)
  double axial_b = 0.0019;        ///< (1/m)
  double axial_z0 = 0.4;          ///< (m)
  double grazing_c = 0.0001;      ///< (m^1.5)
  double lateral_px = 0.8;        ///< sigma of the lateral noise (px)
  double focal_px = 580;          ///< focal length of the IR camera (px)
  double baseline = 0.075;        ///< projector-camera baseline (m)
  double disparity_step_px = 0.125;  ///< disparity resolution (px): depth comes in layers z^2 / (f b) * step apart
};

/// Intel's D400 tuning guide: depth RMS = z^2 * subpixel / (f * baseline).
struct RealSenseNoise {
  double subpixel = 0.08;          ///< RMS disparity error (px)
  double baseline = 0.05;          ///< stereo baseline (m)
  double ripple_fraction = 0.97;   ///< ripple rms = fraction * RMS, the rest white (the tabletop frames: docs/sensor_models.md)
  double ripple_wavelength_px = 32;  ///< wavelength of the ripple across the image (px)
};

/// Laser triangulation: sub-millimeter noise along the ray.
struct LaserNoise {
  double sigma = 0.0002;  ///< axial sigma (m)
};

struct SensorModel {
  Sensor kind = Sensor::Ideal;
  SensorCamera camera;
  KinectNoise kinect;
  RealSenseNoise realsense;
  LaserNoise laser;
};

/// The published defaults of a sensor (Kinect v1: 640x480, 57 degrees; D435: 848x480, 87
/// degrees; laser: 640x480, 40 degrees, 0.2 m baseline). For Ideal, only kind is meaningful.
SensorModel default_sensor_model(Sensor sensor);

/// The exact image the rays saw: one entry per pixel, row-major (row 0 at the top).
struct DepthImage {
  int width = 0;
  int height = 0;
  double focal_px = 0;                ///< fx = fy (square pixels); principal point at the image center
  std::vector<float> depth;           ///< z along the optical axis (m); NaN = the ray hit nothing
  std::vector<float> cos_incidence;   ///< |cos| of the angle between the ray and the surface normal
  std::vector<std::uint8_t> lit;      ///< 1 when the projector (or second camera, or laser) sees the hit
};

/// The depth image model produces from image (same size): NaN where the sensor returns
/// nothing. Applies, in order: range limits, shadows (!lit), grazing incidence, the support
/// window (thin parts), mixed pixels at depth edges, the sensor's depth noise (Kinect: axial
/// sigma then disparity quantization; RealSense: white noise plus ripple; laser: Gaussian),
/// and random dropouts. Lateral noise is the caller's (it jitters the rays). Deterministic for a
/// seed. Throws Error for an image whose arrays do not match its size or for Sensor::Ideal.
std::vector<float> apply_sensor_model(const SensorModel& model, const DepthImage& image, std::uint64_t seed);

/// The Kinect axial sigma (m) at depth z (m) and incidence angle theta (radians), and the
/// spacing of its depth layers at z.
double kinect_axial_sigma(const KinectNoise& k, double z, double theta);
double kinect_layer_spacing(const KinectNoise& k, double z);
/// The D4xx depth RMS (m) at depth z for a camera of focal length focal_px.
double realsense_depth_rms(const RealSenseNoise& r, double z, double focal_px);

}  // namespace infermod
