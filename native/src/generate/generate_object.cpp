#include "infermod/generate/generate_object.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "infermod/base/error.h"
#include "infermod/generate/articulation.h"
#include "infermod/generate/carry_faces.h"
#include "infermod/generate/curve_room.h"
#include "infermod/generate/fitting_net.h"
#include "infermod/generate/fitting_process.h"
#include "infermod/generate/patch_graph.h"
#include "infermod/generate/patch_mapping.h"
#include "infermod/generate/repetition.h"

namespace infermod {

namespace {

/// Default spacings as divisions of the template's bounding-box diagonal (docs/generate.md):
/// ten patches across keep the net at about two hundred nodes for the example templates,
/// fifty samples across resolve a block's faces and edges (thin walls need a finer spacing,
/// docs/generate.md, Limits).
constexpr double kDiagonalPerNodeSpacing = 10.0;
constexpr double kDiagonalPerSampleSpacing = 50.0;
/// Default curve step in cross-section extents: neighboring runs of a Hilbert or turtle curve
/// keep the copies apart and 90-degree joints have room.
constexpr double kCurveStepPerCrossSection = 3.0;
/// A flat template (zero cross-section) still gets a positive step, this fraction of its size.
constexpr double kMinCrossSectionFraction = 1e-6;
/// Default voxel of the solid in sample spacings: a little over one spacing, so every voxel
/// along the surface has samples near it.
constexpr double kVoxelPerSampleSpacing = 1.5;
/// Share of the progress bar for the fitting loop (sampling before it, articulation and solid
/// after it).
constexpr double kProgressFittingBegin = 0.05, kProgressFittingEnd = 0.5;

/// Wall-clock seconds per stage.
class Laps {
 public:
  double next() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }
  double total() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - first_).count(); }

 private:
  std::chrono::steady_clock::time_point first_ = std::chrono::steady_clock::now(), last_ = first_;
};

AxisRegion region_at(const ResolvedAnnotations& ra, double t) {
  if (!ra.has_repeat) return AxisRegion::Head;
  return t < ra.repeat_min ? AxisRegion::Head : (t < ra.repeat_max ? AxisRegion::Repeat : AxisRegion::Tail);
}

/// Translation of a part's samples when placed in region `slot` of its set (Algorithm 9,
/// GetTransformParams: the offset between the two parts' rim centers).
Eigen::Vector3d slot_translation(const ResolvedAnnotations& ra, const SampleLabels& nl, std::int32_t node,
                                 std::int32_t slot) {
  if (slot < 0 || nl.set[node] < 0) return Eigen::Vector3d::Zero();
  const auto& c = ra.part_centers[nl.set[node]];
  return c[slot] - c[nl.part[node]];
}

/// FindClosestNodeInRegion: the node of part c nearest to node i's place in its own part
/// carried into part c (-1 when part c has no node).
std::int32_t counterpart_in(const PatchGraph& g, const ResolvedAnnotations& ra, std::int32_t i, std::int32_t c) {
  const SampleLabels& nl = g.node_labels;
  const std::int32_t s = nl.set[i];
  const Eigen::Vector3d want =
      g.nodes.positions.row(i).transpose() - ra.part_centers[s][nl.part[i]] + ra.part_centers[s][c];
  std::int32_t best = -1;
  double bd = std::numeric_limits<double>::infinity();
  for (std::int32_t x = 0; x < static_cast<std::int32_t>(nl.set.size()); ++x)
    if (nl.set[x] == s && nl.part[x] == c) {
      const double d = (g.nodes.positions.row(x).transpose() - want).squaredNorm();
      if (d < bd) bd = d, best = x;
    }
  return best;
}

