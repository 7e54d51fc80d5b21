// The PCL 1.13 peer of the real-scan suite: local-feature recognition the way PCL's
// correspondence-grouping tutorial sets it up (uniform-sampling keypoints, SHOT352 descriptors
// on NormalEstimationOMP normals, nearest-descriptor matching in a FLANN k-d tree, Hough voting
// with BOARD reference frames or geometric-consistency grouping), plus an ICP refinement of every
// instance. Written for this benchmark from PCL's documented API; it is a peer, not part of
// infermod.
//
//   pcl_peer --scene SCENE.{pcd,ply} --model NAME=MODEL.{pcd,ply} [--model ...] --out POSES.json
//            [--model-ss 0.01] [--scene-ss 0.03] [--rf-rad 0.015] [--descr-rad 0.02]
//            [--cg-size 0.01] [--cg-thresh 5] [--grouping hough|gc] [--match-sq 0.25]
//            [--normal-k 10] [--icp-iterations 10] [--icp-distance D] [--threads 2]
//
// POSES.json: {"instances": [{"template", "pose" (16 numbers, row-major, model -> scene),
// "correspondences", "icp_fitness", "icp_converged"}], "counts": {...}, "seconds": {...}}.
// Lengths are in the files' units (meters for every case of the suite).

#include <pcl/correspondence.h>
#include <pcl/features/board.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/shot_omp.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/common/transforms.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/recognition/cg/geometric_consistency.h>
#include <pcl/recognition/cg/hough_3d.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Point = pcl::PointXYZ;
using Cloud = pcl::PointCloud<Point>;
using Normals = pcl::PointCloud<pcl::Normal>;
using Descriptors = pcl::PointCloud<pcl::SHOT352>;
using Frames = pcl::PointCloud<pcl::ReferenceFrame>;
using Poses = std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>>;

struct Options {
  std::string scene, out;
  std::vector<std::pair<std::string, std::string>> models;  // name, file
  float model_ss = 0.01f;      // keypoint spacing on the model (m)
  float scene_ss = 0.03f;      // keypoint spacing on the scene (m)
  float rf_rad = 0.015f;       // BOARD reference-frame radius (m)
  float descr_rad = 0.02f;     // SHOT support radius (m)
  float cg_size = 0.01f;       // Hough bin size or consistency tolerance (m)
  float cg_thresh = 5.0f;      // minimum votes (correspondences) per instance
  float match_sq = 0.25f;      // squared SHOT distance below which a nearest descriptor matches
  int normal_k = 10;           // neighbors per normal
  int icp_iterations = 10;     // 0 skips ICP
  float icp_distance = -1;     // ICP correspondence distance (m); -1: 2 * model_ss
  std::string grouping = "hough";
  int threads = 2;
};

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

float number(const std::string& flag, const char* text) {
  char* end = nullptr;
  const float v = std::strtof(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) fail(flag + ": expected a number, got \"" + text + "\"");
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << "pcl_peer --scene FILE --model NAME=FILE [--model ...] --out POSES.json [options]\n"
                   "  --model-ss --scene-ss --rf-rad --descr-rad --cg-size --cg-thresh --match-sq\n"
                   "  --normal-k --icp-iterations --icp-distance --grouping hough|gc --threads\n";
      std::exit(0);
    }
    if (i + 1 >= argc) fail(a + ": missing value");
    const char* v = argv[++i];
    if (a == "--scene") o.scene = v;
    else if (a == "--out") o.out = v;
    else if (a == "--model") {
      const std::string s = v;
      const auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size()) fail("--model: expected NAME=FILE, got \"" + s + "\"");
      o.models.emplace_back(s.substr(0, eq), s.substr(eq + 1));
    } else if (a == "--model-ss") o.model_ss = number(a, v);
    else if (a == "--scene-ss") o.scene_ss = number(a, v);
    else if (a == "--rf-rad") o.rf_rad = number(a, v);
    else if (a == "--descr-rad") o.descr_rad = number(a, v);
    else if (a == "--cg-size") o.cg_size = number(a, v);
    else if (a == "--cg-thresh") o.cg_thresh = number(a, v);
    else if (a == "--match-sq") o.match_sq = number(a, v);
    else if (a == "--normal-k") o.normal_k = static_cast<int>(number(a, v));
    else if (a == "--icp-iterations") o.icp_iterations = static_cast<int>(number(a, v));
    else if (a == "--icp-distance") o.icp_distance = number(a, v);
    else if (a == "--threads") o.threads = static_cast<int>(number(a, v));
    else if (a == "--grouping") {
      o.grouping = v;
      if (o.grouping != "hough" && o.grouping != "gc") fail("--grouping: expected hough or gc, got \"" + o.grouping + "\"");
    } else fail("unknown option " + a);
  }
  if (o.scene.empty() || o.out.empty() || o.models.empty()) fail("--scene, --out and at least one --model are required");
  if (o.icp_distance < 0) o.icp_distance = 2 * o.model_ss;
  return o;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool has_field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return true;
  return false;
}

