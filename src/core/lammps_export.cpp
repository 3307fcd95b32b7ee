#include "core/lammps_export.h"

#include "core/errors.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/outputs.h"
#include "core/slope_geometry.h"

namespace tiltbox {
namespace {

// Collects the fixed discs of the scene's walls by building them on a recording engine:
// the same rows the engines get, without duplicating the layout rules.
class WallRecorder final : public Engine {
 public:
  std::vector<DiscSpec> discs;
  std::string name() const override { return "recorder"; }
  nlohmann::json settings() const override { return {}; }
  double time_step() const override { return 0.0; }
  int add_disc(const DiscSpec& d) override {
    discs.push_back(d);
    return static_cast<int>(discs.size() - 1);
  }
  int add_segment(const SegmentSpec&) override { return 0; }  // backing segments: see docs
  int add_rigid_body(const RigidBodySpec&) override { return 0; }  // walls have none
  void remove_disc(int) override {}
  void fix_disc(int) override {}
  void remove_segment(int) override {}
  void set_preparation_friction(std::optional<double>) override {}
  void set_gravity(const Vec2&) override {}
  void set_segment_velocity(int, const Vec2&) override {}
  void set_body_force(int, const Vec2&) override {}
  void set_body_velocity(int, std::optional<Vec2>) override {}
  void set_adhesion(const AdhesionLaw&) override {}
  void step() override {}
  std::uint64_t steps_taken() const override { return 0; }
  std::size_t disc_count() const override { return discs.size(); }
  void snapshot(DiscSnapshot&) const override {}
  void contacts(std::vector<Contact>&) const override {}
  std::size_t touching_contact_count() const override { return 0; }
  void save_state(BinaryWriter&) const override {}
  void load_state(BinaryReader&) override {}
};

}  // namespace

LammpsExport export_lammps(const Scene& scene, const Packing& packing, const LammpsContactLaw& law,
                           const std::string& dir, long long run_steps) {
  if (!(law.time_step_s > 0.0) || !(law.skin_m > 0.0) || !(law.inertia_scale >= 1.0)) {
    throw std::invalid_argument("export_lammps: the law needs a time step, a skin and an inertia scale >= 1");
  }
  if (scene.material.rolling_friction > 0.0) {
    // gran/hooke/history has no rolling resistance; pair granular's "rolling sds" has, but
    // with its own stiffness convention: not exported until that mapping is verified.
    throw InputError(scene.file, "/material", "rolling resistance (rolling_friction " +
                                                  std::to_string(scene.material.rolling_friction) +
                                                  ") has no counterpart in the exported gran/hooke/history model");
  }
  LammpsExport out;
  WallRecorder walls;
  build_box_walls(walls, scene.box, law.mu);
  out.mobile_discs = packing.size();
  out.wall_discs = walls.discs.size();

  // LAMMPS' atom_style sphere takes a density per atom and computes m = rho_file (4/3) pi r^3;
  // rho_file = 3 rho L / (4 r) makes that the rod's mass rho pi r^2 L.
  // With inertia scaling every mass is S times the rod's (LammpsContactLaw::inertia_scale).
  const double S = law.inertia_scale;
  auto density_for = [&](double r) { return S * 3.0 * scene.material.density * scene.rod_length / (4.0 * r); };
  double x_lo = -0.1, x_hi = scene.box.length + 0.1, y_lo = -0.1, y_hi = 2.0 * scene.box.height;
  std::ostringstream data;
  data << "LAMMPS data file: tiltbox scene " << scene.name << " (SI units, per rod of " << scene.rod_length
       << " m)\n\n"
       << packing.size() + walls.discs.size() << " atoms\n2 atom types\n\n"
       << exact(x_lo) << ' ' << exact(x_hi) << " xlo xhi\n"
       << exact(y_lo) << ' ' << exact(y_hi) << " ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
  long long id = 1;
  double mass_sum = 0.0, r_mean = 0.0;
  for (std::size_t i = 0; i < packing.size(); ++i, ++id) {
    const double r = packing.radius[i];
    data << id << " 1 " << exact(2.0 * r) << ' ' << exact(density_for(r)) << ' ' << exact(packing.centre[i].x())
         << ' ' << exact(packing.centre[i].y()) << " 0\n";
    mass_sum += S * scene.material.density * kPi * r * r * scene.rod_length;
    r_mean += r;
  }
  for (const DiscSpec& d : walls.discs) {
    data << id++ << " 2 " << exact(2.0 * d.radius) << ' ' << exact(density_for(d.radius)) << ' '
         << exact(d.position.x()) << ' ' << exact(d.position.y()) << " 0\n";
  }
  out.data_file = dir + "/packing.data";
  write_file_atomically(out.data_file, data.str());

  // LAMMPS scales its dashpots by the effective mass of each pair (F = m_eff gamma v); the
  // paper's are absolute (F = eta v). Matched at the mean disc pair: m_eff = m_mean / 2.
  const double m_eff = 0.5 * mass_sum / static_cast<double>(std::max<std::size_t>(1, packing.size()));
  out.gamma_n = law.eta_n / m_eff;
  out.gamma_t = law.eta_s / m_eff;

  const double dt = law.time_step_s;
  const long long settle = std::llround(scene.tilt.settle_time_s / dt);
  const long long tilt =
      std::llround((scene.tilt.max_box_angle_deg - scene.tilt.initial_box_angle_deg) / scene.tilt.rate_deg_per_s / dt);
  std::ostringstream in;
  in << "# tiltbox scene " << scene.name << " for LAMMPS: gran/hooke/history in 2D, SI units, per rod.\n"
     << "# Written by `tiltbox export --format lammps`; differences from tiltbox's dem engine: docs/dem-engine.md.\n"
     << "units           si\ndimension       2\nboundary        f f p\natom_style      sphere\n"
     << "comm_modify     vel yes\nnewton          off\n"
     << "read_data       packing.data\n"
     << "group           mobile type 1\ngroup           wall type 2\n"
     << "# Kn Kt gamma_n gamma_t xmu dampflag\n"
     << "pair_style      gran/hooke/history " << exact(law.kn) << ' ' << exact(law.ks) << ' ' << exact(out.gamma_n)
     << ' ' << exact(out.gamma_t) << ' ' << exact(law.mu) << " 1\n"
     << "pair_coeff      * *\n"
     << "neighbor        " << exact(law.skin_m) << " bin\n"
     << "neigh_modify    delay 0 every 1 check yes exclude type 2 2\n"
     << "timestep        " << exact(dt) << "\n"
     << "fix             integrate mobile nve/sphere disc\n"
     << "fix             plane all enforce2d\n"
     << "# Tilting: gravity turns in the box frame at the scene's rate after settling.\n"
     << "variable        a0 equal " << exact(scene.tilt.initial_box_angle_deg) << "\n"
     << "variable        rate equal " << exact(scene.tilt.rate_deg_per_s) << "\n"
     << "variable        settle equal " << settle << "\n"
     << "variable        angle equal v_a0+v_rate*dt*(step>v_settle)*(step-v_settle)\n"
     << "variable        gx equal -sin(v_angle*PI/180)\nvariable        gy equal -cos(v_angle*PI/180)\n"
     << "fix             grav mobile gravity " << exact(scene.gravity / S) << " vector v_gx v_gy 0.0\n"
     << "thermo_style    custom step time v_angle ke atoms\n";
  if (run_steps > 0) {
    in << "thermo          " << std::max<long long>(1, run_steps / 10) << "\nrun             " << run_steps << "\n";
  } else {
    in << "thermo          " << std::max<long long>(1, std::llround(0.05 / dt)) << "\n"
       << "dump            discs mobile custom " << std::max<long long>(1, std::llround(0.1 / dt))
       << " discs.*.txt id x y vx vy radius\n"
       << "run             " << settle + tilt << "\n";
  }
  out.input_file = dir + "/in.tilt";
  write_file_atomically(out.input_file, in.str());
  return out;
}

}  // namespace tiltbox
