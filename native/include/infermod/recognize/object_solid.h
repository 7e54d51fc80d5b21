#pragma once
// Algorithm 4, lines 1-3: the placed patches' sub-samples merged into one oriented point set and
// turned into a closed mesh by the surface module (MLS projection, App. B, then OpenVDB
// contouring in place of Marching Cubes).
#include "infermod/recognize/structure_recognition.h"
#include "infermod/surface/mesh_from_samples.h"

namespace infermod {

/// Which faces an object's solid is made of.
enum class SolidMesh {
  Samples,  ///< Algorithm 4: the placed patches' sub-samples contoured (edges rounded at the voxel size)
  Faces,    ///< the template's own faces (holes capped) at the object's pose: sharp edges and flat faces kept
};

struct ObjectSolidOptions {
  /// Beyond the dissertation: Faces skips Algorithm 4 and places the template's closed mesh,
  /// which is exact wherever the pose is, at the template's own face count (docs/reconstruct.md).
  /// A template whose capped faces do not close (faces_solid_problem) gets the Samples solid.
  SolidMesh mesh = SolidMesh::Faces;
  /// MLS and contouring; voxel size 0 = voxel_fraction x delta x scale. The MLS projection is
  /// off by default here (the dissertation's Algorithm 4 runs it): the merged sub-samples are
  /// points of the template's own surface already, so the projection costs time and changes
  /// next to nothing (docs/reconstruct.md).
  MeshFromSamplesOptions surface = [] {
    MeshFromSamplesOptions m;
    m.project = false;
    return m;
  }();
  double voxel_fraction = 0.2;      ///< voxel edge as a fraction of the object's support radius; > 0
  /// The merged sub-samples are thinned to one per cell of this size (fraction of the object's
  /// support radius) before MLS: overlapping patches hold each spot several times over and the
  /// MLS cost grows with the count. 0 keeps every sub-sample.
  double thin_fraction = 0.2;
  /// A fitted patch keeps its own ICP transform when its center lies within this fraction of
  /// the support radius of where the object's pose puts it; otherwise (a patch that slid) and
  /// for inferred patches, the object's pose places it. >= 0.
  double max_patch_offset_fraction = 0.25;
  /// Beyond the dissertation: when the patch-built surface comes out open (the YCB cans, whose
  /// thin rims the sub-samples resolve too coarsely for MLS), the template's own
  /// closed mesh (holes capped) at the object's pose is the solid instead, so every object
  /// gets a closed mesh. false = keep the patch-built surface as it is.
  bool template_fallback = true;
};

struct ObjectSolid {
  Mesh mesh;                    ///< closed, outward, in cloud coordinates
  std::size_t samples = 0;      ///< merged sub-samples after thinning
  MeshFromSamplesResult surface;
  bool from_template = false;   ///< mesh is the posed template: asked for (SolidMesh::Faces) or the patch-built surface was open (template_fallback)
};

/// Why the template's faces, holes capped, cannot be a closed solid; "" when they can.
std::string faces_solid_problem(const TemplateModel& model);

/// Builds the solid of a recognized object. delta is the template's support radius (template
/// units); pose is the object's template -> cloud similarity. Throws Error when the surface
/// module does (e.g. too few samples); Cancelled via progress.
ObjectSolid build_object_solid(const TemplateModel& model, const StructureResult& structure, const Similarity& pose,
                               const ObjectSolidOptions& options, Progress& progress = no_progress());

}  // namespace infermod