// Reads positions and, when the file has them, normals; drops points without a finite position
// (an organized Kinect frame stores missing pixels as NaN) so the k-d trees see only real ones.
void load(const std::string& path, Cloud& points, Normals& normals, bool& has_normals) {
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ends_with(path, ".pcd")) rc = pcl::io::loadPCDFile(path, blob);
  else if (ends_with(path, ".ply")) rc = pcl::io::loadPLYFile(path, blob);
  else fail(path + ": expected a .pcd or .ply file");
  if (rc < 0) fail(path + ": PCL could not read it");
  Cloud all;
  pcl::fromPCLPointCloud2(blob, all);
  has_normals = has_field(blob, "normal_x") && has_field(blob, "normal_y") && has_field(blob, "normal_z");
  Normals all_normals;
  if (has_normals) pcl::fromPCLPointCloud2(blob, all_normals);
  points.clear(), normals.clear();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Point& p = all[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    if (has_normals && !std::isfinite(all_normals[i].normal_x)) continue;
    points.push_back(p);
    if (has_normals) normals.push_back(all_normals[i]);
  }
  if (points.empty()) fail(path + ": no finite points");
}

struct Features {
  Cloud::Ptr points{new Cloud}, keypoints{new Cloud};
  Normals::Ptr normals{new Normals};
  Descriptors::Ptr descriptors{new Descriptors};
  Frames::Ptr frames{new Frames};
};

// Normals (unless the file gave them), keypoints, SHOT descriptors and BOARD frames of one cloud.
// Estimated normals face the sensor at the origin: right for the camera-frame scenes and the
// point models cut from them; models sampled from meshes bring their outward normals instead.
void describe(Features& f, bool has_normals, float spacing, const Options& o) {
  if (!has_normals) {
    pcl::NormalEstimationOMP<Point, pcl::Normal> ne(o.threads);
    ne.setKSearch(o.normal_k);
    ne.setInputCloud(f.points);
    ne.compute(*f.normals);
  }
  pcl::UniformSampling<Point> us;
  us.setInputCloud(f.points);
  us.setRadiusSearch(spacing);
  us.filter(*f.keypoints);

  pcl::SHOTEstimationOMP<Point, pcl::Normal, pcl::SHOT352> shot(o.threads);
  shot.setRadiusSearch(o.descr_rad);
  shot.setInputCloud(f.keypoints);
  shot.setInputNormals(f.normals);
  shot.setSearchSurface(f.points);
  shot.compute(*f.descriptors);

  if (o.grouping == "hough") {
    pcl::BOARDLocalReferenceFrameEstimation<Point, pcl::Normal, pcl::ReferenceFrame> board;
    board.setFindHoles(true);
    board.setRadiusSearch(o.rf_rad);
    board.setInputCloud(f.keypoints);
    board.setInputNormals(f.normals);
    board.setSearchSurface(f.points);
    board.compute(*f.frames);
  }
}

bool finite_descriptor(const pcl::SHOT352& d) { return std::isfinite(d.descriptor[0]); }

// For every scene keypoint, its nearest model descriptor, kept when close enough.
pcl::CorrespondencesPtr match(const Features& model, const Features& scene, float max_sq) {
  pcl::CorrespondencesPtr out(new pcl::Correspondences);
  pcl::KdTreeFLANN<pcl::SHOT352> tree;
  tree.setInputCloud(model.descriptors);
  std::vector<int> index(1);
  std::vector<float> sq(1);
  for (std::size_t i = 0; i < scene.descriptors->size(); ++i) {
    const pcl::SHOT352& d = (*scene.descriptors)[i];
    if (!finite_descriptor(d)) continue;  // a keypoint with too few neighbors has no descriptor
    if (tree.nearestKSearch(d, 1, index, sq) == 1 && sq[0] < max_sq)
      out->emplace_back(index[0], static_cast<int>(i), sq[0]);
  }
  return out;
}

// Model keypoints whose descriptor is not finite would poison FLANN's distances; keep only the
// finite ones, with their frames, in step.
void drop_invalid(Features& f) {
  Cloud::Ptr k(new Cloud);
  Descriptors::Ptr d(new Descriptors);
  Frames::Ptr r(new Frames);
  for (std::size_t i = 0; i < f.descriptors->size(); ++i) {
    if (!finite_descriptor((*f.descriptors)[i])) continue;
    k->push_back((*f.keypoints)[i]);
    d->push_back((*f.descriptors)[i]);
    if (!f.frames->empty()) r->push_back((*f.frames)[i]);
  }
  f.keypoints = k, f.descriptors = d, f.frames = r;
}

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string quoted(const std::string& s) {
  std::string r = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') r += '\\';
    r += c;
  }
  return r + "\"";
}

