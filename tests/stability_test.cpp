// Numerical stability under stress, engine level (tools/stability runs the whole-test
// battery into docs/stability.md): huge adhesion, interpenetrating discs, a 9:1 size
// ratio and a million steps at rest stay finite and bounded on both engines.
#include <cmath>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "engine_test_support.h"

namespace tiltbox {
namespace {

struct Bounds {
  double max_speed = 0.0;
  bool finite = true;
};

Bounds measure(const Engine& e) {
  DiscSnapshot s;
  e.snapshot(s);
  Bounds b;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || s.fixed[i]) continue;
    b.finite = b.finite && std::isfinite(s.position[i].x()) && std::isfinite(s.position[i].y()) &&
               std::isfinite(s.velocity[i].x()) && std::isfinite(s.velocity[i].y());
    b.max_speed = std::max(b.max_speed, s.velocity[i].norm());
  }
  return b;
}

void floor_and_walls(Engine& e, double mu) {
  e.add_segment({Vec2(-0.05, 0.0), Vec2(0.05, 0.0), mu});
  e.add_segment({Vec2(-0.05, 0.0), Vec2(-0.05, 0.1), 0.0});
  e.add_segment({Vec2(0.05, 0.0), Vec2(0.05, 0.1), 0.0});
}

void run_for(Engine& e, double seconds) {
  const auto steps = static_cast<long>(std::lround(seconds / e.time_step()));
  for (long k = 0; k < steps; ++k) e.step();
}

class Stress : public ::testing::TestWithParam<std::string> {};

TEST_P(Stress, AdhesionOfAHundredDiscWeightsStaysBounded) {
  const double r = 0.0045;
  const ContactModel model = test::soft_rods(r);
  auto e = test::make_test_engine(GetParam(), model, r);
  floor_and_walls(*e, model.friction);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) e->add_disc({Vec2(-0.0135 + 2 * r * col, r + 2 * r * row), r, false});
  }
  const double weight = model.density * kPi * r * r * model.rod_length * 9.81;
  AdhesionLaw law;
  law.model = AdhesionLaw::Model::Constant;
  law.force_N = 100.0 * weight;
  e->set_adhesion(law);
  e->set_gravity(Vec2(0.0, -9.81));
  run_for(*e, 0.5);
  // Bounded, not growing: the dem engine comes to rest; Box2D, whose position correction
  // fights the pull every step, keeps a jitter of a few cm/s (docs/stability.md).
  double first = 0.0, last = 0.0;
  for (int k = 0; k < 10; ++k) {
    run_for(*e, 0.05);
    const Bounds b = measure(*e);
    ASSERT_TRUE(b.finite);
    (k < 5 ? first : last) = std::max(k < 5 ? first : last, b.max_speed);
  }
  EXPECT_LT(last, GetParam() == "dem" ? 0.001 : 0.1) << GetParam();
  EXPECT_LT(last, 2.0 * first + 1e-6) << GetParam() << ": the jitter grows";
}

TEST_P(Stress, DiscsStartingHalfInsideEachOtherComeApartWithoutExploding) {
  const double r = 0.004;
  const ContactModel model = test::soft_rods(r);
  auto e = test::make_test_engine(GetParam(), model, r);
  floor_and_walls(*e, model.friction);
  e->add_disc({Vec2(0.0, r), r, false});
  e->add_disc({Vec2(r, r), r, false});  // centres one radius apart: half a diameter of overlap
  e->set_gravity(Vec2(0.0, -9.81));
  double worst = 0.0;
  for (int k = 0; k < 10; ++k) {
    run_for(*e, 0.02);
    const Bounds b = measure(*e);
    ASSERT_TRUE(b.finite);
    worst = std::max(worst, b.max_speed);
  }
  // Bounded: far below the speed an overlap of r released at the paper's stiffness would
  // give (sqrt(k/m) r, about 10 m/s here); both engines resolve it gently.
  EXPECT_LT(worst, 1.0) << GetParam();
  DiscSnapshot s;
  e->snapshot(s);
  EXPECT_GT((s.position[1] - s.position[0]).norm(), r);  // no longer half inside each other
}

TEST_P(Stress, ALargeDiscOnSmallOnesNineToOneStaysFinite) {
  const double r_small = 0.0005, r_large = 0.0045;
  const ContactModel model = test::soft_rods(r_small);
  auto e = test::make_test_engine(GetParam(), model, r_small);
  floor_and_walls(*e, model.friction);
  for (int k = 0; k < 20; ++k) e->add_disc({Vec2(-0.0095 + 2 * r_small * k, r_small), r_small, false});
  e->add_disc({Vec2(0.0, 2 * r_small + r_large + 0.0005), r_large, false});
  e->set_gravity(Vec2(0.0, -9.81));
  run_for(*e, 0.3);
  const Bounds b = measure(*e);
  EXPECT_TRUE(b.finite);
  EXPECT_LT(b.max_speed, 0.05) << GetParam();
  DiscSnapshot s;
  e->snapshot(s);
  EXPECT_GT(s.position.back().y(), r_large) << "the large disc sank through the small ones";
}

INSTANTIATE_TEST_SUITE_P(BothEngines, Stress, ::testing::Values("box2d", "dem"));

// A million steps of a resting pyramid (dem, the paper's contact law with soft springs):
// the drift stays below a micrometre, the energy does not grow.
TEST(StressDem, AMillionStepsAtRestDriftLessThanAMicrometre) {
  const double r = 0.004;
  const ContactModel model = test::soft_rods(r);
  auto e = test::make_test_engine("dem", model, r);
  floor_and_walls(*e, model.friction);
  e->add_disc({Vec2(-r, r), r, false});
  e->add_disc({Vec2(r, r), r, false});
  e->add_disc({Vec2(0.0, r + std::sqrt(3.0) * r), r, false});
  e->set_gravity(Vec2(0.0, -9.81));
  run_for(*e, 0.3);  // settle
  DiscSnapshot before, after;
  e->snapshot(before);
  for (int k = 0; k < 1000000; ++k) e->step();
  e->snapshot(after);
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_LT((after.position[i] - before.position[i]).norm(), 1e-6) << "disc " << i;
    EXPECT_LT(after.velocity[i].norm(), 1e-5) << "disc " << i;
  }
}

// Past the critical step the explicit integration explodes: the engine must say so (the
// disc and the step), not grind on with discs flung ever further (it once did: its cell
// grid grew with their bounding box).
TEST(StressDem, TwiceTheCriticalStepStopsWithADiagnosis) {
  const double r = 0.004;
  DemSettings settings;
  settings.time_step_fraction = 2.0;
  settings.allow_unstable_time_step = true;
  DemEngine e(test::soft_rods(r), settings, r);
  floor_and_walls(e, 0.3);
  for (int k = 0; k < 6; ++k) e.add_disc({Vec2(-0.02 + 2 * r * k, r), r, false});
  e.set_gravity(Vec2(0.0, -9.81));
  try {
    for (int k = 0; k < 200000; ++k) e.step();
    FAIL() << "ran 200000 steps at twice the critical step without a diagnosis";
  } catch (const SimulationError& err) {
    EXPECT_NE(std::string(err.what()).find("unstable"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("step"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace tiltbox
