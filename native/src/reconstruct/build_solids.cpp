#include "infermod/reconstruct/build_solids.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "infermod/base/error.h"

namespace infermod {

void build_solids(std::vector<ReconstructedObject>& objects, const std::vector<TemplateModel>& models,
                  const ObjectSolidOptions& options, Progress& progress) {
  // Objects in parallel (each solid's stages are only partly threaded), a few per thread at a
  // time: progress is reported, and a cancellation seen, between those chunks only, from this
  // thread (Progress is single-threaded).
  const std::size_t chunk = 4 * static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()));
  for (std::size_t begin = 0; begin < objects.size(); begin += chunk) {
    // The last step of a run: its fraction stays where the search left it.
    progress.step(0.99, "building solids: " + std::to_string(begin) + " of " + std::to_string(objects.size()) + " done");
    const std::size_t end = std::min(objects.size(), begin + chunk);
    tbb::parallel_for(begin, end, [&](std::size_t k) {
      ReconstructedObject& o = objects[k];
      try {
        o.solid = build_object_solid(models[static_cast<std::size_t>(o.model)], o.structure, o.pose, options);
        o.solid_error.clear();
      } catch (const Error& e) {
        o.solid.reset();
        o.solid_error = e.what();
      }
    });
  }
}

}  // namespace infermod
