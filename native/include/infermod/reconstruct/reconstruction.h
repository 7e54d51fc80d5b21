#pragma once
// Reconstruct, the whole job (dissertation Ch. III): from a scene cloud and template meshes to
// one posed, closed solid per object found. The one entry every front-end calls (the CLI, the
// Python binding, the Blender operator through it): normals for a cloud without them, the prior
// library (cached), the cloud's density and noise, the templates prepared and calibrated, the
// scene loop, the solids.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/geometry/mesh.h"
#include "infermod/geometry/point_cloud.h"
#include "infermod/reconstruct/reconstruct_options.h"
#include "infermod/reconstruct/reconstruct_result.h"

namespace infermod {

struct TemplateInput {
  std::string name;    ///< unique; names the objects found
  Mesh mesh;           ///< in its file's units (see units); no faces = a point-cloud template, meshed at setup
  Points normals;      ///< a point-cloud template's normals (#P by 3, pointing out), or none (estimated)
  std::optional<Eigen::Vector3f> viewpoint;  ///< where a point-cloud template was scanned from, if known
  std::string source;  ///< the file it was read from, for the report ("" = given as arrays)
  std::string units = "auto";  ///< the file's units: auto (read off its size against the cloud's), m, dm, cm, mm, in, ft, or a factor
};

struct ReconstructionInput {
  PointCloud cloud;              ///< normals pointing out of the objects, or none (estimated)
  std::string cloud_source;      ///< the file it was read from, for the report ("" = given as arrays)
  std::vector<TemplateInput> templates;
  std::string priors_cache;      ///< prior library file: templates analyzed before are not analyzed again ("" = none)
  /// Wall-clock seconds the setup and the search may take, counted from the Reconstruction's
  /// construction (0 = no limit). An input of the run rather than a stage option: it bounds
  /// the run on this machine and changes no result a run that ends in time gets.
  double time_limit = 0.0;
};

/// A template read from a mesh file, or from a point-cloud file (.pcd, .xyz, a PLY without
/// faces: meshed at setup, point_template.h), its absolute path recorded (io/read_file.h).
TemplateInput read_template(const std::string& name, const std::string& path, const std::string& units = "auto");

/// Reads the cloud and the templates (name, path) from files (io/read_file.h), recording their
/// absolute paths. Throws Error naming the file for a bad one, or a name given twice.
ReconstructionInput read_reconstruction_input(const std::string& cloud_path,
                                              const std::vector<std::pair<std::string, std::string>>& templates);

/// The reported poses map a template as given (in its file's units) into the cloud; inside,
/// the scene loop works on templates brought to the cloud's units. accept, reject and
/// build_solid take objects as next() gave them.

/// The job one object at a time: the constructor does the setup, next() proposes, the caller
/// accepts or rejects (the dissertation's semi-automatic mode); reconstruct() keeps them all.
class Reconstruction {
 public:
  /// Throws Error for an empty cloud, NaN values, no templates, a degenerate template, a
  /// point-cloud template too small to mesh, a template no common unit makes fit the cloud
  /// (checked before any analysis, template_units.h), or bad options; Cancelled via progress.
  /// Throws Error when input.time_limit runs out during the setup, before the search began.
  Reconstruction(ReconstructionInput input, const ReconstructOptions& options, Progress& progress = no_progress());
  ~Reconstruction();

  /// The next object, or none when the evidence has run out or input.time_limit has: the
  /// search then stops where it is, keeps what was accepted, and result() says so (notes,
  /// stats.stop_reason).
  std::optional<ReconstructedObject> next(Progress& progress = no_progress());
  void accept(ReconstructedObject object);
  void reject(const ReconstructedObject& object);
  /// Builds an object's closed mesh (Algorithm 4, lines 1-3). Throws Error when it cannot be built.
  ObjectSolid build_solid(const ReconstructedObject& object, Progress& progress = no_progress()) const;
  /// Builds the solids of objects, in parallel (build_solids.h).
  void build_solids(std::vector<ReconstructedObject>& objects, Progress& progress = no_progress()) const;
  std::vector<ReconstructedObject> kept() const;
  /// Everything so far: the kept objects (with the solids they carry), templates, stats, timings.
  ReconstructResult result() const;
  const ReconstructOptions& options() const;

 private:
  void setup(ReconstructionInput input, const ReconstructOptions& options, Progress& progress);
  struct State;
  std::unique_ptr<State> state_;
};

/// The whole job, keeping every object found; the solids are built when options.solid.build
/// (an object whose solid cannot be built says why in its solid_error), also for the objects
/// found before input.time_limit ran out.
ReconstructResult reconstruct(ReconstructionInput input, const ReconstructOptions& options, Progress& progress = no_progress());

}  // namespace infermod
