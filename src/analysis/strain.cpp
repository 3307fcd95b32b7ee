#include "analysis/strain.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace tiltbox {

double nail_angle_of_axis_deg(double axis_to_surface_deg) {
  // A nail at angle t runs along cos t * upslope - sin t * outward: the axis at -t.
  double t = std::fmod(-axis_to_surface_deg, 180.0);
  if (t < 0.0) t += 180.0;
  return t >= 180.0 ? t - 180.0 : t;
}

std::optional<double> StrainMeasure::dilatancy_deg() const {
  const double gamma = shear_strain();
  if (!(gamma > 0.0)) return std::nullopt;
  return rad_to_deg(std::asin(std::clamp(volumetric_strain() / gamma, -1.0, 1.0)));
}

nlohmann::json StrainMeasure::to_json() const {
  const auto psi = dilatancy_deg();
  return {{"discs", discs},
          {"e_along", e_along},
          {"e_normal", e_normal},
          {"e_shear", e_shear},
          {"rotation_rad", rotation_rad},
          {"max_extension", max_extension},
          {"min_extension", min_extension},
          {"shear_strain", shear_strain()},
          {"volumetric_strain", volumetric_strain()},
          {"dilatancy_deg", psi ? nlohmann::json(*psi) : nlohmann::json()},
          {"extension_to_surface_deg", extension_to_surface_deg},
          {"extension_nail_angle_deg", extension_nail_angle_deg}};
}

std::optional<StrainMeasure> best_fit_strain(const std::vector<Vec2>& before, const std::vector<Vec2>& after,
                                             const SlopeAxes& axes) {
  const std::size_t n = before.size();
  if (n < 3 || after.size() != n) return std::nullopt;
  // Positions in the surface frame (along, outward), relative to the group's centroid.
  auto frame = [&](const Vec2& p) { return Eigen::Vector2d(p.dot(axes.upslope), p.dot(axes.outward)); };
  Eigen::Vector2d x_mean = Eigen::Vector2d::Zero(), u_mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    x_mean += frame(before[i]);
    u_mean += frame(after[i] - before[i]);
  }
  x_mean /= static_cast<double>(n);
  u_mean /= static_cast<double>(n);
  // Normal equations: L (sum dx dx^T) = sum du dx^T.
  Eigen::Matrix2d xx = Eigen::Matrix2d::Zero(), ux = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d dx = frame(before[i]) - x_mean, du = frame(after[i] - before[i]) - u_mean;
    xx += dx * dx.transpose();
    ux += du * dx.transpose();
  }
  // Collinear discs leave xx singular: its smaller eigenvalue against the larger says so.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spread(xx);
  if (!(spread.eigenvalues()(0) > 1e-9 * spread.eigenvalues()(1))) return std::nullopt;
  const Eigen::Matrix2d L = ux * xx.inverse();
  const Eigen::Matrix2d e = 0.5 * (L + L.transpose());

  StrainMeasure s;
  s.discs = n;
  s.e_along = e(0, 0);
  s.e_normal = e(1, 1);
  s.e_shear = e(0, 1);
  s.rotation_rad = 0.5 * (L(1, 0) - L(0, 1));
  const double centre = 0.5 * (e(0, 0) + e(1, 1));
  const double radius = std::hypot(0.5 * (e(0, 0) - e(1, 1)), e(0, 1));
  s.max_extension = centre + radius;
  s.min_extension = centre - radius;
  // The major axis of a symmetric 2x2 tensor: tan 2a = 2 e_an / (e_aa - e_nn).
  double axis = 0.5 * rad_to_deg(std::atan2(2.0 * e(0, 1), e(0, 0) - e(1, 1)));
  if (axis <= -90.0) axis += 180.0;
  s.extension_to_surface_deg = axis;
  s.extension_nail_angle_deg = nail_angle_of_axis_deg(axis);
  return s;
}

}  // namespace tiltbox
