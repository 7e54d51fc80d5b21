#include <Eigen/Geometry>
#include <chrono>
#include <random>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/moment_signature.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

TemplateAnalysisOptions small_options() {
  TemplateAnalysisOptions o;
  o.sample_count = 120;
  o.subsample_count = 40;
  o.occlusion_rays = 16;
  return o;
}

/// A lumpy, asymmetric closed surface: a UV sphere with its radius modulated.
test::TestMesh lumpy_mesh() {
  test::TestMesh m = test::sphere_mesh(32, 64);
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) {
    const Eigen::Vector3f d = m.vertices.row(i).transpose();
    const float r = 1.0f + 0.25f * std::sin(3 * d.x() + 1) * std::cos(2 * d.y()) + 0.15f * d.z() * d.z() * d.x();
    m.vertices.row(i) = (r * d).transpose();
  }
  return m;
}

/// Every patch's signature recomputed from its sub-samples after a random similarity must equal
/// the stored one (Eqs. 3.2-3.3 on normalized points are similarity-invariant).
void check_signature_invariance(const TemplatePriors& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.2, 5.0);
  const Eigen::Matrix3d r = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  const double s = u(rng);
  const Eigen::Vector3d t(10 * g(rng), 10 * g(rng), 10 * g(rng));
  double worst = 0;
  for (int i = 0; i < p.size(); ++i) {
    const auto b = p.subsample_offsets[static_cast<std::size_t>(i)], e = p.subsample_offsets[static_cast<std::size_t>(i) + 1];
    const PointsD sub = p.subsamples.middleRows(b, e - b);
    const PointsD moved = (s * sub * r.transpose()).rowwise() + t.transpose();
    const Eigen::VectorXd sig = moment_signature(apply_frame(canonical_frame(moved), moved), p.options.omega);
    const Eigen::VectorXd ref = p.signatures.row(i).transpose();
    worst = std::max(worst, (sig - ref).norm() / ref.norm());
  }
  EXPECT_LT(worst, 1e-5);
}

}  // namespace

TEST(PriorAnalysis, ShapesAreConsistent) {
  const auto m = lumpy_mesh();
  const TemplatePriors p = analyze_template(m.vertices, m.faces, small_options());
  const int n = p.size();
  ASSERT_EQ(n, 120);
  EXPECT_NEAR(p.delta, 0.05 * p.diagonal, 1e-12);
  EXPECT_EQ(p.sample_normals.rows(), n);
  EXPECT_EQ(p.signatures.rows(), n);
  EXPECT_EQ(p.signatures.cols(), 55);
  EXPECT_EQ(p.frames.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(p.subsamples.rows(), 40 * n);
  EXPECT_EQ(p.patch_offsets.back(), static_cast<std::int64_t>(p.patch_faces.size()));
  for (int i = 0; i < n; ++i) {
    // Each sample's own face is in its patch; the weights are in [0, 1].
    const auto b = p.patch_faces.begin() + p.patch_offsets[static_cast<std::size_t>(i)],
               e = p.patch_faces.begin() + p.patch_offsets[static_cast<std::size_t>(i) + 1];
    EXPECT_TRUE(std::binary_search(b, e, p.sample_faces[static_cast<std::size_t>(i)]));
    EXPECT_GE(p.feature_weights[i], 0.0);
    EXPECT_LE(p.feature_weights[i], 1.0);
    EXPECT_GT(p.occlusion_weights[i], 0.0);
    EXPECT_LE(p.occlusion_weights[i], 1.0);
    EXPECT_NEAR(p.sample_normals.row(i).norm(), 1.0, 1e-12);
  }
  EXPECT_GT(p.timings.total, 0.0);
}

TEST(MomentSignature, InvariantUnderRandomSimilarityOfLumpyTemplate) {
  const auto m = lumpy_mesh();
  TemplateAnalysisOptions o = small_options();
  o.delta_fraction = 0.12;
  const TemplatePriors p = analyze_template(m.vertices, m.faces, o);
  for (unsigned seed : {1u, 2u, 3u}) check_signature_invariance(p, seed);
}

TEST(MomentSignature, InvariantUnderRandomSimilarityOfBunny) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bunny_lowres.obj");
  const Mesh m = read_mesh(path);
  const TemplatePriors p = analyze_template(m.vertices, m.faces, small_options());
  for (unsigned seed : {4u, 5u}) check_signature_invariance(p, seed);
}

TEST(PriorAnalysis, SeededAndDeterministic) {
  const auto m = lumpy_mesh();
  TemplateAnalysisOptions o = small_options();
  const TemplatePriors a = analyze_template(m.vertices, m.faces, o), b = analyze_template(m.vertices, m.faces, o);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.subsamples, b.subsamples);
  EXPECT_EQ(a.signatures, b.signatures);
  EXPECT_EQ(a.occlusion_weights, b.occlusion_weights);
  EXPECT_EQ(a.graph.edge_nodes, b.graph.edge_nodes);
  o.seed = 2;
  EXPECT_NE(analyze_template(m.vertices, m.faces, o).samples, a.samples);
}

