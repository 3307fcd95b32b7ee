// libFuzzer target: the checkpoint reader (tilt_checkpoint.h) on arbitrary bytes. Every
// input must either decode or be refused with an InputError. Run by tools/fuzz.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/errors.h"
#include "core/tilt_checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    tiltbox::decode_checkpoint(std::string(reinterpret_cast<const char*>(data), size), "fuzz/checkpoint.bin");
  } catch (const tiltbox::InputError&) {
  }
  return 0;
}
