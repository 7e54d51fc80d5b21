// Scoring a result against ground truth (what `infermod eval` reports about recognition). The
// typed Python face, with the docstring, is addon/core/__init__.py (evaluate).
#include <pybind11/stl.h>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/eval/evaluate_result.h"
#include "infermod/scan/scene_json.h"

namespace infermod::python {

namespace {

py::dict truth_match_dict(const TruthMatch& m, const std::string& name) {
  py::dict d;
  d["template"] = name, d["outcome"] = to_string(m.outcome), d["found"] = m.found;
  d["add_s"] = m.add_s, d["add"] = m.add, d["mssd"] = m.mssd, d["mspd"] = m.mspd;
  d["rotation_error_deg"] = m.rotation_error_deg, d["translation_error"] = m.translation_error;
  d["diameter"] = m.diameter;
  return d;
}

}  // namespace

void bind_eval(py::module_& m) {
  m.def("evaluate", [](const std::string& truth_path, const std::string& result_path, const std::string& metric,
                       double threshold, const std::vector<double>& camera) {
    EvaluationOptions o;
    if (!camera.empty()) {
      INFERMOD_CHECK(camera.size() == 5 && camera[0] > 0 && camera[1] > 0 && camera[4] >= 1,
                     "evaluate: camera takes (fx, fy, cx, cy, width) in pixels, with fx, fy > 0 and width >= 1");
      o.match.camera = PinholeCamera{camera[0], camera[1], camera[2], camera[3], static_cast<int>(camera[4])};
    }
    o.match.metric = parse_pose_metric(metric);
    INFERMOD_CHECK(threshold > 0, "evaluate: threshold must be > 0, got " << threshold);
    o.match.threshold = threshold;
    o.self_intersections = false;  // recognition scores only; the CLI reports the meshes
    Scene truth;
    RecognitionResult result;
    EvaluationReport r;
    {
      py::gil_scoped_release nogil;
      truth = read_scene(truth_path);
      result = read_result(result_path);
      result.scene_mesh.clear();
      for (auto& f : result.objects) f.mesh.clear();
      r = evaluate_result(truth, scene_base_dir(truth_path), result, scene_base_dir(result_path), o);
    }
    const MatchResult& mr = r.match;
    py::dict d;
    d["metric"] = to_string(o.match.metric);
    d["threshold"] = threshold;
    d["correct"] = mr.correct, d["precision"] = mr.precision, d["recall"] = mr.recall, d["f1"] = mr.f1;
    d["wrong_template"] = mr.wrong_template, d["wrong_orientation"] = mr.wrong_orientation, d["missed"] = mr.missed;
    d["duplicates"] = mr.duplicates, d["spurious"] = mr.spurious;
    d["average_recall_mssd"] = mr.average_recall;
    d["recall_mssd"] = std::vector<double>(mr.recall_mssd.begin(), mr.recall_mssd.end());
    if (!mr.recall_mspd.empty()) d["average_recall_mspd"] = mr.average_recall_mspd, d["recall_mspd"] = mr.recall_mspd;
    py::list objs;
    for (std::size_t i = 0; i < mr.truth.size(); ++i) objs.append(truth_match_dict(mr.truth[i], truth.objects[i].template_name));
    d["truth_objects"] = objs;
    py::dict sym;
    for (const auto& [name, s] : mr.symmetries) sym[py::str(name)] = symmetries_to_dict(s);
    d["symmetries"] = sym;
    return d;
  }, py::arg("truth"), py::arg("result"), py::arg("metric") = "strict", py::arg("threshold") = MatchOptions{}.threshold,
     py::arg("camera") = std::vector<double>{});
}

}  // namespace infermod::python
