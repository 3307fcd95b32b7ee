// Packing generation: counts and void ratio of the wedge, determinism, the on-disk cache
// and its invalidation, the x,y,r file reader.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/errors.h"
#include "core/packing_cache.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

Scene small() {
  static test::TempDir dir("packing-scene");
  return load_scene(test::write_scene(dir, test::small_scene()));
}

EngineMaker box2d_for(const Scene& s) {
  return [&s] { return make_deposition_engine(s); };
}

// The cache key of the scene's packing, on the engine that deposits it.
nlohmann::json key_of(const Scene& s) { return packing_key(s, *make_deposition_engine(s)); }

// `scene` written into `dir` as `name` and loaded back.
Scene scene_from(const test::TempDir& dir, const nlohmann::json& scene, const std::string& name) {
  return load_scene(test::write_scene(dir, scene, name));
}

// One generation shared by the tests below (it takes a few seconds).
const Packing& generated(PackingReport* report_out = nullptr) {
  static const Scene scene = small();
  static PackingReport report;
  static const Packing packing = generate_wedge_packing(scene, box2d_for(scene), report);
  if (report_out) *report_out = report;
  return packing;
}

TEST(Packing, WedgeHasTheCountsAndDensityItReports) {
  const Scene scene = small();
  PackingReport report;
  const Packing& p = generated(&report);
  // The size mix survives deposition and carving: the large discs keep their 60 % of the
  // mass within 7 points on this 250-disc wedge (carving takes off a top layer a little
  // richer in large discs; measured 0.547 here, 0.609 on the full-size A1 wedge), and the discs' total area is the wedge's solid area by the
  // measured void ratio within 10 % (the slack: a rough surface a disc deep on a small wedge).
  ASSERT_EQ(report.count_per_size.size(), 2u);
  double area_large = 0.0, area_all = 0.0;
  for (double r : p.radius) {
    area_all += kPi * r * r;
    if (r > 0.003) area_large += kPi * r * r;
  }
  EXPECT_NEAR(area_large / area_all, scene.packing.sizes[0].weight_fraction, 0.07);
  ASSERT_EQ(report.mass_fraction_per_size.size(), 2u);
  EXPECT_NEAR(report.mass_fraction_per_size[0], area_large / area_all, 1e-12);
  const double wedge_area = 0.5 * scene.box.length * scene.packing.crest_height;
  EXPECT_NEAR(area_all / (wedge_area / (1.0 + report.void_ratio)), 1.0, 0.10);
  EXPECT_EQ(report.count_per_size[0] + report.count_per_size[1], p.size());
  // A dense random packing of bidisperse discs: void ratio of random close packing or a
  // little looser (0.16-0.25); the rods' 0.201 lies inside.
  EXPECT_GT(report.void_ratio, 0.14);
  EXPECT_LT(report.void_ratio, 0.26);
  EXPECT_EQ(report.deposited, report.carved + p.size() + report.lost_in_slump);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.centre[i].x(), 0.0);
    EXPECT_LE(p.centre[i].x(), scene.box.length);
    EXPECT_LE(p.centre[i].y(), scene.packing.crest_height * p.centre[i].x() / scene.box.length + 0.005);
  }
}

TEST(Packing, DeterministicForAGivenSeed) {
  const Scene scene = small();
  PackingReport report;
  const Packing again = generate_wedge_packing(scene, box2d_for(scene), report);
  const Packing& first = generated();
  ASSERT_EQ(again.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    ASSERT_EQ(again.centre[i].x(), first.centre[i].x()) << i;  // bitwise
    ASSERT_EQ(again.centre[i].y(), first.centre[i].y()) << i;
    ASSERT_EQ(again.radius[i], first.radius[i]) << i;
  }
}

TEST(PackingCache, StoresAndReloadsBitwiseAndRejectsOtherKeys) {
  test::TempDir cache("cache");
  const Scene scene = small();
  const auto engine = make_deposition_engine(scene);
  const nlohmann::json key = packing_key(scene, *engine);
  PackingReport report;
  const Packing& p = generated(&report);
  const std::string file = cache_file_for(cache.path().string(), key);
  store_cached_packing(file, key, p, report);

  PackingReport loaded_report;
  const auto loaded = load_cached_packing(file, key, loaded_report);
  ASSERT_TRUE(loaded.has_value());
  EXPECT_TRUE(loaded_report.from_cache);
  EXPECT_EQ(loaded_report.void_ratio, report.void_ratio);
  ASSERT_EQ(loaded->size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(loaded->centre[i].x(), p.centre[i].x());
    ASSERT_EQ(loaded->centre[i].y(), p.centre[i].y());
  }

  // Another seed, another material, another generator version: never this file.
  Scene other = scene;
  other.packing.seed = 8;
  EXPECT_NE(packing_key(other, *engine), key);
  EXPECT_FALSE(load_cached_packing(file, packing_key(other, *engine), loaded_report).has_value());
  other = scene;
  other.material.friction_deg = 20.0;
  EXPECT_FALSE(load_cached_packing(file, packing_key(other, *engine), loaded_report).has_value());
  nlohmann::json older = key;
  older["generator_version"] = 0;
  EXPECT_FALSE(load_cached_packing(file, older, loaded_report).has_value());
  EXPECT_NE(cache_file_for(cache.path().string(), older), file);

  // A damaged file (truncated mid-row) is regenerated, not half-used.
  {
    std::ofstream(file, std::ios::app) << "0.1,0.2\n";
  }
  EXPECT_FALSE(load_cached_packing(file, key, loaded_report).has_value());
}

