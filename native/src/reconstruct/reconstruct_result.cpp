#include "infermod/reconstruct/reconstruct_result.h"

namespace infermod {
namespace {

ResultValue count(std::size_t n) { return static_cast<std::int64_t>(n); }

}  // namespace

ResultFields stat_fields(const ReconstructStats& s) {
  return {{"seeds", count(s.seeds)},
          {"hypotheses", count(s.hypotheses)},
          {"structure_failures", count(s.structure_failures)},
          {"verification_failures", count(s.verification_failures)},
          {"duplicates", count(s.duplicates)},
          {"repeats", count(s.repeats)},
          {"turns", count(s.turns)},
          {"rejected", count(s.rejected)},
          {"sweep_clusters", count(s.sweep_clusters)},
          {"sweep_objects", count(s.sweep_objects)},
          {"tolerance_steps", std::int64_t{s.tolerance_steps}},
          {"final_tolerance_factor", s.final_tolerance_factor},
          {"ground_points", count(s.ground_points)},
          {"recognition_points", count(s.recognition_points)},
          {"noise", s.noise},
          {"noise_allowed", s.noise_allowed},
          {"ground_spread", s.ground_spread},
          {"viewpoint", s.viewpoint},
          {"sparse_normals", s.sparse_normals},
          {"normals_estimated", s.normals_estimated},
          {"normal_orientation", s.normal_orientation},
          {"stop_reason", s.stop_reason}};
}

ResultFields timing_fields(const ReconstructTimings& t) {
  return {{"normals", t.normals},     {"analysis", t.analysis}, {"calibration", t.calibration}, {"prepare", t.prepare},
          {"ground", t.ground},       {"search", t.search},     {"structure", t.structure},     {"challenge", t.challenge},
          {"sweep", t.sweep},         {"solids", t.solids},     {"total", t.total},
          {"first_run", t.first_run}, {"warm_total", t.total - t.first_run}};
}

}  // namespace infermod
