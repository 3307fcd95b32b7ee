#pragma once
// The settled arrangement of discs a tilt test starts from, and how it is made: dense
// frictionless deposition in the box, carving to the wedge, a slump with friction on.
#include <functional>
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/engine.h"
#include "core/scene.h"
#include "core/slope_geometry.h"

namespace tiltbox {

struct Packing {
  std::vector<Vec2> centre;   ///< m, box frame
  std::vector<double> radius; ///< m
  std::size_t size() const { return centre.size(); }
};

/// How near the scene's void ratio a preparation must come to have reached it (issue 4:
/// 0.201 within 0.005); result.json says whether it did.
constexpr double kVoidRatioTolerance = 0.005;

/// What the preparation reached, for result.json.
struct PackingReport {
  double target_void_ratio = 0.0;
  double void_ratio = 0.0;               ///< measured inside the wedge, one large diameter in from every boundary
  double deposition_friction = 0.0;      ///< the scene's packing.deposition_friction it was made with
  std::vector<std::size_t> count_per_size;
  std::vector<double> mass_fraction_per_size;  ///< reached; the scene asks for the weight fractions
  std::size_t deposited = 0;             ///< discs rained into the box
  std::size_t carved = 0;                ///< removed above the wedge surface
  std::size_t lost_in_slump = 0;         ///< left over the toe while settling
  /// Each settling stage: whether it came to rest (99th-percentile speed under its
  /// tolerance) or hit its time cap, its simulated time and the speeds it ended with.
  struct Stage {
    bool at_rest = false;
    double sim_time_s = 0.0, p99_speed_m_per_s = 0.0, max_speed_m_per_s = 0.0;
    nlohmann::json to_json() const;
  };
  Stage deposition, slump;
  double generation_wall_time_s = 0.0;
  double generation_sim_time_s = 0.0;
  bool from_cache = false;
  std::string source;                    ///< cache file or packing file
  nlohmann::json to_json() const;
};

/// "frictionless", or "friction 0.1": how a deposition is described in progress lines.
std::string describe_deposition_friction(double mu);

using EngineMaker = std::function<std::unique_ptr<Engine>()>;
using StatusSink = std::function<void(const std::string&)>;

struct SettleResult {
  double sim_time_s = 0.0;
  std::size_t removed = 0;
  bool at_rest = false;
  double p99_speed = 0.0, max_speed = 0.0;  ///< at the end
};

/// The discs a deposition starts from: radii for `solid_area` (m^2) of the size classes,
/// shuffled by `seed`, on a loose grid of `rows` rows `pitch` = 1.1 d_max apart across
/// [0, width], each jittered sideways within its column so no column stacks exactly.
struct LooseGrid {
  std::vector<DiscSpec> discs;
  double pitch = 0.0;
  std::size_t rows = 0;
};
LooseGrid loose_grid(const std::vector<SizeClass>& sizes, double solid_area, double width, std::uint64_t seed);

/// Steps until the discs are at rest (the 99th-percentile speed below `speed_tolerance`,
/// checked every 0.05 s) but at least `min_time_s` and at most `max_time_s`. Discs that
/// leave the box region (x outside [0, box.length] or y below 0, by more than `margin`)
/// are removed and counted; a non-finite position is a SimulationError.
SettleResult settle_until_at_rest(Engine& engine, const BoxSpec& box, double min_time_s, double max_time_s,
                                  double speed_tolerance, double margin, const std::string& stage,
                                  const StatusSink& status);

/// Builds the scene's wedge by deposition. Deterministic for a given scene, seed and build.
Packing generate_wedge_packing(const Scene& scene, const EngineMaker& make_engine, PackingReport& report,
                               const StatusSink& status = {});

/// Reads x, y, r rows (metres; comma or white-space separated; '#' comments; an optional
/// "x,y,r" header). Bad rows are InputErrors naming the file and line.
Packing read_packing_file(const std::string& file, const Scene& scene);
/// The same from a stream; `file` names it in messages.
Packing read_packing_stream(std::istream& in, const std::string& file, const Scene& scene);

/// Solid fraction of the discs inside the wedge below `surface`, inset by `inset` from the
/// floor, the end wall, the toe and the surface, by point sampling on a grid of `spacing`.
double measure_solid_fraction(const Packing& packing, const BoxSpec& box, const SurfaceLine& surface, double inset,
                              double spacing);

/// The active dynamic discs of a snapshot as a packing.
Packing packing_from(const DiscSnapshot& discs);

/// Number of discs per size class (nearest diameter).
std::vector<std::size_t> count_per_size(const Packing& packing, const std::vector<SizeClass>& sizes);

/// Fraction of the disc mass (area) per size class (nearest diameter).
std::vector<double> mass_fraction_per_size(const Packing& packing, const std::vector<SizeClass>& sizes);

/// Everything that defines a generated packing: the cache key.
nlohmann::json packing_key(const Scene& scene, const Engine& deposition_engine);

}  // namespace tiltbox
