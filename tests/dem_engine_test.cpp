// The in-house spring-dashpot engine against analytic answers: the contact law, the
// critical time step, restitution and contact duration of a binary collision, energy
// conservation without damping, no tension, a resting column, rolling on an incline, history
// across neighbour-list rebuilds, and results independent of the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/errors.h"
#include "core/tilt_protocol.h"
#include "engines/dem/dem_engine.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

constexpr double kRadius = 0.0025;
constexpr double kRod = 0.05;
double disc_mass(double r = kRadius) { return 2700.0 * kPi * r * r * kRod; }

// A contact model with a chosen normal damping ratio z for two equal discs (m_eff = m/2).
ContactModel model_with_damping(double z, double friction = 0.0) {
  ContactModel m;
  m.rod_length = kRod;
  m.density = 2700.0;
  m.friction = friction;
  m.kn = 1e8;  // per unit length: 5e6 N/m per rod
  m.ks = m.kn / 3.0;
  const double k = m.kn * kRod, m_eff = 0.5 * disc_mass();
  m.eta_n = z * 2.0 * std::sqrt(k * m_eff) / kRod;
  m.eta_s = 0.0;
  return m;
}

DemSettings fine_steps(double fraction = 0.02) {
  DemSettings s;
  s.time_step_fraction = fraction;
  return s;
}

TEST(DemContactLaw, NoTensionCoulombAndDashpotOffWhileSliding) {
  dem::ContactLaw law{1000.0, 500.0, 10.0, 5.0, 0.3};
  dem::SpringState s;
  const double dt = 1e-3;
  auto f = dem::apply_contact_law(law, s, 1e-3, 0.0, dt);  // compress 1 mm
  EXPECT_DOUBLE_EQ(s.en, 1.0);
  EXPECT_DOUBLE_EQ(f.fn, 1.0 + 10.0 * 1e-3 / dt);
  f = dem::apply_contact_law(law, s, 0.0, 1e-2, dt);  // shear far past mu e_N
  EXPECT_TRUE(f.sliding);
  EXPECT_DOUBLE_EQ(s.es, 0.3 * 1.0);
  EXPECT_DOUBLE_EQ(f.fs, 0.3);  // dashpot off on the slider
  f = dem::apply_contact_law(law, s, -2e-3, 0.0, dt);  // open beyond zero: nothing, history gone
  EXPECT_EQ(f.fn, 0.0);
  EXPECT_EQ(f.fs, 0.0);
  EXPECT_EQ(s.en, 0.0);
  EXPECT_EQ(s.es, 0.0);
}

TEST(DemContactLaw, CriticalTimeStep) {
  const double m = 1e-3, k = 1e6;
  EXPECT_NEAR(dem::critical_time_step(m, k, 0.0), 2.0 * std::sqrt(m / k), 1e-15);
  // Heavily overdamped: the dashpot limits the step to about 2 m / eta.
  const double eta = 100.0 * 2.0 * std::sqrt(k * m);
  EXPECT_NEAR(dem::critical_time_step(m, k, eta) / (2.0 * m / eta), 1.0, 1e-4);
}

TEST(DemEngine, PaperParametersGiveThePapersTimeStepScale) {
  // Table 2 per 0.05 m rod, lightest type I disc (5 mm): critical step 1.3e-6 s, so the
  // paper's 2e-7 s is 0.15 of it; type II (1.6 mm) is limited to 1.4e-7 s by its dashpot.
  ContactModel m;
  m.rod_length = kRod;
  m.kn = 9e9;
  m.ks = 3e8;
  m.eta_n = 7.9e4;
  m.eta_s = 1.4e4;
  m.friction = std::tan(deg_to_rad(16.0));
  // The step is the smaller of the normal mode (mass m) and the tangential-rotational mode
  // (m/3), both overdamped: about 2 m / eta for each.
  auto expected = [&](double r) {
    const double mass = 2700.0 * kPi * r * r * kRod;
    return std::min(dem::critical_time_step(mass, 9e9 * kRod, 7.9e4 * kRod),
                    dem::critical_time_step(mass / 3.0, 3e8 * kRod, 1.4e4 * kRod));
  };
  DemEngine type1(m, DemSettings{}, 0.0025);
  EXPECT_DOUBLE_EQ(type1.critical_time_step(), expected(0.0025));
  EXPECT_NEAR(type1.critical_time_step(), 1.25e-6, 0.01e-6);
  EXPECT_GT(2e-7 / type1.critical_time_step(), 0.1);  // the paper's step: a sixth of it
  EXPECT_LT(2e-7 / type1.critical_time_step(), 0.2);
  DemEngine type2(m, DemSettings{}, 0.0008);
  EXPECT_DOUBLE_EQ(type2.critical_time_step(), expected(0.0008));
  EXPECT_LT(type2.critical_time_step(), 2e-7);  // the paper's step would be unstable for type II
}

