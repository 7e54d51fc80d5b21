#pragma once
// A cluttered heap of posed template instances on a ground plane, for benchmarks with ground
// truth (the dissertation's synthetic examples are piles, Ch. III C).
#include <cstdint>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/scan/scene.h"

namespace infermod {

struct PileOptions {
  int count = 20;                 ///< instances in total; >= 1
  /// Relative weight of each template (one per template, >= 0, not all 0); empty = equal weights.
  /// Counts are count * weight / sum rounded by largest remainder, so weights that sum to count
  /// are exact counts.
  std::vector<double> mix;
  double scale_min = 1.0;         ///< uniform scale drawn from [scale_min, scale_max]; > 0
  double scale_max = 1.0;
  std::uint64_t seed = 1;         ///< the same templates, options and seed give the same pile
  double ground_z = 0.0;          ///< height of the ground plane
  double cell_fraction = 0.02;    ///< height-map cell side, as a fraction of the mean object diameter; (0, 0.5]
  int candidates = 16;            ///< random drop positions tried per object (the lowest cost one wins); >= 1
  double spread = 0.55;           ///< radius of the disc of drop positions, times sqrt(sum of squared object radii); > 0
  double repose = 1.0;            ///< cost of a drop position: resting height + repose * distance from the heap axis; >= 0
};

struct PileResult {
  std::vector<SceneObject> objects;  ///< template_name set from names, pose template -> scene
  std::vector<int> template_of;      ///< index into the templates of each object
  double cell = 0.0;                 ///< height-map cell side used (a length)
  double height = 0.0;               ///< top of the heap above the ground
  double radius = 0.0;               ///< radius of the heap's footprint around the z axis
};

/// Drops count instances of the templates (random rotation uniform on SO(3), random scale, the
/// templates mixed in random order) one by one onto a heap around the z axis resting on the
/// ground plane z = ground_z. Each object is rasterized conservatively into a column grid (per
/// xy cell of side cell, the lowest and highest z of the object's surface over that cell, with
/// triangles subdivided to cell size), so an object lowered until one of its columns touches the
/// heap's top surface in the same column cannot overlap anything already placed (the voxel-column
/// overlap test). Of `candidates` random positions in a disc the one with the lowest resting
/// height + repose * distance from the axis is taken, and the object then slides towards the
/// axis while that does not lift it, so it ends touching its neighbors: a tight heap, objects
/// resting on the ground or on each other (not physically settled; bench/blender_pile_scene.py
/// settles piles with rigid bodies).
/// names[i] names templates[i] (the posed template meshes are in template coordinates).
/// Throws Error for empty or invalid templates, mismatched names, or options out of range;
/// Cancelled via progress.
PileResult pile_scene(const std::vector<std::string>& names, const std::vector<Mesh>& templates,
                      const PileOptions& options = {}, Progress& progress = no_progress());

}  // namespace infermod
