// `infermod convert IN OUT`: change format, optionally down-sample, drop outliers and estimate
// normals on the way.
#include <cstdio>
#include <string>
#include <vector>

#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/cloud/remove_statistical_outliers.h"
#include "infermod/cloud/voxel_downsample.h"
#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "terminal_progress.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct ConvertArgs {
  std::string in, out;
  bool estimate = false;
  int k = NormalEstimationOptions{}.k;
  std::string orient = "auto";
  std::vector<float> viewpoint;
  float voxel = 0.0f;
  bool remove_outliers = false;
  int outlier_k = StatisticalOutlierOptions{}.k;
  double outlier_std = StatisticalOutlierOptions{}.std_ratio;
  bool ascii = false;
};

/// Orients cloud.normals as --orient asks; returns the mode used (auto resolved).
std::string orient(PointCloud& cloud, const ConvertArgs& a, Progress& progress) {
  std::optional<Eigen::Vector3f> vp = cloud.viewpoint;
  if (!a.viewpoint.empty()) vp = Eigen::Vector3f(a.viewpoint[0], a.viewpoint[1], a.viewpoint[2]);
  std::string mode = a.orient;
  if (mode == "auto") mode = vp ? "viewpoint" : "propagation";
  if (mode == "viewpoint") {
    INFERMOD_CHECK(vp, "--orient viewpoint needs --viewpoint X,Y,Z (the file records none)");
    cloud.normals = orient_normals_towards(cloud.positions, cloud.normals, *vp);
  } else if (mode == "propagation") {
    NormalPropagationOptions opt;
    opt.k = a.k;
    cloud.normals = orient_normals_by_propagation(cloud.positions, cloud.normals, opt, progress);
  }
  return mode;
}

int run_convert(const ConvertArgs& a) {
  TerminalProgress progress;
  Stopwatch total;
  Stopwatch t;
  CloudFile file = read_point_cloud(a.in);
  PointCloud cloud = std::move(file.cloud);
  std::printf("read      %9zu points  %7.3f s  (%s)\n", cloud.size(), t.seconds(), file.info.format.c_str());

  if (a.voxel > 0.0f) {
    t = Stopwatch();
    cloud = voxel_downsample(cloud, a.voxel);
    std::printf("voxel     %9zu points  %7.3f s  (voxel %g)\n", cloud.size(), t.seconds(), a.voxel);
  }
  if (a.remove_outliers) {
    t = Stopwatch();
    StatisticalOutlierOptions opt;
    opt.k = a.outlier_k;
    opt.std_ratio = a.outlier_std;
    cloud = select_points(cloud, statistical_inliers(cloud.positions, opt));
    std::printf("outliers  %9zu points  %7.3f s  (k %d, std ratio %g)\n", cloud.size(), t.seconds(), opt.k, opt.std_ratio);
  }
  if (a.estimate) {
    t = Stopwatch();
    NormalEstimationOptions opt;
    opt.k = a.k;
    cloud.normals = estimate_normals(cloud.positions, opt, progress);
    const std::string mode = orient(cloud, a, progress);
    std::printf("normals   %9zu points  %7.3f s  (k %d, orient %s)\n", cloud.size(), t.seconds(), a.k, mode.c_str());
  }
  t = Stopwatch();
  write_point_cloud(a.out, cloud, a.ascii);
  std::printf("write     %9zu points  %7.3f s  -> %s\n", cloud.size(), t.seconds(), a.out.c_str());
  std::printf("total                       %7.3f s\n", total.seconds());
  return 0;
}

}  // namespace

Verb add_convert_verb(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  auto* sub = app.add_subcommand("convert", "Convert a point cloud between PLY, PCD and XYZ, with optional clean-up and normals");
  sub->add_option("input", a->in, "Input cloud (.ply .pcd .xyz .pts .txt .csv .asc)")->required()->check(CLI::ExistingFile);
  sub->add_option("output", a->out, "Output cloud; format from the extension")->required();
  sub->add_flag("--estimate-normals", a->estimate, "Estimate normals by k-nearest-neighbor PCA (replaces any in the file)");
  sub->add_option("--k", a->k, "Neighbors for normal estimation and propagation")->capture_default_str()->check(CLI::Range(3, 1000));
  sub->add_option("--orient", a->orient, "Normal orientation: auto (viewpoint if known, else propagation), viewpoint, propagation, none")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "viewpoint", "propagation", "none"}));
  sub->add_option("--viewpoint", a->viewpoint, "Sensor position X,Y,Z to orient normals towards")->delimiter(',')->expected(3);
  sub->add_option("--voxel", a->voxel, "Voxel-grid down-sampling cell size (0 = off)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--remove-outliers", a->remove_outliers, "Drop statistical outliers");
  sub->add_option("--outlier-k", a->outlier_k, "Neighbors for the outlier test")->capture_default_str()->check(CLI::Range(1, 1000));
  sub->add_option("--outlier-std", a->outlier_std, "Outlier threshold in standard deviations")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--ascii", a->ascii, "Write ASCII instead of binary (PLY, PCD)");
  return {sub, [a]() { return run_convert(*a); }};
}

}  // namespace infermod::cli
