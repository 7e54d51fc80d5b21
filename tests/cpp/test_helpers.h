#pragma once
// Shared fixtures for the C++ tests: paths to bundled and shared data, temporary files, and
// analytic shapes to check against.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "infermod/base/error.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod::test {

inline std::string bundled(const std::string& name) { return std::string(INFERMOD_TEST_DATA) + "/" + name; }

/// Path of a file in ../shared/data, or "" when the team's data folder is absent (fresh clone).
inline std::string shared_data(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(INFERMOD_SHARED_DATA) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

#define INFERMOD_REQUIRE_SHARED(var, relative)                                              \
  const std::string var = ::infermod::test::shared_data(relative);                          \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" << relative << " is absent (fresh clone without the team's data)"

/// A fresh path in a per-test temporary folder.
inline std::string temp_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() / "infermod_tests" /
             (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// n points uniformly distributed on a sphere (radius, center) with exact outward normals.
inline PointCloud sphere_cloud(int n, float radius = 1.0f, Eigen::Vector3f center = Eigen::Vector3f::Zero(),
                               unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  PointCloud c;
  c.positions.resize(n, 3);
  c.normals.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    c.normals.row(i) = d.transpose();
    c.positions.row(i) = (center + radius * d).transpose();
  }
  return c;
}

/// n points uniformly on the square [0, side]^2 of the plane z = 0, with Gaussian noise of sigma
/// (> 0) along every axis.
inline Points noisy_plane(int n, double sigma, unsigned seed = 1, float side = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, side);
  std::normal_distribution<float> g(0.0f, static_cast<float>(sigma));
  Points p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << u(rng) + g(rng), u(rng) + g(rng), g(rng);
  return p;
}

/// The message of the infermod::Error that f throws, or "" when it throws none.
inline std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// Whether text contains part, saying both when not (an empty text: nothing was thrown).
inline ::testing::AssertionResult mentions(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not mention '" << part << "'";
}

}  // namespace infermod::test
