#pragma once
// PNG figures of a run (cairo): the pictures the paper shows (Figs. 6-10), drawn from the
// analysed states. Each function writes one file and throws std::runtime_error when it
// cannot.
#include <optional>
#include <string>
#include <vector>

#include "analysis/micromechanics.h"
#include "core/engine.h"
#include "core/slip_surface.h"
#include "core/slope_geometry.h"

namespace tiltbox {

struct BoxOutline {
  double length = 0.0, height = 0.0;
};

/// The slope with every disc coloured by its displacement since tilting began (Figs. 6a, 10),
/// and the slip surface's base points when given.
void draw_displacement_field(const std::string& path, const std::string& title, const DiscSnapshot& now,
                             const DiscSnapshot& start, const BoxOutline& box, const SurfaceLine& surface,
                             const SlipSurface* slip = nullptr);

/// Rose diagram of contact normal directions M(alpha) from the surface direction, with the
/// sigma1 axis (Fig. 6c).
void draw_rose(const std::string& path, const std::string& title, const Fabric& fabric, double sigma1_to_surface_deg);

struct LabelledHistogram {
  std::string label;
  std::vector<double> values;
};
/// Histograms over theta in [-90, 90) (bins of bin_deg), one line each (Figs. 7, 8).
void draw_theta_histograms(const std::string& path, const std::string& title, const std::string& y_label,
                           double bin_deg, const std::vector<LabelledHistogram>& series);

/// y against x with an optional vertical marker (the failure angle) and horizontal line
/// (the threshold).
void draw_curve(const std::string& path, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::vector<double>& x, const std::vector<double>& y,
                std::optional<double> x_marker, std::optional<double> y_line);

/// The measurement cells on the slope, coloured by mobilized friction, with the principal
/// stress axes (sigma1 long, sigma2 short, lengths by magnitude) at each cell centre.
void draw_stress_cells(const std::string& path, const std::string& title, const std::vector<CellMeasure>& cells,
                       const SurfaceLine& surface, const BoxOutline& box);

}  // namespace tiltbox
