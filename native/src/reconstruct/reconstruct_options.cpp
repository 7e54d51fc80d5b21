#include "infermod/reconstruct/reconstruct_options.h"

#include "infermod/base/error.h"
#include "infermod/reconstruct/option_table.h"

namespace infermod {
namespace {

/// The dissertation's choices wherever it made one. Its tolerances were set by hand from
/// accepted scores; here they stay calibrated, the one departure kept (there is no hand to set
/// them).
ReconstructOptions dissertation_preset() {
  ReconstructOptions o;
  o.prepare.noise = 0.0;                  // the method takes the noise as known and small (Example 3)
  o.prepare.sparse_normal_points = 0.0;   // the given normals
  o.prepare.use_viewpoint = false;
  o.prepare.max_patch_points = 0.0;       // every point of the cloud
  o.prepare.ground = GroundRemoval::Off;
  o.search.normal_weight = 0.0;           // the moment signature of Eq. 3.3 alone
  o.search.sign_flips = false;
  o.search.search_alignments = false;     // Eq. 3.10's one alignment
  o.search.tolerance_floor = 0.5;
  o.search.idle_steps = 0;                // the tolerances keep falling while points are left
  o.search.repeat_distance_fraction = 0.0;  // every hypothesis is tried
  o.structure.coarse_icp_iterations = 0;  // the walk starts from the root's alignment
  o.structure.precheck_fraction = 0.0;
  o.verify.min_purity = 0.0;
  o.verify.polish_steps.clear();
  o.compete.seeds = 0;
  o.compete.point_pairs = 0;
  o.sweep.enabled = false;
  o.remove.mode = RemovalMode::BoundingBox;
  o.solid.object.mesh = SolidMesh::Samples;  // Algorithm 4's solid
  o.solid.object.surface.project = true;  // with its MLS projection
  o.solid.object.thin_fraction = 0.1;
  o.preset = "dissertation";
  return o;
}

}  // namespace

std::vector<std::string> preset_names() { return {"default", "dissertation"}; }

std::string preset_description(const std::string& name) {
  if (name == "default") return "infermod's choices, each measured against the dissertation's (docs/reconstruct.md)";
  if (name == "dissertation") return "the dissertation's choices wherever it made one (its tolerances stay calibrated)";
  reconstruct_preset(name);  // throws for an unknown name
  return "";
}

ReconstructOptions reconstruct_preset(const std::string& name) {
  if (name == "default") return {};
  if (name == "dissertation") return dissertation_preset();
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown preset '" + name + "' (known: " + known + ")");
}

void check_options(const ReconstructOptions& o) {
  check_option_ranges(o);
  INFERMOD_CHECK(o.search.ring <= o.templates.analysis.max_ring,
                 "option search.ring (" << o.search.ring << ") exceeds the rings the prior graph stores (templates.max_ring "
                                        << o.templates.analysis.max_ring << ")");
}

}  // namespace infermod
