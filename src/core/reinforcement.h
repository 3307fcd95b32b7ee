#pragma once
// Builds a scene's slope stabilization (ReinforcementSpec, scene.h) into a tilt model whose
// rods are already in place: tape strips become rigid clusters of the rods they glue, a
// toe block becomes fixed wall segments with the rods inside it removed, and nails become
// free rigid rows of discs, either placed with the rods they displace removed or built
// lifted out of the slope for the tilt run to push in (Drive). Engine-neutral: it works
// through the Engine interface only, and it is deterministic, so a model rebuilt from a
// checkpoint gets the same ids.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/engine.h"
#include "core/scene.h"
#include "core/slope_geometry.h"

namespace tiltbox {

struct ReinforcementReport {
  struct Strip {
    double along_from_m = 0.0, along_to_m = 0.0;
    std::size_t rods = 0;
    int first_disc = -1;  ///< the cluster's discs are first_disc .. first_disc + rods - 1 (none: -1)
  };
  struct Nail {
    double head_along_m = 0.0;
    Vec2 head = Vec2::Zero(), tip = Vec2::Zero();  ///< on the surface, and the embedded end
    std::size_t discs = 0;
    std::size_t rods_removed = 0;
    int first_disc = -1;  ///< the sheet's discs are first_disc .. first_disc + discs - 1, outer end first
                          ///< (-1 and no discs for a void_only control)
  };
  std::vector<Strip> strips;
  std::vector<Nail> nails;
  /// Pushed nails: the tilt run drives these bodies at `velocity` for the first `steps`
  /// steps of its settling (kinematic), which brings each sheet's head flush, then frees them.
  struct Drive {
    std::vector<int> bodies;  ///< a disc id of each driven sheet
    Vec2 velocity = Vec2::Zero();
    std::uint64_t steps = 0;
  };
  Drive drive;
  bool toe_block = false;
  double toe_block_length_m = 0.0, toe_block_height_m = 0.0;
  std::size_t toe_block_rods_removed = 0;
  /// Ids of every disc that is part of a rigid cluster or nail (they cannot be frozen).
  std::vector<int> rigid_discs;
  nlohmann::json to_json() const;
};

/// Default nail positions along the surface (m from the toe), evenly spaced where a nail
/// of the spec fits at any angle: from where the slope is deep enough to take the whole
/// embedment straight down (plus two large rods) to one nail length below the crest.
std::vector<double> default_nail_positions(const ReinforcementSpec::Nails& nails, const SurfaceLine& surface,
                                           double surface_length, double margin);

/// Builds the scene's reinforcement into `engine` (its rods already added). `surface` is
/// the surface of the packing the rods came from. Throws InputError naming the scene when
/// a measure does not fit the box (a nail through the floor, a block taller than the box).
ReinforcementReport build_reinforcement(const Scene& scene, Engine& engine, const SurfaceLine& surface,
                                        double wall_friction);

}  // namespace tiltbox
