#pragma once
// A scene with ground truth: template meshes by name and posed instances of them, the input of
// the synthetic scanner and the truth the benchmark harness evaluates against (docs/formats.md,
// SCENE.json).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "infermod/geometry/mesh.h"

namespace infermod {

/// A 4x4 similarity mapping template coordinates to scene coordinates, x_scene = s R x + t
/// (shared/DESIGN.md); the bottom row is (0, 0, 0, 1).
using Pose = Eigen::Matrix4d;

/// The parts of a similarity pose.
struct PoseParts {
  double scale = 1.0;                                  ///< s > 0
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< R, orthonormal, det +1
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< t
};

/// Splits pose into s, R, t. Throws Error naming what (e.g. "objects[3].pose") when pose is not a
/// similarity: a non-finite entry, a bottom row other than (0, 0, 0, 1), a reflection, a zero
/// scale, or columns that are not orthogonal with equal length (relative tolerance 1e-4).
PoseParts decompose_pose(const Pose& pose, const std::string& what = "pose");
/// The pose s R x + t.
Pose compose_pose(double scale, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);
/// Rows of points mapped by pose (computed in double, stored as float).
Points apply_pose(const Pose& pose, const Points& points);

struct SceneTemplate {
  std::string name;  ///< unique key objects refer to
  std::string path;  ///< mesh file (.obj or .ply); relative paths are relative to the scene file's folder
  /// A mesh that is not a template: its objects are scanned but are not in the truth, so a find
  /// on one counts as false (a bowl, a mug, a mesh left out of the template set).
  bool distractor = false;
};

struct SceneObject {
  std::string template_name;          ///< one of Scene::templates' names
  Pose pose = Pose::Identity();       ///< template -> scene
};

struct Scene {
  std::vector<SceneTemplate> templates;
  std::vector<SceneObject> objects;
  bool ground = true;      ///< a ground plane at z = ground_z supports the objects
  double ground_z = 0.0;

  /// Index of the template named name, or -1.
  int template_index(const std::string& name) const;
};

/// The truth of scene: scene without its distractor templates and their objects.
Scene truth_scene(const Scene& scene);

/// Throws Error when two templates share a name, a name or path is empty, an object names a
/// template that is not listed, or a pose is not a similarity (see decompose_pose).
void validate_scene(const Scene& scene);

/// The template meshes of scene, in the order of scene.templates, read with read_mesh; relative
/// paths are resolved against base_dir. Throws Error naming the template when a file is missing
/// or malformed.
std::vector<Mesh> load_scene_templates(const Scene& scene, const std::string& base_dir);

/// The mesh of object i of scene in scene coordinates (templates as returned by
/// load_scene_templates).
Mesh posed_object_mesh(const Scene& scene, const std::vector<Mesh>& templates, std::size_t object);

}  // namespace infermod
