#pragma once
// Generate (Ch. IV, Algorithm 5): a new solid object from an annotated template along a curve.
#include <cstdint>
#include <string>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/generate/annotations.h"
#include "infermod/generate/interchange.h"
#include "infermod/generate/parameterization.h"
#include "infermod/geometry/mesh.h"
#include "infermod/surface/mesh_from_samples.h"

namespace infermod {

/// How generate_object builds its solid.
enum class GenerateSolid : std::uint8_t {
  Samples,  ///< the placed samples meshed with MLS + OpenVDB (Ch. IV B.5, the dissertation's)
  Faces,    ///< the template's own triangles carried along the curve (carry_faces.h)
};

/// Parameters of generate_object. Lengths of 0 take the default fraction of the template's
/// bounding-box diagonal.
struct GenerateOptions {
  double node_spacing = 0.0;       ///< spacing of the patch samples (graph nodes, length); 0 = diagonal / 10
  double sample_spacing = 0.0;     ///< spacing of the surface samples the patches carry (length); 0 = diagonal / 50
  int relax_iterations = 5;        ///< App. A relaxation passes for the surface samples (0 = random placement)
  int support_required = 2;        ///< fitted neighbors a node needs before its validation fires (capped by its degree); >= 1
  double strip_width = 0.0;        ///< articulation strip width on each side of a crease (length); 0 = 1.5 x sample spacing
  std::uint64_t seed = 1;          ///< sampling and interchange picks derive from this seed
  bool build_mesh = true;          ///< false: stop after the placed samples (no solid)
  GenerateSolid solid = GenerateSolid::Samples;  ///< samples (MLS + OpenVDB, rounded edges) or faces (the template's triangles, crisp)
  /// The solid stage (voxel 0 = 1.5 x sample spacing x stretch). The MLS projection stays on:
  /// the samples lie on the template surface, but without it the signed distance along sharp
  /// template edges and joint chamfers left stray bubbles and an occasional self-intersection
  /// in the tests (project = false halves the solid stage for users who accept that). The
  /// narrow band is 2 voxels (not 1) on each side: thin walls (a pipe, a pallet board) along
  /// bent curves otherwise leave band gaps that open the mesh.
  MeshFromSamplesOptions mesh = [] {
    MeshFromSamplesOptions m;
    m.grid.band_width = 2;
    return m;
  }();
};

/// Wall-clock seconds per stage.
struct GenerateTimings {
  double sampling = 0.0;      ///< template samples, patch samples, graph, annotation labels
  double fitting = 0.0;       ///< Petri net loop of Algorithm 5 including patch mapping (Algorithm 6)
  double articulation = 0.0;  ///< Algorithm 7
  double solid = 0.0;         ///< mesh_from_samples, or carry_faces for the faces solid
  double total = 0.0;
};

struct GenerateCounts {
  std::int32_t nodes = 0;             ///< patches (graph nodes)
  std::int32_t edges = 0;             ///< neighbor-graph edges
  std::int32_t boundary_edges = 0;    ///< edges crossing a region boundary
  std::int32_t anchor_nodes = 0;      ///< nodes on anchor samples
  std::int32_t annotated_nodes = 0;   ///< nodes on annotated samples
  std::int32_t template_samples = 0;  ///< surface samples on the template
  std::int32_t repetitions = 0;       ///< copies of the repeat region (0 without one)
  std::int32_t fitted_patches = 0;    ///< (node, iteration, region) fittings done
  std::int32_t petri_steps = 0;       ///< firings of the whole net
  std::int32_t trial_seeds = 0;       ///< times the loop was stuck and seeded trial tokens
  std::int32_t places = 0, transitions = 0;
  std::int64_t placed_samples = 0;    ///< samples placed by patch mapping
  std::int64_t removed_samples = 0;   ///< removed at joints (Algorithm 7)
  std::int64_t filler_samples = 0;    ///< added at joints (Algorithm 7)
  std::int32_t joints = 0;            ///< interior curve vertices
  std::int32_t cut_triangles = 0;     ///< faces solid: triangles split at region and joint planes
  std::int32_t split_edges = 0;       ///< faces solid: seam edges split at T-junctions
};

struct GenerateResult {
  Mesh mesh;                          ///< one closed mesh (empty when build_mesh is false)
  Points samples, normals;            ///< every placed sample after articulation (what the solid is built from)
  GenerateCounts counts;
  GenerateTimings timings;
  std::vector<InterchangePick> picks; ///< ordered by set, slot, repetition
  double stretch = 1.0;               ///< axial stretch of the layout (RepetitionPlan)
  double sample_spacing = 0.0, node_spacing = 0.0;  ///< the spacings used
  double cross_section_radius = 0.0;  ///< largest distance of a template sample from the axis line
  int axis = 0;                       ///< primary axis used
  MeshFromSamplesResult solid;        ///< stage details of the solid
};

/// Algorithm 5 wired as Fig. 40: the template (vertices #V by 3, faces #F by 3) is sampled into
/// patches (graph nodes, each owning the nearby surface samples of its own region); per node a
/// matching-status place, a fit-ready place, a validation and a fitting transition form a
/// colored Petri net; the loop fires it, cleans up tokens after each firing (repetition
/// redirection, Algorithm 8; interchange entries, Algorithm 9; spent tokens), and when nothing
/// fired seeds trial tokens at the validation transition with the most support, until every
/// node of every needed repetition and part is fitted. Each fitting maps the node's samples on
/// the curve (Algorithm 6); the joints are cleaned (Algorithm 7); the samples become one closed
/// mesh (mesh_from_samples), or, with solid = Faces, the template's own triangles are carried
/// along the curve instead (carry_faces). Deterministic for a given seed.
/// Throws Error for a bad template, annotations naming missing vertices, a template without
/// anchor samples, a curve shorter than the template, a curve bending tighter than the
/// template's cross-section or passing too close to itself, bad options, and for the faces
/// solid a template with interchange parts, a twisted curve or an open result; Cancelled via
/// progress.
GenerateResult generate_object(const Points& vertices, const Faces& faces, const Annotations& annotations,
                               const Parameterization& curve, const GenerateOptions& options = {},
                               Progress& progress = no_progress());

/// Validates options (Error naming the field).
void validate_generate_options(const GenerateOptions& options);

/// The grid step generate's curve makers use by default for a template: three times the
/// largest cross-section extent (so neighboring runs of a Hilbert or turtle curve keep the
/// copies apart and 90-degree joints have room).
double default_curve_step(const Points& vertices, const Annotations& annotations);

}  // namespace infermod
