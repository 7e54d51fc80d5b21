#include "infermod/geometry/bounds.h"

#include "infermod/base/error.h"

namespace infermod {

AxisAlignedBox bounding_box(const Points& positions) {
  INFERMOD_CHECK(positions.rows() > 0, "bounding_box: no points");
  AxisAlignedBox box;
  box.min = positions.colwise().minCoeff().transpose();
  box.max = positions.colwise().maxCoeff().transpose();
  return box;
}

}  // namespace infermod
