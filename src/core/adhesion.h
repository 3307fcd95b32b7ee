#pragma once
// Capillary adhesion between discs (MODEL.md section 3, eqs. 9-10): an attracting force
// along the centre line, no moment, added to the contact forces every step. The law is
// engine-neutral; each engine finds the candidate pairs with its own neighbour search and
// asks this law for the force. Prepared packings are dry: adhesion is switched on only for
// the tilt test (adhesion during deposition would prop the packing open).
//
// Models (docs/scene-format.md, docs/adhesion.md):
//   constant  F = P_S for every pair touching or closer than the rupture distance (the
//             paper's runs: 0.2 N per rod for the moist rods).
//   toroidal  the paper's eq. 9 bridge: b = R (tan B + 1 - sec B), r = R (sec B - 1),
//             suction s = T (1/r - 1/b), F = s pi b^2 + 2 pi b T, with R the pair's
//             equivalent radius 2 r_i r_j / (r_i + r_j) (the radius of the equal pair with
//             the same Derjaguin force), constant up to the rupture distance.
//   willett   Willett et al. (2000), Langmuir 16, 9396: F = P_S / (1 + 1.05 S + 2.5 S^2),
//             S = gap sqrt(R / V), V the bridge volume, R as above; the bridge breaks at
//             the rupture distance (1 + theta / 2) V^(1/3) of Lian et al. (1993), J. Colloid
//             Interface Sci. 161, 138. P_S is the force at contact per rod.
#include <nlohmann/json.hpp>

namespace tiltbox {

class JsonReader;

/// Bonds of more than this many weights of the lightest disc (Scene::bond_to_smallest_weight)
/// are strong: there the engines' shortcuts that hold on A1, A2 (7.7 weights) and B1 have not
/// been shown to converge (Box2D's step, the dem engine's softened contacts; at B2's 25 both
/// moved the angle by degrees: docs/results-session23.md), and runs say so in their caveats.
inline constexpr double kStrongBondWeights = 10.0;

struct AdhesionLaw {
  enum class Model { None, Constant, Toroidal, Willett };
  Model model = Model::None;
  double force_N = 0.0;               ///< constant, willett: P_S per rod at contact
  double rupture_distance_m = 0.0;    ///< constant, toroidal: the largest gap a bridge spans
  double surface_tension_N_per_m = 0.0728;
  double retention_angle_deg = 30.0;  ///< toroidal: the water-retention angle B
  double bridge_volume_m3 = 0.0;      ///< willett
  double contact_angle_deg = 0.0;     ///< willett

  bool enabled() const { return model != Model::None; }
  /// The largest gap (surface to surface) at which the pair still attracts.
  double range() const;
  /// Attracting force per rod between discs of radii ri, rj at surface gap `gap` (< 0 when
  /// they overlap); 0 beyond the range.
  double force(double gap, double ri, double rj) const;
  /// The toroidal bridge's force for equivalent radius R (eq. 9).
  double toroidal_force(double R) const;

  static AdhesionLaw read(JsonReader& block);
  nlohmann::json to_json() const;
};

}  // namespace tiltbox
