// The LAMMPS export: every disc and wall disc written once, masses equal to the rods',
// the dem engine's contact law in the input script, the damping matched at the mean pair.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/lammps_export.h"
#include "core/outputs.h"
#include "test_support.h"

namespace tiltbox {
namespace {

TEST(LammpsExport, DataFileHoldsTheRodsWithTheirMasses) {
  test::TempDir dir("lammps");
  const Scene scene = load_scene(test::write_scene(dir, test::small_scene()));
  Packing p;
  p.centre = {Vec2(0.05, 0.006), Vec2(0.06, 0.004)};
  p.radius = {0.0045, 0.0025};
  LammpsContactLaw law{2.5e-7, 4.5e8, 1.5e7, 3950.0, 700.0, std::tan(deg_to_rad(16.0)), 1.0, 0.00125};
  const LammpsExport e = export_lammps(scene, p, law, dir.path().string(), 100);
  EXPECT_EQ(e.mobile_discs, 2u);
  EXPECT_GT(e.wall_discs, 50u);  // the rough floor and end wall rows

  std::ifstream data(e.data_file);
  std::string line;
  std::size_t atoms = 0, mobile = 0;
  bool in_atoms = false;
  while (std::getline(data, line)) {
    if (line.rfind("Atoms", 0) == 0) {
      in_atoms = true;
      continue;
    }
    if (!in_atoms || line.empty()) continue;
    std::istringstream row(line);
    long long id;
    int type;
    double diameter, density, x, y, z;
    ASSERT_TRUE(row >> id >> type >> diameter >> density >> x >> y >> z) << line;
    ++atoms;
    // LAMMPS' m = rho_atom (4/3) pi r^3 must be the rod's mass rho pi r^2 L.
    const double r = 0.5 * diameter;
    EXPECT_NEAR(density * 4.0 / 3.0 * kPi * r * r * r, 2700.0 * kPi * r * r * 0.05, 1e-15);
    if (type == 1) {
      EXPECT_EQ(x, p.centre[mobile].x());
      ++mobile;
    }
  }
  EXPECT_EQ(atoms, e.mobile_discs + e.wall_discs);
  EXPECT_EQ(mobile, 2u);

  std::ifstream in(e.input_file);
  std::stringstream script;
  script << in.rdbuf();
  const std::string s = script.str();
  EXPECT_NE(s.find("pair_style      gran/hooke/history 450000000 15000000 "), std::string::npos) << s;
  EXPECT_NE(s.find("fix             integrate mobile nve/sphere disc"), std::string::npos);
  EXPECT_NE(s.find("timestep        2.4999999999999999e-07"), std::string::npos);
  EXPECT_NE(s.find("run             100"), std::string::npos);
  EXPECT_NE(s.find("neighbor        0.00125 bin"), std::string::npos);  // the dem engine's skin
  // gamma = eta / m_eff at the mean pair (half the mean disc mass).
  const double mean_mass = 0.5 * (2700.0 * kPi * 0.05 * (0.0045 * 0.0045 + 0.0025 * 0.0025));
  EXPECT_NEAR(e.gamma_n, 3950.0 / (0.5 * mean_mass), 1e-6 * e.gamma_n);
}

TEST(LammpsExport, CarriesTheDemEnginesInertiaScaling) {
  // LAMMPS must integrate the scaled equations the dem engine's long step was chosen for:
  // masses x S, gravity / S (the weight stays the rod's), damping matched at the scaled pair.
  test::TempDir dir("lammps-scaled");
  const Scene scene = load_scene(test::write_scene(dir, test::small_scene()));
  Packing p;
  p.centre = {Vec2(0.05, 0.006)};
  p.radius = {0.0045};
  const double S = 100.0;
  LammpsContactLaw law{2.5e-5, 4.5e6, 1.5e5, 395.0, 70.0, std::tan(deg_to_rad(16.0)), S, 0.00125};
  const LammpsExport e = export_lammps(scene, p, law, dir.path().string(), 100);
  const double rod_mass = 2700.0 * kPi * 0.0045 * 0.0045 * 0.05;
  EXPECT_NEAR(e.gamma_n, 395.0 / (0.5 * S * rod_mass), 1e-9 * e.gamma_n);

  std::ifstream data(e.data_file);
  std::string line;
  while (std::getline(data, line) && line.rfind("Atoms", 0) != 0) {}
  std::getline(data, line);  // the blank line after the header
  ASSERT_TRUE(std::getline(data, line));
  std::istringstream row(line);
  long long id;
  int type;
  double diameter, density;
  ASSERT_TRUE(row >> id >> type >> diameter >> density);
  const double r = 0.5 * diameter;
  EXPECT_NEAR(density * 4.0 / 3.0 * kPi * r * r * r / (S * rod_mass), 1.0, 1e-12);

  std::stringstream script;
  script << std::ifstream(e.input_file).rdbuf();
  EXPECT_NE(script.str().find("fix             grav mobile gravity " + exact(scene.gravity / S) + " vector"),
            std::string::npos)
      << script.str();
}

}  // namespace
}  // namespace tiltbox
