// `infermod mesh SAMPLES --out MESH`: oriented samples of a whole object -> closed triangle mesh
// (MLS projection, narrow-band signed distance, volume-to-mesh), with per-stage timings.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string>

#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/base/error.h"
#include "infermod/io/obj.h"
#include "infermod/io/ply.h"
#include "infermod/io/read_file.h"
#include "infermod/surface/mesh_from_samples.h"
#include "terminal_progress.h"
#include "thread_option.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct MeshArgs {
  std::string in, out;
  MeshFromSamplesOptions options;
  bool estimate = false;
  int k = NormalEstimationOptions{}.k;
  bool ascii = false;
};

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

int run_mesh(const MeshArgs& a) {
  const std::string ext = lower_extension(a.out);
  INFERMOD_CHECK(ext == ".ply" || ext == ".obj", "--out " << a.out << ": the mesh is written as .ply or .obj");
  TerminalProgress progress;
  Stopwatch total;
  Stopwatch t;
  CloudFile file = read_point_cloud(a.in);
  PointCloud cloud = std::move(file.cloud);
  std::printf("read        %9zu points  %7.3f s  (%s)\n", cloud.size(), t.seconds(), file.info.format.c_str());
  if (a.estimate) {
    t = Stopwatch();
    const NormalOrientation how = estimate_oriented_normals(cloud, a.k, progress);
    std::printf("normals     %9zu points  %7.3f s  (k %d, oriented %s)\n", cloud.size(), t.seconds(), a.k, to_string(how));
  }
  INFERMOD_CHECK(cloud.has_normals(), a.in << " has no normals (nx, ny, nz); meshing needs oriented normals: add "
                                             "--estimate-normals to estimate and orient them");

  const MeshFromSamplesResult r = mesh_from_samples(cloud.positions, cloud.normals, a.options, progress);
  if (a.options.project)
    std::printf("projection  %9zu points  %7.3f s  (h %g)\n", cloud.size(), r.projection_seconds, r.h);
  std::printf("grid        %9zu voxels  %7.3f s  (voxel %g)\n", r.active_voxels, r.grid_seconds, r.voxel_size);
  std::printf("meshing     %9zu faces   %7.3f s  (adaptivity %g)\n", static_cast<std::size_t>(r.mesh.faces.rows()) ,
              r.meshing_seconds, a.options.adaptivity);
  std::printf("cleanup     %9zu removed %7.3f s  (of %zu components)\n", r.components_removed, r.cleanup_seconds, r.components);

  t = Stopwatch();
  if (ext == ".obj") {
    write_obj(a.out, r.mesh);
  } else {
    PointCloud vertices;
    vertices.positions = r.mesh.vertices;
    write_ply(a.out, vertices, r.mesh.faces, a.ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian);
  }
  std::printf("write       %9zu verts   %7.3f s  -> %s\n", static_cast<std::size_t>(r.mesh.vertices.rows()), t.seconds(), a.out.c_str());
  std::printf("total                         %7.3f s\n", total.seconds());
  return 0;
}

}  // namespace

Verb add_mesh_verb(CLI::App& app) {
  auto a = std::make_shared<MeshArgs>();
  auto* sub = app.add_subcommand("mesh", "Closed triangle mesh from oriented samples of a whole object (MLS + OpenVDB)");
  add_threads_option(sub);
  sub->add_option("samples", a->in, "Samples with normals (.ply .pcd .xyz ...)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "Output mesh (.ply or .obj)")->required();
  sub->add_option("--voxel", a->options.grid.voxel_size, "Voxel size (0 = 1.5 x sample spacing)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--h", a->options.mls.h, "MLS kernel width h, Eq. B.8 (0 = 2 x sample spacing)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--c", a->options.mls.c, "MLS tangential weight c, Eq. B.9")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--adaptivity", a->options.adaptivity, "Mesh adaptivity in [0, 1] (0 = uniform)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--band", a->options.grid.band_width, "Narrow-band voxels on each side of the samples")->capture_default_str()->check(CLI::Range(1, 16));
  sub->add_option("--min-component", a->options.min_component_volume_fraction,
                  "Drop components enclosing less than this fraction of the largest")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_flag("--no-projection", [a](std::int64_t) { a->options.project = false; }, "Samples already lie on the surface: skip the MLS projection");
  sub->add_flag("--estimate-normals", a->estimate, "Estimate and orient normals first (needed when the file has none)");
  sub->add_option("--k", a->k, "Neighbors for --estimate-normals")->capture_default_str()->check(CLI::Range(3, 1000));
  sub->add_flag("--ascii", a->ascii, "Write ASCII PLY");
  return {sub, [a]() { return run_mesh(*a); }};
}

}  // namespace infermod::cli
