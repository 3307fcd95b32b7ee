#pragma once
// A scene's settled packing and protocol as a LAMMPS data file and input script
// (pair_style gran/hooke/history in 2D), so a scene can move to LAMMPS and its MPI
// parallelism. Where the two models differ, docs/dem-engine.md says how.
#include <string>

#include "core/packing.h"
#include "core/scene.h"

namespace tiltbox {

/// The contact law as the dem engine runs it (per rod, after any stiffness scaling).
struct LammpsContactLaw {
  double time_step_s = 0.0;
  double kn = 0.0, ks = 0.0;        ///< N/m per rod
  double eta_n = 0.0, eta_s = 0.0;  ///< N s/m per rod
  double mu = 0.0;
  /// The dem engine's inertia scaling S: LAMMPS then integrates the same scaled equations
  /// (masses and inertias times S, gravity / S so the weight is the rod's, damping matched
  /// at the scaled mean pair). Without it LAMMPS would take the scaled model's long step
  /// with the true masses and blow up.
  double inertia_scale = 1.0;
  /// The neighbour list's skin, m: the dem engine's (skin_fraction of the smallest
  /// diameter), so both codes list the same pairs and rebuild at the same drift.
  double skin_m = 0.0;
};

struct LammpsExport {
  std::string data_file;   ///< written path
  std::string input_file;
  std::size_t mobile_discs = 0;
  std::size_t wall_discs = 0;
  double gamma_n = 0.0, gamma_t = 0.0;  ///< LAMMPS' mass-scaled damping, 1/s
};

/// Writes DIR/packing.data and DIR/in.tilt. `run_steps` > 0 replaces the tilt protocol by
/// a fixed number of steps at the initial angle (benchmarks).
LammpsExport export_lammps(const Scene& scene, const Packing& packing, const LammpsContactLaw& law,
                           const std::string& dir, long long run_steps = 0);

}  // namespace tiltbox
