// libFuzzer target: the annotation sidecar through parse_annotations and then
// resolve_annotations on a fixed template (a unit cube, 8 vertices, 12 faces), so wrong ids,
// huge ids and bad groups reach the checks a user's sidecar reaches.
#include "fuzz_support.h"
#include "infermod/generate/annotations.h"

namespace {

struct Cube {
  infermod::Points vertices{8, 3};
  infermod::Faces faces{12, 3};
  Cube() {
    for (int i = 0; i < 8; ++i) vertices.row(i) << float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1);
    faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
             2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Cube cube;
  const std::string text(reinterpret_cast<const char*>(data), size);
  infermod::Annotations a;
  try {
    a = infermod::parse_annotations(text);
  } catch (const infermod::Error& e) {
    fuzz::check_message(e);
    return 0;
  }
  // What annotations_to_json writes must parse back (an Error here escapes: a finding).
  infermod::parse_annotations(infermod::annotations_to_json(a), "round trip");
  try {
    infermod::resolve_annotations(cube.vertices, cube.faces, a);
  } catch (const infermod::Error& e) {
    fuzz::check_message(e);
  }
  return 0;
}
