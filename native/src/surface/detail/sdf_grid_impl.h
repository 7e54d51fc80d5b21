#pragma once
// The OpenVDB grid behind SignedDistanceGrid, visible only to the surface .cpp files that mesh it.
#include <openvdb/openvdb.h>

#include "infermod/surface/signed_distance_grid.h"

namespace infermod {

struct SignedDistanceGrid::Impl {
  openvdb::FloatGrid::Ptr grid;  ///< level set: negative inside, background = +band
  float band = 0.0f;             ///< clamp value, a length
};

}  // namespace infermod