struct Collision {
  double restitution;
  double duration;
};

Collision collide(double z) {
  DemEngine e(model_with_damping(z), fine_steps(0.005), kRadius);
  const double v0 = 0.05;
  const int a = e.add_disc({Vec2(-kRadius - 1e-5, 0.0), kRadius, false});
  const int b = e.add_disc({Vec2(kRadius + 1e-5, 0.0), kRadius, false});
  e.set_velocity(a, Vec2(v0, 0.0));
  e.set_velocity(b, Vec2(-v0, 0.0));
  DiscSnapshot s;
  int touching_steps = 0;
  bool started = false;
  for (int i = 0; i < 200000; ++i) {
    e.step();
    const bool touching = e.touching_contact_count() > 0;
    if (touching) started = true;
    touching_steps += touching ? 1 : 0;
    if (started && !touching) break;
  }
  e.snapshot(s);
  return {(s.velocity[static_cast<std::size_t>(b)].x() - s.velocity[static_cast<std::size_t>(a)].x()) / (2.0 * v0),
          touching_steps * e.time_step()};
}

TEST(DemEngine, BinaryCollisionRestitutionAndDuration) {
  const double k = 1e8 * kRod, m_eff = 0.5 * disc_mass();
  for (double z : {0.05, 0.2, 0.5}) {
    const Collision c = collide(z);
    const double expected_e = std::exp(-kPi * z / std::sqrt(1.0 - z * z));
    const double expected_t = kPi / (std::sqrt(k / m_eff) * std::sqrt(1.0 - z * z));
    EXPECT_NEAR(c.restitution, expected_e, 0.01) << "z = " << z;
    EXPECT_NEAR(c.duration / expected_t, 1.0, 0.01) << "z = " << z;
  }
}

// Frictionless, undamped discs bouncing in a closed box for 0.2 s: the largest relative
// change of kinetic + spring energy.
double energy_drift(double fraction, std::size_t* builds = nullptr) {
  ContactModel m = model_with_damping(0.0);
  DemEngine e(m, fine_steps(fraction), kRadius);
  const double L = 0.05;
  e.add_segment({Vec2(0, 0), Vec2(L, 0), 0.0});
  e.add_segment({Vec2(L, 0), Vec2(L, L), 0.0});
  e.add_segment({Vec2(L, L), Vec2(0, L), 0.0});
  e.add_segment({Vec2(0, L), Vec2(0, 0), 0.0});
  int id = 0;
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col, ++id) {
      e.add_disc({Vec2(0.005 + 0.008 * col, 0.005 + 0.008 * row), kRadius, false});
      e.set_velocity(id, Vec2(0.3 * std::sin(1.7 * id), 0.3 * std::cos(2.3 * id)));
    }
  }
  const double k = m.kn * kRod;
  auto energy = [&] {
    DiscSnapshot s;
    e.snapshot(s);
    double total = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) total += 0.5 * s.mass[i] * s.velocity[i].squaredNorm();
    std::vector<Contact> cs;
    e.contacts(cs);
    for (const Contact& c : cs) total += c.normal_force * c.normal_force / (2.0 * k);
    return total;
  };
  const double e0 = energy();
  double worst = 0.0;
  const auto per_block = static_cast<int>(std::lround(0.002 / e.time_step()));
  for (int block = 0; block < 100; ++block) {
    for (int i = 0; i < per_block; ++i) e.step();
    worst = std::max(worst, std::abs(energy() / e0 - 1.0));
  }
  if (builds) *builds = e.neighbour_list_builds();
  return worst;
}

