// libFuzzer target: the scene loader on arbitrary bytes. Every input must either load or
// be refused with an InputError (exit 2 in the app); anything else (a crash, a sanitizer
// report, another exception) is a bug. Run by tools/fuzz.
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json document = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) return 0;  // malformed JSON: JsonReader::parse_file refuses it
  try {
    tiltbox::read_scene(document, "fuzz/scene.json");
  } catch (const tiltbox::InputError&) {
  }
  return 0;
}
