// libFuzzer target: the packing-file reader (x, y, r rows) on arbitrary bytes. Every input
// must either read or be refused with an InputError. Run by tools/fuzz.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/errors.h"
#include "core/packing.h"
#include "core/scene.h"

namespace {
const tiltbox::Scene& scene() {
  static const tiltbox::Scene s = [] {
    tiltbox::Scene sc;
    sc.box.length = 0.82;
    sc.box.height = 0.3;
    return sc;
  }();
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    tiltbox::read_packing_stream(in, "fuzz/packing.csv", scene());
  } catch (const tiltbox::InputError&) {
  }
  return 0;
}