/// The patch graph as the fitting net sees it: labels, axial positions, and where the nodes of
/// a part land in every region of their set.
FittingGraph fitting_graph(const PatchGraph& g, const ResolvedAnnotations& ra) {
  const SampleLabels& nl = g.node_labels;
  FittingGraph fg;
  fg.adjacency = g.adjacency;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(nl.set.size()); ++i) {
    FittingNode n;
    n.region = nl.region[i];
    n.set = nl.set[i];
    n.part = nl.part[i];
    n.anchor = !nl.annotated[i];
    n.axial = g.nodes.positions(i, ra.axis);
    for (std::int32_t k = 0; n.set >= 0 && k < ra.part_counts[n.set]; ++k) {
      const double axial = n.axial + slot_translation(ra, nl, i, k)[ra.axis];
      n.slots.push_back({axial, region_at(ra, axial)});
      n.counterparts.push_back(counterpart_in(g, ra, i, k));
    }
    fg.nodes.push_back(std::move(n));
  }
  for (std::size_t s = 0; s < ra.part_centers.size(); ++s) {
    fg.slot_regions.emplace_back();
    for (const auto& center : ra.part_centers[s]) fg.slot_regions.back().push_back(region_at(ra, center[ra.axis]));
  }
  return fg;
}

/// Algorithm 6 for one fitting: the node's samples carried along the curve, each with the
/// repetition offset of the axial region it lands in (a part placed in another region may
/// land across a slab boundary).
struct PatchPlacer {
  const PatchGraph& graph;
  const ResolvedAnnotations& ra;
  const Parameterization& curve;
  AxisLayout layout;
  const RepetitionPlan& plan;

  MappedPatch map(const Fitting& f) const {
    const Eigen::Vector3d tr = slot_translation(ra, graph.node_labels, f.node, f.slot);
    std::map<int, Indices> by_region;
    for (const auto d : graph.owned[f.node])
      by_region[static_cast<int>(region_at(ra, graph.samples.positions(d, ra.axis) + tr[ra.axis]))].push_back(d);
    MappedPatch all;
    for (const auto& [region, ids] : by_region) {
      PointsD p(static_cast<Eigen::Index>(ids.size()), 3), nrm(static_cast<Eigen::Index>(ids.size()), 3);
      for (std::size_t k = 0; k < ids.size(); ++k) {
        p.row(static_cast<Eigen::Index>(k)) = graph.samples.positions.row(ids[k]);
        nrm.row(static_cast<Eigen::Index>(k)) = graph.sample_normals.row(ids[k]);
      }
      const double offset = plan.offset(static_cast<AxisRegion>(region), f.repetition);
      append_patch(all, map_patch(curve, layout, p, nrm, tr, offset));
    }
    return all;
  }
};

MappedPatch join_patches(const std::map<Fitting, MappedPatch>& patches) {
  MappedPatch placed;
  for (const auto& [f, p] : patches) append_patch(placed, p);
  return placed;
}

RepetitionPlan plan_along(const Parameterization& curve, const ResolvedAnnotations& ra) {
  const double head = ra.has_repeat ? ra.repeat_min - ra.axis_min : ra.axis_max - ra.axis_min;
  const double repeat = ra.has_repeat ? ra.repeat_max - ra.repeat_min : 0.0;
  const double tail = ra.has_repeat ? ra.axis_max - ra.repeat_max : 0.0;
  return plan_repetition(curve.length(), head, repeat, tail);
}

AxisLayout axis_layout(const ResolvedAnnotations& ra, double stretch) {
  AxisLayout layout;
  layout.axis = ra.axis;
  layout.axis_b = ra.axis_b;
  layout.axis_c = ra.axis_c;
  layout.axis_min = ra.axis_min;
  layout.center = ra.center;
  layout.stretch = stretch;
  return layout;
}

PatchGraphOptions patch_graph_options(const GenerateOptions& o, double diagonal) {
  PatchGraphOptions go;
  go.sample_spacing = o.sample_spacing > 0 ? o.sample_spacing : diagonal / kDiagonalPerSampleSpacing;
  go.node_spacing = o.node_spacing > 0 ? o.node_spacing : diagonal / kDiagonalPerNodeSpacing;
  go.relax_iterations = o.relax_iterations;
  go.seed = o.seed;
  return go;
}

