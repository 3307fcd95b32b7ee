#pragma once
// Average stress in a region from contact forces, the paper's eq. 12
// (sigma_ij = (1/V) sum l_i F_j), in the Love-Weber form that also holds at walls: every
// disc whose centre lies in the region contributes, for each of its contacts, the vector
// from its centre to the contact point times the force on it. For a contact between two
// discs inside the region the two halves add up to the whole branch vector l of eq. 12.
// Compression is positive (soil mechanics); V = area x rod length, as forces are per rod.
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "core/engine.h"

namespace tiltbox {

/// The whole force on contact side b from side a (N per rod): normal, tangential, and the
/// capillary pull that acts against the normal force.
Vec2 contact_force_on_b(const Contact& c);

struct StressState {
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();  ///< Pa, box frame, compression > 0
  std::size_t discs = 0;                           ///< disc centres in the region
  double sigma1 = 0.0, sigma2 = 0.0;               ///< principal stresses, sigma1 >= sigma2
  double sigma1_direction_deg = 0.0;               ///< axis of sigma1 from +x (box frame), in (-90, 90]
  /// Normal and shear stress on a plane with unit normal `n`; the shear is along `t`.
  double normal_on(const Vec2& n) const { return n.dot(sigma * n); }
  double shear_on(const Vec2& n, const Vec2& t) const { return t.dot(sigma * n); }
};

/// Stress in the region `inside` (a test on disc centres) of area `area_m2`.
StressState region_stress(const std::vector<Contact>& contacts, const DiscSnapshot& discs,
                          const std::function<bool(const Vec2&)>& inside, double area_m2, double rod_length);

/// Fills the principal values and direction from `sigma` (its symmetric part).
void compute_principal(StressState& s);

/// Axial angle a - b folded into (-90, 90] degrees (directions without a sense).
double axial_difference_deg(double a_deg, double b_deg);

}  // namespace tiltbox
