#pragma once
// Failure = first visible movement of the surface rods: a displacement statistic of the
// watched discs (near the surface, inside a window along it), measured relative to the box
// from the start of tilting, passes a threshold. Engine-neutral.
#include <optional>
#include <vector>

#include "core/engine.h"
#include "core/scene.h"
#include "core/slope_geometry.h"

namespace tiltbox {

/// Discs whose top lies within `depth` of the surface (normal to it) and whose centre lies
/// within [window_start, window_end] along it.
std::vector<int> select_watched_discs(const DiscSnapshot& discs, const SurfaceLine& surface, double depth,
                                      double window_start, double window_end);

class FailureDetector {
 public:
  FailureDetector(const FailureSpec& spec, std::vector<int> watched, const DiscSnapshot& at_tilt_start);

  /// Displacement statistic of the watched discs now (a removed disc keeps its last value).
  double measure(const DiscSnapshot& now);
  double last_max() const { return last_max_; }
  const std::vector<int>& watched() const { return watched_; }
  /// The latest displacement per watched disc, and its restoration from a checkpoint.
  const std::vector<double>& displacements() const { return displacement_; }
  void restore_displacements(const std::vector<double>& d) { displacement_ = d; }

 private:
  FailureSpec spec_;
  std::vector<int> watched_;
  std::vector<Vec2> start_;
  std::vector<double> displacement_;  ///< per watched disc, latest
  std::vector<double> scratch_;
  double last_max_ = 0.0;
};

/// Statistic of a set of values (mean, median, 90th percentile, max); `scratch` avoids
/// allocation in the loop.
double displacement_statistic(FailureSpec::Statistic s, const std::vector<double>& values,
                              std::vector<double>& scratch);

/// First x at which y reaches `threshold`, interpolated linearly between samples.
std::optional<double> first_crossing(const std::vector<double>& x, const std::vector<double>& y, double threshold);

/// First x at which y has grown by at least `rate` per unit x over the last `window` of x:
/// (y[i] - y[j]) / (x[i] - x[j]) >= rate, j the first sample with x[j] >= x[i] - window
/// (and j < i). Samples in increasing x.
std::optional<double> first_runaway(const std::vector<double>& x, const std::vector<double>& y, double rate,
                                    double window);

/// Least-squares slope dy/dx of the samples with x <= x0 + window, fitted together with
/// the origin point (x0, 0): the statistic is zero where tilting began. Nothing when
/// fewer than two samples lie in the window.
std::optional<double> initial_growth_rate(double x0, const std::vector<double>& x, const std::vector<double>& y,
                                          double window);

}  // namespace tiltbox
