#include <filesystem>
#include <fstream>

#include "infermod/base/error.h"
#include "infermod/priors/prior_library.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

TemplateAnalysisOptions tiny_options() {
  TemplateAnalysisOptions o;
  o.sample_count = 40;
  o.subsample_count = 20;
  o.occlusion_rays = 8;
  o.delta = 0.4;
  return o;
}

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

TEST(PriorLibrary, RoundTripKeepsEverything) {
  const auto cube = test::cube_mesh(2);
  const auto sphere = test::sphere_mesh(12, 24);
  PriorLibrary lib;
  bool reused = true;
  const TemplatePriors& c = lib.ensure("cube", cube.vertices, cube.faces, tiny_options(), no_progress(), &reused);
  EXPECT_FALSE(reused);
  lib.ensure("sphere", sphere.vertices, sphere.faces, tiny_options());
  const std::string path = test::temp_path("lib.priors");
  lib.save(path);
  const PriorLibrary back = PriorLibrary::load(path);
  EXPECT_EQ(back.names(), (std::vector<std::string>{"cube", "sphere"}));
  const TemplatePriors& d = back.get("cube");
  EXPECT_EQ(d.samples, c.samples);
  EXPECT_EQ(d.subsamples, c.subsamples);
  EXPECT_EQ(d.signatures, c.signatures);
  EXPECT_EQ(d.feature_weights, c.feature_weights);
  EXPECT_EQ(d.occlusion_weights, c.occlusion_weights);
  EXPECT_EQ(d.patch_faces, c.patch_faces);
  EXPECT_EQ(d.graph.edge_nodes, c.graph.edge_nodes);
  EXPECT_EQ(d.graph.ring_nodes, c.graph.ring_nodes);
  ASSERT_EQ(d.frames.size(), c.frames.size());
  EXPECT_EQ(d.frames[3].matrix(), c.frames[3].matrix());
  EXPECT_EQ(d.graph.relative.back(), c.graph.relative.back());
  EXPECT_EQ(d.options.delta, 0.4);
  // The symmetries travel with the priors (format version 3): the cube's 24 rotations, the ball.
  ASSERT_EQ(c.symmetries.discrete.size(), 24u);
  ASSERT_EQ(d.symmetries.discrete.size(), c.symmetries.discrete.size());
  EXPECT_EQ(d.symmetries.discrete[5], c.symmetries.discrete[5]);
  EXPECT_EQ(d.symmetries.center, c.symmetries.center);
  EXPECT_TRUE(back.get("sphere").symmetries.spherical);
  EXPECT_FALSE(d.symmetries.continuous);
  EXPECT_EQ(back.key("cube"), template_key(cube.vertices, cube.faces, tiny_options()));
  EXPECT_THROW(back.get("torus"), Error);
}

TEST(PriorLibrary, EnsureReusesOnlyAnUnchangedTemplate) {
  auto cube = test::cube_mesh(2);
  PriorLibrary lib;
  lib.ensure("cube", cube.vertices, cube.faces, tiny_options());
  bool reused = false;
  lib.ensure("cube", cube.vertices, cube.faces, tiny_options(), no_progress(), &reused);
  EXPECT_TRUE(reused);
  auto other = tiny_options();
  other.alpha_degrees = 80;  // a parameter changed: analyzed again
  lib.ensure("cube", cube.vertices, cube.faces, other, no_progress(), &reused);
  EXPECT_FALSE(reused);
  cube.vertices(0, 0) += 1e-3f;  // the mesh changed
  lib.ensure("cube", cube.vertices, cube.faces, other, no_progress(), &reused);
  EXPECT_FALSE(reused);
  EXPECT_EQ(lib.size(), 1u);
}

TEST(PriorLibrary, CorruptTruncatedAndStaleFilesAreRejected) {
  const auto cube = test::cube_mesh(1);
  PriorLibrary lib;
  lib.ensure("cube", cube.vertices, cube.faces, tiny_options());
  const std::string path = test::temp_path("lib.priors");
  lib.save(path);
  const std::string good = read_bytes(path);
  std::string problem;

  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;  // inside the payload
  write_bytes(path, flipped);
  EXPECT_THROW(PriorLibrary::load(path), Error);
  EXPECT_EQ(PriorLibrary::load_or_empty(path, &problem).size(), 0u);
  EXPECT_NE(problem.find("corrupt"), std::string::npos) << problem;

  write_bytes(path, good.substr(0, good.size() - 17));
  EXPECT_THROW(PriorLibrary::load(path), Error);
  EXPECT_EQ(PriorLibrary::load_or_empty(path, &problem).size(), 0u);
  EXPECT_NE(problem.find("truncated"), std::string::npos) << problem;

  std::string stale = good;
  stale[8] = static_cast<char>(PriorLibrary::kFormatVersion + 1);  // the version follows the 8-byte magic
  write_bytes(path, stale);
  EXPECT_EQ(PriorLibrary::load_or_empty(path, &problem).size(), 0u);
  EXPECT_NE(problem.find("stale"), std::string::npos) << problem;

  write_bytes(path, "not a library at all");
  EXPECT_THROW(PriorLibrary::load(path), Error);
  EXPECT_EQ(PriorLibrary::load_or_empty(test::temp_path("missing.priors"), &problem).size(), 0u);
  EXPECT_FALSE(problem.empty());

  // A rebuilt library overwrites the bad file and loads cleanly.
  PriorLibrary rebuilt = PriorLibrary::load_or_empty(path, &problem);
  rebuilt.ensure("cube", cube.vertices, cube.faces, tiny_options());
  rebuilt.save(path);
  EXPECT_EQ(PriorLibrary::load(path).get("cube").samples, lib.get("cube").samples);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}
