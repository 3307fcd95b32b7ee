// The direct shear scene type (core/direct_shear.h) on both engines, on a small box of
// 5 and 3 mm discs: the normal stress the shear plane carries is the applied load plus the
// weight of the discs above it (statics), rolling resistance raises the shear strength,
// and bad shear scenes are refused with the file and JSON path.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/direct_shear.h"
#include "core/errors.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

nlohmann::json small_shear_scene() {
  return {{"kind", "direct_shear"},
          {"name", "small-shear"},
          {"rod_length", 0.05},
          {"material", "rods-paper"},
          {"packing",
           {{"sizes", {{{"diameter", 0.005}, {"weight_fraction", 0.6}}, {{"diameter", 0.003}, {"weight_fraction", 0.4}}}},
            {"seed", 3}}},
          {"shear_box", {{"width", 0.10}, {"half_height", 0.02}}},
          {"loading",
           {{"normal_stress_Pa", {1000}},
            {"consolidation_time_s", 0.3},
            {"shear_velocity_m_per_s", 0.01},
            {"max_displacement_m", 0.004}}},
          {"engines", {{"dem", {{"stiffness_scale", 0.01}}}}}};
}

DirectShearResult run_small(const nlohmann::json& doc, const std::string& engine) {
  const DirectShearScene scene = read_direct_shear_scene(doc, "small-shear.json");
  return run_direct_shear(
      scene, [&] { return make_engine(engine, scene.base); }, [&] { return make_deposition_engine(scene.base); });
}

class DirectShear : public ::testing::TestWithParam<std::string> {};

TEST_P(DirectShear, ThePlaneCarriesTheLoadPlusTheWeightAboveIt) {
  const nlohmann::json doc = small_shear_scene();
  const DirectShearResult r = run_small(doc, GetParam());
  ASSERT_EQ(r.tests.size(), 1u);
  // Weight per area of the discs whose centres lie above the plane (those straddling it
  // are split by their centres: a small error at this disc size, inside the tolerance).
  const double h = 0.02, rho = 2700.0, L = 0.05, W = 0.10;
  double above = 0.0;
  for (std::size_t i = 0; i < r.packing.size(); ++i) {
    if (r.packing.centre[i].y() > h) above += rho * kPi * r.packing.radius[i] * r.packing.radius[i] * L * 9.81;
  }
  double sigma = 0.0, tau = 0.0;
  for (const ShearRecord& rec : r.tests[0].curve) {
    sigma += rec.normal_stress_Pa;
    tau += rec.shear_stress_Pa;
  }
  sigma /= static_cast<double>(r.tests[0].curve.size());
  tau /= static_cast<double>(r.tests[0].curve.size());
  const double expected = 1000.0 + above / (W * L);
  EXPECT_NEAR(sigma / expected, 1.0, 0.05) << "sigma on the plane " << sigma << " Pa, expected " << expected;
  // The sample resists: a positive shear stress below the 45 deg of the plates.
  EXPECT_GT(tau, 0.0);
  EXPECT_LT(r.tests[0].peak_friction_deg, 45.0);
  EXPECT_GT(r.tests[0].peak_friction_deg, 5.0);
  EXPECT_NEAR(r.void_ratio, 0.18, 0.04);  // the frictionless deposition of the tilt scenes
}

INSTANTIATE_TEST_SUITE_P(Engines, DirectShear, ::testing::Values("box2d", "dem"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(DirectShear, RollingResistanceRaisesThePeakFrictionAngle) {
  nlohmann::json doc = small_shear_scene();
  const double plain = run_small(doc, "box2d").tests[0].peak_friction_deg;
  doc["material"] = {{"density", 2700}, {"friction_deg", 16}, {"kn", 9e9}, {"ks", 3e8}, {"eta_n", 7.9e4},
                     {"eta_s", 1.4e4}, {"rolling_friction", 0.3}};
  const double rolling = run_small(doc, "box2d").tests[0].peak_friction_deg;
  EXPECT_GT(rolling, plain + 2.0) << "mu_r = 0: " << plain << " deg, mu_r = 0.3: " << rolling << " deg";
}

TEST(DirectShear, BadScenesNameTheFileAndPath) {
  const struct {
    const char* pointer;
    nlohmann::json value;
    const char* path;
  } cases[] = {
      {"/shear_box/half_height", 0.01, "/shear_box/half_height"},
      {"/shear_box/width", 0.05, "/shear_box/width"},
      {"/loading/normal_stress_Pa/0", -5.0, "/loading/normal_stress_Pa/0"},
      {"/loading/max_displacement_m", 0.08, "/loading/max_displacement_m"},
      {"/loading/speed", 1.0, "/loading/speed"},
      {"/output/peak_window_m", 0.003, "/output/peak_window_m"},  // more than half the 4 mm travel
      {"/output/peak_window_m", 0.0, "/output/peak_window_m"},
      {"/kind", "biaxial", "/kind"},
  };
  for (const auto& c : cases) {
    nlohmann::json doc = small_shear_scene();
    doc[nlohmann::json::json_pointer(c.pointer)] = c.value;
    try {
      read_direct_shear_scene(doc, "bad-shear.json");
      ADD_FAILURE() << c.pointer << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("bad-shear.json: ") + c.path), std::string::npos) << what;
    }
  }
  // The dem engine's restored time scale belongs to tilt tests: refused before any work.
  nlohmann::json slowed = small_shear_scene();
  slowed["engines"]["dem"]["inertia_scale"] = 100.0;
  slowed["engines"]["dem"]["restore_time_scale"] = true;
  try {
    run_small(slowed, "dem");
    ADD_FAILURE() << "restore_time_scale accepted in a direct shear test";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("small-shear.json: /engines/dem/restore_time_scale"), std::string::npos)
        << e.what();
  }
}

