// libFuzzer target: PLY (all three encodings) through read_point_cloud, as `infermod info` and the add-on
// read it. Accepted or rejected with a message; a crash, sanitizer report or bad message is a finding.
#include "fuzz_support.h"
#include "infermod/io/read_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    infermod::read_point_cloud(fuzz::input_file(data, size, "ply"));
  } catch (const infermod::Error& e) {
    fuzz::check_message(e);
  }
  return 0;
}
