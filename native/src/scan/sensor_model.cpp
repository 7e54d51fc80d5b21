#include "infermod/scan/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "infermod/base/error.h"
#include "infermod/base/random.h"
#include "scan/detail/gaussian.h"

namespace infermod {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Pixels that share a surface with p: their depths differ by less than the edge jump.
bool same_surface(float zp, float zq, double jump) { return std::isfinite(zq) && std::abs(zq - zp) <= jump * zp; }

}  // namespace

Sensor parse_sensor(const std::string& name) {
  if (name == "ideal") return Sensor::Ideal;
  if (name == "kinect") return Sensor::Kinect;
  if (name == "realsense") return Sensor::RealSense;
  if (name == "laser") return Sensor::Laser;
  throw Error("sensor must be ideal, kinect, realsense or laser, got '" + name + "'");
}

const char* to_string(Sensor s) {
  switch (s) {
    case Sensor::Ideal: return "ideal";
    case Sensor::Kinect: return "kinect";
    case Sensor::RealSense: return "realsense";
    case Sensor::Laser: return "laser";
  }
  return "?";
}

SensorModel default_sensor_model(Sensor sensor) {
  SensorModel m;
  m.kind = sensor;
  SensorCamera& c = m.camera;
  switch (sensor) {
    case Sensor::Ideal: break;
    case Sensor::Kinect:
      // 640x480 with f = 580 px: 57.8 x 45 degrees (Microsoft quotes 57 x 43).
      c.width = 640, c.height = 480, c.horizontal_fov_degrees = 2 * std::atan(320.0 / 580.0) * 180 / kPi;
      c.min_range = 0.5, c.max_range = 4.0, c.projector_baseline = 0.075;
      c.flying_fraction = 0.6;  // matched to PCL's Kinect frame (BENCHMARKS.md, issue 18)
      break;
    case Sensor::RealSense:
      // D435 depth at 848x480, 87 degrees horizontal (f about 447 px); 0.2 m is its minimum range there.
      c.width = 848, c.height = 480, c.horizontal_fov_degrees = 87;
      c.min_range = 0.2, c.max_range = 6.0, c.projector_baseline = 0.05;
      c.support_radius = 2;
      c.flying_fraction = 0.8;  // matched to the tabletop frames (BENCHMARKS.md, issue 18)
      break;
    case Sensor::Laser:
      // A Minolta Vivid 910-like triangulation scanner with its middle lens.
      c.width = 640, c.height = 480, c.horizontal_fov_degrees = 40;
      c.min_range = 0.5, c.max_range = 2.5, c.projector_baseline = 0.2;
      c.max_incidence_degrees = 80, c.flying_fraction = 0, c.support_radius = 1, c.support_fraction = 0.3, c.dropout = 0.01;
      break;
  }
  return m;
}

double kinect_axial_sigma(const KinectNoise& k, double z, double theta) {
  const double t = std::min(theta, 0.49 * kPi);  // the grazing term diverges at pi/2
  return k.axial_a + k.axial_b * (z - k.axial_z0) * (z - k.axial_z0) + k.grazing_c / std::sqrt(z) * t * t / ((kPi / 2 - t) * (kPi / 2 - t));
}

double kinect_layer_spacing(const KinectNoise& k, double z) { return z * z / (k.focal_px * k.baseline) * k.disparity_step_px; }

double realsense_depth_rms(const RealSenseNoise& r, double z, double focal_px) { return z * z * r.subpixel / (focal_px * r.baseline); }

