#pragma once
// What the paper measures inside the slope (MODEL.md section 4), for one state of a run,
// from the engine-neutral contact list: stress, principal directions and mobilized
// friction per measurement cell (eqs. 12-13), and the fabric of the contact normals.
//
// Angles are measured in the frame of the settled surface (slope_cells.h):
//  - alpha, a contact normal's direction from the upslope surface direction, in [0, 180)
//    (normals have no sense): the rose M(alpha) of Fig. 6c.
//  - theta, the contact angle between a contact plane and the plane parallel to the
//    surface (Figs. 7-9), in [-90, 90): the angle of the normal, turned to point out of the
//    slope, from the outward surface normal, positive towards upslope. Shearing the slope
//    downhill presses contacts at positive theta together and opens those at negative theta.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/slope_cells.h"
#include "analysis/strain.h"
#include "analysis/stress.h"
#include "core/engine.h"

namespace tiltbox {

struct CellMeasure {
  SlopeCell cell;
  StressState stress;
  std::size_t contacts = 0;                 ///< disc-disc contacts whose point lies in the cell
  double sigma1_to_surface_deg = 0.0;       ///< sigma1 axis from the upslope surface direction
  double stress_ratio_surface_plane = 0.0;  ///< tau / sigma_n on the plane parallel to the surface
  std::optional<double> mobilized_friction_deg;  ///< eq. 13; none without contacts
  double mean_displacement_m = 0.0;         ///< of the discs in the cell, since tilting began
  /// Best-fit strain (strain.h) of the discs whose centres lay in the cell when tilting
  /// began, and of those in it at the state analysed before this one (none for the first).
  std::optional<StrainMeasure> strain_since_start, strain_increment;
};

/// One depth row of cells along the mid-slope (the paper's Fig. 6b: friction by depth).
struct RowMeasure {
  int row = 0;
  double depth0 = 0.0, depth1 = 0.0;
  std::optional<double> mean_mobilized_friction_deg;    ///< mean of the row's cells
  std::optional<double> pooled_mobilized_friction_deg;  ///< eq. 13 over all the row's contacts
  double sigma1_to_surface_deg = 0.0;                   ///< of the row's mean stress
  double mean_displacement_m = 0.0;                     ///< mean of the row's cells
  std::optional<StrainMeasure> strain_since_start, strain_increment;  ///< over the row's discs
};

/// Histograms over the analysed region's disc-disc contacts; bins of `bin_deg` from 0
/// (alpha) or from -90 (theta).
struct Fabric {
  double bin_deg = 10.0;
  std::vector<double> alpha_counts;  ///< M(alpha)
  std::vector<double> theta_counts;  ///< N(theta)
  /// tau / sigma_n on a plane at each theta bin centre, from the region's stress (Fig. 9).
  std::vector<double> theta_stress_ratio;
};

/// A contact's identity across states (its two bodies) and its contact angle.
struct KeyedAngle {
  std::uint64_t key;
  double theta_deg;
  bool operator<(const KeyedAngle& o) const { return key < o.key; }
};

struct StateAnalysis {
  std::string label;      ///< "start", "failure", or "tilt"
  double slope_deg = 0.0, box_deg = 0.0;
  std::vector<CellMeasure> cells;
  std::vector<RowMeasure> rows;
  std::vector<StressState> scene_regions;  ///< the scene's own regions, in its order
  StressState region;     ///< all cells together
  double region_sigma1_to_surface_deg = 0.0;
  std::optional<StrainMeasure> region_strain_since_start, region_strain_increment;  ///< all cells' discs
  Fabric fabric;
  /// Mean of the cells' phi_mo over the deformed cells (mean displacement >= the failure
  /// threshold), and F_S = tan(phi) / tan(that mean); none when no cell has deformed.
  std::optional<double> mean_mobilized_friction_deg;
  std::size_t deformed_cells = 0;
  std::optional<double> safety_factor;
  /// Same over the top row of cells, deformed or not (before failure nothing has deformed).
  std::optional<double> top_row_mobilized_friction_deg;
  std::vector<KeyedAngle> region_contacts;  ///< sorted by key, for contacts generated and lost
  nlohmann::json summary_json() const;
};

struct AnalysisInputs {
  const std::vector<Contact>& contacts;
  const DiscSnapshot& now;
  const DiscSnapshot& start;  ///< the same discs when tilting began
  const SurfaceLine& surface;
  double box_length = 0.0, rod_length = 0.0;
  double deformed_threshold_m = 0.0;
  /// The state analysed before this one, for the strain increment; none for the first.
  const DiscSnapshot* before = nullptr;
};

StateAnalysis analyse_state(const AnalysisSpec& spec, const AnalysisInputs& in);

/// The slid layer of a state: every cell of the band from the surface down to the slip
/// surface's maximum depth (at least the top row), the paper's "mean mobilized friction
/// within the deformed area" read off its friction-by-depth profile (Fig. 6b).
struct SlidLayer {
  double depth_m = 0.0;
  std::optional<double> mean_mobilized_friction_deg;  ///< eq. 13, mean of the layer's cells
  std::optional<double> safety_factor;                ///< F_S of that mean (the paper's)
  /// atan(tau / sigma_n) on planes parallel to the surface, from the cells' stress: a
  /// slope in equilibrium has exactly tan(slope) there.
  std::optional<double> stress_ratio_friction_deg;
  nlohmann::json to_json() const;
};
SlidLayer slid_layer(const StateAnalysis& state, double slip_depth_m, double internal_friction_deg);

/// Contact angle theta of a contact normal (degrees, [-90, 90)).
double contact_angle_deg(const Vec2& normal, const SlopeAxes& axes);
/// Direction alpha of a contact normal (degrees, [0, 180)).
double normal_direction_deg(const Vec2& normal, const SlopeAxes& axes);

/// Contacts of the region generated (in `now`, not `before`) and lost (the reverse),
/// binned by theta like Fabric::theta_counts: N_g(theta) and N_d(theta) of Fig. 8.
struct ContactTurnover {
  std::vector<double> generated, lost;
};
ContactTurnover contact_turnover(const std::vector<KeyedAngle>& before, const std::vector<KeyedAngle>& now,
                                 double bin_deg);

}  // namespace tiltbox
