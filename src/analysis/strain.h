#pragma once
// The strain of a group of discs between two states, as the affine displacement field that
// fits their displacements best (least squares): u(x) = u0 + L (x - x0). Its symmetric
// part is the strain (small-strain measure of the group's deformation; for a slide it is
// the mean gradient across the group), its skew part the rotation.
//
// Why: the soil-nail literature puts the most effective inclusion along the soil's
// direction of greatest extension (Jewell and Wroth 1987, Geotechnique 37(1): a
// reinforcement works by carrying the tension the soil would otherwise strain into), not
// along sigma_3. In simple shear parallel to the surface with dilatancy angle psi that
// direction leans 45 + psi/2 deg from the surface, upslope into the slope; where the
// stress and strain axes are not coaxial the two predictions differ. Measuring it in the
// unreinforced slope tests the nail-angle study's optimum against both.
//
// Frame: the settled surface (slope_cells.h). Extension is positive (the opposite of the
// stress convention), so a dilating group has a positive volumetric strain.
#include <cstddef>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/slope_cells.h"

namespace tiltbox {

struct StrainMeasure {
  std::size_t discs = 0;
  double e_along = 0.0, e_normal = 0.0, e_shear = 0.0;  ///< tensor components, surface frame
  double rotation_rad = 0.0;                            ///< counter-clockwise, the skew part
  double max_extension = 0.0, min_extension = 0.0;      ///< principal strains, max >= min
  /// Axis of the greatest extension from the upslope surface direction, counter-clockwise,
  /// in (-90, 90]; the stress cells' convention for sigma1.
  double extension_to_surface_deg = 0.0;
  /// The same axis as a nail's installation angle: from the surface, upslope into the
  /// slope positive, in [0, 180) (90 = perpendicular; tiltbox's nails.angle_to_surface_deg).
  double extension_nail_angle_deg = 0.0;
  double shear_strain() const { return max_extension - min_extension; }      ///< engineering, gamma_max
  double volumetric_strain() const { return max_extension + min_extension; }  ///< > 0 dilates
  /// asin(volumetric / shear): the dilatancy angle of plane strain; none without shear.
  std::optional<double> dilatancy_deg() const;
  nlohmann::json to_json() const;
};

/// The best-fit strain of the discs whose positions were `before` and are `after` (the
/// same discs, in order). None for fewer than three discs or discs (nearly) on one line,
/// whose positions cannot fix a 2D gradient.
std::optional<StrainMeasure> best_fit_strain(const std::vector<Vec2>& before, const std::vector<Vec2>& after,
                                             const SlopeAxes& axes);

/// A nail's installation angle (upslope into the slope positive, [0, 180)) for an axis at
/// `axis_to_surface_deg` counter-clockwise from the upslope surface direction.
double nail_angle_of_axis_deg(double axis_to_surface_deg);

}  // namespace tiltbox
