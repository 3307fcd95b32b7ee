// Slope stabilization (core/reinforcement.h) on both engines: tape strips glue exactly the
// rods of their bands into rigid clusters, a toe block keeps every rod out of its corner,
// nails are rigid rows at the angle asked, pushed nails end where placed ones would with the
// rods pushed aside, a void-only control removes the same rods and adds no sheet, the
// default nail positions fit every angle, bad reinforcement blocks are refused, and on the
// test wedge tape strips raise the failure angle, as they do in the paper's C1 against B1.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/packing_cache.h"
#include "core/reinforcement.h"
#include "core/tilt_test.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

nlohmann::json wedge() {
  nlohmann::json j = test::small_scene();
  j["engines"]["dem"] = {{"stiffness_scale", 0.01}, {"threads", 1}};
  return j;
}

// A tape band of the small wedge (surface 0.26 m long), a toe block and two nails.
nlohmann::json tape() { return {{"strips", 3}, {"strip_length_m", 0.06}, {"depth_m", 0.012}}; }
nlohmann::json nails(double angle) {
  return {{"count", 2}, {"length_m", 0.03}, {"embedment_m", 0.025}, {"thickness_m", 0.005}, {"angle_to_surface_deg", angle}};
}

struct Built {
  test::TempDir dir{"reinforce"};
  Scene scene;
  Packing packing;
  std::unique_ptr<Engine> engine;
  ReinforcementReport report;
  DiscSnapshot before;  ///< the rods as the packing had them, before the reinforcement
  SurfaceLine surface;
  Built(const nlohmann::json& reinforcement, const std::string& engine_name) {
    nlohmann::json j = wedge();
    j["reinforcement"] = reinforcement;
    scene = load_scene(test::write_scene(dir, j));
    PackingReport r;
    packing = prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), r);
    {
      auto plain = make_engine(engine_name, scene);
      Scene bare = scene;
      bare.reinforcement = {};
      build_tilt_model(bare, *plain, packing);
      plain->snapshot(before);
    }
    const double d = scene.largest_diameter();
    surface = fit_surface(before, 2.0 * d, 2.0 * d, scene.box.length - 2.0 * d);
    engine = make_engine(engine_name, scene);
    report = build_tilt_model(scene, *engine, packing);
  }
};

class Reinforcement : public ::testing::TestWithParam<const char*> {};

TEST_P(Reinforcement, TapeStripsGlueExactlyTheRodsOfTheirBandsIntoRigidClusters) {
  Built b({{"tape", tape()}}, GetParam());
  ASSERT_EQ(b.report.strips.size(), 3u);
  // Count the band's rods independently, from the packing before the tape.
  const double length = b.scene.box.length / std::cos(deg_to_rad(b.surface.inclination_deg));
  std::size_t in_band = 0, glued = 0;
  for (std::size_t i = 0; i < b.before.size(); ++i) {
    if (!b.before.active[i] || b.before.fixed[i]) continue;
    const double along = b.surface.along(b.before.position[i]);
    in_band += b.surface.depth_below(b.before.position[i]) <= 0.012 && along >= length - 0.18 && along < length;
  }
  for (const auto& s : b.report.strips) {
    EXPECT_NEAR(s.along_to_m - s.along_from_m, 0.06, 1e-12);
    EXPECT_GT(s.rods, 5u);
    glued += s.rods;
  }
  EXPECT_EQ(glued, in_band);
  EXPECT_EQ(b.report.rigid_discs.size(), glued);

  // Rigid: the distances inside a strip do not change while the slope settles.
  DiscSnapshot s0, s1;
  b.engine->snapshot(s0);
  for (int k = 0; k < 400; ++k) b.engine->step();
  b.engine->snapshot(s1);
  const std::vector<int>& ids = b.report.rigid_discs;
  const std::size_t n0 = b.report.strips[0].rods;
  double moved = 0.0;
  for (std::size_t k = 1; k < n0; ++k) {
    const auto i = static_cast<std::size_t>(ids[0]), j = static_cast<std::size_t>(ids[k]);
    EXPECT_NEAR((s1.position[i] - s1.position[j]).norm(), (s0.position[i] - s0.position[j]).norm(), 2e-6) << k;
    moved = std::max(moved, (s1.position[j] - s0.position[j]).norm());
  }
  EXPECT_GT(moved, 1e-7);  // it did settle (it is not fixed)
}

