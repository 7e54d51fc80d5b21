#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "infermod/cloud/voxel_downsample.h"
#include "infermod/base/error.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

// An 8 x 8 x 8 lattice of spacing 0.25 from offset, shuffled: with voxel size 1 it fills
// 2 x 2 x 2 voxels of 64 points each. All values are exact in binary floating point.
PointCloud shuffled_lattice(const Eigen::Vector3f& offset) {
  std::vector<Eigen::Vector3i> cells;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) cells.emplace_back(i, j, k);
  std::shuffle(cells.begin(), cells.end(), std::mt19937(21));
  PointCloud c;
  const auto n = static_cast<Eigen::Index>(cells.size());
  c.positions.resize(n, 3);
  c.normals.resize(n, 3);
  c.colors.resize(n, 3);
  for (Eigen::Index r = 0; r < n; ++r) {
    const Eigen::Vector3i& cell = cells[static_cast<std::size_t>(r)];
    c.positions.row(r) = (offset + 0.25f * cell.cast<float>()).transpose();
    // Half of each voxel's points face +x, half +y.
    c.normals.row(r) = (cell.sum() % 2 ? Eigen::Vector3f(1, 0, 0) : Eigen::Vector3f(0, 1, 0)).transpose();
    c.colors.row(r) = (cell.cast<float>() / 8.0f).transpose();
  }
  return c;
}

}  // namespace

TEST(Voxel, KnownLatticeGivesExactCountsCentroidsAndOrder) {
  const Eigen::Vector3f offset(10.0f, -3.0f, 0.5f);
  const PointCloud c = shuffled_lattice(offset);
  const PointCloud d = voxel_downsample(c, 1.0f);
  ASSERT_EQ(d.size(), 8u);
  ASSERT_TRUE(d.has_normals());
  ASSERT_TRUE(d.has_colors());

  // Expected order: voxels as their first point appears in the input.
  std::vector<Eigen::Vector3i> order;
  for (Eigen::Index r = 0; r < c.positions.rows(); ++r) {
    const Eigen::Vector3i v = ((c.positions.row(r).transpose() - offset) / 1.0f).array().floor().cast<int>();
    if (std::find(order.begin(), order.end(), v) == order.end()) order.push_back(v);
  }
  ASSERT_EQ(order.size(), 8u);
  for (std::size_t o = 0; o < 8; ++o) {
    const auto r = static_cast<Eigen::Index>(o);
    const Eigen::Vector3f voxel_min = offset + order[o].cast<float>();
    EXPECT_TRUE(d.positions.row(r).isApprox((voxel_min + Eigen::Vector3f::Constant(0.375f)).transpose(), 1e-6f))
        << "voxel " << o << " centroid " << d.positions.row(r);
    EXPECT_TRUE(d.normals.row(r).isApprox(Eigen::RowVector3f(1, 1, 0).normalized(), 1e-6f)) << d.normals.row(r);
    const Eigen::Vector3f color = (order[o].cast<float>() * 4.0f + Eigen::Vector3f::Constant(1.5f)) / 8.0f;
    EXPECT_TRUE(d.colors.row(r).isApprox(color.transpose(), 1e-6f)) << d.colors.row(r);
  }
}

TEST(Voxel, EveryInputPointIsMappedToTheVoxelItFellIn) {
  const Eigen::Vector3f offset(10.0f, -3.0f, 0.5f);
  const PointCloud c = shuffled_lattice(offset);
  Indices voxel_of;
  const PointCloud d = voxel_downsample(c, 1.0f, &voxel_of);
  ASSERT_EQ(voxel_of.size(), c.size());
  std::vector<int> members(d.size(), 0);
  for (std::size_t i = 0; i < voxel_of.size(); ++i) {
    ASSERT_GE(voxel_of[i], 0);
    ASSERT_LT(static_cast<std::size_t>(voxel_of[i]), d.size());
    ++members[static_cast<std::size_t>(voxel_of[i])];
    // Same unit cube as its centroid.
    const Eigen::Vector3f cell = ((c.positions.row(static_cast<Eigen::Index>(i)).transpose() - offset)).array().floor();
    const Eigen::Vector3f centroid_cell = ((d.positions.row(voxel_of[i]).transpose() - offset)).array().floor();
    EXPECT_EQ(cell, centroid_cell) << "point " << i;
  }
  for (const int m : members) EXPECT_EQ(m, 64);
}

TEST(Voxel, SmallVoxelsKeepEveryPointAndLargeOnesMergeAll) {
  const PointCloud c = shuffled_lattice(Eigen::Vector3f::Zero());
  const PointCloud same = voxel_downsample(c, 0.2f);
  ASSERT_EQ(same.size(), c.size());
  EXPECT_TRUE(same.positions.isApprox(c.positions));  // one point per voxel: input order kept
  const PointCloud one = voxel_downsample(c, 100.0f);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_TRUE(one.positions.row(0).isApprox(Eigen::RowVector3f::Constant(0.875f)));
}

TEST(Voxel, CancellingNormalsFallBackToTheFirstNormal) {
  PointCloud c;
  c.positions.resize(2, 3);
  c.positions << 0, 0, 0, 0.1f, 0, 0;
  c.normals.resize(2, 3);
  c.normals << 0, 0, 1, 0, 0, -1;
  const PointCloud d = voxel_downsample(c, 1.0f);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.normals.row(0), Eigen::RowVector3f(0, 0, 1));
  EXPECT_FALSE(d.has_colors());
}

TEST(Voxel, EmptyInputGivesEmptyOutput) {
  PointCloud c;
  c.viewpoint = Eigen::Vector3f(1, 2, 3);
  const PointCloud d = voxel_downsample(c, 0.5f);
  EXPECT_TRUE(d.empty());
  EXPECT_EQ(d.viewpoint, c.viewpoint);
}

TEST(Voxel, BadSizesAndOverflowThrow) {
  const PointCloud c = shuffled_lattice(Eigen::Vector3f::Zero());
  for (const float bad : {0.0f, -1.0f, std::nanf(""), INFINITY}) EXPECT_THROW(voxel_downsample(c, bad), Error) << bad;
  try {
    voxel_downsample(c, 0.0f);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_size"), std::string::npos) << e.what();
  }
  PointCloud wide;
  wide.positions.resize(2, 3);
  wide.positions << 0, 0, 0, 1e6f, 1e6f, 1e6f;
  EXPECT_THROW(voxel_downsample(wide, 1e-3f), Error);
  EXPECT_EQ(voxel_downsample(wide, 1.0f).size(), 2u);  // 1e18 cells still fit
  PointCloud mismatched = c;
  mismatched.normals.conservativeResize(5, 3);
  EXPECT_THROW(voxel_downsample(mismatched, 1.0f), Error);
}
