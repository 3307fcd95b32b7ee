// The micromechanics of a state (src/analysis): eq. 12 stress, eq. 13 mobilized friction
// and the fabric angles against hand-computed values, and on settled piles of both engines
// the floor force against the weight and the vertical stress against the overburden.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "analysis/micromechanics.h"
#include "analysis/pictures.h"
#include "analysis/stress.h"
#include "analysis/vtk_writer.h"
#include "core/packing.h"
#include "engine_test_support.h"
#include "test_support.h"

namespace tiltbox {
namespace {

DiscSnapshot two_discs(const Vec2& a, const Vec2& b, double r) {
  DiscSnapshot s;
  s.position = {a, b};
  s.velocity = {Vec2::Zero(), Vec2::Zero()};
  s.angular_velocity = {0.0, 0.0};
  s.radius = {r, r};
  s.mass = {1.0, 1.0};
  s.active = {1, 1};
  s.fixed = {0, 0};
  return s;
}

Contact contact_between(const DiscSnapshot& s, double fn, double ft) {
  Contact c;
  c.a = 0;
  c.b = {BodyRef::Kind::Disc, 1};
  c.branch = s.position[1] - s.position[0];
  c.normal = c.branch.normalized();
  c.point = s.position[0] + s.radius[0] * c.normal;
  c.normal_force = fn;
  c.tangential_force = ft;
  return c;
}

TEST(Stress, OneContactGivesBranchTimesForceOverVolumeSplitAtTheContactPoint) {
  const DiscSnapshot s = two_discs(Vec2(0.0, 0.0), Vec2(0.01, 0.0), 0.005);
  const Contact c = contact_between(s, 2.0, 0.5);  // tangent = normal turned by -90 deg = (0, -1)
  const double area = 1e-3, rod = 0.05, volume = area * rod;
  const StressState both = region_stress({c}, s, [](const Vec2&) { return true; }, area, rod);
  EXPECT_NEAR(both.sigma(0, 0), 0.01 * 2.0 / volume, 1e-9);
  EXPECT_NEAR(both.sigma(0, 1), 0.01 * -0.5 / volume, 1e-9);
  EXPECT_NEAR(both.sigma(1, 0), 0.0, 1e-9);
  EXPECT_NEAR(both.sigma(1, 1), 0.0, 1e-9);
  // Only disc b inside: half the branch (centre of b to the contact point).
  const StressState half = region_stress({c}, s, [](const Vec2& p) { return p.x() > 0.005; }, area, rod);
  EXPECT_NEAR(half.sigma(0, 0), 0.5 * both.sigma(0, 0), 1e-9);
  EXPECT_EQ(half.discs, 1u);
}

TEST(Stress, CapillaryPullIsTensionAlongTheNormal) {
  const DiscSnapshot s = two_discs(Vec2(0.0, 0.0), Vec2(0.0, 0.01), 0.005);
  Contact c = contact_between(s, 0.0, 0.0);
  c.adhesion_force = 0.2;
  const StressState st = region_stress({c}, s, [](const Vec2&) { return true; }, 1e-3, 0.05);
  EXPECT_NEAR(st.sigma(1, 1), -0.01 * 0.2 / (1e-3 * 0.05), 1e-9);
}

TEST(Stress, PrincipalValuesAndDirectionOfARotatedTensor) {
  StressState s;
  const double a = deg_to_rad(30.0), c = std::cos(a), sn = std::sin(a);
  Eigen::Matrix2d r;
  r << c, -sn, sn, c;
  s.sigma = r * Eigen::Vector2d(3.0, 1.0).asDiagonal() * r.transpose();
  compute_principal(s);
  EXPECT_NEAR(s.sigma1, 3.0, 1e-12);
  EXPECT_NEAR(s.sigma2, 1.0, 1e-12);
  EXPECT_NEAR(s.sigma1_direction_deg, 30.0, 1e-9);
  EXPECT_NEAR(axial_difference_deg(170.0, 10.0), -20.0, 1e-12);
  EXPECT_NEAR(axial_difference_deg(-80.0, 20.0), 80.0, 1e-12);
}

TEST(Fabric, ContactAngleAndNormalDirectionInTheSurfaceFrame) {
  const SlopeAxes axes(SurfaceLine{0.0, 20.0});
  const double b = deg_to_rad(20.0);
  EXPECT_NEAR(axes.upslope.x(), std::cos(b), 1e-12);
  EXPECT_NEAR(axes.outward.y(), std::cos(b), 1e-12);
  const double t = deg_to_rad(30.0);
  const Vec2 n = std::cos(t) * axes.outward + std::sin(t) * axes.upslope;
  EXPECT_NEAR(contact_angle_deg(n, axes), 30.0, 1e-9);
  EXPECT_NEAR(contact_angle_deg(-n, axes), 30.0, 1e-9);  // a normal has no sense
  EXPECT_NEAR(contact_angle_deg(axes.upslope, axes), -90.0, 1e-9);
  EXPECT_NEAR(normal_direction_deg(axes.upslope, axes), 0.0, 1e-9);
  EXPECT_NEAR(normal_direction_deg(-axes.outward, axes), 90.0, 1e-9);
  EXPECT_NEAR(normal_direction_deg(n, axes), 60.0, 1e-9);
}

TEST(Fabric, TurnoverCountsContactsGeneratedAndLost) {
  const std::vector<KeyedAngle> before{{1, -45.0}, {2, 5.0}, {3, 10.0}};
  const std::vector<KeyedAngle> now{{2, 6.0}, {3, 11.0}, {4, 45.0}, {5, 44.0}};
  const ContactTurnover t = contact_turnover(before, now, 10.0);
  ASSERT_EQ(t.generated.size(), 18u);
  EXPECT_EQ(t.lost[4], 1.0);       // -45 in [-50, -40)
  EXPECT_EQ(t.generated[13], 2.0); // 44, 45 in [40, 50)
  double g = 0, l = 0;
  for (std::size_t k = 0; k < 18; ++k) g += t.generated[k], l += t.lost[k];
  EXPECT_EQ(g, 2.0);
  EXPECT_EQ(l, 1.0);
}

// One contact under the mid-slope cell: eq. 13 gives the angle of its force to the surface
// normal, whichever disc the engine calls a.
TEST(MobilizedFriction, OneContactGivesItsForceAngleFromTheSurfaceNormal) {
  const SurfaceLine surface{0.0, 20.0};
  const SlopeAxes axes(surface);
  AnalysisSpec spec;
  spec.enabled = true;
  const double box_length = 0.82;
  const std::vector<SlopeCell> cells = measurement_cells(spec, surface, box_length);
  ASSERT_EQ(cells.size(), 36u);
  const double mid = 0.5 * (cells[2].along0 + cells[2].along1);
  const Vec2 origin(0.0, 0.0);
  const Vec2 lower = origin + mid * axes.upslope - 0.006 * axes.outward;  // row 0 (0-9 mm)
  const Vec2 upper = lower + 0.004 * axes.outward;
  for (bool flip : {false, true}) {
    DiscSnapshot s = flip ? two_discs(upper, lower, 0.002) : two_discs(lower, upper, 0.002);
    // The tangent (normal turned by -90 deg) points upslope when b is the upper disc and
    // downslope when a is: either way f_T > 0 pushes the upper disc upslope, resisting the
    // downhill slide, and the force on it leans 10 deg from the outward normal.
    const Contact c = contact_between(s, 1.0, std::tan(deg_to_rad(10.0)));
    const AnalysisInputs in{{c}, s, s, surface, box_length, 0.05, 0.001};
    const StateAnalysis a = analyse_state(spec, in);
    const CellMeasure& m = a.cells[2];
    EXPECT_EQ(m.cell.row, 0);
    EXPECT_EQ(m.contacts, 1u);
    ASSERT_TRUE(m.mobilized_friction_deg.has_value());
    EXPECT_NEAR(*m.mobilized_friction_deg, 10.0, 1e-9) << "flip " << flip;
    EXPECT_EQ(a.fabric.theta_counts[8] + a.fabric.theta_counts[9], 1.0);  // theta = 0, on a bin edge
  }
}

// A bed of discs settled on a flat floor between frictionless side walls.
struct SettledBed {
  DiscSnapshot discs;
  std::vector<Contact> contacts;
  int floor = -1;
  double width = 0.0;
};

SettledBed settle_bed(const std::string& engine_name, double width, double solid_area) {
  const double r_small = 0.0025;
  const ContactModel model = test::soft_rods(r_small);
  auto engine = test::make_test_engine(engine_name, model, r_small);
  SettledBed bed;
  bed.width = width;
  bed.floor = engine->add_segment({Vec2(0.0, 0.0), Vec2(width, 0.0), model.friction});
  engine->add_segment({Vec2(0.0, 0.0), Vec2(0.0, 1.0), 0.0});
  engine->add_segment({Vec2(width, 0.0), Vec2(width, 1.0), 0.0});
  const LooseGrid grid = loose_grid({{0.009, 0.6}, {0.005, 0.4}}, solid_area, width, 3);
  for (const DiscSpec& d : grid.discs) engine->add_disc(d);
  engine->set_gravity(Vec2(0.0, -9.81));
  const auto steps = static_cast<int>(std::lround(1.5 / engine->time_step()));
  for (int k = 0; k < steps; ++k) engine->step();
  engine->snapshot(bed.discs);
  engine->contacts(bed.contacts);
  return bed;
}

class SettledPile : public ::testing::TestWithParam<std::string> {};

TEST_P(SettledPile, FloorCarriesTheWeightWithinOnePercent) {
  const SettledBed bed = settle_bed(GetParam(), 0.12, 0.12 * 0.03);
  double weight = 0.0;
  for (std::size_t i = 0; i < bed.discs.size(); ++i) weight += bed.discs.mass[i] * 9.81;
  double floor = 0.0;
  for (const Contact& c : bed.contacts) {
    if (c.b.kind == BodyRef::Kind::Segment && c.b.index == bed.floor) floor += -contact_force_on_b(c).y();
  }
  EXPECT_NEAR(floor / weight, 1.0, 0.01) << GetParam() << ": floor " << floor << " N, weight " << weight << " N";
}

TEST_P(SettledPile, VerticalStressFollowsTheOverburden) {
  const double width = 0.30;
  const SettledBed bed = settle_bed(GetParam(), width, width * 0.06);
  double top = 0.0;
  for (std::size_t i = 0; i < bed.discs.size(); ++i) top = std::max(top, bed.discs.position[i].y());
  // Bands 24 mm high (three large discs: thinner bands see single force chains) across the
  // bed's whole width (the frictionless side walls carry no vertical load).
  for (double y_mid = top - 0.024; y_mid > 0.018; y_mid -= 0.012) {
    const double y0 = y_mid - 0.012, y1 = y_mid + 0.012, x0 = 0.0, x1 = width;
    const StressState s = region_stress(
        bed.contacts, bed.discs,
        [&](const Vec2& p) { return p.x() >= x0 && p.x() < x1 && p.y() >= y0 && p.y() < y1; }, (x1 - x0) * (y1 - y0),
        0.05);
    // The weight above the band's mid-height, per unit width and rod length (rho_bulk g z
    // with the bed's own bulk density), each disc's mass split at y_mid by its area.
    double above = 0.0;
    for (std::size_t i = 0; i < bed.discs.size(); ++i) {
      const double r = bed.discs.radius[i], h = bed.discs.position[i].y() - y_mid;
      double fraction = 1.0;
      if (h < r) {
        if (h <= -r) continue;
        const double c = std::clamp(-h / r, -1.0, 1.0);  // area of the disc above y_mid
        fraction = (std::acos(c) - c * std::sqrt(1.0 - c * c)) / kPi;
      }
      above += fraction * bed.discs.mass[i] * 9.81;
    }
    const double overburden = above / (width * 0.05);
    EXPECT_NEAR(s.sigma(1, 1) / overburden, 1.0, 0.06)
        << GetParam() << " at y = " << y_mid << " m: sigma_yy " << s.sigma(1, 1) << " Pa, overburden " << overburden;
  }
}

// A contact's age counts from when it began: a disc dropped 1 mm onto the floor touches
// it after sqrt(2 h / g) = 14.3 ms and then rests.
TEST_P(SettledPile, ContactAgeCountsFromTouchdown) {
  const double r = 0.0045;
  auto engine = test::make_test_engine(GetParam(), test::soft_rods(r), r);
  engine->add_segment({Vec2(-0.1, 0.0), Vec2(0.1, 0.0), 0.3});
  engine->add_disc({Vec2(0.0, r + 0.001), r, false});
  engine->set_gravity(Vec2(0.0, -9.81));
  const auto steps = static_cast<int>(std::lround(0.5 / engine->time_step()));
  for (int k = 0; k < steps; ++k) engine->step();
  std::vector<Contact> contacts;
  engine->contacts(contacts);
  ASSERT_EQ(contacts.size(), 1u);
  const double fall = std::sqrt(2.0 * 0.001 / 9.81);
  EXPECT_LE(contacts[0].age_s, 0.5 - fall + 2.0 * engine->time_step());
  EXPECT_GE(contacts[0].age_s, 0.5 - fall - 0.02);  // allows a rebound of a few ms
}

INSTANTIATE_TEST_SUITE_P(BothEngines, SettledPile, ::testing::Values("box2d", "dem"));

TEST(Outputs, ParaViewFilesLoadInVtksReaderAndPicturesAreWritten) {
  test::TempDir dir("vtk");
  const DiscSnapshot s = two_discs(Vec2(0.01, 0.01), Vec2(0.02, 0.01), 0.005);
  const Contact c = contact_between(s, 1.0, 0.1);
  write_discs_vtp(dir.file("discs.vtp"), s, s);
  write_contacts_vtp(dir.file("contacts.vtp"), {c}, s);
  const std::string check =
      "/usr/bin/python3 -c \"import sys; from vtkmodules.vtkIOXML import vtkXMLPolyDataReader as R\n"
      "def n(f, arr):\n r = R(); r.SetFileName(f); r.Update(); o = r.GetOutput()\n"
      " assert r.GetErrorCode() == 0, f\n"
      " a = o.GetPointData().GetArray(arr) or o.GetCellData().GetArray(arr); assert a is not None, arr\n"
      " return o.GetNumberOfPoints(), o.GetNumberOfCells(), a.GetValue(0)\n"
      "d = n(sys.argv[1], 'radius'); k = n(sys.argv[2], 'normal_force_n')\n"
      "assert d == (2, 2, 0.005), d; assert k == (2, 1, 1.0), k\" " +
      dir.file("discs.vtp") + " " + dir.file("contacts.vtp");
  EXPECT_EQ(std::system(check.c_str()), 0) << check;

  draw_displacement_field(dir.file("field.png"), "test", s, s, {0.05, 0.03}, SurfaceLine{0.02, 0.0});
  Fabric f;
  f.alpha_counts.assign(18, 1.0);
  f.theta_counts.assign(18, 1.0);
  draw_rose(dir.file("rose.png"), "test", f, 30.0);
  for (const char* name : {"field.png", "rose.png"}) {
    std::ifstream in(dir.file(name), std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << name;
  }
  EXPECT_THROW(draw_rose("/nonexistent-dir/rose.png", "x", f, 0.0), std::runtime_error);
}

}  // namespace
}  // namespace tiltbox
