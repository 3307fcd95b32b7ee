#pragma once
// A scene: everything that defines one tilting-box test, read and validated from JSON.
// Field-by-field documentation: docs/scene-format.md. All lengths in metres, angles in
// degrees, masses and forces per rod of length `rod_length`.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/adhesion.h"
#include "core/material.h"

namespace tiltbox {

/// One wall of the box. Rough walls are rows of fixed discs (geometric roughness that stops
/// the bottom layer rolling like a bearing); flat walls are segments with their own friction.
struct WallSpec {
  enum class Kind { Rough, Flat };
  Kind kind = Kind::Rough;
  double disc_diameter = 0.005;  ///< rough: diameter of the fixed discs, touching in a row
  double friction_deg = 16.0;    ///< flat: wall friction angle
};

struct BoxSpec {
  double length = 0.82;  ///< along the floor, toe (x = 0) to upslope end wall (x = length)
  double height = 0.30;  ///< of the end wall
  WallSpec floor;
  std::optional<WallSpec> upslope_wall;  ///< at x = length; absent = open
};

struct SizeClass {
  double diameter = 0.0;         ///< m
  double weight_fraction = 0.0;  ///< of the total rod mass; the fractions sum to 1
};

struct PackingSpec {
  enum class Region { Wedge, File };
  std::vector<SizeClass> sizes;
  double target_void_ratio = 0.201;
  /// Sliding friction of every contact while the discs are rained in (no rolling
  /// resistance): 0 packs as densely as discs can, more leaves the bed looser. The knob
  /// that brings the void ratio to target_void_ratio (tools/packing-density finds it).
  double deposition_friction = 0.0;
  std::uint64_t seed = 1;
  Region region = Region::Wedge;
  double crest_height = 0.26;     ///< wedge: surface height at the upslope wall
  std::string file;               ///< file: path of x,y,r rows (resolved against the scene's folder)
  double slump_time_s = 1.0;      ///< wedge: settling with friction after carving
};

struct TiltSpec {
  double initial_box_angle_deg = 0.0;
  double rate_deg_per_s = 1.0;
  double max_box_angle_deg = 60.0;
  double settle_time_s = 0.5;  ///< at the initial angle, with friction, before tilting starts
  /// Tilt only until the slope reaches this inclination, then hold it for hold_time_s and
  /// report the displacement (the paper's Fig. 11 adhesion sweep at a fixed 25 deg).
  std::optional<double> hold_slope_deg;
  double hold_time_s = 5.0;
  /// Discs whose centre lies deeper than this below the settled surface are fixed before
  /// settling: a shallow slide does not need the deep wedge to move (an economy whose
  /// error on the failure angle is measured in docs/economy.md). Absent: every disc moves.
  std::optional<double> freeze_below_depth_m;

