#pragma once
// What a slope's reinforcement carries. For each rigid inclusion (a nail, a tape strip): the
// loads on it from the rods and walls, the internal forces along it (axial force, shear and
// bending moment at sections across its axis), and how far it has moved and turned since
// tilting began. A sheet that rides with the sliding layer carries little and turns with it;
// one that holds the layer is bent and sheared where the slip surface crosses it.
//
// The internal forces are the statics of a free body: at the section at s along the axis,
// the tip-side part (everything beyond s) transmits the sum of the external loads on it:
// every contact force at its contact point, every rolling couple, every disc's weight at
// its centre. A body that accelerates is out of balance by its mass times its acceleration,
// so the tip-side and head-side sums differ by that much; in a quasi-static tilt that is
// small, and `net_force_n` (all loads on the body together, zero for a body at rest) says
// how small. Engine-neutral: it reads the engine's contact list and a disc snapshot.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/engine.h"
#include "core/reinforcement.h"
#include "core/slope_geometry.h"

namespace tiltbox {

/// One rigid inclusion: its discs are first_disc .. first_disc + discs - 1.
struct InclusionRef {
  std::string kind;  ///< "nail" or "strip"
  int index = 0;     ///< within its kind, in the order built
  int first_disc = -1;
  std::size_t discs = 0;
  /// Unit axis when tilting began: a nail's from its outer end (the head) to its tip, a
  /// strip's the settled surface's upslope direction.
  Vec2 axis = Vec2::UnitX();
};

/// The inclusions of a built reinforcement, nails first (a toe block is fixed: not one).
std::vector<InclusionRef> inclusions_of(const ReinforcementReport& report, const SurfaceLine& start_surface);

/// Internal forces at one section across the axis, on the convention that the tip-side
/// part acts on the rest: axial > 0 is tension; shear is along the normal n (the current
/// axis turned by +90 deg); moment is counter-clockwise, about the section's centre.
struct SectionForces {
  double s_m = 0.0;      ///< along the axis from the first disc's centre
  double depth_m = 0.0;  ///< of the section's centre under the settled surface
  double axial_n = 0.0, shear_n = 0.0, moment_nm = 0.0;  ///< per rod
};

struct InclusionLoads {
  InclusionRef ref;
  std::size_t contacts = 0;          ///< touching contacts with anything outside it
  double sliding_fraction = 0.0;     ///< of those, at the Coulomb limit
  Vec2 contact_force_n = Vec2::Zero();  ///< sum of the contact forces on it, box frame, N per rod
  double axial_n = 0.0;              ///< contact_force_n along the current axis
  double normal_n = 0.0;             ///< and along its normal n
  double weight_n = 0.0;             ///< |m g| of the whole inclusion
  double net_force_n = 0.0;          ///< |contact forces + weight|: m |a|, zero at rest
  double max_tension_n = 0.0;        ///< largest axial force over the sections (0 if none is in tension)
  double max_compression_n = 0.0;    ///< largest compression, as a positive number (0 if none)
  double max_abs_shear_n = 0.0;
  double max_abs_moment_nm = 0.0;
  double max_moment_s_m = 0.0, max_moment_depth_m = 0.0;  ///< where |moment| peaks
  double displacement_m = 0.0;       ///< of its centre of mass since tilting began
  double rotation_deg = 0.0;         ///< counter-clockwise since tilting began
  std::vector<SectionForces> sections;
  nlohmann::json to_json() const;    ///< everything but the sections
};

/// The loads on `ref` in the state `now` (contacts `contacts`), with gravity `gravity`
/// (m/s^2, box frame) on its discs, compared with `start` for its motion. Internal forces
/// at `sections` - 1 sections evenly spaced between its end discs' centres (sections >= 2).
InclusionLoads inclusion_loads(const InclusionRef& ref, const std::vector<Contact>& contacts, const DiscSnapshot& now,
                               const DiscSnapshot& start, const Vec2& gravity, const SurfaceLine& start_surface,
                               int sections);

}  // namespace tiltbox