// A synthetic curve at sigma = 1000 Pa, one row per 0.1 mm, whose mobilized angle is
// `angle_deg(displacement)`: the summary needs no simulation.
ShearTestResult synthetic_test(double travel_m, double (*angle_deg)(double)) {
  ShearTestResult t;
  for (double d = 1e-4; d <= travel_m + 1e-12; d += 1e-4) {
    t.curve.push_back({d, 1000.0 * std::tan(deg_to_rad(angle_deg(d))), 1000.0, 0.0, 0.0});
  }
  return t;
}

TEST(ShearCurveSummary, APeakInsideTheTravelIsFoundWhereItIsAndNotFlagged) {
  // 20 deg rising to a 25 deg peak at 2 mm, falling to 18 deg from 4 mm on.
  ShearTestResult t = synthetic_test(0.01, [](double d) {
    return d < 0.002 ? 20.0 + 5.0 * d / 0.002 : (d < 0.004 ? 25.0 - 7.0 * (d - 0.002) / 0.002 : 18.0);
  });
  summarize_shear_curve(t, 1e-4, 0.001);
  // Smoothed over +-1 mm of a triangle, the peak lies a little below 25 deg, at 2 mm.
  EXPECT_NEAR(t.peak_friction_deg, 23.4, 0.3);
  EXPECT_NEAR(t.peak_displacement_m, 0.002, 2e-4);
  EXPECT_FALSE(t.peak_at_end_of_travel);
  EXPECT_NEAR(t.residual_friction_deg, 18.0, 1e-9);  // the last quarter is flat
}

TEST(ShearCurveSummary, ANarrowerWindowReadsASharpPeakCloserToItsTop) {
  // The triangle above, smoothed over +-0.3 mm instead of +-1 mm. Its sides climb 2.5 and
  // fall 3.5 deg per mm, so a +-0.3 mm mean of the apex lies about 0.5 deg below 25 deg
  // (24.49 by hand, at 1.9 mm), where +-1 mm reads about 23.4.
  auto triangle = [](double d) {
    return d < 0.002 ? 20.0 + 5.0 * d / 0.002 : (d < 0.004 ? 25.0 - 7.0 * (d - 0.002) / 0.002 : 18.0);
  };
  ShearTestResult wide = synthetic_test(0.01, triangle), narrow = synthetic_test(0.01, triangle);
  summarize_shear_curve(wide, 1e-4, 0.001);
  summarize_shear_curve(narrow, 1e-4, 0.0003);
  EXPECT_NEAR(narrow.peak_friction_deg, 24.49, 0.05);
  EXPECT_GT(narrow.peak_friction_deg, wide.peak_friction_deg + 0.8);
  EXPECT_NEAR(narrow.peak_displacement_m, 0.0019, 1.5e-4);
}

TEST(DirectShear, TheScenesPeakWindowIsTheOneTheTestIsReadWith) {
  nlohmann::json doc = small_shear_scene();
  EXPECT_DOUBLE_EQ(read_direct_shear_scene(doc, "s.json").peak_window_m, 0.002);  // the documented default
  doc["output"]["peak_window_m"] = 0.0006;
  ASSERT_DOUBLE_EQ(read_direct_shear_scene(doc, "s.json").peak_window_m, 0.0006);
  // The run's own summary is its curve read over +-0.3 mm, and not over the default +-1 mm.
  const ShearTestResult run = run_small(doc, "box2d").tests[0];
  ShearTestResult narrow = run, wide = run;
  summarize_shear_curve(narrow, 2.5e-4, 0.0003);
  summarize_shear_curve(wide, 2.5e-4, 0.001);
  EXPECT_DOUBLE_EQ(run.peak_friction_deg, narrow.peak_friction_deg);
  EXPECT_DOUBLE_EQ(run.peak_displacement_m, narrow.peak_displacement_m);
  EXPECT_NE(run.peak_friction_deg, wide.peak_friction_deg);
}

TEST(ShearCurveSummary, ACurveStillRisingAtTheEndFlagsItsPeakAsALowerBound) {
  ShearTestResult t = synthetic_test(0.006, [](double d) { return 15.0 + 1000.0 * d; });
  summarize_shear_curve(t, 1e-4, 0.001);
  EXPECT_TRUE(t.peak_at_end_of_travel);
  EXPECT_GT(t.peak_displacement_m, 0.006 - 0.0011);
  EXPECT_LT(t.peak_friction_deg, 21.0);  // below the last row's 21 deg: a lower bound
}

}  // namespace
}  // namespace tiltbox
