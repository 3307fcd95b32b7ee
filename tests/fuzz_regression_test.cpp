// Replays the inputs in tests/fuzz-regressions/ (hand-made hostile inputs, and any crash
// tools/fuzz ever found): each must load or be refused with an InputError, never crash.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/packing.h"
#include "core/scene.h"
#include "core/tilt_checkpoint.h"

namespace tiltbox {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::filesystem::path> inputs(const std::string& kind) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(TILTBOX_FUZZ_REGRESSIONS_DIR) + "/" + kind)) {
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzRegressions, SceneInputsLoadOrAreRefused) {
  const auto files = inputs("scene");
  ASSERT_GE(files.size(), 8u);
  for (const auto& f : files) {
    const nlohmann::json doc = nlohmann::json::parse(slurp(f), nullptr, false);
    if (doc.is_discarded()) continue;
    try {
      read_scene(doc, f.string());
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(f.string() + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(FuzzRegressions, PackingInputsReadOrAreRefused) {
  Scene scene;
  scene.box.length = 0.82;
  scene.box.height = 0.3;
  const auto files = inputs("packing");
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    std::istringstream in(slurp(f));
    try {
      const Packing p = read_packing_stream(in, f.string(), scene);
      for (std::size_t i = 0; i < p.size(); ++i) EXPECT_GT(p.radius[i], 0.0) << f;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(f.string() + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(FuzzRegressions, CheckpointInputsDecodeOrAreRefused) {
  const auto files = inputs("checkpoint");
  ASSERT_GE(files.size(), 5u);
  for (const auto& f : files) {
    try {
      decode_checkpoint(slurp(f), f.string());
      ADD_FAILURE() << f << " is not a whole checkpoint but decoded";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(f.string() + ": ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace tiltbox
