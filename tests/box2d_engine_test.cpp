// The Box2D adapter: unit conversion at the boundary, masses per rod, free fall and an
// incline against analytic answers, friction (mixing and switching), floor force = weight.
#include <gtest/gtest.h>

#include <cmath>

#include "core/tilt_protocol.h"
#include "engines/box2d/box2d_engine.h"

namespace tiltbox {
namespace {

ContactModel rods() {
  ContactModel m;
  m.rod_length = 0.05;
  m.density = 2700.0;
  m.friction = std::tan(deg_to_rad(16.0));
  return m;
}

TEST(Box2DUnits, RoundTripAtTheBoundary) {
  for (double unit : {1e-3, 1e-2, 1.0}) {
    Box2DSettings s;
    s.length_unit_m = unit;
    Box2DEngine e(rods(), s);
    for (double x : {0.0016, 0.009, 0.82}) {
      EXPECT_NEAR(e.from_box2d_length(e.to_box2d_length(x)), x, 1e-15);
      EXPECT_NEAR(e.from_box2d_force(e.to_box2d_force(x)), x, 1e-15);
    }
    EXPECT_DOUBLE_EQ(e.to_box2d_length(unit), 1.0);
  }
  // Default: 1 unit = 1 mm, so the smallest type II disc (0.8 mm radius) is 0.8 units.
  Box2DEngine e(rods(), Box2DSettings{});
  EXPECT_DOUBLE_EQ(e.to_box2d_length(0.0008), 0.8);
}

TEST(Box2DUnits, DiscMassIsPerRod) {
  Box2DEngine e(rods(), Box2DSettings{});
  e.add_disc({Vec2(0.1, 0.1), 0.0045, false});
  DiscSnapshot s;
  e.snapshot(s);
  const double expected = 2700.0 * kPi * 0.0045 * 0.0045 * 0.05;  // 8.59 g
  EXPECT_NEAR(s.mass[0], expected, 1e-12);
  EXPECT_NEAR(s.position[0].x(), 0.1, 1e-7);
  EXPECT_NEAR(s.radius[0], 0.0045, 1e-15);
}

TEST(Box2DDynamics, FreeFallMatchesSemiImplicitEuler) {
  // Box2D integrates v += g dt, x += v dt: y_n = y0 - g dt^2 n (n + 1) / 2 exactly.
  Box2DEngine e(rods(), Box2DSettings{});
  e.add_disc({Vec2(0.0, 1.0), 0.0045, false});
  e.set_gravity(Vec2(0.0, -9.81));
  const int n = 100;
  for (int i = 0; i < n; ++i) e.step();
  DiscSnapshot s;
  e.snapshot(s);
  const double dt = e.time_step();
  EXPECT_NEAR(s.position[0].y(), 1.0 - 9.81 * dt * dt * n * (n + 1) / 2.0, 2e-6);
  EXPECT_NEAR(s.velocity[0].y(), -9.81 * dt * n, 1e-5);
  EXPECT_NEAR(s.position[0].x(), 0.0, 1e-9);
}

// A disc on a flat segment, gravity turned by `angle` as the tilt protocol does; returns
// the acceleration along the plane measured between 0.05 s and 0.2 s, and the final spin.
struct InclineRun {
  double acceleration;
  double spin;
  bool sliding;
};

InclineRun roll_down(double wall_friction, double angle_deg, bool friction_on) {
  Box2DEngine e(rods(), Box2DSettings{});
  const double r = 0.0045;
  e.add_segment({Vec2(-2.0, 0.0), Vec2(2.0, 0.0), wall_friction});
  e.add_disc({Vec2(0.0, r), r, false});
  e.set_preparation_friction(friction_on ? std::nullopt : std::optional<double>(0.0));
  e.set_gravity(gravity_in_box_frame(9.81, angle_deg));
  DiscSnapshot s;
  double v1 = 0.0;
  for (int i = 1; i <= 200; ++i) {
    e.step();
    if (i == 50) {
      e.snapshot(s);
      v1 = s.velocity[0].x();
    }
  }
  e.snapshot(s);
  std::vector<Contact> contacts;
  e.contacts(contacts);
  return {(s.velocity[0].x() - v1) / (150 * e.time_step()), s.angular_velocity[0],
          !contacts.empty() && contacts[0].sliding};
}

TEST(Box2DDynamics, DiscRollsWithoutSlipAtTwoThirdsGSinTheta) {
  // Solid disc rolling without slip: a = (2/3) g sin(theta), needs mu >= tan(theta) / 3.
  const double theta = 20.0;
  const InclineRun run = roll_down(0.5, theta, true);
  EXPECT_NEAR(-run.acceleration, 2.0 / 3.0 * 9.81 * std::sin(deg_to_rad(theta)), 0.01);
  EXPECT_GT(run.spin, 0.0);  // rolling towards -x spins counter-clockwise
  EXPECT_FALSE(run.sliding);
}

TEST(Box2DDynamics, WallFrictionIsTheSegmentsOwnDespiteMixing) {
  // mu_wall = 0.05 < tan(20 deg)/3: the disc slips, a = g (sin - mu cos). Box2D mixes
  // fixture frictions as sqrt(f1 f2); uncorrected, the pair would get sqrt(0.287*0.05) =
  // 0.12, enough to roll (a = 2.24 instead of 2.89 m/s^2).
  const double theta = 20.0, mu = 0.05;
  const InclineRun run = roll_down(mu, theta, true);
  const double a = 9.81 * (std::sin(deg_to_rad(theta)) - mu * std::cos(deg_to_rad(theta)));
  EXPECT_NEAR(-run.acceleration, a, 0.01);
  EXPECT_TRUE(run.sliding);
}

TEST(Box2DDynamics, FrictionOffMeansFrictionless) {
  const double theta = 20.0;
  const InclineRun run = roll_down(0.5, theta, false);
  EXPECT_NEAR(-run.acceleration, 9.81 * std::sin(deg_to_rad(theta)), 0.01);
  EXPECT_NEAR(run.spin, 0.0, 1e-9);
}

TEST(Box2DContacts, FloorForceEqualsWeightOfAPile) {
  // A pile of discs on a row of fixed discs: the floor row's upward force balances the
  // weight within 1 %; contact forces are read from the solver's impulses / dt.
  Box2DEngine e(rods(), Box2DSettings{});
  const double rf = 0.0025;
  std::vector<int> floor;
  for (int k = 0; k < 40; ++k) floor.push_back(e.add_disc({Vec2(rf + 2 * rf * k, -rf), rf, true}));
  // Frictionless side walls flush with the ends of the floor row: they carry no weight.
  e.add_segment({Vec2(0.0, -0.005), Vec2(0.0, 0.2), 0.0});
  e.add_segment({Vec2(0.2, -0.005), Vec2(0.2, 0.2), 0.0});
  double weight = 0.0;
  for (int row = 0; row < 6; ++row) {
    for (int k = 0; k < 18; ++k) {
      const double r = (k + row) % 3 == 0 ? 0.0045 : 0.0025;
      e.add_disc({Vec2(0.006 + 0.011 * k + 0.002 * (row % 2), 0.006 + 0.011 * row), r, false});
      weight += 2700.0 * kPi * r * r * 0.05 * 9.81;
    }
  }
  e.set_gravity(Vec2(0.0, -9.81));
  for (int i = 0; i < 3000; ++i) e.step();
  std::vector<Contact> contacts;
  e.contacts(contacts);
  double floor_up = 0.0;
  for (const Contact& c : contacts) {
    const bool a_floor = std::find(floor.begin(), floor.end(), c.a) != floor.end();
    const bool b_floor = c.b.kind == BodyRef::Kind::Disc && std::find(floor.begin(), floor.end(), c.b.index) != floor.end();
    if (a_floor == b_floor) continue;
    const Vec2 tangent(c.normal.y(), -c.normal.x());
    const Vec2 on_b = c.normal_force * c.normal + c.tangential_force * tangent;  // force on b
    floor_up += a_floor ? on_b.y() : -on_b.y();
  }
  EXPECT_NEAR(floor_up / weight, 1.0, 0.01) << "floor " << floor_up << " N, weight " << weight << " N";
  EXPECT_GT(e.touching_contact_count(), 100u);
}

TEST(Box2DContacts, RemovedDiscIsInactive) {
  Box2DEngine e(rods(), Box2DSettings{});
  const int a = e.add_disc({Vec2(0.0, 0.0), 0.002, false});
  const int b = e.add_disc({Vec2(0.1, 0.0), 0.002, true});
  e.remove_disc(a);
  e.remove_disc(b);
  e.remove_disc(a);  // idempotent
  DiscSnapshot s;
  e.snapshot(s);
  EXPECT_EQ(s.active[0], 0);
  EXPECT_EQ(s.active[1], 0);
  EXPECT_EQ(e.disc_count(), 2u);
}

// Bonds above 10 weights of the lightest disc carry a caveat at any step (box2d_engine.cpp,
// kStrongBondWeights: no step has been shown converged there): B2's 25 weights do, at the
// 0.5 ms default as at 0.0625 ms; A2's 7.7 do not; B2 as shipped (0.2 N per rod, 75
// weights) is named as beyond what was measured.
TEST(Box2DCaveats, StrongBondsAreNamedWithTheMeasuredStepDependence) {
  Box2DEngine dry(rods(), Box2DSettings{});
  EXPECT_TRUE(dry.caveats().empty());
  Box2DEngine a2(rods(), Box2DSettings{});
  a2.expect_bond_to_weight(7.7);
  EXPECT_TRUE(a2.caveats().empty());
  Box2DEngine b2(rods(), Box2DSettings{});
  b2.expect_bond_to_weight(25.05);
  const std::vector<std::string> caveats = b2.caveats();
  ASSERT_EQ(caveats.size(), 1u);
  EXPECT_NE(caveats[0].find("bonds of 25 weights of the lightest disc (above 10) at time_step_s 0.5 ms"),
            std::string::npos) << caveats[0];
  EXPECT_EQ(caveats[0].find("beyond the 25 measured"), std::string::npos) << caveats[0];
  EXPECT_NE(caveats[0].find("56.86 deg at 0.5, 0.25, 0.125 and 0.0625 ms with touching bonds, still rising"),
            std::string::npos) << caveats[0];
  EXPECT_NE(caveats[0].find("at the default step the iterations fall short too"), std::string::npos) << caveats[0];
  EXPECT_NE(caveats[0].find("--settings \"default dt025 dt0125 dtref it100 engref\""), std::string::npos)
      << caveats[0];
  EXPECT_NE(caveats[0].find("59.93 deg at 0.5, 0.25, 0.125 and 0.0625 ms, within 0.5 deg of converged only from "
                            "0.125 ms"),
            std::string::npos) << caveats[0];
  Box2DSettings finest;
  finest.time_step_s = 0.0000625;
  Box2DEngine b2_finest(rods(), finest);
  b2_finest.expect_bond_to_weight(25.05);
  EXPECT_EQ(b2_finest.caveats().size(), 1u);
  Box2DEngine shipped_b2(rods(), Box2DSettings{});
  shipped_b2.expect_bond_to_weight(75.2);
  ASSERT_EQ(shipped_b2.caveats().size(), 1u);
  EXPECT_NE(shipped_b2.caveats()[0].find("75 weights is beyond the 25 measured"), std::string::npos);
}

}  // namespace
}  // namespace tiltbox