TEST_P(Reinforcement, TheToeBlockKeepsEveryRodOutOfItsCorner) {
  Built b({{"toe_block", {{"length_m", 0.03}}}}, GetParam());
  ASSERT_TRUE(b.report.toe_block);
  const double H = b.report.toe_block_height_m;
  EXPECT_NEAR(H, b.surface.height_at(0.03), 1e-12);  // flush by default
  EXPECT_GT(b.report.toe_block_rods_removed, 0u);
  for (int k = 0; k < 1000; ++k) b.engine->step();
  DiscSnapshot s;
  b.engine->snapshot(s);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || s.fixed[i]) continue;
    const Vec2& p = s.position[i];
    const bool inside = p.x() > 0.0 && p.x() < 0.03 && p.y() > 0.0 && p.y() < H;
    EXPECT_FALSE(inside) << "rod " << i << " at (" << p.x() << ", " << p.y() << ") is inside the block";
  }
}

TEST_P(Reinforcement, NailsAreRigidRowsAtTheAngleAskedWithNoRodOverlappingThem) {
  for (double angle : {57.5, 90.0, 135.0}) {
    Built b({{"nails", nails(angle)}}, GetParam());
    ASSERT_EQ(b.report.nails.size(), 2u);
    for (const auto& n : b.report.nails) {
      const Vec2 d = (n.tip - n.head).normalized();
      const double a = deg_to_rad(b.surface.inclination_deg);
      const Vec2 t(std::cos(a), std::sin(a)), inward(std::sin(a), -std::cos(a));
      EXPECT_NEAR(rad_to_deg(std::atan2(d.dot(inward), d.dot(t))), angle, 1e-9);
      EXPECT_NEAR((n.tip - n.head).norm(), 0.025, 1e-12);  // the embedment
      EXPECT_NEAR(b.surface.depth_below(n.head), 0.0, 1e-12);
    }
    DiscSnapshot s;
    b.engine->snapshot(s);
    std::vector<std::uint8_t> nail(s.size(), 0);
    for (int id : b.report.rigid_discs) nail[static_cast<std::size_t>(id)] = 1;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!s.active[i] || s.fixed[i] || nail[i]) continue;
      for (int id : b.report.rigid_discs) {
        const auto j = static_cast<std::size_t>(id);
        EXPECT_GE((s.position[i] - s.position[j]).norm(), s.radius[i] + s.radius[j] - 1e-9) << angle;
      }
    }
  }
}

TEST_P(Reinforcement, PushedNailsEndFlushAtTheAngleAskedWithTheRodsPushedAside) {
  nlohmann::json pushed = nails(57.5);
  pushed["insertion"] = "push";
  Built b({{"nails", pushed}}, GetParam());
  Built placed({{"nails", nails(57.5)}}, GetParam());
  // The drive the tilt run makes through the first steps of its settling (tilt_test.cpp).
  const ReinforcementReport::Drive& drive = b.report.drive;
  ASSERT_EQ(drive.bodies.size(), 2u);
  ASSERT_GT(drive.steps, 0u);
  for (int id : drive.bodies) b.engine->set_body_velocity(id, drive.velocity);
  for (std::uint64_t k = 0; k < drive.steps; ++k) b.engine->step();
  for (int id : drive.bodies) b.engine->set_body_velocity(id, std::nullopt);
  DiscSnapshot s;
  b.engine->snapshot(s);
  std::vector<std::uint8_t> sheet(s.size(), 0);
  for (int id : b.report.rigid_discs) sheet[static_cast<std::size_t>(id)] = 1;
  std::size_t rods = 0;
  double worst_overlap = 0.0;  // of a rod on a sheet disc, in units of the rod's radius
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || s.fixed[i] || sheet[i]) continue;
    ++rods;
    for (int id : b.report.rigid_discs) {
      const auto j = static_cast<std::size_t>(id);
      worst_overlap = std::max(worst_overlap, (s.radius[i] + s.radius[j] - (s.position[i] - s.position[j]).norm()) / s.radius[i]);
    }
  }
  std::size_t removed = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& n = b.report.nails[k];
    const Vec2 dir = (n.tip - n.head).normalized();
    // Driven a whole number of steps: the outer end and the tip stop where a placed sheet is,
    // to 1e-6 m on the dem engine; Box2D adds v dt in single precision each step (measured:
    // 19 um over the 3 cm travel, 0.8 % of the sheet's radius).
    const double tol = GetParam() == std::string("box2d") ? 3e-5 : 1e-6;
    EXPECT_NEAR((s.position[static_cast<std::size_t>(n.first_disc)] - (n.head - 0.005 * dir)).norm(), 0.0, tol);
    EXPECT_NEAR((s.position[static_cast<std::size_t>(n.first_disc) + n.discs - 1] - n.tip).norm(), 0.0, tol);
    EXPECT_LT(n.rods_removed, placed.report.nails[k].rods_removed) << "only rods above the surface go";
    removed += n.rods_removed;
  }
  EXPECT_EQ(rods + removed, b.packing.size()) << "every other rod is still in the box";
  EXPECT_LT(worst_overlap, 0.1) << "pushed aside, not run through";
}

