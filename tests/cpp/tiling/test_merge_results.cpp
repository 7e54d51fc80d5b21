#include "infermod/tiling/merge_results.h"

#include <gtest/gtest.h>

#include "infermod/base/error.h"

namespace infermod {
namespace {

FoundObject find_at(double x, double score, double scale = 1.0) {
  FoundObject f;
  f.template_name = "crate";
  f.pose = Pose::Identity();
  f.pose.block<3, 3>(0, 0) *= scale;
  f.pose(0, 3) = x;
  f.score = score;
  return f;
}

// Two tiles split at x = 0 of the box -4..4; the template's box is centered on (0.5, 0, 0) of
// its own frame, one unit across.
struct TwoTiles : ::testing::Test {
  AxisAlignedBox box{Eigen::Vector3f(-4, -1, -1), Eigen::Vector3f(4, 1, 1)};
  std::vector<AxisAlignedBox> cores = {{Eigen::Vector3f(-4, -1, -1), Eigen::Vector3f(0, 1, 1)},
                                       {Eigen::Vector3f(0, -1, -1), Eigen::Vector3f(4, 1, 1)}};
  std::map<std::string, TemplateExtent> extents = {{"crate", {Eigen::Vector3d(0.5, 0, 0), 1.0}}};
};

TEST_F(TwoTiles, KeepsEachFindFromTheTileOwningItsCenterAndOneOfATwiceFoundObject) {
  // Object A (center -2) seen whole by tile 0, cut off by tile 1, which put it at center -0.8:
  // that center lies in tile 0's core, so tile 1's find goes. Object B sits on the split: each
  // tile's pose puts its center a hair inside its own core; the higher score stays.
  const std::vector<std::vector<FoundObject>> finds = {{find_at(-2.5, 0.9), find_at(-0.50001, 0.7)},
                                                       {find_at(-1.3, 0.4), find_at(-0.49999, 0.8)}};
  const MergedResults m = merge_results(box, cores, finds, extents);
  ASSERT_EQ(m.kept.size(), 2u);
  EXPECT_EQ(m.kept[0].tile, 0);
  EXPECT_EQ(m.kept[0].object, 0);
  EXPECT_NEAR(m.kept[0].center.x(), -2.0, 1e-12);
  EXPECT_EQ(m.kept[1].tile, 1);
  EXPECT_EQ(m.kept[1].object, 1);
  EXPECT_EQ(m.outside_core, 1u);
  EXPECT_EQ(m.duplicates, 1u);
}

TEST_F(TwoTiles, TheDuplicateDistanceScalesWithThePose) {
  // Centers 0.4 apart: two objects at scale 1 (0.4 > 0.25 x 1), one object at scale 2 (< 0.25 x 2).
  const std::vector<std::vector<FoundObject>> at_one = {{find_at(-2.5, 0.9), find_at(-2.1, 0.8)}, {}};
  EXPECT_EQ(merge_results(box, cores, at_one, extents).kept.size(), 2u);
  const std::vector<std::vector<FoundObject>> at_two = {{find_at(-3.0, 0.9, 2.0), find_at(-2.6, 0.8, 2.0)}, {}};
  const MergedResults m = merge_results(box, cores, at_two, extents);
  EXPECT_EQ(m.kept.size(), 1u);
  EXPECT_EQ(m.duplicates, 1u);
}

TEST_F(TwoTiles, AFindOfATemplateWithoutAMeshIsAnError) {
  FoundObject f = find_at(-2.5, 0.9);
  f.template_name = "barrel";
  try {
    merge_results(box, cores, {{f}, {}}, extents);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("barrel"), std::string::npos) << e.what();
  }
  EXPECT_THROW(merge_results(box, cores, {{}}, extents), Error);
}

}  // namespace
}  // namespace infermod