TEST(DemEngine, EnergyIsConservedWithoutDampingAndConvergesWithTheStep) {
  // About 750 impacts. Each contact ends on geometry a fraction of a step late or early,
  // an O((w dt)^2) error per impact, so the drift is bounded by the step and shrinks with it.
  std::size_t builds = 0;
  const double coarse = energy_drift(0.04, &builds);
  const double fine = energy_drift(0.02);
  std::cout << "energy drift over 0.2 s: " << coarse << " at 0.04 dt_crit, " << fine << " at 0.02 dt_crit\n";
  EXPECT_LT(coarse, 0.02);
  EXPECT_LT(fine, 0.006);
  EXPECT_LT(fine, 0.6 * coarse);
  EXPECT_GT(builds, 10u);  // the history survived many neighbour-list rebuilds
}

TEST(DemEngine, NoTensionAContactPulledApartLetsGo) {
  // An undamped disc pressed on a wall by gravity; gravity then pulls it away. The contact
  // force never turns attractive, and once free the disc accelerates at exactly g.
  ContactModel m = model_with_damping(0.0);
  DemEngine e(m, fine_steps(0.05), kRadius);
  e.add_segment({Vec2(-0.01, 0.0), Vec2(0.01, 0.0), 0.0});
  e.add_disc({Vec2(0.0, kRadius), kRadius, false});
  e.set_gravity(Vec2(0.0, -9.81));
  for (int i = 0; i < 2000; ++i) e.step();
  e.set_gravity(Vec2(0.0, 9.81));
  std::vector<Contact> cs;
  double min_force = 0.0;
  int free_steps = 0;
  DiscSnapshot s;
  double v_prev = 0.0;
  for (int i = 0; i < 4000; ++i) {
    e.step();
    e.contacts(cs);
    for (const Contact& c : cs) min_force = std::min(min_force, c.normal_force);
    e.snapshot(s);
    if (cs.empty() && s.position[0].y() > kRadius) {
      if (free_steps++ > 0) {
        EXPECT_NEAR((s.velocity[0].y() - v_prev) / e.time_step(), 9.81, 1e-6);
      }
    }
    v_prev = s.velocity[0].y();
  }
  EXPECT_GE(min_force, 0.0);
  EXPECT_GT(free_steps, 100);
}

TEST(DemEngine, AGivenAssemblysOverlapsCarryNoForceAtFirst) {
  // Discs added overlapping (an imported packing) start with zero springs, as the paper's
  // incremental law starts: moving apart they carry nothing and keep their velocities.
  DemEngine e(model_with_damping(0.3), fine_steps(), kRadius);
  const int a = e.add_disc({Vec2(0.0, 0.0), kRadius, false});
  const int b = e.add_disc({Vec2(1.5 * kRadius, 0.0), kRadius, false});
  e.set_velocity(a, Vec2(-0.01, 0.0));
  e.set_velocity(b, Vec2(0.01, 0.0));
  for (int i = 0; i < 2000; ++i) e.step();
  DiscSnapshot s;
  e.snapshot(s);
  EXPECT_EQ(s.velocity[0].x(), -0.01);
  EXPECT_EQ(s.velocity[1].x(), 0.01);
}

// A column of 10 discs resting on a wall: its floor force over its weight. `snapshot`
// receives the discs at the end.
double resting_column_floor_over_weight(const DemSettings& settings, DiscSnapshot* snapshot = nullptr) {
  ContactModel m = model_with_damping(0.7, 0.3);
  DemEngine e(m, settings, kRadius);
  e.add_segment({Vec2(-0.01, 0.0), Vec2(0.01, 0.0), 0.5});
  const int n = 10;
  for (int k = 0; k < n; ++k) e.add_disc({Vec2(0.0, kRadius + 2.0 * kRadius * k), kRadius, false});
  e.set_gravity(Vec2(0.0, -9.81));
  for (int i = 0; i < 300000; ++i) e.step();
  std::vector<Contact> cs;
  e.contacts(cs);
  double floor = 0.0;
  for (const Contact& c : cs) {
    if (c.b.kind == BodyRef::Kind::Segment) floor += c.normal_force;
  }
  if (snapshot) e.snapshot(*snapshot);
  return floor / (n * disc_mass() * 9.81);
}