TEST_P(Reinforcement, AVoidOnlyControlRemovesTheSameRodsAndPutsNoSheetIn) {
  Built sheets({{"nails", nails(57.5)}}, GetParam());
  nlohmann::json control = nails(57.5);
  control["void_only"] = true;
  Built voids({{"nails", control}}, GetParam());
  ASSERT_EQ(voids.report.nails.size(), 2u);
  EXPECT_TRUE(voids.report.rigid_discs.empty());
  EXPECT_EQ(voids.engine->disc_count(), sheets.engine->disc_count() - sheets.report.rigid_discs.size());
  DiscSnapshot with_sheets, with_voids;
  sheets.engine->snapshot(with_sheets);
  voids.engine->snapshot(with_voids);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_GT(voids.report.nails[k].rods_removed, 0u);
    EXPECT_EQ(voids.report.nails[k].rods_removed, sheets.report.nails[k].rods_removed);
    EXPECT_EQ(voids.report.nails[k].discs, 0u);
    EXPECT_EQ(voids.report.nails[k].first_disc, -1);
  }
  for (std::size_t i = 0; i < with_voids.size(); ++i) EXPECT_EQ(with_voids.active[i], with_sheets.active[i]) << i;
}

INSTANTIATE_TEST_SUITE_P(BothEngines, Reinforcement, ::testing::Values("box2d", "dem"));

TEST(NailPositions, TheDefaultsFitEveryAngleFrom0To180Degrees) {
  // The D cases' geometry: a 0.82 m box, the settled surface at 17.6 deg through the toe.
  SurfaceLine surface;
  surface.inclination_deg = 17.6;
  const double length = 0.82 / std::cos(deg_to_rad(17.6));
  ReinforcementSpec::Nails n;  // five 0.10 m sheets, fully inserted
  const double margin = 0.006;
  const std::vector<double> at = default_nail_positions(n, surface, length, margin);
  ASSERT_EQ(at.size(), 5u);
  const double a = deg_to_rad(17.6);
  for (double s : at) {
    for (double angle = 0.0; angle <= 180.0; angle += 7.5) {
      const double th = deg_to_rad(angle);
      const Vec2 head = s * Vec2(std::cos(a), std::sin(a));
      const Vec2 dir = std::cos(th) * Vec2(std::cos(a), std::sin(a)) + std::sin(th) * Vec2(std::sin(a), -std::cos(a));
      const Vec2 tip = head + 0.10 * dir;
      EXPECT_GE(tip.y(), margin - 1e-12) << s << " m, " << angle << " deg";
      EXPECT_LE(tip.x(), 0.82) << s << " m, " << angle << " deg";
      EXPECT_GE(tip.x(), 0.0) << s << " m, " << angle << " deg";
    }
  }
  for (std::size_t k = 1; k < at.size(); ++k) EXPECT_NEAR(at[k] - at[k - 1], at[1] - at[0], 1e-12);  // even
}

TEST(ReinforcementScene, BadBlocksAreRefusedNamingThePath) {
  test::TempDir dir("reinforce-bad");
  auto refused = [&](const nlohmann::json& r, const std::string& path) {
    nlohmann::json j = wedge();
    j["reinforcement"] = r;
    try {
      load_scene(test::write_scene(dir, j));
    } catch (const InputError& e) {
      return std::string(e.what()).find(path) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(refused({{"tape", {{"strips", 10}, {"strip_length_m", 0.06}}}}, "/reinforcement/tape"));  // longer than the surface
  EXPECT_TRUE(refused({{"tape", {{"strips", 3}, {"strip_length_m", 0.06}, {"depth_m", 0.001}}}},
                      "/reinforcement/tape/depth_m"));  // below one rod
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.001}}}}, "/reinforcement/nails/thickness_m"));  // under a quarter rod
  EXPECT_TRUE(refused({{"nails", {{"count", 3}, {"thickness_m", 0.005}, {"positions_along_m", {0.1, 0.2}}}}},
                      "/reinforcement/nails/count"));
  EXPECT_TRUE(refused({{"nails", {{"embedment_m", 0.2}, {"length_m", 0.1}, {"thickness_m", 0.005}}}},
                      "/reinforcement/nails/embedment_m"));
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"friction_deg", 90.0}}}}, "/reinforcement/nails/friction_deg"));
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"void_only", 1}}}}, "/reinforcement/nails/void_only"));
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"insertion", "hammer"}}}}, "/reinforcement/nails/insertion"));
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"insertion_speed_m_s", 0.01}}}},
                      "/reinforcement/nails/insertion_speed_m_s"));  // a placed sheet has no speed
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"insertion", "push"}, {"insertion_speed_m_s", 0.0}}}},
                      "/reinforcement/nails/insertion_speed_m_s"));
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"insertion", "push"}, {"void_only", true}}}},
                      "/reinforcement/nails/void_only"));
  EXPECT_TRUE(refused({{"nails", {{"thickness_m", 0.005}, {"friction_deg", "rough"}}}}, "/reinforcement/nails/friction_deg"));
  EXPECT_TRUE(refused({{"toe_block", {{"length_m", 0.2}}}}, "/reinforcement/toe_block/length_m"));  // over half the box
  EXPECT_TRUE(refused({{"anchors", nlohmann::json::object()}}, "/reinforcement"));
}

