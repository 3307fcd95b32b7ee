#pragma once
// The measurement cells of the paper's Fig. 6b, in coordinates of the settled slope
// surface: distance along it from the toe and depth below it, normal to it.
#include <vector>

#include "core/scene.h"
#include "core/slope_geometry.h"

namespace tiltbox {

/// Unit vectors of the settled surface in the box frame.
struct SlopeAxes {
  Vec2 upslope;  ///< along the surface, toe to crest
  Vec2 outward;  ///< normal to the surface, out of the slope
  explicit SlopeAxes(const SurfaceLine& surface);
};

struct SlopeCell {
  int column = 0, row = 0;  ///< column 0 nearest the toe, row 0 at the surface
  double along0 = 0.0, along1 = 0.0, depth0 = 0.0, depth1 = 0.0;  ///< m
  double area() const { return (along1 - along0) * (depth1 - depth0); }
  bool contains(const SurfaceLine& surface, const Vec2& p) const;
};

/// Columns of `cell_length_m` over `cells_along_m` centred on the slope, `rows` deep.
std::vector<SlopeCell> measurement_cells(const AnalysisSpec& spec, const SurfaceLine& surface, double box_length);

}  // namespace tiltbox
