#include "infermod/geometry/mesh.h"

#include "infermod/base/error.h"

namespace infermod {

void validate_mesh(const Mesh& mesh, const char* what) {
  const auto nv = mesh.vertices.rows();
  INFERMOD_CHECK(mesh.vertex_normals.rows() == 0 || mesh.vertex_normals.rows() == nv,
                 what << ": " << mesh.vertex_normals.rows() << " vertex normals for " << nv << " vertices");
  for (Eigen::Index i = 0; i < nv; ++i)
    INFERMOD_CHECK(mesh.vertices.row(i).allFinite(), what << ": vertex " << i << " has a NaN or infinite coordinate");
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const auto v = mesh.faces(f, c);
      INFERMOD_CHECK(v >= 0 && v < nv, what << ": face " << f << " names vertex " << v << " but there are " << nv << " vertices");
    }
  }
}

}  // namespace infermod
