#include "analysis/slope_cells.h"

#include <cmath>

namespace tiltbox {

SlopeAxes::SlopeAxes(const SurfaceLine& surface) {
  const double b = deg_to_rad(surface.inclination_deg);
  upslope = Vec2(std::cos(b), std::sin(b));
  outward = Vec2(-std::sin(b), std::cos(b));
}

bool SlopeCell::contains(const SurfaceLine& surface, const Vec2& p) const {
  const double s = surface.along(p), d = surface.depth_below(p);
  return s >= along0 && s < along1 && d >= depth0 && d < depth1;
}

std::vector<SlopeCell> measurement_cells(const AnalysisSpec& spec, const SurfaceLine& surface, double box_length) {
  const double slope_length = box_length / std::cos(deg_to_rad(surface.inclination_deg));
  const int columns = std::max(1, static_cast<int>(std::floor(spec.cells_along_m / spec.cell_length_m + 1e-9)));
  const double start = 0.5 * (slope_length - columns * spec.cell_length_m);
  std::vector<SlopeCell> cells;
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < columns; ++col) {
      SlopeCell c;
      c.column = col;
      c.row = row;
      c.along0 = start + col * spec.cell_length_m;
      c.along1 = c.along0 + spec.cell_length_m;
      c.depth0 = row * spec.cell_depth_m;
      c.depth1 = c.depth0 + spec.cell_depth_m;
      cells.push_back(c);
    }
  }
  return cells;
}

}  // namespace tiltbox
