// libFuzzer target: SCENE.json text through parse_scene_json. An accepted scene must survive a
// round trip: what scene_to_json writes parses back and writes the same text again.
#include "fuzz_support.h"
#include "infermod/scan/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  infermod::Scene scene;
  try {
    scene = infermod::parse_scene_json(text);
  } catch (const infermod::Error& e) {
    fuzz::check_message(e);
    return 0;
  }
  const std::string once = infermod::scene_to_json(scene);
  const std::string twice = infermod::scene_to_json(infermod::parse_scene_json(once, "round trip"));
  if (once != twice) {
    std::fprintf(stderr, "fuzz: SCENE.json round trip changed:\n%s\n---\n%s\n", once.c_str(), twice.c_str());
    std::abort();
  }
  return 0;
}
