#include <gtest/gtest.h>

#include <map>
#include <memory>

#include "infermod/base/error.h"
#include "infermod/eval/interpenetration_volume.h"
#include "infermod/sampling/area_weighted_sampling.h"
#include "infermod/scan/pile_scene.h"
#include "infermod/spatial/kd_tree.h"
#include "shapes.h"

namespace infermod {
namespace {

struct PileFixture {
  std::vector<std::string> names = {"box", "can"};
  std::vector<Mesh> templates = {test::box_mesh(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1.0f, 0.6f, 0.3f)),
                                 test::cylinder_mesh(0.25f, 0.8f, 24)};
  std::vector<Mesh> posed(const PileResult& r) const {
    std::vector<Mesh> out;
    for (std::size_t i = 0; i < r.objects.size(); ++i) {
      Mesh m = templates[r.template_of[i]];
      m.vertices = apply_pose(r.objects[i].pose, m.vertices);
      out.push_back(m);
    }
    return out;
  }
};

TEST(Pile, CountsFollowTheMixAndPosesAreSimilarities) {
  PileFixture f;
  PileOptions o;
  o.count = 8;
  o.mix = {3, 5};
  o.scale_min = 0.8, o.scale_max = 1.2;
  const PileResult r = pile_scene(f.names, f.templates, o);
  ASSERT_EQ(r.objects.size(), 8u);
  std::map<std::string, int> counts;
  for (const auto& obj : r.objects) {
    ++counts[obj.template_name];
    const PoseParts p = decompose_pose(obj.pose);
    EXPECT_GE(p.scale, 0.8 - 1e-9);
    EXPECT_LE(p.scale, 1.2 + 1e-9);
  }
  EXPECT_EQ(counts["box"], 3);
  EXPECT_EQ(counts["can"], 5);
}

TEST(Pile, NoInterpenetrationAndEveryObjectIsSupported) {
  PileFixture f;
  PileOptions o;
  o.count = 16;
  o.seed = 7;
  const PileResult r = pile_scene(f.names, f.templates, o);
  const std::vector<Mesh> posed = f.posed(r);

  // Independent overlap check (vertical ray parity, not the pile's height map).
  const InterpenetrationResult overlap = interpenetration_volume(posed, 0.01);
  const double box_volume = 1.0 * 0.6 * 0.3;
  EXPECT_LT(overlap.total, 1e-3 * box_volume) << overlap.pairs.size() << " overlapping pairs";

  // Every object rests on the ground or touches another object (within two height-map cells);
  // some rest on others (a heap, not a layer).
  // Gaps are measured between samples (spacing about 0.01), so the tolerance adds two spacings.
  std::vector<Points> samples;
  std::vector<std::unique_ptr<KdTree>> trees;
  for (const auto& m : posed) {
    const SurfaceMesh sm = build_surface_mesh(m.vertices, m.faces);
    samples.push_back(sample_area_weighted(sm, 4000, 3).positions.cast<float>());
    trees.push_back(std::make_unique<KdTree>(Points(sample_area_weighted(sm, 20000, 4).positions.cast<float>())));
  }
  int on_ground = 0, stacked = 0;
  const double tol = 2.0 * r.cell + 0.02;
  for (std::size_t i = 0; i < posed.size(); ++i) {
    const float zmin = posed[i].vertices.col(2).minCoeff();
    EXPECT_GE(zmin, -1e-5f) << "object " << i << " is below the ground";
    if (zmin < 1e-4f) {
      ++on_ground;
      continue;
    }
    double nearest = 1e30;
    for (std::size_t j = 0; j < posed.size(); ++j) {
      if (j == i) continue;
      const KdTree& tree = *trees[j];
      for (Eigen::Index k = 0; k < samples[i].rows(); ++k) {
        Indices idx;
        std::vector<float> sq;
        tree.knn(samples[i].row(k).transpose(), 1, idx, sq);
        nearest = std::min(nearest, std::sqrt(static_cast<double>(sq[0])));
      }
    }
    EXPECT_LT(nearest, tol) << "object " << i << " floats " << zmin << " above the ground, " << nearest << " from anything";
    ++stacked;
  }
  EXPECT_GT(on_ground, 0);
  EXPECT_GT(stacked, 0) << "no object rests on another: the pile is not a heap";
  EXPECT_GT(r.height, 0.3);
}

TEST(Pile, SeededAndDeterministic) {
  PileFixture f;
  PileOptions o;
  o.count = 6;
  const PileResult a = pile_scene(f.names, f.templates, o), b = pile_scene(f.names, f.templates, o);
  o.seed = 2;
  const PileResult c = pile_scene(f.names, f.templates, o);
  for (std::size_t i = 0; i < a.objects.size(); ++i) EXPECT_EQ(a.objects[i].pose, b.objects[i].pose);
  EXPECT_NE(a.objects[0].pose, c.objects[0].pose);
}

TEST(Pile, BadOptionsAreErrors) {
  PileFixture f;
  PileOptions o;
  o.count = 0;
  EXPECT_THROW(pile_scene(f.names, f.templates, o), Error);
  o.count = 3;
  o.mix = {1};
  EXPECT_THROW(pile_scene(f.names, f.templates, o), Error);
  o.mix = {};
  o.scale_min = 2, o.scale_max = 1;
  EXPECT_THROW(pile_scene(f.names, f.templates, o), Error);
}

}  // namespace
}  // namespace infermod
