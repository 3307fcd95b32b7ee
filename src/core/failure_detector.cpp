#include "core/failure_detector.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace tiltbox {

std::vector<int> select_watched_discs(const DiscSnapshot& discs, const SurfaceLine& surface, double depth,
                                      double window_start, double window_end) {
  std::vector<int> watched;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    if (!discs.active[i] || discs.fixed[i]) continue;
    const Vec2& p = discs.position[i];
    const double s = surface.along(p);
    if (s < window_start || s > window_end) continue;
    const double top_depth = surface.depth_below(p) - discs.radius[i];
    if (top_depth <= depth) watched.push_back(static_cast<int>(i));
  }
  return watched;
}

FailureDetector::FailureDetector(const FailureSpec& spec, std::vector<int> watched, const DiscSnapshot& at_tilt_start)
    : spec_(spec), watched_(std::move(watched)) {
  start_.reserve(watched_.size());
  for (int id : watched_) start_.push_back(at_tilt_start.position[static_cast<std::size_t>(id)]);
  displacement_.assign(watched_.size(), 0.0);
  scratch_.reserve(watched_.size());
}

double FailureDetector::measure(const DiscSnapshot& now) {
  last_max_ = 0.0;
  for (std::size_t k = 0; k < watched_.size(); ++k) {
    const auto id = static_cast<std::size_t>(watched_[k]);
    if (now.active[id]) displacement_[k] = (now.position[id] - start_[k]).norm();
    last_max_ = std::max(last_max_, displacement_[k]);
  }
  return displacement_statistic(spec_.statistic, displacement_, scratch_);
}

double displacement_statistic(FailureSpec::Statistic s, const std::vector<double>& values,
                              std::vector<double>& scratch) {
  if (values.empty()) return 0.0;
  switch (s) {
    case FailureSpec::Statistic::Mean:
      return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
    case FailureSpec::Statistic::Max:
      return *std::max_element(values.begin(), values.end());
    case FailureSpec::Statistic::Median:
    case FailureSpec::Statistic::P90: {
      scratch.assign(values.begin(), values.end());
      const double q = s == FailureSpec::Statistic::Median ? 0.5 : 0.9;
      const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(scratch.size() - 1)));
      std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(k), scratch.end());
      return scratch[k];
    }
  }
  return 0.0;
}

std::optional<double> first_crossing(const std::vector<double>& x, const std::vector<double>& y, double threshold) {
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (y[i] < threshold) continue;
    if (i == 0) return x[0];
    const double f = (threshold - y[i - 1]) / (y[i] - y[i - 1]);
    return x[i - 1] + f * (x[i] - x[i - 1]);
  }
  return std::nullopt;
}

std::optional<double> first_runaway(const std::vector<double>& x, const std::vector<double>& y, double rate,
                                    double window) {
  std::size_t j = 0;
  for (std::size_t i = 1; i < x.size() && i < y.size(); ++i) {
    while (j + 1 < i && x[j] < x[i] - window) ++j;
    if (x[i] > x[j] && (y[i] - y[j]) / (x[i] - x[j]) >= rate) return x[i];
  }
  return std::nullopt;
}

std::optional<double> initial_growth_rate(double x0, const std::vector<double>& x, const std::vector<double>& y,
                                          double window) {
  // Sums over the origin point (x0, 0) and the samples in the window, relative to x0.
  double n = 1.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  std::size_t inside = 0;
  for (std::size_t i = 0; i < x.size() && i < y.size() && x[i] <= x0 + window; ++i) {
    const double u = x[i] - x0;
    n += 1.0;
    sx += u;
    sy += y[i];
    sxx += u * u;
    sxy += u * y[i];
    ++inside;
  }
  const double denominator = n * sxx - sx * sx;
  if (inside < 2 || denominator <= 0.0) return std::nullopt;
  return (n * sxy - sx * sy) / denominator;
}

}  // namespace tiltbox
