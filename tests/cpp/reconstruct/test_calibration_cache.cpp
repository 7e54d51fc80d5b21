// The calibration cache (reconstruct/calibration_cache.h): what it keys on, and a file that is
// damaged or from another version is never trusted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "infermod/reconstruct/calibration_cache.h"
#include "infermod/reconstruct/option_table.h"
#include "infermod/reconstruct/reconstruct_options.h"
#include "recognize/recognize_test_helpers.h"
#include "test_helpers.h"

namespace infermod {
namespace {

constexpr double kDensity = 1.0 / (0.002 * 0.002);

CalibratedTolerances some_tolerances(double root) { return {root, 0.25, 0.5, 0.125, 400, 37}; }

TEST(CalibrationCache, SavedEntriesReadBackToTheBit) {
  const std::string path = test::temp_path("calibration_round_trip.calibration");
  CalibrationCache cache;
  cache.add(7, some_tolerances(0.1));
  cache.add(9, some_tolerances(1.0 / 3.0));
  cache.save(path);
  std::string problem = "unset";
  const CalibrationCache back = CalibrationCache::load_or_empty(path, &problem);
  EXPECT_EQ(problem, "");
  ASSERT_EQ(back.size(), 2u);
  ASSERT_NE(back.find(9), nullptr);
  EXPECT_EQ(back.find(9)->tol_root, 1.0 / 3.0);
  EXPECT_EQ(back.find(9)->matches, 37);
  EXPECT_EQ(back.find(8), nullptr);
  // No temporary file is left beside it.
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    EXPECT_EQ(e.path().string().find("calibration_round_trip.calibration."), std::string::npos) << e.path();
}

TEST(CalibrationCache, DamagedOrStaleFilesGiveAnEmptyCacheAndSaySo) {
  const std::string path = test::temp_path("calibration_damaged.calibration");
  CalibrationCache cache;
  cache.add(7, some_tolerances(0.1));
  cache.save(path);
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  const auto rewrite = [&](std::string b) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << b;
  };
  std::string problem;
  std::string flipped = bytes;
  flipped[8 + 4 + 8 + 8] ^= 0x10;  // a bit of the first entry's tol_root
  rewrite(flipped);
  EXPECT_EQ(CalibrationCache::load_or_empty(path, &problem).size(), 0u);
  EXPECT_TRUE(test::mentions(problem, "checksum mismatch"));
  std::string stale = bytes;
  stale[8] = static_cast<char>(CalibrationCache::kFormatVersion + 1);
  rewrite(stale);
  EXPECT_EQ(CalibrationCache::load_or_empty(path, &problem).size(), 0u);
  EXPECT_TRUE(test::mentions(problem, "stale"));
  rewrite(bytes.substr(0, bytes.size() - 3));
  EXPECT_EQ(CalibrationCache::load_or_empty(path, &problem).size(), 0u);
  EXPECT_TRUE(test::mentions(problem, "truncated"));
  rewrite("not a cache at all");
  EXPECT_EQ(CalibrationCache::load_or_empty(path, &problem).size(), 0u);
  EXPECT_TRUE(test::mentions(problem, "not a calibration cache"));
  // A missing file is no problem: the first run has none.
  EXPECT_EQ(CalibrationCache::load_or_empty(test::temp_path("calibration_absent.calibration"), &problem).size(), 0u);
  EXPECT_EQ(problem, "");
}

TEST(CalibrationCache, TheOldestEntriesGoBeyondTheLimit) {
  CalibrationCache cache;
  for (std::uint64_t k = 0; k < CalibrationCache::kMaxEntries + 5; ++k) cache.add(k, some_tolerances(0.1));
  EXPECT_EQ(cache.size(), CalibrationCache::kMaxEntries);
  EXPECT_EQ(cache.find(4), nullptr);
  EXPECT_NE(cache.find(5), nullptr);
  // Storing a key again makes it the newest, not a second entry.
  cache.add(5, some_tolerances(0.2));
  cache.add(CalibrationCache::kMaxEntries + 5, some_tolerances(0.1));
  EXPECT_NE(cache.find(5), nullptr);
  EXPECT_EQ(cache.find(5)->tol_root, 0.2);
  EXPECT_EQ(cache.find(6), nullptr);
}

TEST(CalibrationCache, KeysChangeWithWhatCalibrationReadsOnly) {
  const std::vector<TemplateModel> models{test::box_model(), test::coarse_can_model()};
  const ReconstructOptions base;
  const std::vector<std::uint64_t> keys = calibration_keys(models, kDensity, base);
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_NE(keys[0], keys[1]);
  EXPECT_EQ(calibration_keys(models, kDensity, base), keys);
  // The cloud's density and the measured noise.
  EXPECT_NE(calibration_keys(models, kDensity * (1 + 1e-12), base)[0], keys[0]);
  ReconstructOptions noisy = base;
  noisy.prepare.noise = 0.0015;
  EXPECT_NE(calibration_keys(models, kDensity, noisy)[0], keys[0]);
  // An option of a stage calibration reads, and the seed.
  for (const auto& [key, text] : {std::pair<std::string, std::string>{"calibrate.max_seeds", "300"}, {"search.kappa", "0.5"},
                                  {"structure.min_sample_fraction", "0.2"}, {"templates.alpha", "80"}, {"seed", "2"}}) {
    ReconstructOptions o = base;
    set_option_text(o, key, text);
    EXPECT_NE(calibration_keys(models, kDensity, o)[0], keys[0]) << key;
  }
  // Options of the later stages do not touch it.
  for (const auto& [key, text] : {std::pair<std::string, std::string>{"compete.turn_margin", "0.02"}, {"solid.build", "false"},
                                  {"sweep.per_place", "3"}, {"verify.min_coverage", "0.3"}}) {
    ReconstructOptions o = base;
    set_option_text(o, key, text);
    EXPECT_EQ(calibration_keys(models, kDensity, o)[0], keys[0]) << key;
  }
  // Every template's mesh: the other template's changes the key too (it sets the density
  // recognition runs at).
  std::vector<TemplateModel> other = models;
  other[1].mesh.vertices *= 1.01f;
  EXPECT_NE(calibration_keys(other, kDensity, base)[0], keys[0]);
}

}  // namespace
}  // namespace infermod
