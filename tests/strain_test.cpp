// The best-fit strain of a group of discs (src/analysis/strain.h) against fields whose
// strain is known by hand, and its axis against the nail-angle convention.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "analysis/micromechanics.h"
#include "analysis/strain.h"

namespace tiltbox {
namespace {

// A scatter of points around `centre`, 2 cm across: a cell's worth of disc centres.
std::vector<Vec2> scatter(const Vec2& centre, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) p.emplace_back(centre.x() + u(rng), centre.y() + u(rng));
  return p;
}

// The points moved by u(x) = u0 + G (x - x0), G given in the surface frame (along, outward).
std::vector<Vec2> moved(const std::vector<Vec2>& before, const Eigen::Matrix2d& g_surface, const SlopeAxes& axes,
                        const Vec2& u0) {
  std::vector<Vec2> after;
  for (const Vec2& x : before) {
    const Eigen::Vector2d s(x.dot(axes.upslope), x.dot(axes.outward));
    const Eigen::Vector2d du = g_surface * s;
    after.push_back(x + u0 + du(0) * axes.upslope + du(1) * axes.outward);
  }
  return after;
}

TEST(Strain, AnAffineFieldIsRecoveredExactly) {
  const SlopeAxes axes(SurfaceLine{0.02, 23.0});
  Eigen::Matrix2d g;
  g << 0.003, -0.002, 0.0005, 0.001;  // rows: d(u_along), d(u_outward) by (along, outward)
  const std::vector<Vec2> before = scatter(Vec2(0.4, 0.1), 40, 1);
  const auto e = best_fit_strain(before, moved(before, g, axes, Vec2(0.01, -0.003)), axes);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->discs, 40u);
  EXPECT_NEAR(e->e_along, 0.003, 1e-12);
  EXPECT_NEAR(e->e_normal, 0.001, 1e-12);
  EXPECT_NEAR(e->e_shear, 0.5 * (-0.002 + 0.0005), 1e-12);
  EXPECT_NEAR(e->rotation_rad, 0.5 * (0.0005 + 0.002), 1e-12);
  // Principal values of [[3, -0.75], [-0.75, 1]] x 1e-3: 2 +- 1.25.
  EXPECT_NEAR(e->max_extension, 0.00325, 1e-12);
  EXPECT_NEAR(e->min_extension, 0.00075, 1e-12);
  EXPECT_NEAR(e->volumetric_strain(), 0.004, 1e-12);
}

// Simple shear parallel to the surface, the upper layers moving downslope: the greatest
// extension runs 45 deg from the surface, upslope into the slope (a nail at 45 deg). With
// dilation at angle psi (the surface-normal strain gamma tan psi) it steepens to 45 + psi/2.
TEST(Strain, SimpleShearDownslopeExtendsAlongTheNailAt45PlusHalfTheDilatancy) {
  const SlopeAxes axes(SurfaceLine{0.0, 20.0});
  const std::vector<Vec2> before = scatter(Vec2(0.3, 0.08), 30, 2);
  const double gamma = 0.004;
  for (double psi : {0.0, 10.0, 20.0}) {
    Eigen::Matrix2d g;
    g << 0.0, -gamma, 0.0, gamma * std::tan(deg_to_rad(psi));
    const auto e = best_fit_strain(before, moved(before, g, axes, Vec2::Zero()), axes);
    ASSERT_TRUE(e.has_value());
    EXPECT_NEAR(e->extension_nail_angle_deg, 45.0 + 0.5 * psi, 1e-9) << "psi " << psi;
    EXPECT_NEAR(e->extension_to_surface_deg, -(45.0 + 0.5 * psi), 1e-9);
    ASSERT_TRUE(e->dilatancy_deg().has_value());
    EXPECT_NEAR(*e->dilatancy_deg(), psi, 1e-9);
    EXPECT_NEAR(e->shear_strain(), gamma / std::cos(deg_to_rad(psi)), 1e-12);
  }
}

// Shear the other way (the lower layers moving downslope against the upper) mirrors it.
TEST(Strain, UpslopeShearExtendsAlongTheNailAt135) {
  const SlopeAxes axes(SurfaceLine{0.0, 20.0});
  const std::vector<Vec2> before = scatter(Vec2(0.3, 0.08), 30, 3);
  Eigen::Matrix2d g;
  g << 0.0, 0.004, 0.0, 0.0;
  const auto e = best_fit_strain(before, moved(before, g, axes, Vec2::Zero()), axes);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->extension_nail_angle_deg, 135.0, 1e-9);
  EXPECT_NEAR(e->extension_to_surface_deg, 45.0, 1e-9);
}

TEST(Strain, ARigidMotionHasNoStrain) {
  const SlopeAxes axes(SurfaceLine{0.0, 15.0});
  const std::vector<Vec2> before = scatter(Vec2(0.2, 0.05), 20, 4);
  const double turn = 0.01;  // rad: rotate by a small angle about the origin, then translate
  std::vector<Vec2> after;
  for (const Vec2& x : before) {
    after.emplace_back(std::cos(turn) * x.x() - std::sin(turn) * x.y() + 0.02,
                       std::sin(turn) * x.x() + std::cos(turn) * x.y() - 0.01);
  }
  const auto e = best_fit_strain(before, after, axes);
  ASSERT_TRUE(e.has_value());
  // A finite rotation's best-fit gradient is R - I: its symmetric part is 1 - cos(turn), 5e-5.
  EXPECT_NEAR(e->shear_strain(), 0.0, 1e-12);
  EXPECT_NEAR(e->volumetric_strain(), 2.0 * (std::cos(turn) - 1.0), 1e-12);
  EXPECT_NEAR(e->rotation_rad, std::sin(turn), 1e-12);
}