// Acceleration down the slope (negative x) of a disc rolling without slip on a `theta`
// incline, measured over `window_s` after as long a run-in.
double rolling_acceleration(const DemSettings& settings, double theta, double window_s) {
  ContactModel m = model_with_damping(0.7, 0.5);
  m.eta_s = m.eta_n;
  DemEngine e(m, settings, kRadius);
  e.add_segment({Vec2(-2.0, 0.0), Vec2(2.0, 0.0), 0.5});
  e.add_disc({Vec2(0.0, kRadius - 1e-6), kRadius, false});
  e.set_gravity(gravity_in_box_frame(9.81, 0.0));
  for (int i = 0; i < 20000; ++i) e.step();  // seat it on the wall first
  e.set_gravity(gravity_in_box_frame(9.81, theta));
  DiscSnapshot s;
  const int steps = static_cast<int>(std::lround(window_s / e.time_step()));
  for (int i = 0; i < steps; ++i) e.step();
  e.snapshot(s);
  const double v1 = s.velocity[0].x();
  for (int i = 0; i < steps; ++i) e.step();
  e.snapshot(s);
  return (s.velocity[0].x() - v1) / (steps * e.time_step());
}

TEST(DemEngine, RestingColumnFloorForceEqualsWeight) {
  EXPECT_NEAR(resting_column_floor_over_weight(fine_steps(0.1)), 1.0, 1e-6);
}

TEST(DemEngine, DiscRollsDownAnInclineAtTwoThirdsGSinTheta) {
  const double theta = 20.0;
  const double a = rolling_acceleration(fine_steps(0.1), theta, 0.1);
  EXPECT_NEAR(-a / (2.0 / 3.0 * 9.81 * std::sin(deg_to_rad(theta))), 1.0, 0.01);
}

// Inertia scaling (DemSettings::inertia_scale = S): masses and moments of inertia times S
// in the equations of motion, forces unchanged. Statics stay exact, accelerations are 1/S.
DemSettings scaled_inertia(double S, double fraction) {
  DemSettings s = fine_steps(fraction);
  s.inertia_scale = S;
  return s;
}

TEST(DemInertiaScaling, LeavesTheStaticsExact) {
  // The resting column of the test above with S = 100: the floor carries the true weight.
  DiscSnapshot snap;
  EXPECT_NEAR(resting_column_floor_over_weight(scaled_inertia(100.0, 0.1), &snap), 1.0, 1e-6);
  // The snapshot reports the rods' true masses (for energies and stresses).
  EXPECT_DOUBLE_EQ(snap.mass[0], disc_mass());
}

TEST(DemInertiaScaling, DividesEveryAccelerationByTheScale) {
  const double S = 10.0, g = 9.81;
  // Free flight of a disc and of a two-disc rigid body: exactly g / S.
  DemEngine e(model_with_damping(0.5), scaled_inertia(S, 0.1), kRadius);
  const int disc = e.add_disc({Vec2(0.0, 0.0), kRadius, false});
  const int body = e.add_rigid_body({{{Vec2(0.1, 0.0), kRadius, false}, {Vec2(0.1 + 2.0 * kRadius, 0.0), kRadius, false}}, std::nullopt});
  e.set_gravity(Vec2(0.0, -g));
  const int steps = 1000;
  for (int i = 0; i < steps; ++i) e.step();
  DiscSnapshot s;
  e.snapshot(s);
  const double t = steps * e.time_step();
  EXPECT_NEAR(s.velocity[static_cast<std::size_t>(disc)].y() / (-g / S * t), 1.0, 1e-9);
  EXPECT_NEAR(s.velocity[static_cast<std::size_t>(body)].y() / (-g / S * t), 1.0, 1e-9);

  // Rolling without slip down a 20 deg incline: (2/3) g sin(theta) / S, as in the test above.
  const double theta = 20.0;
  const double a = rolling_acceleration(scaled_inertia(S, 0.1), theta, 0.3);
  EXPECT_NEAR(-a / (2.0 / 3.0 * g * std::sin(deg_to_rad(theta)) / S), 1.0, 0.01);
}

