#include "infermod/recognize/object_pose.h"

namespace infermod {

ObjectPose estimate_object_pose(const CloudView& cloud, const TemplateModel& model, const StructureResult& s,
                                double scale, const ObjectPoseOptions& o) {
  const TemplatePriors& p = model.priors;
  std::vector<std::int32_t> fitted;
  for (std::int32_t i = 0; i < p.size(); ++i)
    if (s.state[static_cast<std::size_t>(i)] == NodeState::Fitted) fitted.push_back(i);
  ObjectPose out;
  if (fitted.size() >= 3) {
    PointsD src(static_cast<Eigen::Index>(fitted.size()), 3), dst(static_cast<Eigen::Index>(fitted.size()), 3);
    for (std::size_t k = 0; k < fitted.size(); ++k) {
      const Eigen::Vector3d mu = p.samples.row(fitted[k]).transpose();
      src.row(static_cast<Eigen::Index>(k)) = mu.transpose();
      dst.row(static_cast<Eigen::Index>(k)) = s.transforms[static_cast<std::size_t>(fitted[k])].apply(mu).transpose();
    }
    out.pose = fit_similarity(src, dst, {}, o.estimate_scale, scale);
  } else {
    for (std::int32_t i = 0; i < p.size(); ++i)
      if (s.state[static_cast<std::size_t>(i)] == NodeState::Fitted) { out.pose = s.transforms[static_cast<std::size_t>(i)]; break; }
    out.pose.scale = scale;
  }
  if (o.icp.iterations > 0) {
    IcpOptions icp = o.icp;
    icp.estimate_scale = icp.estimate_scale || o.estimate_scale;
    const IcpResult r = icp_refine(cloud, model.dense, model.dense_normals, out.pose, icp);
    out.pose = r.transform;
    out.rms = r.rms;
    out.pairs = r.pairs;
  }
  return out;
}

}  // namespace infermod
