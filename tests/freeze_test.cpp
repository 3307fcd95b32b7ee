// Freezing the deep part of a slope (Engine::fix_disc, tilt.freeze_below_depth_m): a frozen
// disc stops where it stands and carries what rests on it, on both engines.
#include <cmath>

#include <gtest/gtest.h>

#include "core/tilt_test.h"
#include "engine_test_support.h"
#include "engines/engine_factory.h"
#include "test_support.h"
#include "core/packing_cache.h"

namespace tiltbox {
namespace {

class Freeze : public ::testing::TestWithParam<std::string> {};

TEST_P(Freeze, AFrozenDiscStaysWhereItStoodAndCarriesTheDiscOnIt) {
  const double r = 0.004;
  auto engine = test::make_test_engine(GetParam(), test::soft_rods(r), r);
  const int low = engine->add_disc({Vec2(0.0, 0.05), r, false});
  const int high = engine->add_disc({Vec2(0.0, 0.05 + 2.0 * r), r, false});
  engine->set_gravity(Vec2(0.0, -9.81));
  for (int k = 0; k < 20; ++k) engine->step();  // moving, then frozen mid-air
  DiscSnapshot before;
  engine->snapshot(before);
  engine->fix_disc(low);
  engine->fix_disc(low);  // idempotent
  const auto steps = static_cast<int>(std::lround(0.5 / engine->time_step()));
  for (int k = 0; k < steps; ++k) engine->step();
  DiscSnapshot after;
  engine->snapshot(after);
  EXPECT_TRUE(after.fixed[static_cast<std::size_t>(low)]);
  EXPECT_NEAR((after.position[static_cast<std::size_t>(low)] - before.position[static_cast<std::size_t>(low)]).norm(),
              0.0, 1e-6);
  // The upper disc came to rest on it: its centre two radii above, within 2 % of r.
  const Vec2 gap = after.position[static_cast<std::size_t>(high)] - after.position[static_cast<std::size_t>(low)];
  EXPECT_NEAR(gap.y(), 2.0 * r, 0.02 * r);
  EXPECT_LT(after.velocity[static_cast<std::size_t>(high)].norm(), 1e-3);
  engine->remove_disc(low);  // a frozen disc can still be removed
  engine->step();
}

INSTANTIATE_TEST_SUITE_P(BothEngines, Freeze, ::testing::Values("box2d", "dem"));

TEST(FreezeTilt, DeepDiscsAreFixedAndTheTestStillFails) {
  test::TempDir dir("freeze");
  nlohmann::json j = test::small_scene();
  j["tilt"]["freeze_below_depth_m"] = 0.02;
  const Scene scene = load_scene(test::write_scene(dir, j));
  PackingReport report;
  const Packing packing = prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), report);
  auto engine = make_engine("box2d", scene);
  const TiltResult r = run_tilt_test(scene, *engine, packing, {});
  EXPECT_GT(r.frozen, 0u);
  EXPECT_LT(r.frozen, packing.size());
  EXPECT_LE(r.particles + r.frozen, packing.size());  // free at the start + frozen (+ lost while settling)
  EXPECT_GE(r.particles + r.frozen + r.removed, packing.size());
  ASSERT_TRUE(r.failure_angle_deg.has_value());
  EXPECT_NEAR(r.void_ratio_at_start, report.void_ratio, 0.03);  // frozen discs still count as slope
}

}  // namespace
}  // namespace tiltbox