TEST(PriorAnalysis, DegenerateInputsGiveErrorsOrDocumentedFallbacks) {
  const TemplateAnalysisOptions o = small_options();
  EXPECT_THROW(analyze_template(Points(0, 3), Faces(0, 3), o), Error);  // empty
  Points line(3, 3);
  line << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  Faces one(1, 3);
  one << 0, 1, 2;
  EXPECT_THROW(analyze_template(line, one, o), Error);  // no area
  one << 0, 1, 7;
  EXPECT_THROW(analyze_template(line, one, o), Error);  // bad index
  {
    auto bad = o;
    bad.alpha_degrees = 0;
    const auto c = test::cube_mesh(1);
    EXPECT_THROW(analyze_template(c.vertices, c.faces, bad), Error);
    bad = o, bad.omega = 0;
    EXPECT_THROW(analyze_template(c.vertices, c.faces, bad), Error);
    bad = o, bad.delta = -1;
    EXPECT_THROW(analyze_template(c.vertices, c.faces, bad), Error);
  }
  // Zero-area faces and duplicated vertices (the cube helper duplicates edge vertices): ignored
  // and welded; no patch holds a degenerate face.
  auto cube = test::cube_mesh(2);
  const Eigen::Index nf = cube.faces.rows();
  cube.faces.conservativeResize(nf + 2, 3);
  cube.faces.row(nf) << 0, 0, 1;   // collapsed
  cube.faces.row(nf + 1) << 0, 1, 2;  // collinear (one row of a face's grid)
  const TemplatePriors p = analyze_template(cube.vertices, cube.faces, o);
  for (auto f : p.patch_faces) EXPECT_LT(f, nf);
  // Non-manifold: a fin glued onto a cube edge (three faces on one edge).
  auto fin = test::cube_mesh(1);
  const Eigen::Index nv = fin.vertices.rows();
  fin.vertices.conservativeResize(nv + 1, 3);
  fin.vertices.row(nv) << 2.0f, 2.0f, 0.5f;
  // The cube's edge from (1,1,0) to (1,1,1): vertices with x = 1, y = 1.
  int e0 = -1, e1 = -1;
  for (Eigen::Index i = 0; i < nv; ++i)
    if (fin.vertices(i, 0) == 1 && fin.vertices(i, 1) == 1) (fin.vertices(i, 2) == 0 ? e0 : e1) = static_cast<int>(i);
  fin.faces.conservativeResize(fin.faces.rows() + 1, 3);
  fin.faces.row(fin.faces.rows() - 1) << e0, e1, static_cast<int>(nv);
  EXPECT_NO_THROW(analyze_template(fin.vertices, fin.faces, o));
  // A template smaller than delta: delta is clamped to the diagonal and every patch holds every
  // face that passes the angle test.
  auto tiny = o;
  tiny.delta = 100.0;
  tiny.sample_count = 20;
  const auto c = test::cube_mesh(1);
  const TemplatePriors q = analyze_template(c.vertices, c.faces, tiny);
  EXPECT_TRUE(q.delta_clamped);
  EXPECT_NEAR(q.delta, std::sqrt(3.0), 1e-6);
  EXPECT_EQ(q.graph.edge_count(), 20 * 19 / 2);
  for (int i = 0; i < q.size(); ++i) EXPECT_EQ(q.patch_offsets[i + 1] - q.patch_offsets[i], 10);  // all but the opposite side
}

TEST(PriorAnalysis, CancelledByProgress) {
  struct CancelAt : Progress {
    int calls = 0;
    void report(double, const std::string&) override { ++calls; }
    bool cancelled() override { return calls > 3; }
  } progress;
  const auto m = test::sphere_mesh(12, 24);
  EXPECT_THROW(analyze_template(m.vertices, m.faces, small_options(), progress), Cancelled);
}

TEST(PriorAnalysis, StanfordBunnyFullResolution) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bun_zipper.ply");
  const Mesh m = read_mesh(path);
  TemplateAnalysisOptions o;
  o.sample_count = 500;
  o.delta_fraction = 0.05;
  const TemplatePriors p = analyze_template(m.vertices, m.faces, o);
  EXPECT_EQ(p.size(), 500);
  EXPECT_EQ(connected_components(p.graph), 1);
  EXPECT_GT(p.feature_weights.maxCoeff(), 0.99);
  std::printf("bunny (%ld faces): total %.3f s (sampling %.3f, patches %.3f, sub-sampling %.3f, signatures %.3f, features %.3f, occlusion %.3f, graph %.3f)\n",
              static_cast<long>(m.faces.rows()), p.timings.total, p.timings.sampling, p.timings.patches, p.timings.subsampling,
              p.timings.signatures, p.timings.features, p.timings.occlusion, p.timings.graph);
}