TEST(DemInertiaScaling, SlowsTheProtocolOnlyWhenAskedToRestoreTheTimeScale) {
  // Accelerations are 1/S of the unscaled ones, so the unscaled motion takes sqrt(S) times
  // longer; restore_time_scale asks the tilt to take that much longer too.
  DemSettings scaled = scaled_inertia(100.0, 0.1);
  EXPECT_EQ(DemEngine(model_with_damping(0.5), scaled, kRadius).time_dilation(), 1.0);
  scaled.restore_time_scale = true;
  EXPECT_EQ(DemEngine(model_with_damping(0.5), scaled, kRadius).time_dilation(), 10.0);
  DemSettings paper;
  paper.restore_time_scale = true;  // S = 1: nothing to restore
  EXPECT_EQ(DemEngine(model_with_damping(0.5), paper, kRadius).time_dilation(), 1.0);
  const TiltSpec slowed = TiltSpec{}.slowed_by(10.0);
  EXPECT_DOUBLE_EQ(slowed.rate_deg_per_s, TiltSpec{}.rate_deg_per_s / 10.0);
  EXPECT_DOUBLE_EQ(slowed.settle_time_s, TiltSpec{}.settle_time_s * 10.0);
  EXPECT_DOUBLE_EQ(slowed.hold_time_s, TiltSpec{}.hold_time_s * 10.0);
  EXPECT_EQ(slowed.max_box_angle_deg, TiltSpec{}.max_box_angle_deg);  // angles stay
}

TEST(DemInertiaScaling, LengthensThePapersOverdampedCriticalStepAlmostByTheScale) {
  // Table 2, the lightest type II disc (1.6 mm): the dashpot limits the step to about
  // 2 m / eta, so a heavier m lengthens it nearly in proportion until the spring takes over.
  ContactModel m;
  m.rod_length = kRod;
  m.kn = 9e9;
  m.ks = 3e8;
  m.eta_n = 7.9e4;
  m.eta_s = 1.4e4;
  const double r = 0.0008, mass = 2700.0 * kPi * r * r * kRod;
  auto expected = [&](double S) {
    return std::min(dem::critical_time_step(S * mass, 9e9 * kRod, 7.9e4 * kRod),
                    dem::critical_time_step(S * mass / 3.0, 3e8 * kRod, 1.4e4 * kRod));
  };
  const DemEngine paper(m, DemSettings{}, r);
  const DemEngine ten(m, scaled_inertia(10.0, 0.2), r);
  EXPECT_DOUBLE_EQ(ten.critical_time_step(), expected(10.0));
  EXPECT_GT(ten.critical_time_step() / paper.critical_time_step(), 8.0);
  EXPECT_LT(ten.critical_time_step() / paper.critical_time_step(), 10.0);
  EXPECT_THROW(DemEngine(m, scaled_inertia(0.5, 0.2), r), std::invalid_argument);
}

TEST(DemInertiaScaling, IsRefusedWithRollingResistanceUnlessAllowedAndThenACaveat) {
  // Validated on frictional discs only (docs/dem-engine.md): with rolling resistance it is
  // refused, naming the measured bias, even with the time scale restored (under which the
  // rolling law alone is invariant: RollingLaw tests); allowed explicitly, the run says so.
  ContactModel frictional = model_with_damping(0.7, 0.3);
  ContactModel rolling = frictional;
  rolling.rolling_friction = 0.06;
  const double r = 0.0015;
  EXPECT_TRUE(DemEngine(frictional, scaled_inertia(100.0, 0.2), r).caveats().empty());
  EXPECT_TRUE(DemEngine(rolling, DemSettings{}, r).caveats().empty());
  for (const bool restored : {false, true}) {
    DemSettings settings = scaled_inertia(100.0, 0.2);
    settings.restore_time_scale = restored;
    try {
      DemEngine refused(rolling, settings, r);
      ADD_FAILURE() << "inertia scaling with rolling resistance accepted, restore_time_scale " << restored;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("1.62 deg"), std::string::npos) << e.what();
    }
  }
  DemSettings allowed = scaled_inertia(100.0, 0.2);
  allowed.allow_biased_inertia_scaling = true;
  const std::vector<std::string> caveats = DemEngine(rolling, allowed, r).caveats();
  ASSERT_EQ(caveats.size(), 1u);
  EXPECT_NE(caveats[0].find("inertia_scale"), std::string::npos) << caveats[0];
  EXPECT_NE(caveats[0].find("rolling resistance"), std::string::npos) << caveats[0];
  EXPECT_NE(caveats[0].find("1.62 deg"), std::string::npos) << caveats[0];
}