TEST(PackingCache, PrepareUsesTheCacheOnTheSecondCall) {
  test::TempDir cache("prepare");
  const Scene scene = small();
  PackingReport first, second;
  const Packing a = prepare_packing(scene, box2d_for(scene), cache.path().string(), first);
  const Packing b = prepare_packing(scene, box2d_for(scene), cache.path().string(), second);
  EXPECT_FALSE(first.from_cache);
  EXPECT_TRUE(second.from_cache);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.centre.back().x(), b.centre.back().x());
}

TEST(PackingFile, ReadsRowsAndRejectsBadOnes) {
  test::TempDir dir("packing-file");
  const Scene scene = small();
  const std::string good = dir.file("good.csv");
  test::write_text(good, "# digitized\nx,y,r\n0.01,0.005,0.0045\n0.02 0.005 0.0025\n");
  const Packing p = read_packing_file(good, scene);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p.radius[1], 0.0025);

  const std::pair<const char*, const char*> bad[] = {
      {"0.01,0.005\n", "line 1: expected 3 values"},
      {"0.01,0.005,abc\n", "line 1: not a finite number"},
      {"0.01,0.005,0.002\n0.01,0.005,-0.002\n", "line 2: radius must be > 0"},
      {"5.0,0.005,0.002\n", "line 1: disc centre (5.0, 0.005) lies outside the box"},
      {"# nothing\n", "packing file holds no discs"},
  };
  for (const auto& [text, message] : bad) {
    const std::string f = dir.file("bad.csv");
    test::write_text(f, text);
    try {
      read_packing_file(f, scene);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(f + ": " + message), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_packing_file(dir.file("missing.csv"), scene), InputError);
}

TEST(PackingCache, RunSettingsDoNotChangeThePackingKey) {
  // Deposition runs at pinned settings: changing the run's Box2D step must neither change
  // the packing nor invalidate its cache.
  test::TempDir dir("key");
  nlohmann::json s = test::small_scene();
  const Scene plain = scene_from(dir, s, "plain.json");
  s["engines"]["box2d"]["time_step_s"] = 2.5e-4;
  const Scene finer = scene_from(dir, s, "finer.json");
  EXPECT_EQ(key_of(plain), key_of(finer));
  EXPECT_EQ(make_engine("box2d", finer)->settings()["time_step_s"], 2.5e-4);
}

TEST(PackingCache, DepositionFrictionEntersTheKeyOnlyWhenSet) {
  // Frictionless packings cached before the key existed must stay valid; a rough
  // deposition is another packing.
  test::TempDir dir("key-friction");
  nlohmann::json s = test::small_scene();
  const Scene plain = scene_from(dir, s, "plain.json");
  s["packing"]["deposition_friction"] = 0.0;
  const Scene zero = scene_from(dir, s, "zero.json");
  s["packing"]["deposition_friction"] = 0.2;
  const Scene rough = scene_from(dir, s, "rough.json");
  const nlohmann::json key = key_of(plain);
  EXPECT_FALSE(key.contains("deposition_friction"));
  EXPECT_EQ(key, key_of(zero));
  EXPECT_NE(key, key_of(rough));
}

TEST(PackingDensity, DepositionFrictionLoosensThePacking) {
  // Friction while the discs rain in lets arches form: the bed packs looser, the knob by
  // which a preparation reaches the rods' void ratio (docs/calibration.md). On this wedge
  // (seed 7) measured 0.184 frictionless and 0.218 at 0.3; seeds 8 and 9 rose by 0.033 and
  // 0.024. The effect is not monotonic beyond (1.0: 0.195-0.225), so the test stays at 0.3.
  test::TempDir dir("friction-density");
  nlohmann::json s = test::small_scene();
  s["packing"]["deposition_friction"] = 0.3;
  const Scene rough = load_scene(test::write_scene(dir, s));
  PackingReport frictionless, with_friction;
  generated(&frictionless);
  const Packing p = generate_wedge_packing(rough, box2d_for(rough), with_friction);
  EXPECT_DOUBLE_EQ(with_friction.deposition_friction, 0.3);
  EXPECT_DOUBLE_EQ(frictionless.deposition_friction, 0.0);
  EXPECT_GT(with_friction.void_ratio, frictionless.void_ratio + 0.015);
  EXPECT_EQ(with_friction.to_json()["void_ratio_on_target"].get<bool>(),
            std::abs(with_friction.void_ratio - 0.201) <= kVoidRatioTolerance);
}

}  // namespace
}  // namespace tiltbox