TEST(ReinforcementScene, ANailsFrictionIsReadAndAbsentMeansTheRods) {
  test::TempDir dir("reinforce-friction");
  nlohmann::json j = wedge();
  j["reinforcement"] = {{"nails", nails(90.0)}};
  EXPECT_FALSE(load_scene(test::write_scene(dir, j, "plain.json")).reinforcement.nails->friction_deg.has_value());
  j["reinforcement"]["nails"]["friction_deg"] = 35.0;
  const Scene rough = load_scene(test::write_scene(dir, j, "rough.json"));
  EXPECT_EQ(rough.reinforcement.nails->friction_deg.value_or(0.0), 35.0);
}

TEST(ReinforcementScene, ANailThroughTheFloorIsAnInputError) {
  nlohmann::json r = {{"nails", nails(90.0)}};
  r["nails"]["positions_along_m"] = {0.02};  // near the toe the slope is 6 mm deep
  r["nails"].erase("count");
  EXPECT_THROW(Built(r, "box2d"), InputError);
}

TEST(ReinforcementScene, ASheetThinnerThanTheSmallestRodIsBuiltByBox2DAndRefusedByTheDemEngine) {
  // 2 mm against the wedge's 5 mm rods: above the scene's floor of a quarter rod (1.25 mm).
  nlohmann::json r = {{"nails", nails(57.5)}};
  r["nails"]["thickness_m"] = 0.002;
  Built b(r, "box2d");
  ASSERT_EQ(b.report.nails.size(), 2u);
  DiscSnapshot s;
  b.engine->snapshot(s);
  for (const auto& n : b.report.nails) {
    // A row of 2 mm discs one radius apart over the 3 cm sheet: 31 discs.
    EXPECT_EQ(n.discs, 31u);
    for (std::size_t k = 0; k < n.discs; ++k) {
      EXPECT_DOUBLE_EQ(s.radius[static_cast<std::size_t>(n.first_disc) + k], 0.001);
    }
  }
  try {
    Built dem(r, "dem");
    ADD_FAILURE() << "the dem engine built a sheet thinner than its smallest rod";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/reinforcement/nails/thickness_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("box2d"), std::string::npos) << e.what();
  }
  r["nails"]["void_only"] = true;  // a control without a sheet has nothing too thin
  Built control(r, "dem");
  EXPECT_TRUE(control.report.rigid_discs.empty());
}

TEST(ReinforcementTilt, TapeStripsRaiseTheFailureAngleOfTheTestWedge) {
  // The paper's C1 against B1: +3 deg (27-29 against 24-26.5). Same packing, Box2D.
  test::TempDir dir("reinforce-tilt");
  nlohmann::json plain = wedge(), taped = wedge();
  taped["reinforcement"] = {{"tape", tape()}};
  auto angle = [&](const nlohmann::json& j, const std::string& name) {
    const Scene scene = load_scene(test::write_scene(dir, j, name));
    PackingReport r;
    const Packing p = prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), r);
    auto engine = make_engine("box2d", scene);
    const TiltResult t = run_tilt_test(scene, *engine, p, {});
    EXPECT_TRUE(t.failure_angle_deg.has_value());
    return t.failure_angle_deg.value_or(0.0);
  };
  const double bare = angle(plain, "plain.json"), with_tape = angle(taped, "taped.json");
  EXPECT_GT(with_tape, bare + 1.0) << "plain " << bare << " deg, taped " << with_tape << " deg";
}

}  // namespace
}  // namespace tiltbox