TEST(Strain, TooFewOrCollinearDiscsFixNoStrain) {
  const SlopeAxes axes(SurfaceLine{0.0, 10.0});
  const std::vector<Vec2> two = {Vec2(0.0, 0.0), Vec2(0.01, 0.0)};
  EXPECT_FALSE(best_fit_strain(two, two, axes).has_value());
  const std::vector<Vec2> line = {Vec2(0.0, 0.0), Vec2(0.01, 0.01), Vec2(0.02, 0.02), Vec2(0.03, 0.03)};
  EXPECT_FALSE(best_fit_strain(line, line, axes).has_value());
  const std::vector<Vec2> three = {Vec2(0.0, 0.0), Vec2(0.01, 0.0), Vec2(0.0, 0.01)};
  EXPECT_TRUE(best_fit_strain(three, three, axes).has_value());
  EXPECT_FALSE(best_fit_strain(three, two, axes).has_value()) << "the two lists must hold the same discs";
}

// The nail convention: angle t to the surface, upslope into the slope, is the axis at -t.
// sigma_1 at 37.6 deg to the surface (D1 without sheets, session 28) puts sigma_3 at the
// nail angle 52.4 and sigma_1 itself at 142.4.
TEST(Strain, AxesConvertToNailAngles) {
  EXPECT_NEAR(nail_angle_of_axis_deg(-52.4), 52.4, 1e-12);
  EXPECT_NEAR(nail_angle_of_axis_deg(37.6), 142.4, 1e-12);
  EXPECT_NEAR(nail_angle_of_axis_deg(90.0), 90.0, 1e-12);
  EXPECT_NEAR(nail_angle_of_axis_deg(0.0), 0.0, 1e-12);
}

// analyse_state fits the strain of the discs in each cell, each row and the whole band:
// since the start always, and since the state before when it is given.
TEST(Strain, TheStateAnalysisMeasuresTheBandsStrainSinceTheStartAndTheIncrement) {
  const SurfaceLine surface{0.0, 20.0};
  const SlopeAxes axes(surface);
  AnalysisSpec spec;
  spec.enabled = true;
  const double box_length = 0.82;
  // Discs on a 3 mm grid over the band (0.10-0.72 m along, 0-54 mm deep), all free.
  DiscSnapshot start;
  for (double s = 0.1; s < 0.72; s += 0.003) {
    for (double d = 0.0015; d < 0.054; d += 0.003) {
      start.position.push_back(s * axes.upslope - d * axes.outward);
    }
  }
  const std::size_t n = start.position.size();
  start.velocity.assign(n, Vec2::Zero());
  start.angular_velocity.assign(n, 0.0);
  start.radius.assign(n, 0.0014);
  start.mass.assign(n, 1.0);
  start.active.assign(n, 1);
  start.fixed.assign(n, 0);
  Eigen::Matrix2d g1, g2;
  g1 << 0.0, -0.002, 0.0, 0.0;  // simple shear downslope: nail angle 45
  g2 << 0.0, -0.002, 0.0, 0.002 * std::tan(deg_to_rad(20.0));  // then with dilation: 55
  DiscSnapshot before = start, now = start;
  before.position = moved(start.position, g1, axes, Vec2::Zero());
  now.position = moved(before.position, g2, axes, Vec2::Zero());
  const std::vector<Contact> none;
  const AnalysisInputs first{none, before, start, surface, box_length, 0.05, 0.001};
  const StateAnalysis a = analyse_state(spec, first);
  ASSERT_TRUE(a.region_strain_since_start.has_value());
  EXPECT_NEAR(a.region_strain_since_start->extension_nail_angle_deg, 45.0, 1e-6);
  EXPECT_FALSE(a.region_strain_increment.has_value()) << "no state before the first";
  const AnalysisInputs second{none, now, start, surface, box_length, 0.05, 0.001, &before};
  const StateAnalysis b = analyse_state(spec, second);
  ASSERT_TRUE(b.region_strain_increment.has_value());
  EXPECT_NEAR(b.region_strain_increment->extension_nail_angle_deg, 55.0, 1e-6);
  ASSERT_EQ(b.rows.size(), 6u);
  for (const RowMeasure& r : b.rows) {
    ASSERT_TRUE(r.strain_increment.has_value());
    EXPECT_NEAR(r.strain_increment->extension_nail_angle_deg, 55.0, 1e-6) << "row " << r.row;
  }
  for (const CellMeasure& m : b.cells) {
    ASSERT_TRUE(m.strain_increment.has_value());
    EXPECT_NEAR(*m.strain_increment->dilatancy_deg(), 20.0, 1e-6);
  }
  const nlohmann::json j = b.summary_json();
  EXPECT_NEAR(j.at("region_strain_increment").at("extension_nail_angle_deg").get<double>(), 55.0, 1e-6);
  EXPECT_NEAR(j.at("rows").at(0).at("strain_increment").at("dilatancy_deg").get<double>(), 20.0, 1e-6);
}

}  // namespace
}  // namespace tiltbox
