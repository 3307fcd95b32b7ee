// Capillary adhesion (core/adhesion.h) on both engines: the law's values against hand
// computations, a held pair pressed together with exactly P_S, nothing at the rupture
// distance, the same forces on both engines, and Newton's third law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>

#include "engine_test_support.h"

namespace tiltbox {
namespace {

constexpr double kR = 0.0025;

std::unique_ptr<Engine> make(const std::string& name) { return test::make_test_engine(name, test::soft_rods(kR), kR); }

AdhesionLaw constant(double force, double rupture = 0.0) {
  AdhesionLaw a;
  a.model = AdhesionLaw::Model::Constant;
  a.force_N = force;
  a.rupture_distance_m = rupture;
  return a;
}

TEST(AdhesionLaw, ToroidalBridgeMatchesEquationNineByHand) {
  // R = 4.5 mm (a pair of 9 mm rods), B = 30 deg, T = 0.0728 N/m:
  // b = R (tan B + 1 - sec B) = 1.9019e-3 m, r = R (sec B - 1) = 6.9615e-4 m,
  // s = T (1/r - 1/b) = 66.298 Pa, P_S = s pi b^2 + 2 pi b T = 7.534e-4 + 8.700e-4 N.
  AdhesionLaw a;
  a.model = AdhesionLaw::Model::Toroidal;
  a.retention_angle_deg = 30.0;
  EXPECT_NEAR(a.force(0.0, 0.0045, 0.0045), 1.6234e-3, 1e-7);
  EXPECT_NEAR(a.toroidal_force(0.0045), a.force(-1e-5, 0.0045, 0.0045), 1e-15);  // overlap: same bridge
  EXPECT_EQ(a.force(1e-6, 0.0045, 0.0045), 0.0);  // rupture distance 0: touching pairs only
}

TEST(AdhesionLaw, WillettFallsWithTheGapAndBreaksAtTheRuptureDistance) {
  AdhesionLaw a;
  a.model = AdhesionLaw::Model::Willett;
  a.force_N = 0.2;
  a.bridge_volume_m3 = 1e-12;  // rupture at (1 + 0) * 1e-4 m
  EXPECT_DOUBLE_EQ(a.range(), 1e-4);
  EXPECT_DOUBLE_EQ(a.force(0.0, kR, kR), 0.2);
  const double s = 5e-5 * std::sqrt(kR / 1e-12);  // R = 2 r r / (r + r) = r
  EXPECT_NEAR(a.force(5e-5, kR, kR), 0.2 / (1.0 + 1.05 * s + 2.5 * s * s), 1e-15);
  EXPECT_EQ(a.force(1.0001e-4, kR, kR), 0.0);
}

class Adhesion : public ::testing::TestWithParam<std::string> {};

TEST_P(Adhesion, AHeldPairIsPressedTogetherWithExactlyPS) {
  // A free disc touching a fixed one, no gravity: the contact must carry P_S.
  auto e = make(GetParam());
  e->add_disc({Vec2(0.0, 0.0), kR, true});
  e->add_disc({Vec2(2.0 * kR, 0.0), kR, false});
  e->set_adhesion(constant(0.05));
  for (int i = 0; i < static_cast<int>(0.2 / e->time_step()); ++i) e->step();
  std::vector<Contact> cs;
  e->contacts(cs);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_NEAR(cs[0].normal_force / 0.05, 1.0, 0.01) << GetParam();
  EXPECT_DOUBLE_EQ(cs[0].adhesion_force, 0.05);
}

TEST_P(Adhesion, NothingAtTheRuptureDistanceAndPSJustInside) {
  const double rupture = 2e-4;
  for (const double gap : {rupture * 1.01, rupture * 0.99}) {
    auto e = make(GetParam());
    e->add_disc({Vec2(0.0, 0.0), kR, true});
    e->add_disc({Vec2(2.0 * kR + gap, 0.0), kR, false});
    e->set_adhesion(constant(0.05, rupture));
    e->step();
    DiscSnapshot s;
    e->snapshot(s);
    const double expected = gap > rupture ? 0.0 : -0.05 / s.mass[1] * e->time_step();
    EXPECT_NEAR(s.velocity[1].x(), expected, 1e-6 * 0.05 / s.mass[1] * e->time_step()) << GetParam() << " gap " << gap;
  }
}

TEST_P(Adhesion, NewtonsThirdLawHoldsToRounding) {
  // A loose cloud of discs across small gaps (Willett bridges, no contacts, no gravity):
  // the total momentum stays zero.
  auto e = make(GetParam());
  AdhesionLaw a;
  a.model = AdhesionLaw::Model::Willett;
  a.force_N = 0.1;
  a.bridge_volume_m3 = 1e-12;
  for (int k = 0; k < 30; ++k) {
    e->add_disc({Vec2((2.0 * kR + 5e-5) * (k % 6) + 2e-5 * (k / 6), (2.0 * kR + 6e-5) * (k / 6)), kR, false});
  }
  e->set_adhesion(a);
  for (int i = 0; i < 5; ++i) e->step();
  DiscSnapshot s;
  e->snapshot(s);
  Vec2 p = Vec2::Zero();
  double scale = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    p += s.mass[i] * s.velocity[i];
    scale += s.mass[i] * s.velocity[i].norm();
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(p.norm() / scale, GetParam() == "box2d" ? 1e-5 : 1e-12);  // Box2D works in float
}

TEST_P(Adhesion, ABondedDiscInAPocketRollsOutAtTheAnalyticAngle) {
  // A free disc resting on two fixed touching discs of its size, the bond P_S (rupture
  // distance 0) at both contacts, gravity tilted towards the downhill support. It rolls out
  // over that support once gravity's moment about the pivot beats the uphill bond's: with
  // the centres an equilateral triangle, m g sin(theta - 30 deg) = (sqrt 3 / 2) P_S. No
  // friction enters (at the onset the uphill contact is unloaded, so the pivot's contact
  // force passes through the centre), and the downhill bond passes through the pivot.
  // The tilt starts at 25 deg, inside the unbonded pocket (Box2D finds its contacts, and so
  // the bonds, only in its first step), runs at 20 deg/s to 3 deg short of the answer, then
  // at 2 deg/s. Tolerance: the disc is seen moving R/20 about 0.3 deg after it starts to roll
  // when unbonded (from the acceleration at 2 deg/s), less when a bond snaps; 0.5 deg holds both.
  for (const double bond_weights : {0.0, 0.5}) {
    auto e = make(GetParam());
    e->add_disc({Vec2(-kR, 0.0), kR, true});
    e->add_disc({Vec2(kR, 0.0), kR, true});
    const int top = e->add_disc({Vec2(0.0, std::sqrt(3.0) * kR - 1e-8), kR, false});
    DiscSnapshot s;
    e->snapshot(s);
    const double weight = s.mass[static_cast<std::size_t>(top)] * 9.81;
    e->set_adhesion(constant(bond_weights * weight));
    const double expected_deg = 30.0 + rad_to_deg(std::asin(std::sqrt(3.0) / 2.0 * bond_weights));
    const double slow_from_deg = expected_deg - 3.0;
    double tilt_deg = 25.0;
    double moved_at_deg = -1.0;
    Vec2 rest = Vec2::Zero();
    const auto steps_settling = static_cast<std::int64_t>(0.1 / e->time_step());
    for (std::int64_t i = 0; tilt_deg < expected_deg + 1.0; ++i) {
      if (i >= steps_settling) tilt_deg += (tilt_deg < slow_from_deg ? 20.0 : 2.0) * e->time_step();
      const double t = deg_to_rad(tilt_deg);
      e->set_gravity(Vec2(9.81 * std::sin(t), -9.81 * std::cos(t)));
      e->step();
      if (i + 1 < steps_settling) continue;
      e->snapshot(s);
      const Vec2 p = s.position[static_cast<std::size_t>(top)];
      if (i + 1 == steps_settling) rest = p;
      if ((p - rest).norm() > kR / 20.0) {
        moved_at_deg = tilt_deg;
        break;
      }
    }
    EXPECT_GT(moved_at_deg, expected_deg - 0.2) << GetParam() << ", bond " << bond_weights << " weights";
    EXPECT_LT(moved_at_deg, expected_deg + 0.5) << GetParam() << ", bond " << bond_weights << " weights";
  }
}

INSTANTIATE_TEST_SUITE_P(Engines, Adhesion, ::testing::Values("box2d", "dem"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(Adhesion, BothEnginesGiveTheSameForcesOnTheSameConfiguration) {
  // The first step's velocity change of every disc is F dt / m: compare engine to engine.
  AdhesionLaw a;
  a.model = AdhesionLaw::Model::Willett;
  a.force_N = 0.1;
  a.bridge_volume_m3 = 1e-12;
  DiscSnapshot snaps[2];
  double dts[2];
  int n = 0;
  for (const char* name : {"box2d", "dem"}) {
    auto e = make(name);
    for (int k = 0; k < 12; ++k) {
      e->add_disc({Vec2((2.0 * kR + 4e-5) * (k % 4), (2.0 * kR + 7e-5) * (k / 4) + 1e-5 * (k % 2)), kR, false});
    }
    e->set_adhesion(a);
    e->step();
    e->snapshot(snaps[n]);
    dts[n++] = e->time_step();
  }
  double largest = 0.0;
  for (std::size_t i = 0; i < snaps[0].size(); ++i) {
    const Vec2 f_box2d = snaps[0].velocity[i] * snaps[0].mass[i] / dts[0];
    const Vec2 f_dem = snaps[1].velocity[i] * snaps[1].mass[i] / dts[1];
    EXPECT_LT((f_box2d - f_dem).norm(), 1e-5 * 0.1) << "disc " << i;
    largest = std::max(largest, f_dem.norm());
  }
  EXPECT_GT(largest, 0.002);  // the bridges do pull (about 8 mN across a 40 um gap): not a comparison of zeros
}

}  // namespace
}  // namespace tiltbox
