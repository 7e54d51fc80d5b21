#include "infermod/tiling/tile_cloud.h"

#include <gtest/gtest.h>

#include <random>

#include "infermod/base/error.h"
#include "infermod/tiling/tile_manifest.h"
#include "test_helpers.h"

namespace infermod {
namespace {

// A site longer than wide and flat, as a warehouse floor: 10 x 4 x 1.
Points site(int n, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << 10.0f * u(rng), 4.0f * u(rng), u(rng);
  return p;
}

bool in_box(const AxisAlignedBox& b, const Eigen::Vector3f& p) {
  return (p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all();
}

TEST(TileCloud, CoresPartitionTheCloudAndTilesHoldEveryPointWithinTheOverlap) {
  const Points p = site(20000);
  TileCloudOptions o;
  o.overlap = 0.6;
  o.tiles = 8;
  const TiledCloud t = tile_cloud(p, o);
  ASSERT_EQ(t.tiles.size(), 8u);
  std::vector<AxisAlignedBox> cores;
  double volume = 0.0;
  std::size_t core_points = 0;
  for (const Tile& tile : t.tiles) cores.push_back(tile.core), volume += tile.core.extent().prod(), core_points += tile.core_points;
  EXPECT_NEAR(volume, t.box.extent().prod(), 1e-4 * volume);
  EXPECT_EQ(core_points, static_cast<std::size_t>(p.rows()));
  // Halving the longest side: a flat site is cut in x and y only.
  for (const Tile& tile : t.tiles) EXPECT_EQ(tile.core.extent().z(), t.box.extent().z());

  for (std::size_t k = 0; k < t.tiles.size(); ++k) {
    const Tile& tile = t.tiles[k];
    const AxisAlignedBox grown{(tile.core.min.array() - 0.6f).matrix(), (tile.core.max.array() + 0.6f).matrix()};
    Indices expected;
    std::size_t owned = 0;
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
      if (in_box(grown, p.row(i).transpose())) expected.push_back(static_cast<std::int32_t>(i));
      owned += tile_owning(cores, t.box, p.row(i).transpose().cast<double>()) == static_cast<int>(k);
    }
    EXPECT_EQ(tile.points, expected) << "tile " << k;
    EXPECT_EQ(tile.core_points, owned) << "tile " << k;
  }
}

TEST(TileCloud, EveryPointWithinTheOverlapOfACenterIsInTheTileThatOwnsIt) {
  const Points p = site(20000, 5);
  TileCloudOptions o;
  o.overlap = safe_tile_overlap(0.5);
  o.max_points = 3000;
  const TiledCloud t = tile_cloud(p, o);
  std::vector<AxisAlignedBox> cores;
  for (const Tile& tile : t.tiles) {
    cores.push_back(tile.core);
    EXPECT_LE(tile.core_points, 3000u);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-1.0, 11.0), y(-1.0, 5.0), z(-1.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d c(x(rng), y(rng), z(rng));
    const int owner = tile_owning(cores, t.box, c);
    ASSERT_GE(owner, 0);
    const Eigen::Vector3d q = c.cwiseMax(t.box.min.cast<double>()).cwiseMin(t.box.max.cast<double>());
    const Indices& held = t.tiles[static_cast<std::size_t>(owner)].points;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      if ((p.row(i).transpose().cast<double>() - q).norm() < o.overlap)
        ASSERT_TRUE(std::binary_search(held.begin(), held.end(), static_cast<std::int32_t>(i))) << "point " << i << ", center " << c.transpose();
  }
}

TEST(TileCloud, APointOnASplitPlaneBelongsToTheUpperTileOnly) {
  Points p(4, 3);
  p << 0, 0, 0, 4, 0, 0, 2, 0, 0, 4, 1, 1;
  TileCloudOptions o;
  o.overlap = 0.5;
  o.tiles = 2;
  const TiledCloud t = tile_cloud(p, o);
  ASSERT_EQ(t.tiles.size(), 2u);
  const std::vector<AxisAlignedBox> cores = {t.tiles[0].core, t.tiles[1].core};
  EXPECT_EQ(tile_owning(cores, t.box, Eigen::Vector3d(2, 0, 0)), 1);
  EXPECT_EQ(tile_owning(cores, t.box, Eigen::Vector3d(1.999, 0, 0)), 0);
  EXPECT_EQ(tile_owning(cores, t.box, Eigen::Vector3d(4, 1, 1)), 1);    // the box's own high face
  EXPECT_EQ(tile_owning(cores, t.box, Eigen::Vector3d(-3, 5, -2)), 0);  // outside: the nearest core
  EXPECT_EQ(t.tiles[0].core_points + t.tiles[1].core_points, 4u);
}

TEST(TileCloud, BadInputIsAnErrorNamingIt) {
  TileCloudOptions o;
  EXPECT_THROW(tile_cloud(site(10), o), Error);  // no overlap
  o.overlap = 1.0;
  EXPECT_THROW(tile_cloud(Points(0, 3), o), Error);
  try {
    tile_cloud(site(10), TileCloudOptions{-1.0, 10, 0});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos);
  }
}

TEST(TileManifest, RoundTripsExactlyAndNamesABadKey) {
  TileManifest m;
  m.cloud = "/data/site.ply";
  m.points = 12;
  m.box = {Eigen::Vector3f(0.1f, -2.3f, 0), Eigen::Vector3f(1.0f / 3.0f, 5, 7)};
  m.overlap = 0.45;
  m.largest_diameter = 0.3;
  m.tiles.push_back({"tile_000.ply", m.box, m.box, 12, 12});
  const std::string path = test::temp_path("TILES.json");
  write_tile_manifest(path, m);
  const TileManifest back = read_tile_manifest(path);
  EXPECT_EQ(back.cloud, m.cloud);
  EXPECT_EQ(back.box.max, m.box.max);  // exact: the cores must partition the same box after the round trip
  ASSERT_EQ(back.tiles.size(), 1u);
  EXPECT_EQ(back.tiles[0].core.min, m.box.min);
  EXPECT_EQ(back.tiles[0].core_points, 12u);
  try {
    parse_tile_manifest(R"({"format": "infermod tiles", "version": 1, "cloud": "", "points": 3, "box": {"min": [0,0,0], "max": [1,1]}})");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("box.max"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace infermod
