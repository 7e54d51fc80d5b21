// libFuzzer target: RESULT.json text through parse_result_json (what `infermod eval` reads from
// infermod and from peers). An accepted result must survive a round trip: what result_to_json
// writes parses back and writes the same text again.
#include "fuzz_support.h"
#include "infermod/eval/result_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  infermod::RecognitionResult result;
  try {
    result = infermod::parse_result_json(text);
  } catch (const infermod::Error& e) {
    fuzz::check_message(e);
    return 0;
  }
  const std::string once = infermod::result_to_json(result);
  const std::string twice = infermod::result_to_json(infermod::parse_result_json(once, "round trip"));
  if (once != twice) {
    std::fprintf(stderr, "fuzz: RESULT.json round trip changed:\n%s\n---\n%s\n", once.c_str(), twice.c_str());
    std::abort();
  }
  return 0;
}
