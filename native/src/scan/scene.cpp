#include "infermod/scan/scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <set>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"

namespace infermod {

PoseParts decompose_pose(const Pose& pose, const std::string& what) {
  INFERMOD_CHECK(pose.allFinite(), what << ": a pose entry is NaN or infinite");
  INFERMOD_CHECK(std::abs(pose(3, 0)) < 1e-9 && std::abs(pose(3, 1)) < 1e-9 && std::abs(pose(3, 2)) < 1e-9 &&
                     std::abs(pose(3, 3) - 1.0) < 1e-9,
                 what << ": the bottom row of a pose must be (0, 0, 0, 1), got (" << pose.row(3) << ")");
  const Eigen::Matrix3d m = pose.topLeftCorner<3, 3>();
  const double det = m.determinant();
  INFERMOD_CHECK(det > 0.0, what << ": the 3x3 part of the pose has determinant " << det
                                 << " (a reflection or a zero scale); a pose is s R x + t with s > 0");
  const double s = std::cbrt(det);
  const Eigen::Matrix3d r = m / s;
  const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  INFERMOD_CHECK(err < 1e-4, what << ": the 3x3 part of the pose is not a rotation times a uniform scale "
                                  << "(|R^T R - I| = " << err << "); shear and non-uniform scale are not allowed");
  PoseParts p;
  p.scale = s;
  // Re-orthonormalize so that downstream code sees an exact rotation.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  p.rotation = svd.matrixU() * svd.matrixV().transpose();
  p.translation = pose.topRightCorner<3, 1>();
  return p;
}

Pose compose_pose(double scale, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Pose p = Pose::Identity();
  p.topLeftCorner<3, 3>() = scale * rotation;
  p.topRightCorner<3, 1>() = translation;
  return p;
}

Points apply_pose(const Pose& pose, const Points& points) {
  Points out(points.rows(), 3);
  const Eigen::Matrix3d m = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = pose.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    out.row(i) = (m * points.row(i).transpose().cast<double>() + t).cast<float>().transpose();
  return out;
}

int Scene::template_index(const std::string& name) const {
  for (std::size_t i = 0; i < templates.size(); ++i)
    if (templates[i].name == name) return static_cast<int>(i);
  return -1;
}

void validate_scene(const Scene& scene) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < scene.templates.size(); ++i) {
    const auto& t = scene.templates[i];
    INFERMOD_CHECK(!t.name.empty(), "templates[" << i << "].name is empty");
    INFERMOD_CHECK(!t.path.empty(), "templates[" << i << "] (\"" << t.name << "\").path is empty");
    INFERMOD_CHECK(names.insert(t.name).second, "templates[" << i << "]: the name \"" << t.name << "\" is used twice");
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& o = scene.objects[i];
    INFERMOD_CHECK(scene.template_index(o.template_name) >= 0,
                   "objects[" << i << "].template: \"" << o.template_name << "\" is not one of the scene's templates");
    decompose_pose(o.pose, "objects[" + std::to_string(i) + "].pose");
  }
  INFERMOD_CHECK(std::isfinite(scene.ground_z), "ground.z is NaN or infinite");
}

std::vector<Mesh> load_scene_templates(const Scene& scene, const std::string& base_dir) {
  std::vector<Mesh> meshes;
  meshes.reserve(scene.templates.size());
  for (const auto& t : scene.templates) {
    std::filesystem::path p(t.path);
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    try {
      meshes.push_back(read_mesh(p.string()));
    } catch (const Error& e) {
      throw Error("template \"" + t.name + "\": " + e.what());
    }
  }
  return meshes;
}

Mesh posed_object_mesh(const Scene& scene, const std::vector<Mesh>& templates, std::size_t object) {
  INFERMOD_CHECK(object < scene.objects.size(), "object " << object << " is out of range (" << scene.objects.size() << " objects)");
  const auto& o = scene.objects[object];
  const int ti = scene.template_index(o.template_name);
  INFERMOD_CHECK(ti >= 0 && static_cast<std::size_t>(ti) < templates.size(),
                 "objects[" << object << "]: template \"" << o.template_name << "\" has no mesh");
  Mesh m;
  m.vertices = apply_pose(o.pose, templates[ti].vertices);
  m.faces = templates[ti].faces;
  return m;
}

Scene truth_scene(const Scene& scene) {
  Scene truth = scene;
  truth.templates.clear(), truth.objects.clear();
  for (const auto& t : scene.templates)
    if (!t.distractor) truth.templates.push_back(t);
  for (const auto& o : scene.objects)
    if (truth.template_index(o.template_name) >= 0) truth.objects.push_back(o);
  return truth;
}

}  // namespace infermod
