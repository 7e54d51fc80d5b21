#include "infermod/reconstruct/result_file.h"

#include <cstdio>
#include <filesystem>

#include "infermod/io/ply.h"

namespace infermod {
namespace {

ResultFields object_details(const ReconstructedObject& o) {
  const Verification& v = o.verification;
  ResultFields d = {{"found_by", o.found_by},
                    {"tolerance_factor", o.tolerance_factor},
                    {"turned", o.turned},
                    {"root_score", o.root_score},
                    {"ring_score", o.ring_score},
                    {"patches_fitted", std::int64_t{o.patches_fitted}},
                    {"patches_inferred", std::int64_t{o.patches_inferred}},
                    {"patches_contradicted", std::int64_t{o.patches_contradicted}},
                    {"points", static_cast<std::int64_t>(o.removed_points.size())},
                    {"fit_rms", o.fit_rms},
                    {"supported_share", v.supported_share()},
                    {"coverage", v.coverage},
                    {"purity", v.purity()},
                    {"explained", std::int64_t{v.explained}},
                    {"violations", std::int64_t{v.violations}}};
  if (o.solid) d.emplace_back("solid_source", std::string(o.solid->from_template ? "template" : "patches"));
  if (!o.solid_error.empty()) d.emplace_back("solid_error", o.solid_error);
  return d;
}

// "none", "4 rotations", "continuous" (about symmetry_axis, with "+ flip" when it has one) or
// "spherical": the symmetry set in words; the rotations themselves stay in the prior library.
std::string symmetry_summary(const Symmetries& s) {
  if (s.spherical) return "spherical";
  if (s.continuous) return s.discrete.size() > 1 ? "continuous + flip" : "continuous";
  if (s.discrete.size() <= 1) return "none";
  return std::to_string(s.discrete.size()) + " rotations";
}

ResultFields template_details(const TemplateSummary& t) {
  const Symmetries& s = t.symmetries;
  char axis[96];
  std::snprintf(axis, sizeof axis, "%.6g %.6g %.6g", s.axis.x(), s.axis.y(), s.axis.z());
  return {{"tol_root", t.start.root},
          {"tol_ring", t.start.ring},
          {"calibrated_tol_root", t.calibrated_tol_root},
          {"calibrated_tol_ring", t.calibrated_tol_ring},
          {"calibration_seeds", std::int64_t{t.calibration_seeds}},
          {"calibration_matches", std::int64_t{t.calibration_matches}},
          {"calibration_cached", t.calibration_cached},
          {"priors", std::int64_t{t.priors}},
          {"delta", t.delta},
          {"diameter", t.diameter},
          {"unit_scale", t.unit_scale},
          {"units", t.units},
          {"from_points", static_cast<std::int64_t>(t.from_points)},
          {"symmetry", symmetry_summary(s)},
          {"symmetry_rotations", static_cast<std::int64_t>(s.discrete.size())},
          {"symmetry_axis", std::string(axis)}};
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

ResultFields option_fields(const ReconstructResult& r) {
  ResultFields f = {{"preset", r.preset}};
  for (const auto& [key, value] : r.changed_options) f.emplace_back(key, value);
  return f;
}

}  // namespace

std::string solid_file_name(std::size_t i, const ReconstructedObject& object) {
  return std::to_string(i) + "_" + object.template_name + ".ply";
}

RecognitionResult result_file_contents(const ReconstructResult& r, const std::vector<std::string>& mesh_names) {
  RecognitionResult out;
  out.method = "infermod reconstruct";
  out.cloud = r.cloud_source;
  out.seconds = r.timings.total;
  for (const auto& t : r.templates) out.templates.push_back({t.name, t.source, template_details(t)});
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const ReconstructedObject& o = r.objects[i];
    FoundObject f;
    f.template_name = o.template_name;
    f.pose = o.pose.matrix();
    f.mesh = i < mesh_names.size() ? mesh_names[i] : "";
    f.score = o.score;
    f.details = object_details(o);
    out.objects.push_back(std::move(f));
  }
  out.summary = {{"leftover_points", static_cast<std::int64_t>(r.leftover.size())},
                 {"ground_points", static_cast<std::int64_t>(r.ground.size())},
                 {"cloud_density", r.cloud_density}};
  if (!r.notes.empty()) out.summary.emplace_back("notes", joined(r.notes));
  out.sections = {{"stats", stat_fields(r.stats)}, {"timings_s", timing_fields(r.timings)}, {"options", option_fields(r)}};
  return out;
}

std::string write_reconstruction(const ReconstructResult& r, const std::string& folder, const std::string& report) {
  namespace fs = std::filesystem;
  fs::create_directories(folder);
  const std::string path = report.empty() ? (fs::path(folder) / "RESULT.json").string() : report;
  const fs::path report_folder = fs::absolute(path).parent_path();
  fs::create_directories(report_folder);
  // Mesh paths in RESULT.json are relative to its own folder.
  std::vector<std::string> names(r.objects.size());
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const ReconstructedObject& o = r.objects[i];
    if (!o.solid) continue;
    const fs::path file = fs::path(folder) / solid_file_name(i, o);
    PointCloud v;
    v.positions = o.solid->mesh.vertices;
    write_ply(file.string(), v, o.solid->mesh.faces, PlyEncoding::BinaryLittleEndian);
    names[i] = fs::proximate(fs::absolute(file), report_folder).generic_string();
  }
  RecognitionResult contents = result_file_contents(r, names);
  // A point-cloud template is written as the mesh made of it, so that eval can score against it.
  for (std::size_t i = 0; i < r.templates.size(); ++i) {
    const TemplateSummary& t = r.templates[i];
    if (!t.point_mesh) continue;
    const fs::path file = fs::path(folder) / ("template_" + t.name + ".ply");
    PointCloud v;
    v.positions = t.point_mesh->vertices;
    write_ply(file.string(), v, t.point_mesh->faces, PlyEncoding::BinaryLittleEndian);
    contents.templates[i].path = fs::proximate(fs::absolute(file), report_folder).generic_string();
  }
  write_result(path, contents);
  return path;
}

}  // namespace infermod
