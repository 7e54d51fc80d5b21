#include "infermod/io/read_file.h"

#include "infermod/base/error.h"
#include "infermod/io/obj.h"
#include "infermod/io/pcd.h"
#include "infermod/io/ply.h"
#include "infermod/io/xyz.h"
#include "io/detail/file_bytes.h"

namespace infermod {
namespace {

bool is_text_list(const std::string& ext) {
  return ext == "xyz" || ext == "pts" || ext == "txt" || ext == "csv" || ext == "asc";
}

[[noreturn]] void unsupported(const std::string& path, const std::string& ext, const char* supported) {
  INFERMOD_CHECK(false, path << ": " << (ext.empty() ? std::string("no file extension") : "unsupported extension \"." + ext + "\"")
                             << "; supported: " << supported);
  throw Error(path);  // unreachable: the check above always throws
}

}  // namespace

CloudFile read_point_cloud(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  CloudFile file;
  if (ext == "ply") {
    file = read_ply(path);
  } else if (ext == "pcd") {
    file = read_pcd(path);
  } else if (is_text_list(ext)) {
    file = read_xyz(path);
  } else {
    unsupported(path, ext, ".ply, .pcd, .xyz, .pts, .txt, .csv, .asc");
  }
  INFERMOD_CHECK(!file.cloud.empty(), path << ": contains no points");
  return file;
}

Mesh read_mesh(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == "obj") return read_obj(path);
  if (ext != "ply") unsupported(path, ext, ".obj, .ply");
  CloudFile file = read_ply(path);
  INFERMOD_CHECK(file.faces.rows() > 0, path << ": has no faces; a mesh is needed");
  Mesh mesh;
  mesh.vertices = std::move(file.cloud.positions);
  mesh.faces = std::move(file.faces);
  mesh.vertex_normals = std::move(file.cloud.normals);
  return mesh;
}

void write_point_cloud(const std::string& path, const PointCloud& cloud, bool ascii) {
  const std::string ext = detail::lower_extension(path);
  if (ext == "ply") {
    write_ply(path, cloud, Faces(), ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian);
  } else if (ext == "pcd") {
    write_pcd(path, cloud, ascii ? PcdEncoding::Ascii : PcdEncoding::Binary);
  } else if (is_text_list(ext)) {
    write_xyz(path, cloud);  // always text
  } else {
    unsupported(path, ext, ".ply, .pcd, .xyz, .pts, .txt, .csv, .asc");
  }
}

}  // namespace infermod