int run(const Options& o) {
  using clock = std::chrono::steady_clock;
  std::ostringstream inst, counts;
  inst << std::setprecision(9);
  const auto t0 = clock::now();

  Features scene;
  bool scene_normals = false;
  {
    Normals ignored;
    load(o.scene, *scene.points, ignored, scene_normals);
  }
  // The scene's normals are always estimated, as in the tutorial (a scan file rarely has any).
  describe(scene, false, o.scene_ss, o);
  const double t_scene = since(t0);
  counts << "\"scene_points\": " << scene.points->size() << ", \"scene_keypoints\": " << scene.keypoints->size();

  // One search tree of the scene for every instance's ICP, built once.
  pcl::search::KdTree<Point>::Ptr scene_tree(new pcl::search::KdTree<Point>);
  scene_tree->setInputCloud(scene.points);

  bool first = true;
  double t_models = 0, t_group = 0, t_icp = 0;
  for (const auto& [name, path] : o.models) {
    auto t = clock::now();
    Features model;
    bool has_normals = false;
    load(path, *model.points, *model.normals, has_normals);
    describe(model, has_normals, o.model_ss, o);
    drop_invalid(model);
    if (model.keypoints->empty()) fail(path + ": no model keypoint has a SHOT descriptor (too few points within descr-rad)");
    t_models += since(t);

    t = clock::now();
    const pcl::CorrespondencesPtr corr = match(model, scene, o.match_sq);
    Poses poses;
    std::vector<pcl::Correspondences> groups;
    if (o.grouping == "hough") {
      pcl::Hough3DGrouping<Point, Point, pcl::ReferenceFrame, pcl::ReferenceFrame> hough;
      hough.setHoughBinSize(o.cg_size);
      hough.setHoughThreshold(o.cg_thresh);
      hough.setUseInterpolation(true);
      hough.setUseDistanceWeight(false);
      hough.setInputCloud(model.keypoints);
      hough.setInputRf(model.frames);
      hough.setSceneCloud(scene.keypoints);
      hough.setSceneRf(scene.frames);
      hough.setModelSceneCorrespondences(corr);
      hough.recognize(poses, groups);
    } else {
      pcl::GeometricConsistencyGrouping<Point, Point> gc;
      gc.setGCSize(o.cg_size);
      gc.setGCThreshold(static_cast<int>(o.cg_thresh));
      gc.setInputCloud(model.keypoints);
      gc.setSceneCloud(scene.keypoints);
      gc.setModelSceneCorrespondences(corr);
      gc.recognize(poses, groups);
    }
    t_group += since(t);
    counts << ", " << quoted(name + "_model_keypoints") << ": " << model.keypoints->size() << ", "
           << quoted(name + "_correspondences") << ": " << corr->size() << ", " << quoted(name + "_instances") << ": "
           << poses.size();

    t = clock::now();
    for (std::size_t k = 0; k < poses.size(); ++k) {
      Eigen::Matrix4f pose = poses[k];
      double fitness = -1;
      bool converged = false;
      if (o.icp_iterations > 0) {
        Cloud::Ptr moved(new Cloud);
        pcl::transformPointCloud(*model.points, *moved, pose);
        pcl::IterativeClosestPoint<Point, Point> icp;
        icp.setMaximumIterations(o.icp_iterations);
        icp.setMaxCorrespondenceDistance(o.icp_distance);
        icp.setInputSource(moved);
        icp.setInputTarget(scene.points);
        icp.setSearchMethodTarget(scene_tree, true);
        Cloud aligned;
        icp.align(aligned);
        converged = icp.hasConverged();
        if (converged) {
          pose = icp.getFinalTransformation() * pose;
          fitness = icp.getFitnessScore(o.icp_distance);
        }
      }
      if (!first) inst << ",\n";
      first = false;
      inst << "  {\"template\": " << quoted(name) << ", \"pose\": [";
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) inst << (r || c ? ", " : "") << pose(r, c);
      inst << "], \"correspondences\": " << groups[k].size() << ", \"icp_fitness\": " << fitness
           << ", \"icp_converged\": " << (converged ? "true" : "false") << "}";
    }
    t_icp += since(t);
  }

  std::ofstream f(o.out);
  if (!f) fail(o.out + ": cannot write");
  f << std::setprecision(6) << "{\n \"method\": \"PCL 1.13 SHOT+" << (o.grouping == "hough" ? "Hough3D" : "GC")
    << "+ICP\",\n \"instances\": [\n" << inst.str() << "\n ],\n \"counts\": {" << counts.str() << "},\n"
    << " \"seconds\": {\"scene_features\": " << t_scene << ", \"model_features\": " << t_models
    << ", \"grouping\": " << t_group << ", \"icp\": " << t_icp << ", \"total\": " << since(t0) << "}\n}\n";
  if (!f) fail(o.out + ": write failed");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::cerr << "pcl_peer: " << e.what() << "\n";
    return 1;
  }
}
