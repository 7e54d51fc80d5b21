#pragma once
// FindFeatureDensityProperty of Algorithm 1: the feature-density weight w_feat (Eq. 3.5).
#include <cstdint>
#include <vector>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// Indices into mesh.edges of the feature edges: manifold edges whose two face normals differ by
/// more than dihedral_degrees (45 in the dissertation; a flat fold is 0 degrees), and every
/// non-manifold edge (three or more faces meet there: sharp by construction). Boundary edges are
/// not features. Throws Error unless 0 <= dihedral_degrees <= 180.
std::vector<std::int32_t> feature_edges(const SurfaceMesh& mesh, double dihedral_degrees);

/// The summed length of the feature edges of the patch (edges of the patch faces that are in
/// is_feature), each clipped to the support sphere (center mu, radius delta), so that an edge
/// outside the sphere contributes nothing even when one of its faces reaches into it.
/// is_feature has one entry per mesh edge.
double patch_feature_length(const SurfaceMesh& mesh, const std::vector<char>& is_feature,
                            const std::vector<std::int32_t>& patch_faces, const Eigen::Vector3d& mu, double delta);

/// Eq. 3.5: w_feat(p) = (length(p) / max over patches of length)^2; every weight is 1.0 when no
/// patch has any feature length (a template without features, e.g. a sphere).
Eigen::VectorXd feature_density_weights(const Eigen::VectorXd& feature_lengths);

}  // namespace infermod
