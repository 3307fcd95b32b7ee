// What a rigid inclusion carries (analysis/reinforcement_loads.h), against hand-worked beam
// statics: a row of equal discs on two end supports (a simply supported beam with point
// loads), the same row turned, a column standing on its tip, and the row settled at rest on
// both engines.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/reinforcement_loads.h"
#include "analysis/stress.h"
#include "engine_test_support.h"

namespace tiltbox {
namespace {

constexpr double kG = 9.81;
constexpr double kMass = 0.002;  // kg per rod, per disc
constexpr double kH = 0.005;     // disc spacing, m (discs touching)
constexpr int kDiscs = 11;       // ids 0..10; supports (fixed) are 11 and 12

// A row of kDiscs discs along the x axis turned by `turn_deg` about the origin, held by
// an upward (in the turned frame) reaction of half its weight under each end disc.
struct Row {
  DiscSnapshot discs;
  std::vector<Contact> contacts;
  Vec2 gravity;
};

Vec2 turned(const Vec2& v, double deg) {
  const double a = deg_to_rad(deg);
  return Vec2(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y());
}

Row supported_row(double turn_deg) {
  Row row;
  const double r = 0.5 * kH;
  for (int i = 0; i < kDiscs + 2; ++i) {
    const bool support = i >= kDiscs;
    const Vec2 p = support ? Vec2((i == kDiscs ? 0 : kDiscs - 1) * kH, -2.0 * r) : Vec2(i * kH, 0.0);
    row.discs.position.push_back(turned(p, turn_deg));
    row.discs.velocity.push_back(Vec2::Zero());
    row.discs.angular_velocity.push_back(0.0);
    row.discs.radius.push_back(r);
    row.discs.mass.push_back(kMass);
    row.discs.active.push_back(1);
    row.discs.fixed.push_back(support ? 1 : 0);
  }
  const double reaction = 0.5 * kDiscs * kMass * kG;
  for (int end : {0, kDiscs - 1}) {
    Contact c;
    c.a = end == 0 ? kDiscs : kDiscs + 1;  // the support pushes on the end disc
    c.b = {BodyRef::Kind::Disc, end};
    c.normal = turned(Vec2(0.0, 1.0), turn_deg);
    c.point = turned(Vec2(end * kH, -r), turn_deg);
    c.normal_force = reaction;
    row.contacts.push_back(c);
  }
  row.gravity = turned(Vec2(0.0, -kG), turn_deg);
  return row;
}

const InclusionRef kRow{"nail", 0, 0, kDiscs, Vec2::UnitX()};
const SurfaceLine kFlat{0.0, 0.0};  // depths are measured under y = 0

TEST(InclusionLoads, ASimplySupportedRowCarriesTheBeamMoment) {
  const Row row = supported_row(0.0);
  const InclusionLoads l = inclusion_loads(kRow, row.contacts, row.discs, row.discs, row.gravity, kFlat, 20);
  const double mg = kMass * kG;
  EXPECT_EQ(l.contacts, 2u);
  EXPECT_NEAR(l.weight_n, kDiscs * mg, 1e-12);
  EXPECT_NEAR(l.normal_n, kDiscs * mg, 1e-12) << "the supports carry its weight";
  EXPECT_NEAR(l.net_force_n, 0.0, 1e-12) << "at rest";
  EXPECT_NEAR(l.axial_n, 0.0, 1e-12);
  EXPECT_NEAR(l.max_tension_n + l.max_compression_n, 0.0, 1e-12) << "nothing loads it along its axis";
  // Point loads mg at x_i = i h on a span of 10 h, reactions 5.5 mg: at mid-span the tip
  // side's moment is 5.5 mg 5h - mg (1 + 2 + 3 + 4 + 5) h = 12.5 mg h, the largest anywhere.
  EXPECT_NEAR(l.max_abs_moment_nm, 12.5 * mg * kH, 1e-12);
  EXPECT_NEAR(l.max_moment_s_m, 5.0 * kH, 1e-12);
  ASSERT_EQ(l.sections.size(), 19u);
  // At 5.5 h (section 11 of 20): shear 5.5 mg - 5 mg, moment 5.5 mg 4.5 h - 12.5 mg h.
  const SectionForces& f = l.sections[10];
  EXPECT_NEAR(f.s_m, 5.5 * kH, 1e-12);
  EXPECT_NEAR(f.shear_n, 0.5 * mg, 1e-12);
  EXPECT_NEAR(f.moment_nm, 12.25 * mg * kH, 1e-12);
  EXPECT_NEAR(f.depth_m, 0.0, 1e-12);
  EXPECT_NEAR(l.displacement_m, 0.0, 1e-15);
  EXPECT_NEAR(l.rotation_deg, 0.0, 1e-12);
}

TEST(InclusionLoads, TurningTheWholeStateTurnsNothingButTheFrame) {
  const Row flat = supported_row(0.0), turned_row = supported_row(35.0);
  const InclusionLoads a = inclusion_loads(kRow, flat.contacts, flat.discs, flat.discs, flat.gravity, kFlat, 20);
  const InclusionLoads b =
      inclusion_loads(kRow, turned_row.contacts, turned_row.discs, flat.discs, turned_row.gravity, kFlat, 20);
  EXPECT_NEAR(b.rotation_deg, 35.0, 1e-9);
  // Its centre of mass (5 h from the origin) swung through 35 deg: a chord of 2 (5 h) sin 17.5 deg.
  EXPECT_NEAR(b.displacement_m, 2.0 * 5.0 * kH * std::sin(deg_to_rad(17.5)), 1e-12);
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (std::size_t k = 0; k < a.sections.size(); ++k) {
    EXPECT_NEAR(b.sections[k].s_m, a.sections[k].s_m, 1e-12);
    EXPECT_NEAR(b.sections[k].axial_n, a.sections[k].axial_n, 1e-12);
    EXPECT_NEAR(b.sections[k].moment_nm, a.sections[k].moment_nm, 1e-12);
    if (k != 9) {  // section 9 passes through a disc's centre, on one side or the other by rounding
      EXPECT_NEAR(b.sections[k].shear_n, a.sections[k].shear_n, 1e-12);
    }
  }
  EXPECT_NEAR(b.normal_n, a.normal_n, 1e-12);
}

TEST(InclusionLoads, AColumnStandingOnItsTipIsInCompression) {
  // Eight discs downward from y = 0 (axis from the head at the top to the tip), the floor
  // under the tip pushing up with the whole weight.
  constexpr int n = 8;
  DiscSnapshot s;
  for (int i = 0; i < n; ++i) {
    s.position.push_back(Vec2(0.0, -i * kH));
    s.velocity.push_back(Vec2::Zero());
    s.angular_velocity.push_back(0.0);
    s.radius.push_back(0.5 * kH);
    s.mass.push_back(kMass);
    s.active.push_back(1);
    s.fixed.push_back(0);
  }
  Contact floor;
  floor.a = n - 1;  // the tip disc on the floor segment 0: the normal runs from the disc down
  floor.b = {BodyRef::Kind::Segment, 0};
  floor.normal = Vec2(0.0, -1.0);
  floor.point = Vec2(0.0, -(n - 1) * kH - 0.5 * kH);
  floor.normal_force = n * kMass * kG;
  const InclusionRef column{"nail", 0, 0, n, Vec2(0.0, -1.0)};
  const InclusionLoads l = inclusion_loads(column, {floor}, s, s, Vec2(0.0, -kG), kFlat, 20);
  // Just above the tip disc the section carries every disc above it: 7 mg.
  EXPECT_NEAR(l.max_compression_n, (n - 1) * kMass * kG, 1e-12);
  EXPECT_NEAR(l.max_tension_n, 0.0, 1e-12);
  EXPECT_NEAR(l.max_abs_shear_n, 0.0, 1e-12);
  EXPECT_NEAR(l.axial_n, -n * kMass * kG, 1e-12) << "the floor pushes it back along -axis";
  EXPECT_NEAR(l.sections.back().depth_m, 0.95 * (n - 1) * kH, 1e-12);
}

TEST(InclusionLoads, RefusesAnInclusionOutsideTheSnapshot) {
  const Row row = supported_row(0.0);
  const InclusionRef beyond{"nail", 0, 5, 20, Vec2::UnitX()};
  EXPECT_THROW(inclusion_loads(beyond, row.contacts, row.discs, row.discs, row.gravity, kFlat, 20), std::invalid_argument);
  EXPECT_THROW(inclusion_loads(kRow, row.contacts, row.discs, row.discs, row.gravity, kFlat, 1), std::invalid_argument);
}

// The row as a rigid body of an engine, on two fixed discs under its end discs, settled:
// the engine's contact forces must give the same beam.
class InclusionLoadsOnEngines : public ::testing::TestWithParam<std::string> {};

TEST_P(InclusionLoadsOnEngines, ARowAtRestOnTwoSupportsCarriesTheBeamMoment) {
  const double r = 0.5 * kH;
  auto e = test::make_test_engine(GetParam(), test::soft_rods(r), r);
  RigidBodySpec body;
  for (int i = 0; i < kDiscs; ++i) body.discs.push_back({Vec2(i * kH, 2.0 * r), r, false});
  const int first = e->add_rigid_body(body);
  e->add_disc({Vec2(0.0, 0.0), r, true});
  e->add_disc({Vec2((kDiscs - 1) * kH, 0.0), r, true});
  e->set_gravity(Vec2(0.0, -kG));
  DiscSnapshot start;
  e->snapshot(start);
  for (int i = 0, steps = static_cast<int>(0.3 / e->time_step()); i < steps; ++i) e->step();
  DiscSnapshot now;
  e->snapshot(now);
  std::vector<Contact> contacts;
  e->contacts(contacts);
  const InclusionRef ref{"nail", 0, first, kDiscs, Vec2::UnitX()};
  const InclusionLoads l = inclusion_loads(ref, contacts, now, start, Vec2(0.0, -kG), kFlat, 20);
  const double mg = now.mass[static_cast<std::size_t>(first)] * kG;
  EXPECT_EQ(l.contacts, 2u);
  EXPECT_NEAR(l.normal_n / (kDiscs * mg), 1.0, 1e-3) << "the supports carry its weight";
  EXPECT_LT(l.net_force_n, 1e-3 * kDiscs * mg) << "at rest";
  // Friction at the supports can leave a self-balanced pair of horizontal forces from the
  // settling (Box2D leaves about a tenth of the reaction): the beam then carries it as an
  // axial force, and its lever arm (the contacts lie r under the axis) adds r F_x to the
  // mid-span moment 12.5 mg h. F_x is read from the right support's contact itself.
  double fx_right = 0.0;
  for (const Contact& c : contacts) {
    const bool right = c.a == first + kDiscs - 1 || (c.b.kind == BodyRef::Kind::Disc && c.b.index == first + kDiscs - 1);
    if (right) fx_right += (c.a == first + kDiscs - 1 ? -1.0 : 1.0) * contact_force_on_b(c).x();
  }
  const SectionForces& mid = l.sections[9];  // at 5 h
  EXPECT_NEAR(mid.axial_n, fx_right, 1e-3 * mg) << "the pair passes through the beam";
  EXPECT_NEAR(mid.moment_nm / (12.5 * mg * kH + r * fx_right), 1.0, 0.005) << GetParam();
  EXPECT_LT(std::abs(l.rotation_deg), 0.01);
}

INSTANTIATE_TEST_SUITE_P(Engines, InclusionLoadsOnEngines, ::testing::Values("box2d", "dem"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace tiltbox
