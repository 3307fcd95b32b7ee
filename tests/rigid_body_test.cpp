// Rigid bodies on both engines: a two-disc body on an incline cannot roll, so it stays put
// while tan(theta) < mu and slides at g (sin - mu cos) once tan(theta) > mu; a body's own
// friction sets that mu against discs, leaves walls' alone and survives a restore; a
// driven (kinematic) body moves at its velocity whatever pushes it, and falls once freed.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>

#include "core/binary_io.h"
#include "core/tilt_protocol.h"
#include "engine_test_support.h"

namespace tiltbox {
namespace {

constexpr double kR = 0.0025;
constexpr double kMuWall = 0.3;

std::unique_ptr<Engine> make(const std::string& name) { return test::make_test_engine(name, test::soft_rods(kR), kR); }

struct Slide {
  double acceleration;  ///< along the plane, towards the toe (> 0)
  double displacement;  ///< over the measured interval
  double spin;
};

Slide slide(const std::string& engine_name, double theta_deg) {
  auto e = make(engine_name);
  e->add_segment({Vec2(-2.0, 0.0), Vec2(2.0, 0.0), kMuWall});
  const int first = e->add_rigid_body({{{Vec2(-kR, kR), kR, false}, {Vec2(kR, kR), kR, false}}, std::nullopt});
  e->set_gravity(Vec2(0.0, -9.81));
  const auto steps_for = [&](double t) { return static_cast<int>(std::lround(t / e->time_step())); };
  for (int i = 0, n = steps_for(0.1); i < n; ++i) e->step();  // seat it
  e->set_gravity(gravity_in_box_frame(9.81, theta_deg));
  for (int i = 0, n = steps_for(0.05); i < n; ++i) e->step();
  DiscSnapshot s;
  e->snapshot(s);
  const double x0 = s.position[static_cast<std::size_t>(first)].x();
  const double v0 = s.velocity[static_cast<std::size_t>(first)].x();
  const double t = 0.2;
  for (int i = 0, n = steps_for(t); i < n; ++i) e->step();
  e->snapshot(s);
  // Both discs of the body move together.
  EXPECT_NEAR((s.position[1] - s.position[0]).norm(), 2.0 * kR, 1e-6) << engine_name;
  return {-(s.velocity[static_cast<std::size_t>(first)].x() - v0) / t,
          std::abs(s.position[static_cast<std::size_t>(first)].x() - x0), s.angular_velocity[0]};
}

class RigidBodyOnIncline : public ::testing::TestWithParam<std::string> {};

TEST_P(RigidBodyOnIncline, SlidesExactlyWhenTanThetaPassesMu) {
  const double onset = rad_to_deg(std::atan(kMuWall));  // 16.7 deg
  const Slide below = slide(GetParam(), onset - 1.0);
  EXPECT_LT(below.displacement, 1e-5) << "held by friction";
  const double theta = onset + 1.0;
  const Slide above = slide(GetParam(), theta);
  const double a = 9.81 * (std::sin(deg_to_rad(theta)) - kMuWall * std::cos(deg_to_rad(theta)));
  EXPECT_NEAR(above.acceleration / a, 1.0, 0.03) << "a = g (sin - mu cos) = " << a;
  EXPECT_NEAR(above.spin, 0.0, 1e-3);  // slides, does not roll or tip
}

INSTANTIATE_TEST_SUITE_P(Engines, RigidBodyOnIncline, ::testing::Values("box2d", "dem"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// A body with a friction of its own (a rough sheet, RigidBodySpec::friction) on two fixed
// discs straight under its two: the contact normals start vertical, so it holds while
// tan(theta) < the contact's mu and slides off the bumps once tan(theta) passes it.
struct OwnFrictionRun {
  double displacement;  ///< of the body along the floor over 0.2 s, m
  double contact_mu;    ///< |tangential| / normal of its disc contacts at the end
};

OwnFrictionRun on_fixed_discs(const std::string& engine_name, std::optional<double> own, double theta_deg,
                              std::optional<double> preparation = std::nullopt) {
  auto e = make(engine_name);
  e->add_disc({Vec2(-kR, -kR), kR, true});
  e->add_disc({Vec2(kR, -kR), kR, true});
  RigidBodySpec body{{{Vec2(-kR, kR), kR, false}, {Vec2(kR, kR), kR, false}}, own};
  const int first = e->add_rigid_body(body);
  e->set_preparation_friction(preparation);
  e->set_gravity(Vec2(0.0, -9.81));
  const auto steps_for = [&](double t) { return static_cast<int>(std::lround(t / e->time_step())); };
  for (int i = 0, n = steps_for(0.1); i < n; ++i) e->step();  // seat it
  DiscSnapshot s;
  e->snapshot(s);
  const double x0 = s.position[static_cast<std::size_t>(first)].x();
  e->set_gravity(gravity_in_box_frame(9.81, theta_deg));
  for (int i = 0, n = steps_for(0.2); i < n; ++i) e->step();
  e->snapshot(s);
  std::vector<Contact> cs;
  e->contacts(cs);
  double ft = 0.0, fn = 0.0;
  for (const Contact& c : cs) {
    ft += std::abs(c.tangential_force);
    fn += c.normal_force;
  }
  return {std::abs(s.position[static_cast<std::size_t>(first)].x() - x0), fn > 0.0 ? ft / fn : 0.0};
}

TEST_P(RigidBodyOnIncline, ABodysOwnFrictionGovernsItsContactsWithDiscs) {
  const double own = std::tan(deg_to_rad(30.0));  // the discs' own mu is tan 16 deg
  // At 25 deg the rough body holds, mobilizing tan 25 deg; one rubbing with the discs' mu slides.
  const OwnFrictionRun rough = on_fixed_discs(GetParam(), own, 25.0);
  EXPECT_LT(rough.displacement, 1e-5) << "held by its own friction";
  EXPECT_NEAR(rough.contact_mu, std::tan(deg_to_rad(25.0)), 0.01);
  EXPECT_GT(on_fixed_discs(GetParam(), std::nullopt, 25.0).displacement, 1e-3) << "tan 25 > tan 16: slides";
  // Past its own friction angle it slides too; and while a packing is prepared every
  // contact slides alike (here frictionless), own friction or not.
  EXPECT_GT(on_fixed_discs(GetParam(), own, 33.0).displacement, 1e-3);
  EXPECT_GT(on_fixed_discs(GetParam(), own, 25.0, 0.0).displacement, 1e-3);
}

TEST_P(RigidBodyOnIncline, ABodysOwnFrictionComesBackWithARestoredState) {
  // Held at 25 deg by its own friction alone, saved, restored onto an engine built by the
  // same calls: it is still held (the rebuilt world's contacts take the body's friction).
  const double own = std::tan(deg_to_rad(30.0));
  const auto build = [&] {
    auto e = make(GetParam());
    e->add_disc({Vec2(-kR, -kR), kR, true});
    e->add_disc({Vec2(kR, -kR), kR, true});
    e->add_rigid_body({{{Vec2(-kR, kR), kR, false}, {Vec2(kR, kR), kR, false}}, own});
    return e;
  };
  auto first = build();
  const auto steps_for = [&](double t) { return static_cast<int>(std::lround(t / first->time_step())); };
  first->set_gravity(Vec2(0.0, -9.81));
  for (int i = 0, n = steps_for(0.1); i < n; ++i) first->step();
  first->set_gravity(gravity_in_box_frame(9.81, 25.0));
  for (int i = 0, n = steps_for(0.05); i < n; ++i) first->step();
  BinaryWriter saved;
  first->save_state(saved);
  auto resumed = build();
  resumed->set_gravity(gravity_in_box_frame(9.81, 25.0));
  BinaryReader reader(saved.bytes(), "state");
  resumed->load_state(reader);
  DiscSnapshot s;
  resumed->snapshot(s);
  const double x0 = s.position[2].x();
  for (int i = 0, n = steps_for(0.2); i < n; ++i) resumed->step();
  resumed->snapshot(s);
  EXPECT_LT(std::abs(s.position[2].x() - x0), 1e-5) << "held by its own friction after the restore";
}

TEST_P(RigidBodyOnIncline, ADrivenBodyMovesAtItsVelocityPushingWhatItMeetsAndFallsOnceFreed) {
  // A two-disc body driven sideways at 0.05 m/s keeps its height and speed exactly under
  // gravity (nothing pushes it back); without gravity it pushes a free disc in its way
  // ahead; freed under gravity, it falls at g from rest.
  auto e = make(GetParam());
  const double h = 0.02;
  const int first = e->add_rigid_body({{{Vec2(-kR, h), kR, false}, {Vec2(kR, h), kR, false}}, std::nullopt});
  const auto steps_for = [&](double t) { return static_cast<int>(std::lround(t / e->time_step())); };
  const Vec2 v(0.05, 0.0);
  e->set_gravity(Vec2(0.0, -9.81));
  e->set_body_velocity(first, v);
  const int n = steps_for(0.1);
  for (int i = 0; i < n; ++i) e->step();
  DiscSnapshot s;
  e->snapshot(s);
  const auto at = static_cast<std::size_t>(first);
  const double t = n * e->time_step();
  EXPECT_NEAR(s.position[at].x(), -kR + v.x() * t, 1e-6);
  EXPECT_NEAR(s.position[at].y(), h, 1e-6) << "gravity does not move a driven body";
  EXPECT_NEAR(s.velocity[at].x(), v.x(), 1e-6);

  e->set_gravity(Vec2::Zero());
  const double front = s.position[at + 1].x() + kR;
  const int disc = e->add_disc({Vec2(front + kR + 0.001, h), kR, false});  // 1 mm ahead of it
  for (int i = 0; i < n; ++i) e->step();
  e->snapshot(s);
  EXPECT_GT(s.position[static_cast<std::size_t>(disc)].x(), front + kR + 0.001 + 0.5 * v.x() * t) << "pushed ahead";
  EXPECT_THROW(e->set_body_velocity(disc, v), std::invalid_argument) << "a free disc is no rigid body";

  e->set_body_velocity(first, std::nullopt);
  e->set_gravity(Vec2(0.0, -9.81));
  const double y0 = s.position[at].y();
  const int fall = steps_for(0.05);
  for (int i = 0; i < fall; ++i) e->step();
  e->snapshot(s);
  const double tf = fall * e->time_step();
  EXPECT_NEAR((y0 - s.position[at].y()) / (0.5 * 9.81 * tf * tf), 1.0, 0.02) << "falls at g from rest once freed";
}

TEST_P(RigidBodyOnIncline, ABodysOwnFrictionLeavesItsWallContactsAlone) {
  // The two-disc body on the floor segment (mu 0.3) slides at g (sin - 0.3 cos) whatever its own.
  auto e = make(GetParam());
  e->add_segment({Vec2(-2.0, 0.0), Vec2(2.0, 0.0), kMuWall});
  RigidBodySpec body{{{Vec2(-kR, kR), kR, false}, {Vec2(kR, kR), kR, false}}, 0.9};
  const int first = e->add_rigid_body(body);
  e->set_gravity(Vec2(0.0, -9.81));
  const auto steps_for = [&](double t) { return static_cast<int>(std::lround(t / e->time_step())); };
  for (int i = 0, n = steps_for(0.1); i < n; ++i) e->step();
  const double theta = rad_to_deg(std::atan(kMuWall)) + 1.0;
  e->set_gravity(gravity_in_box_frame(9.81, theta));
  for (int i = 0, n = steps_for(0.05); i < n; ++i) e->step();
  DiscSnapshot s;
  e->snapshot(s);
  const double v0 = s.velocity[static_cast<std::size_t>(first)].x();
  for (int i = 0, n = steps_for(0.2); i < n; ++i) e->step();
  e->snapshot(s);
  const double a = 9.81 * (std::sin(deg_to_rad(theta)) - kMuWall * std::cos(deg_to_rad(theta)));
  EXPECT_NEAR(-(s.velocity[static_cast<std::size_t>(first)].x() - v0) / 0.2 / a, 1.0, 0.03);
}

// The shear box's two hooks: a dead load on a loading plate and a wall moving at a set speed.
class BoundaryDriving : public ::testing::TestWithParam<std::string> {};

TEST_P(BoundaryDriving, ABodyForceAddsToTheFloorForceAndAMovingFloorCarriesTheBody) {
  auto e = make(GetParam());
  const int floor = e->add_segment({Vec2(-2.0, 0.0), Vec2(2.0, 0.0), 0.8});
  const int first = e->add_rigid_body({{{Vec2(-kR, kR), kR, false}, {Vec2(kR, kR), kR, false}}, std::nullopt});
  const double load = 0.5;  // N per rod, about 70 times the body's weight
  e->set_body_force(first, Vec2(0.0, -load));
  e->set_gravity(Vec2(0.0, -9.81));
  const auto steps_for = [&](double t) { return static_cast<int>(std::lround(t / e->time_step())); };
  for (int i = 0, n = steps_for(0.2); i < n; ++i) e->step();
  DiscSnapshot s;
  e->snapshot(s);
  const double weight = (s.mass[0] + s.mass[1]) * 9.81;
  std::vector<Contact> cs;
  e->contacts(cs);
  double floor_force = 0.0;
  for (const Contact& c : cs) {
    if (c.b.kind == BodyRef::Kind::Segment && c.b.index == floor) floor_force += c.normal_force;
  }
  EXPECT_NEAR(floor_force / (weight + load), 1.0, 0.01) << GetParam();

  const double v = 0.01;
  e->set_segment_velocity(floor, Vec2(v, 0.0));
  for (int i = 0, n = steps_for(0.2); i < n; ++i) e->step();
  e->snapshot(s);
  EXPECT_NEAR(s.velocity[static_cast<std::size_t>(first)].x() / v, 1.0, 0.01) << "carried by friction";
  EXPECT_THROW(e->set_body_force(e->add_disc({Vec2(1.0, kR), kR, false}), Vec2(0.0, -1.0)), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Engines, BoundaryDriving, ::testing::Values("box2d", "dem"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace tiltbox
