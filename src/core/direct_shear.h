#pragma once
// The direct shear test of the rods, as a scene type ("kind": "direct_shear"): the
// calibration test of MODEL.md's material (the paper's rods: 22-24 deg by direct shear).
//
// Geometry (box frame, metres; docs/calibration.md has the drawing):
//   lower half  x in [0, W], y in [0, h]: floor plate and side walls, fixed;
//   upper half  x in [d, W + d], y from h up: side walls moving at the shear velocity,
//               d = shear displacement; flanges at y = h (one on the upper half's left
//               wall, one on the lower half's right wall) close the gaps the shear opens;
//   loading plate: a rigid row of the smallest discs on top, free, under a dead load so
//               the normal stress on the sample's top is the test's sigma_n.
// Measured on the shear plane y = h from the contacts that cross it (their branch vectors
// straddle the plane): traction over the overlap area (W - d) per rod length, so tau and
// sigma include the upper half's own weight; plus the horizontal force on the moving walls
// as a boundary check, and the plate's rise (dilation).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/packing.h"
#include "core/scene.h"

namespace tiltbox {

struct ShearBoxSpec {
  double width = 0.25;                 ///< W
  double half_height = 0.05;           ///< h: each half
  double side_wall_friction_deg = 0.0; ///< side walls and flanges (greased)
  double floor_friction_deg = 45.0;    ///< floor plate (a serrated plate: the sample must not slide on it)
};

struct ShearLoadingSpec {
  std::vector<double> normal_stress_Pa;    ///< one test per stress, each from the same packing
  double consolidation_time_s = 0.5;       ///< under the load, before shearing
  double shear_velocity_m_per_s = 0.005;   ///< of the upper half
  double max_displacement_m = 0.025;
};

struct DirectShearScene {
  Scene base;  ///< file, name, rod length, material, packing sizes and seed, engines block
  ShearBoxSpec box;
  ShearLoadingSpec loading;
  double record_every_m = 2.5e-4;  ///< shear-displacement interval of the curve's rows
  /// Full width of the moving average the peak is read from: a single row carries the
  /// stick-slip of a few contacts. In metres, so a finer grain is smoothed over more of its
  /// diameters unless its scene scales the window too (docs/calibration.md measures what
  /// scaling it does to shear-II, which keeps 2 mm: its fit was made there).
  double peak_window_m = 0.002;
  std::optional<std::pair<double, double>> reference_friction_deg;  ///< the rods' measured range
};

/// Whether a scene document asks for a direct shear test (top-level "kind").
bool is_direct_shear_document(const nlohmann::json& document);

/// Validates a direct shear scene (InputError with file and JSON path).
DirectShearScene read_direct_shear_scene(const nlohmann::json& document, const std::string& file);

/// One row of the curve; stresses are means over the interval since the previous row.
struct ShearRecord {
  double displacement_m = 0.0;
  double shear_stress_Pa = 0.0;   ///< on the shear plane
  double normal_stress_Pa = 0.0;  ///< on the shear plane (load plus the upper half's weight)
  double boundary_shear_stress_Pa = 0.0;  ///< from the moving walls' horizontal force
  double dilation_m = 0.0;        ///< rise of the loading plate since shearing began
  double mobilized_friction_deg() const;
};

struct ShearTestResult {
  double applied_normal_stress_Pa = 0.0;
  std::vector<ShearRecord> curve;
  double peak_friction_deg = 0.0;      ///< of the curve smoothed over the scene's peak window
  double peak_displacement_m = 0.0;
  /// The smoothed curve is highest within its last window: still rising (or climbing
  /// again) when the travel ends, so the peak is a lower bound.
  bool peak_at_end_of_travel = false;
  double residual_friction_deg = 0.0;  ///< mean over the last quarter of the displacement
  double max_dilation_m = 0.0;
  std::size_t discs = 0;
  std::uint64_t steps = 0;
  double wall_time_s = 0.0;
  nlohmann::json to_json() const;  ///< without the curve
};

struct DirectShearResult {
  std::vector<ShearTestResult> tests;
  Packing packing;
  PackingReport packing_report;
  double void_ratio = 0.0;  ///< of the sample, measured inside the box one large diameter from the walls
  /// Failure envelopes through the origin, tan(phi) = sum(tau sigma) / sum(sigma^2), over
  /// the tests' peak and residual states.
  double envelope_peak_deg = 0.0, envelope_residual_deg = 0.0;
};

/// Peak (the curve smoothed over +-`half_window_m` of displacement: single rows carry the
/// noise of a few force chains breaking), its displacement and whether it falls within
/// the last window; residual over the last quarter; the largest dilation. Fills those
/// fields of `test` from its curve.
void summarize_shear_curve(ShearTestResult& test, double record_every_m, double half_window_m);

/// Deposits the sample on `make_deposition_engine`'s engine (frictionless, as the tilt
/// scenes' packings, then trimmed to the box height 2h), then for each normal stress
/// consolidates and shears a copy of it on a fresh engine from `make_engine`.
DirectShearResult run_direct_shear(const DirectShearScene& scene, const EngineMaker& make_engine,
                                   const EngineMaker& make_deposition_engine, const StatusSink& status = {});

}  // namespace tiltbox