TEST(DemCaveats, SoftenedContactsUnderStrongBondsAreNamed) {
  // Bonds above 10 weights of the lightest disc with contacts softened (stiffness_scale < 1)
  // carry a caveat (dem_engine.cpp, kStrongBondWeights): B2's 25 weights at the shipped
  // x0.01 do; A2's 7.7 do not, nor the paper's own stiffness at 25.
  const ContactModel m = model_with_damping(0.7, 0.3);
  const double r = 0.0008;
  DemSettings softened;
  softened.stiffness_scale = 0.01;
  DemEngine a2(m, softened, r);
  a2.expect_bond_to_weight(7.7);
  EXPECT_TRUE(a2.caveats().empty());
  DemEngine b2(m, softened, r);
  b2.expect_bond_to_weight(25.05);
  const std::vector<std::string> caveats = b2.caveats();
  ASSERT_EQ(caveats.size(), 1u);
  EXPECT_NE(caveats[0].find("stiffness_scale 0.01 with bonds of 25 weights"), std::string::npos) << caveats[0];
  EXPECT_NE(caveats[0].find("59.07, 61.26, 62.52 and 63.06 deg"), std::string::npos) << caveats[0];
  DemEngine paper(m, DemSettings{}, r);
  paper.expect_bond_to_weight(25.05);
  EXPECT_TRUE(paper.caveats().empty());
}

TEST(DemEngine, ReportsTheRollingDashpotOnlyWhereItActs) {
  // The paper's material has no rolling law: its settings (the key of its cached packings
  // and checkpoints) carry no rolling damping; a rolling material's do.
  ContactModel rolling = model_with_damping(0.7, 0.3);
  rolling.rolling_friction = 0.06;
  DemSettings half;
  half.rolling_damping_ratio = 0.5;
  EXPECT_FALSE(DemEngine(model_with_damping(0.7, 0.3), half, 0.0015).settings().contains("rolling_damping_ratio"));
  EXPECT_DOUBLE_EQ(DemEngine(rolling, half, 0.0015).settings().at("rolling_damping_ratio").get<double>(), 0.5);
}

TEST(DemEngine, ShearSpringSurvivesANeighbourListRebuild) {
  // Two identical runs of a disc held by friction on a wall; in one, removing a far disc
  // forces neighbour-list rebuilds. The contact history must carry over exactly.
  auto run = [](bool rebuild) {
    ContactModel m = model_with_damping(0.7, 0.5);
    DemEngine e(m, fine_steps(0.1), kRadius);
    e.add_segment({Vec2(-1.0, 0.0), Vec2(1.0, 0.0), 0.8});
    e.add_disc({Vec2(0.0, kRadius), kRadius, false});
    const int far = e.add_disc({Vec2(0.5, kRadius), kRadius, false});
    e.set_gravity(Vec2(-0.5, -9.81));  // a gentle pull along the wall, well below friction
    for (int i = 0; i < 50000; ++i) e.step();
    const std::size_t builds = e.neighbour_list_builds();
    if (rebuild) e.remove_disc(far);
    for (int i = 0; i < 1000; ++i) e.step();
    std::vector<Contact> cs;
    e.contacts(cs);
    EXPECT_EQ(e.neighbour_list_builds() > builds, rebuild);
    return cs;
  };
  const auto plain = run(false), rebuilt = run(true);
  ASSERT_GE(plain.size(), 1u);
  ASSERT_GE(rebuilt.size(), 1u);
  EXPECT_EQ(plain[0].b.kind, BodyRef::Kind::Segment);
  EXPECT_NE(plain[0].tangential_force, 0.0);
  EXPECT_EQ(rebuilt[0].tangential_force, plain[0].tangential_force);
  EXPECT_EQ(rebuilt[0].normal_force, plain[0].normal_force);
}

// A 200-disc heap settling on a floor, stepped 5,000 times; rows of ten discs, so with
// threads the runs of pairs are cut between rows and pairs cross into the next run.
Vec2 heap_start(int k) { return Vec2(0.006 + 0.0095 * (k % 10) + 0.001 * (k / 10 % 2), 0.006 + 0.0095 * (k / 10)); }

