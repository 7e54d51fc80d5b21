// libFuzzer target: Wavefront OBJ templates through read_mesh, as reconstruct and the CLI read
// them. Accepted or rejected with a message; a crash, sanitizer report or bad message is a finding.
#include "fuzz_support.h"
#include "infermod/io/read_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    infermod::read_mesh(fuzz::input_file(data, size, "obj"));
  } catch (const infermod::Error& e) {
    fuzz::check_message(e);
  }
  return 0;
}
