#pragma once
#include "infermod/geometry/point_cloud.h"

namespace infermod {
class KdTree;
namespace detail {
/// sample_spacing over an existing tree of samples (no input checks).
float sample_spacing(const KdTree& tree, const Points& samples, int k = 8);
}  // namespace detail
}  // namespace infermod