DiscSnapshot heap_after_steps(int threads, double skin_fraction) {
  DemSettings s = fine_steps(0.2);
  s.threads = threads;
  s.skin_fraction = skin_fraction;
  ContactModel m = model_with_damping(0.5, 0.3);
  m.eta_s = m.eta_n;
  DemEngine e(m, s, kRadius);
  e.add_segment({Vec2(0, 0), Vec2(0.1, 0), 0.3});
  for (int k = 0; k < 200; ++k) {
    const double r = k % 3 == 0 ? 0.0045 : kRadius;
    e.add_disc({heap_start(k), r, false});
  }
  e.set_gravity(Vec2(-1.0, -9.81));
  for (int i = 0; i < 5000; ++i) e.step();
  DiscSnapshot snap;
  e.snapshot(snap);
  return snap;
}

void expect_bitwise_equal(const DiscSnapshot& a, const DiscSnapshot& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.position[i].x(), b.position[i].x()) << what << ", disc " << i;
    ASSERT_EQ(a.position[i].y(), b.position[i].y()) << what << ", disc " << i;
    ASSERT_EQ(a.velocity[i].x(), b.velocity[i].x()) << what << ", disc " << i;
    ASSERT_EQ(a.velocity[i].y(), b.velocity[i].y()) << what << ", disc " << i;
    ASSERT_EQ(a.angular_velocity[i], b.angular_velocity[i]) << what << ", disc " << i;
  }
}

TEST(DemEngine, ResultsDoNotDependOnTheThreadCount) {
  const DiscSnapshot one = heap_after_steps(1, 0.25);
  // The heap has moved: the comparison is not between two copies of the start.
  double moved = 0.0;
  for (int k = 0; k < 200; ++k) moved = std::max(moved, (one.position[static_cast<std::size_t>(k)] - heap_start(k)).norm());
  EXPECT_GT(moved, 1e-3);
  expect_bitwise_equal(one, heap_after_steps(2, 0.25), "2 threads");
  expect_bitwise_equal(one, heap_after_steps(3, 0.25), "3 threads");
}

TEST(DemEngine, ResultsDoNotDependOnTheNeighbourSkin) {
  // The skin decides which pairs are candidates and how often the list is rebuilt, never a
  // force: every touching pair is listed, and a candidate that does not touch adds zeros.
  const DiscSnapshot quarter = heap_after_steps(1, 0.25);
  expect_bitwise_equal(quarter, heap_after_steps(1, 0.05), "skin 0.05");
  expect_bitwise_equal(quarter, heap_after_steps(1, 1.0), "skin 1.0");
}

TEST(DemEngine, DefaultThreadsStaySerialForASmallModel) {
  DemEngine e(model_with_damping(0.5, 0.3), fine_steps(0.2), kRadius);
  for (int k = 0; k < 10; ++k) e.add_disc({Vec2(0.01 * k, 0.01), kRadius, false});
  e.step();
  EXPECT_EQ(e.settings().at("threads_used").get<int>(), 1);
}

TEST(DemEngine, TimeStepAboveCriticalIsRefused) {
  test::TempDir dir("dem-dt");
  nlohmann::json scene = test::small_scene();
  scene["engines"]["dem"]["time_step_s"] = 1e-3;
  const Scene s = load_scene(test::write_scene(dir, scene));
  try {
    make_engine("dem", s);
    FAIL() << "accepted a step above critical";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("/engines/dem: time step"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("exceeds the critical time step"), std::string::npos);
  }
  scene["engines"]["dem"]["allow_unstable_time_step"] = true;
  const Scene forced = load_scene(test::write_scene(dir, scene, "forced.json"));
  EXPECT_NO_THROW(make_engine("dem", forced));
}

TEST(DemEngine, ASceneShippingInertiaScalingRefusesTheCalibratedPreset) {
  // B1 ships inertia_scale 100 for the paper's material; switching its preset to the
  // calibrated one must stop the run, not bias it (exit 2 on the command line).
  test::TempDir dir("dem-biased");
  nlohmann::json scene = test::small_scene();
  scene["engines"]["dem"] = {{"stiffness_scale", 0.01}, {"inertia_scale", 100.0}, {"restore_time_scale", true}};
  EXPECT_NO_THROW(make_engine("dem", load_scene(test::write_scene(dir, scene))));
  scene["material"] = "rods-calibrated";
  try {
    make_engine("dem", load_scene(test::write_scene(dir, scene, "calibrated.json")));
    FAIL() << "accepted inertia scaling with rolling resistance";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("calibrated.json: /engines/dem: inertia_scale"), std::string::npos)
        << err.what();
  }
}

}  // namespace
}  // namespace tiltbox
