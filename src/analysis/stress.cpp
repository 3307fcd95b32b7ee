#include "analysis/stress.h"

#include <cmath>

namespace tiltbox {

Vec2 contact_force_on_b(const Contact& c) {
  const Vec2 tangent(c.normal.y(), -c.normal.x());  // the normal turned by -90 deg (engine.h)
  return (c.normal_force - c.adhesion_force) * c.normal + c.tangential_force * tangent;
}

double axial_difference_deg(double a_deg, double b_deg) {
  double d = std::fmod(a_deg - b_deg, 180.0);
  if (d <= -90.0) d += 180.0;
  if (d > 90.0) d -= 180.0;
  return d;
}

void compute_principal(StressState& s) {
  const double sxx = s.sigma(0, 0), syy = s.sigma(1, 1);
  const double sxy = 0.5 * (s.sigma(0, 1) + s.sigma(1, 0));
  const double centre = 0.5 * (sxx + syy);
  const double radius = std::hypot(0.5 * (sxx - syy), sxy);
  s.sigma1 = centre + radius;
  s.sigma2 = centre - radius;
  // Mohr: the major axis lies at half the angle of (sxx - syy, 2 sxy) from x.
  s.sigma1_direction_deg = axial_difference_deg(rad_to_deg(0.5 * std::atan2(2.0 * sxy, sxx - syy)), 0.0);
}

StressState region_stress(const std::vector<Contact>& contacts, const DiscSnapshot& discs,
                          const std::function<bool(const Vec2&)>& inside, double area_m2, double rod_length) {
  StressState s;
  std::vector<std::uint8_t> in(discs.size(), 0);
  for (std::size_t i = 0; i < discs.size(); ++i) {
    in[i] = discs.active[i] && inside(discs.position[i]) ? 1 : 0;
    s.discs += in[i];
  }
  Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
  for (const Contact& c : contacts) {
    const Vec2 f_on_b = contact_force_on_b(c);
    const auto a = static_cast<std::size_t>(c.a);
    // Compression positive: sigma = -(1/V) sum (x_c - x_p) (f on p); for a, f = -f_on_b.
    if (in[a]) sum += (c.point - discs.position[a]) * f_on_b.transpose();
    if (c.b.kind == BodyRef::Kind::Disc) {
      const auto b = static_cast<std::size_t>(c.b.index);
      if (in[b]) sum -= (c.point - discs.position[b]) * f_on_b.transpose();
    }
  }
  s.sigma = sum / (area_m2 * rod_length);
  compute_principal(s);
  return s;
}

}  // namespace tiltbox