std::vector<float> apply_sensor_model(const SensorModel& m, const DepthImage& im, std::uint64_t seed) {
  INFERMOD_CHECK(m.kind != Sensor::Ideal, "apply_sensor_model: the ideal sensor has no model to apply");
  const std::size_t n = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(std::max(im.height, 0));
  INFERMOD_CHECK(im.width > 0 && im.height > 0 && im.depth.size() == n && im.cos_incidence.size() == n && im.lit.size() == n,
                 "apply_sensor_model: a " << im.width << "x" << im.height << " image needs " << n << " depths, incidences and lit flags, got "
                                          << im.depth.size() << ", " << im.cos_incidence.size() << ", " << im.lit.size());
  const SensorCamera& c = m.camera;
  const int w = im.width, h = im.height;
  const double cos_max = std::cos(c.max_incidence_degrees * kPi / 180);

  // What returns at all: in range, seen by the projector, not too oblique.
  std::vector<float> z(n, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = im.depth[i];
    if (std::isfinite(d) && d >= c.min_range && d <= c.max_range && im.lit[i] && im.cos_incidence[i] >= cos_max) z[i] = d;
  }

  // Correlation-window sensors need their surface over much of the window, so parts a few
  // pixels wide vanish and edges erode.
  std::vector<float> out = z;
  if (c.support_radius > 0) {
    const int r = c.support_radius;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        if (!std::isfinite(z[i])) continue;
        int same = 0, total = 0;
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || yy >= h || xx < 0 || xx >= w) continue;
            ++total;
            same += same_surface(z[i], z[static_cast<std::size_t>(yy) * w + xx], c.edge_jump);
          }
        if (same < c.support_fraction * total) out[i] = kNaN;
      }
  }

  // Mixed pixels: a footprint across a depth edge averages the two layers.
  Rng pick(derive_seed(seed, 11));
  if (c.flying_fraction > 0) {
    const std::vector<float> before = out;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        if (!std::isfinite(before[i])) continue;
        float other = kNaN, jump = 0;
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || nx[k] >= w || ny[k] < 0 || ny[k] >= h) continue;
          const float q = im.depth[static_cast<std::size_t>(ny[k]) * w + nx[k]];  // what the footprint's other part saw
          if (std::isfinite(q) && std::abs(q - before[i]) > c.edge_jump * before[i] && std::abs(q - before[i]) > jump)
            other = q, jump = std::abs(q - before[i]);
        }
        if (std::isfinite(other) && pick.uniform() < c.flying_fraction)
          out[i] = static_cast<float>(before[i] + pick.uniform() * (other - before[i]));
      }
  }

  detail::Gaussian g(derive_seed(seed, 12));
  const double focal = im.focal_px;
  switch (m.kind) {
    case Sensor::Kinect: {
      const KinectNoise& k = m.kinect;
      const double fb = k.focal_px * k.baseline;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(out[i])) continue;
        const double zi = out[i], theta = std::acos(std::min(1.0f, std::max(0.0f, im.cos_incidence[i])));
        // Nguyen et al. measured the output depth, quantization included, so the noise before
        // quantization is what is left of their sigma after the layers' own q^2/12.
        const double sigma = kinect_axial_sigma(k, zi, theta), q = kinect_layer_spacing(k, zi);
        const double pre = std::sqrt(std::max(0.0, sigma * sigma - q * q / 12));
        const double noisy = std::max(1e-3, zi + pre * g());
        const double disparity = std::round(fb / noisy / k.disparity_step_px) * k.disparity_step_px;
        out[i] = disparity > 0 ? static_cast<float>(fb / disparity) : kNaN;
      }
      break;
    }
    case Sensor::RealSense: {
      const RealSenseNoise& r = m.realsense;
      INFERMOD_CHECK(r.ripple_fraction >= 0 && r.ripple_fraction <= 1, "realsense: ripple_fraction must be in [0, 1], got " << r.ripple_fraction);
      // Two plane waves of random direction and phase; each contributes amplitude^2 / 2 to the variance.
      Rng wave(derive_seed(seed, 13));
      double kx[2], ky[2], phase[2];
      for (int j = 0; j < 2; ++j) {
        const double a = 2 * kPi * wave.uniform(), kk = 2 * kPi / r.ripple_wavelength_px;
        kx[j] = kk * std::cos(a), ky[j] = kk * std::sin(a), phase[j] = 2 * kPi * wave.uniform();
      }
      const double white = std::sqrt(1 - r.ripple_fraction * r.ripple_fraction);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          if (!std::isfinite(out[i])) continue;
          const double rms = realsense_depth_rms(r, out[i], focal);
          const double ripple = std::sin(kx[0] * x + ky[0] * y + phase[0]) + std::sin(kx[1] * x + ky[1] * y + phase[1]);
          out[i] = static_cast<float>(out[i] + rms * (white * g() + r.ripple_fraction * ripple));
        }
      break;
    }
    case Sensor::Laser:
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(out[i])) out[i] = static_cast<float>(out[i] + m.laser.sigma * g());
      break;
    case Sensor::Ideal: break;
  }

  if (c.dropout > 0) {
    Rng drop(derive_seed(seed, 14));
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(out[i]) && drop.uniform() < c.dropout) out[i] = kNaN;
  }
  return out;
}

}  // namespace infermod
