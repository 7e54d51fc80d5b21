#pragma once
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct AxisAlignedBox {
  Eigen::Vector3f min = Eigen::Vector3f::Zero();
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
  Eigen::Vector3f extent() const { return max - min; }
  float diagonal() const { return extent().norm(); }
};

/// Bounding box of positions; throws Error when positions is empty.
AxisAlignedBox bounding_box(const Points& positions);

}  // namespace infermod