FittingNetOptions fitting_net_options(const GenerateOptions& o) {
  FittingNetOptions no;
  no.support_required = o.support_required;
  no.seed = o.seed;
  return no;
}

ArticulationOptions articulation_options(const GenerateOptions& o, double sample_spacing) {
  ArticulationOptions ao;
  ao.spacing = sample_spacing;
  ao.strip_width = o.strip_width;
  return ao;
}

/// The axial stretch spreads the samples along the curve: the default voxel follows the wider
/// spacing.
MeshFromSamplesOptions solid_options(const GenerateOptions& o, double sample_spacing, double stretch) {
  MeshFromSamplesOptions mo = o.mesh;
  if (mo.grid.voxel_size <= 0)
    mo.grid.voxel_size = static_cast<float>(kVoxelPerSampleSpacing * sample_spacing * std::max(1.0, stretch));
  return mo;
}

void record_setup(const ResolvedAnnotations& ra, const PatchGraphOptions& go, const PatchGraph& g,
                  GenerateResult& res) {
  res.sample_spacing = go.sample_spacing;
  res.node_spacing = go.node_spacing;
  res.axis = ra.axis;
  GenerateCounts& c = res.counts;
  const auto boundary = mark_boundary_edges(g.node_labels, g.edges);
  c.nodes = static_cast<std::int32_t>(g.nodes.positions.rows());
  c.edges = static_cast<std::int32_t>(g.edges.size());
  c.boundary_edges = static_cast<std::int32_t>(std::count(boundary.begin(), boundary.end(), 1));
  c.anchor_nodes = g.node_labels.anchor_count;
  c.annotated_nodes = c.nodes - g.node_labels.anchor_count;
  c.template_samples = g.samples.size();
}

void record_plan(const RepetitionPlan& plan, const Parameterization& curve, GenerateResult& res) {
  res.counts.repetitions = plan.count;
  res.stretch = plan.stretch;
  res.counts.joints = std::max(0, curve.segment_count() - 1);
}

void record_fitting(const FittingNet& net, const FittingProcessResult& run, const MappedPatch& placed,
                    GenerateResult& res) {
  res.picks = net.picks;
  res.counts.places = net.net.place_count();
  res.counts.transitions = net.net.transition_count();
  res.counts.petri_steps = run.steps;
  res.counts.trial_seeds = run.trial_seeds;
  res.counts.fitted_patches = static_cast<std::int32_t>(net.fitted_count());
  res.counts.placed_samples = placed.positions.rows();
}

void record_articulation(const ArticulationResult& art, GenerateResult& res) {
  res.counts.removed_samples = static_cast<std::int64_t>(art.removed);
  res.counts.filler_samples = static_cast<std::int64_t>(art.filled);
  res.samples = art.positions.cast<float>();
  res.normals = art.normals.cast<float>();
}

}  // namespace

void validate_generate_options(const GenerateOptions& o) {
  INFERMOD_CHECK(std::isfinite(o.node_spacing) && o.node_spacing >= 0, "generate: node_spacing must be >= 0");
  INFERMOD_CHECK(std::isfinite(o.sample_spacing) && o.sample_spacing >= 0, "generate: sample_spacing must be >= 0");
  INFERMOD_CHECK(o.relax_iterations >= 0 && o.relax_iterations <= 200, "generate: relax_iterations must be in 0..200");
  INFERMOD_CHECK(o.support_required >= 1, "generate: support_required must be >= 1");
  INFERMOD_CHECK(std::isfinite(o.strip_width) && o.strip_width >= 0, "generate: strip_width must be >= 0");
  INFERMOD_CHECK(o.solid == GenerateSolid::Samples || o.solid == GenerateSolid::Faces, "generate: unknown solid mode");
}