  /// The same protocol in a time `factor` times slower (Engine::time_dilation): the rate
  /// divided, the settling and hold times multiplied; angles unchanged.
  TiltSpec slowed_by(double factor) const {
    TiltSpec slowed = *this;
    slowed.rate_deg_per_s /= factor;
    slowed.settle_time_s *= factor;
    slowed.hold_time_s *= factor;
    return slowed;
  }
};

struct FailureSpec {
  enum class Statistic { Mean, Median, P90, Max };
  double threshold_m = 0.001;       ///< displacement of the watched discs that marks failure
  double watch_depth_m = 0.0;       ///< discs whose top is this close to the surface; 0 = largest diameter
  double window_start_m = 0.05;     ///< along the surface from the toe
  double window_end_m = 0.81;
  Statistic statistic = Statistic::Mean;
  double stop_after_deg = 1.0;      ///< keep tilting this far past failure
  double slip_threshold_m = 0.002;  ///< a disc moved more than this at the end is in the slide (slip_surface.h)
  std::vector<double> extra_thresholds_m = {0.0005, 0.002, 0.005};  ///< reported for sensitivity
  /// The run-away angle, reported beside the failure angle: where the statistic first grows
  /// faster than `runaway_m_per_deg` per degree of tilt over the last `runaway_window_deg`.
  /// A displacement threshold also counts the slow creep before failure, which grows with
  /// the time a test takes; the onset of run-away sliding does not (docs/failure-criteria.md).
  double runaway_m_per_deg = 0.005;
  double runaway_window_deg = 0.2;
  /// The creep at the start of tilting, reported too: the statistic's growth per degree
  /// over the first `creep_window_deg` of tilt, long before failure. A bed at rest on its
  /// solver shows almost none; a bed that creeps from the start (an under-resolved solver,
  /// docs/failure-criteria.md) reaches the threshold by time rather than by angle.
  double creep_window_deg = 0.5;
};

struct OutputSpec {
  double record_every_deg = 0.02;  ///< series.csv row (and failure check) interval, in box tilt
  bool series = true;
  bool final_packing = false;      ///< write the discs at the end of the run as CSV
  bool pictures = false;           ///< PNG figures of the analysed states (needs `analysis`)
  bool vtk = false;                ///< ParaView .vtp files of discs and contacts per analysed state
  bool contacts_csv = false;       ///< the full contact list per analysed state
};

/// Micromechanics of the slope (MODEL.md section 4): stress, mobilized friction and fabric
/// in measurement cells along the surface, at the start of tilting, every `every_deg` of
/// box tilt, and at failure. Absent from a scene: nothing is measured and nothing costs.
struct AnalysisSpec {
  bool enabled = false;
  double every_deg = 0.0;          ///< 0: only at the start and at failure
  // The paper's cells (Fig. 6b): the mid-slope 0.60 m, one cell per 0.10 m, 9 mm deep rows.
  double cells_along_m = 0.60;     ///< centred on the slope's length
  double cell_length_m = 0.10;
  double cell_depth_m = 0.009;
  int rows = 6;
  double bin_deg = 10.0;           ///< fabric histogram bins
  double internal_friction_deg = 23.0;  ///< phi of F_S = tan phi / tan phi_mo (rods: 22-24 deg)
  /// Extra regions of the scene's own choosing (box frame rectangles), stress per state.
  struct Region {
    std::string name;
    double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;  ///< m
  };
  std::vector<Region> regions;
};

/// Slope stabilization (MODEL.md section 5, Table 3), built into the settled packing before
/// the tilt test settles it at its initial angle. Each measure is optional.
struct ReinforcementSpec {
  /// Surface tape strips, laid end to end from the crest side: every rod whose centre lies
  /// in a strip's band (`depth_m` under the surface, `strip_length_m` along it) is glued to
  /// the others of its strip into one rigid cluster; neighbouring strips are separate.
  struct Tape {
    int strips = 5;
    double strip_length_m = 0.15;
    double depth_m = 0.025;
    double gap_m = 0.0;  ///< between neighbouring strips
  };
  /// A rigid block fixed to the box at the toe, x in [0, length], y in [0, height]; the
  /// rods it displaces are removed (no gap is left: the slope settles against it).
  struct ToeBlock {
    double length_m = 0.04;
    std::optional<double> height_m;      ///< absent: flush with the surface at x = length
    std::optional<double> friction_deg;  ///< of its faces; absent: the box walls' (the rods' mu)
  };
  /// Thin rough sheets (nails): free rigid bodies, each a row of discs of the sheet's
  /// thickness at a spacing of one radius (a bumpy surface). The head lies on the surface
  /// at `positions_along_m`; the sheet runs into the slope at `angle_to_surface_deg` (90:
  /// perpendicular; below 90 it leans upslope into the slope, above 90 downslope).
  struct Nails {
    int count = 5;
    double length_m = 0.10;
    double embedment_m = 0.10;  ///< of the length, below the surface; the rest sticks out
    double angle_to_surface_deg = 90.0;
    double thickness_m = 0.0016;
    /// Of the sheet's contacts with the rods, its roughness beyond the bumps; absent: the
    /// rods' own mu.
    std::optional<double> friction_deg;
    /// A control: the rods the sheets displace are removed and no sheet goes in, so a run
    /// measures what the insertion's void does alone.
    bool void_only = false;
    /// How a sheet goes in. Remove: it is placed and the rods it overlaps are removed (a
    /// void the settling closes). Push: it starts just out of the slope along its own axis
    /// and is driven in at `insertion_speed_m_s` until its head is flush, pushing the rods
    /// aside as the lab's sheets did.
    enum class Insertion { Remove, Push };
    Insertion insertion = Insertion::Remove;
    double insertion_speed_m_s = 0.02;
    /// Absent: evenly spaced where every angle fits (reinforcement.h).
    std::vector<double> positions_along_m;
  };
  std::optional<Tape> tape;
  std::optional<ToeBlock> toe_block;
  std::optional<Nails> nails;
  bool any() const { return tape || toe_block || nails; }
};

struct Reference {
  std::string case_id;
  std::optional<std::pair<double, double>> experiment_deg;
  std::optional<double> paper_dem_deg;
};

struct Scene {
  std::string file;  ///< where it was read from (for messages)
  std::string dir;   ///< its folder, for relative paths
  std::string name;
  std::string description;
  double rod_length = 0.05;
  double gravity = 9.81;
  BoxSpec box;
  Material material;
  AdhesionLaw adhesion;  ///< moist rods; off when the scene has no `adhesion` block
  PackingSpec packing;
  TiltSpec tilt;
  FailureSpec failure;
  OutputSpec output;
  AnalysisSpec analysis;
  ReinforcementSpec reinforcement;
  Reference reference;
  /// The scene document, owned here so engine adapters can validate their own settings
  /// block (`/engines/NAME`) with the file and JSON path in their messages.
  std::shared_ptr<const nlohmann::json> document;

  double largest_diameter() const;
  double smallest_diameter() const;
  /// The adhesion between two touching discs of the smallest size, in weights of one such
  /// disc (0 without adhesion): how strongly the bonds dominate gravity where they matter
  /// most. A2's 0.2 N on 5 mm rods is 7.7; B2's 0.0667 N on 1.6 mm rods is 25.
  double bond_to_smallest_weight() const;
};

/// A command-line override of one scene value: a JSON pointer and a JSON value
/// ("/tilt/rate_deg_per_s=0.5", "/engines/box2d/time_step_s=5e-4", "/material=\"rods-paper\"").
struct SceneOverride {
  std::string pointer;
  nlohmann::json value;
  /// Parses "POINTER=VALUE"; VALUE is JSON, or a bare string when it is not valid JSON.
  static SceneOverride parse(const std::string& text);
};

/// Reads a file's JSON and applies the overrides (InputError for a bad file or pointer).
nlohmann::json load_document(const std::string& file, const std::vector<SceneOverride>& overrides = {});

class JsonReader;
/// Reads `/packing/sizes`: diameters and weight fractions summing to 1.
std::vector<SizeClass> read_size_classes(JsonReader sizes);

/// Loads and validates a scene, after applying the overrides; throws InputError naming the
/// file and JSON path.
Scene load_scene(const std::string& file, const std::vector<SceneOverride>& overrides = {});

/// Validates a scene already parsed (used by load_scene and by tests that build JSON in code).
Scene read_scene(const nlohmann::json& document, const std::string& file);

std::string to_string(FailureSpec::Statistic s);

}  // namespace tiltbox
