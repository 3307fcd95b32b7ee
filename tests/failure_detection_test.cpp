// Failure detection: the crossing of the threshold, the statistics, which discs are watched.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/failure_detector.h"

namespace tiltbox {
namespace {

DiscSnapshot discs_at(const std::vector<Vec2>& positions, double r) {
  DiscSnapshot s;
  for (const auto& p : positions) {
    s.position.push_back(p);
    s.velocity.emplace_back(0, 0);
    s.angular_velocity.push_back(0);
    s.radius.push_back(r);
    s.mass.push_back(1);
    s.active.push_back(1);
    s.fixed.push_back(0);
  }
  return s;
}

TEST(FailureDetection, CrossingIsInterpolatedLinearly) {
  const std::vector<double> angle{20.0, 20.5, 21.0, 21.5};
  const std::vector<double> disp{0.0, 0.0004, 0.0014, 0.01};
  EXPECT_NEAR(*first_crossing(angle, disp, 0.001), 20.5 + 0.5 * 0.6, 1e-12);
  EXPECT_NEAR(*first_crossing(angle, disp, 0.0004), 20.5, 1e-12);
  EXPECT_FALSE(first_crossing(angle, disp, 0.02).has_value());
}

TEST(FailureDetection, Statistics) {
  std::vector<double> v{5, 1, 4, 2, 3, 6, 7, 8, 9, 10};
  std::vector<double> scratch;
  EXPECT_DOUBLE_EQ(displacement_statistic(FailureSpec::Statistic::Mean, v, scratch), 5.5);
  EXPECT_DOUBLE_EQ(displacement_statistic(FailureSpec::Statistic::Max, v, scratch), 10);
  EXPECT_DOUBLE_EQ(displacement_statistic(FailureSpec::Statistic::Median, v, scratch), 5);
  EXPECT_DOUBLE_EQ(displacement_statistic(FailureSpec::Statistic::P90, v, scratch), 9);
}

TEST(FailureDetection, WatchesOnlySurfaceDiscsInTheWindow) {
  const SurfaceLine flat{0.1, 0.0};  // surface y = 0.1
  const double r = 0.002;
  const DiscSnapshot s = discs_at({{0.05, 0.098},    // top at the surface: watched
                                   {0.05, 0.090},    // top 6 mm below: watched with depth 9 mm
                                   {0.05, 0.080},    // top 16 mm below: not watched
                                   {0.005, 0.098},   // before the window
                                   {0.30, 0.098}},   // after it
                                  r);
  const auto w = select_watched_discs(s, flat, 0.009, 0.01, 0.25);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], 0);
  EXPECT_EQ(w[1], 1);
}

TEST(FailureDetector, MeasuresDisplacementSinceTiltStartAndKeepsRemovedDiscs) {
  FailureSpec spec;
  spec.statistic = FailureSpec::Statistic::Mean;
  DiscSnapshot start = discs_at({{0.0, 0.0}, {0.1, 0.0}}, 0.002);
  FailureDetector det(spec, {0, 1}, start);
  DiscSnapshot now = start;
  now.position[0] += Vec2(0.003, -0.004);  // moved 5 mm
  EXPECT_NEAR(det.measure(now), 0.0025, 1e-15);
  EXPECT_NEAR(det.last_max(), 0.005, 1e-15);
  now.active[0] = 0;  // fell off the toe: keeps its last displacement
  now.position[0] = Vec2(1e9, 1e9);
  EXPECT_NEAR(det.measure(now), 0.0025, 1e-15);
}

TEST(FailureDetection, RunAwayIgnoresSteadyCreepAndFindsTheOnsetOfSliding) {
  // Records every 0.02 deg: 1 mm per degree of creep throughout, and from 20 deg on a
  // slide at 10 mm per degree on top of it.
  std::vector<double> x, creep, slide;
  for (int k = 0; k <= 1500; ++k) {
    const double a = 0.02 * k;
    x.push_back(a);
    creep.push_back(0.001 * a);
    slide.push_back(0.001 * a + (a > 20.0 ? 0.01 * (a - 20.0) : 0.0));
  }
  // A 1 mm threshold is reached by creep alone at 1 deg; run-away at 5 mm/deg never.
  EXPECT_NEAR(first_crossing(x, creep, 0.001).value(), 1.0, 1e-9);
  EXPECT_FALSE(first_runaway(x, creep, 0.005, 0.2).has_value());
  // The slide: over a 0.2 deg window the growth passes 5 mm/deg once 20 + 0.2 (5 - 1) / 10
  // = 20.08 deg is behind the window's end (the next record, 20.08 or 20.10).
  const double onset = first_runaway(x, slide, 0.005, 0.2).value();
  EXPECT_GE(onset, 20.08 - 1e-9);
  EXPECT_LE(onset, 20.10 + 1e-9);
  // Too few samples or no growth: nothing.
  EXPECT_FALSE(first_runaway({1.0}, {0.0}, 0.005, 0.2).has_value());
  EXPECT_FALSE(first_runaway({}, {}, 0.005, 0.2).has_value());
}

TEST(FailureDetection, CreepAtStartIsTheGrowthOverTheFirstDegreesOfTiltOnly) {
  // Tilting from 17.6 deg, records every 0.02 deg: 0.6 mm per degree of creep, and from
  // 18.5 deg a slide at 20 mm per degree that a 0.5 deg window must not see.
  std::vector<double> x, y;
  for (int k = 1; k <= 200; ++k) {
    const double a = 17.6 + 0.02 * k;
    x.push_back(a);
    y.push_back(0.0006 * (a - 17.6) + (a > 18.5 ? 0.02 * (a - 18.5) : 0.0));
  }
  EXPECT_NEAR(initial_growth_rate(17.6, x, y, 0.5).value(), 0.0006, 1e-12);
  // A window reaching into the slide reads more (least squares over both parts).
  EXPECT_GT(initial_growth_rate(17.6, x, y, 2.0).value(), 0.003);
  // Noise about a bed at rest averages out: +-0.1 mm alternating reads far below 0.1 mm/deg.
  std::vector<double> noise;
  for (std::size_t i = 0; i < x.size(); ++i) noise.push_back(i % 2 ? 1e-4 : -1e-4);
  EXPECT_LT(std::abs(initial_growth_rate(17.6, x, noise, 0.5).value()), 1e-4);
  // Fewer than two records in the window: nothing.
  EXPECT_FALSE(initial_growth_rate(17.6, x, y, 0.01).has_value());
  EXPECT_FALSE(initial_growth_rate(17.6, {}, {}, 0.5).has_value());
}

}  // namespace
}  // namespace tiltbox