double default_curve_step(const Points& vertices, const Annotations& annotations) {
  INFERMOD_CHECK(vertices.rows() > 0, "template: the mesh is empty");
  const Eigen::Vector3f ext = vertices.colwise().maxCoeff() - vertices.colwise().minCoeff();
  int axis = annotations.axis;
  if (axis < 0) {
    axis = 0;
    for (int k = 1; k < 3; ++k)
      if (ext[k] > ext[axis]) axis = k;
  }
  const double cross = std::max(ext[(axis + 1) % 3], ext[(axis + 2) % 3]);
  return kCurveStepPerCrossSection * std::max(cross, kMinCrossSectionFraction * static_cast<double>(ext.maxCoeff()));
}

GenerateResult generate_object(const Points& vertices, const Faces& faces, const Annotations& annotations,
                               const Parameterization& curve, const GenerateOptions& o, Progress& progress) {
  validate_generate_options(o);
  Laps laps;
  GenerateResult res;
  progress.step(0.0, "generate: sampling the template");

  // Setup (Ch. IV B.1): annotations, surface samples, patches, neighbor graph.
  const ResolvedAnnotations ra = resolve_annotations(vertices, faces, annotations);
  // Refused before any work, with no silent fallback to the samples solid.
  if (o.build_mesh && o.solid == GenerateSolid::Faces) check_carry_faces(ra, curve);
  const SurfaceMesh sm = build_surface_mesh(vertices, faces);
  const PatchGraphOptions go = patch_graph_options(o, sm.diagonal);
  const PatchGraph graph = build_patch_graph(sm, ra, go);
  record_setup(ra, go, graph, res);

  // Plan (Algorithm 8): repetitions and stretch; the curve must leave room for the copies.
  const RepetitionPlan plan = plan_along(curve, ra);
  res.cross_section_radius = cross_section_radius(graph.samples.positions, ra);
  check_curve_room(curve, res.cross_section_radius);
  record_plan(plan, curve, res);
  res.timings.sampling = laps.next();

  // Fitting: Algorithm 5 on the net of Fig. 40, each fitting mapped on the curve (Algorithm 6).
  FittingNet net = build_fitting_net(fitting_graph(graph, ra), plan, fitting_net_options(o));
  const PatchPlacer placer{graph, ra, curve, axis_layout(ra, plan.stretch), plan};
  std::map<Fitting, MappedPatch> patches;  // by fitting, whatever the firing order: the order of the samples
  const FittingProcessResult run = run_fitting_process(
      net, [&](const Fitting& f) { patches[f] = placer.map(f); }, {kProgressFittingBegin, kProgressFittingEnd},
      progress);
  const MappedPatch placed = join_patches(patches);
  record_fitting(net, run, placed, res);
  res.timings.fitting = laps.next();
  progress.step(0.5, "generate: articulation");

  // Articulation (Algorithm 7).
  const ArticulationResult art = articulate(curve, placed, articulation_options(o, go.sample_spacing));
  record_articulation(art, res);
  res.timings.articulation = laps.next();

  // Solid (Ch. IV B.5).
  if (o.build_mesh && o.solid == GenerateSolid::Faces) {
    progress.step(0.6, "generate: carrying the template's faces");
    const CarriedFaces cf = carry_faces(vertices, faces, ra, plan, axis_layout(ra, plan.stretch), curve);
    res.mesh = cf.mesh;
    res.counts.cut_triangles = cf.cut_triangles;
    res.counts.split_edges = cf.split_edges;
  } else if (o.build_mesh) {
    progress.step(0.6, "generate: solid");
    res.solid =
        mesh_from_samples(res.samples, res.normals, solid_options(o, go.sample_spacing, plan.stretch), progress);
    res.mesh = res.solid.mesh;
  }
  res.timings.solid = laps.next();
  res.timings.total = laps.total();
  progress.step(1.0, "generate: done");
  return res;
}

}  // namespace infermod
