#pragma once
// One tilting-box test on any engine: build the box and the discs, settle at the initial
// angle, measure the settled surface, then rotate gravity at the scene's rate while watching
// the surface discs, until shortly after failure or the maximum angle.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/engine.h"
#include "core/packing.h"
#include "core/reinforcement.h"
#include "core/slip_surface.h"
#include "core/slope_geometry.h"
#include "core/scene.h"

namespace tiltbox {

/// One row of the tilt history (series.csv).
struct TiltRecord {
  double time_s = 0.0;             ///< since tilting began
  double box_angle_deg = 0.0;
  double slope_angle_deg = 0.0;    ///< measured initial inclination + box tilt
  double watched_displacement_m = 0.0;  ///< the failure statistic
  double watched_max_displacement_m = 0.0;
  double kinetic_energy_j = 0.0;   ///< per rod-length slice, J
  std::size_t contacts = 0;
  std::size_t active_discs = 0;
  std::size_t removed_discs = 0;
  std::uint64_t steps = 0;
};

/// Contact statistics of a state, from the engine-neutral contact list.
struct ContactStatistics {
  std::size_t contacts = 0;          ///< touching, disc-disc and disc-wall
  double coordination = 0.0;         ///< mean contacts per dynamic disc
  double sliding_fraction = 0.0;     ///< of the contacts at the Coulomb limit
  double mean_overlap_m = 0.0;       ///< disc-disc pairs
  double max_overlap_m = 0.0;
  nlohmann::json to_json() const;
};

ContactStatistics contact_statistics(const Engine& engine, const DiscSnapshot& discs);

struct TiltResult {
  std::optional<double> failure_angle_deg;      ///< slope inclination at failure
  std::optional<double> failure_box_angle_deg;
  std::optional<double> creep_at_start_m_per_deg;  ///< growth over the first FailureSpec::creep_window_deg
  std::optional<double> creep_at_start_m_per_s;    ///< the same per second of tilting
  std::optional<double> runaway_angle_deg;      ///< slope inclination at run-away (FailureSpec)
  /// Failure within the first FailureSpec::creep_window_deg of tilting: the settled slope was
  /// already sliding, so failure_angle_deg is the slope it was settled at, an upper bound on
  /// its failure angle rather than a measurement of it.
  bool failed_as_tilt_began = false;
  double initial_slope_deg = 0.0;               ///< fitted on the settled surface
  double nominal_slope_deg = 0.0;
  double void_ratio_at_start = 0.0;
  std::vector<std::pair<double, std::optional<double>>> failure_angle_by_threshold;  ///< (m, deg)
  std::size_t particles = 0;                    ///< dynamic discs at the start of tilting
  std::size_t watched = 0;
  std::size_t removed = 0;                      ///< left over the toe, whole run
  std::size_t frozen = 0;                       ///< fixed below tilt.freeze_below_depth_m
  std::uint64_t checkpoints_written = 0;        ///< over the whole run, all processes
  nlohmann::json reinforcement = nlohmann::json::object();  ///< what build_reinforcement built
  std::optional<std::size_t> resumed_at_record; ///< set when this process resumed a checkpoint
  std::uint64_t steps = 0;
  double sim_time_s = 0.0;                      ///< settling + tilting
  double wall_time_s = 0.0;
  /// CPU time (user + system, every thread) of the same span: other jobs on a shared
  /// machine stretch the wall time, far less the CPU time.
  double cpu_time_s = 0.0;
  double final_box_angle_deg = 0.0;
  ContactStatistics contacts_at_start;          ///< when tilting begins
  ContactStatistics contacts_at_end;            ///< when the run stops
  SlipSurface slip_surface;                     ///< of the displacement field when the run stops
  /// With tilt.hold_slope_deg: the slope held and the watched displacement at the end of the hold.
  std::optional<double> hold_slope_deg, hold_displacement_m;
  nlohmann::json to_json() const;
};

/// The state behind a record, for observers that measure more than the record (analysis).
struct TiltFrame {
  enum class Moment { Start, Tilting, Failure, End };
  Moment moment = Moment::Tilting;  ///< Failure: the first record past the threshold
  const TiltRecord& record;
  const Engine& engine;
  const DiscSnapshot& now;
  const DiscSnapshot& start;        ///< when tilting began
  const SurfaceLine& surface;       ///< settled, at the start of tilting
  const ReinforcementReport& reinforcement;  ///< what build_reinforcement built (empty: none)
};

struct TiltHooks {
  std::function<void(const TiltRecord&)> on_record;  ///< every record interval
  std::function<void(const std::string&)> status;    ///< phase changes
  /// At the start of tilting, every record, the failure record and the last one (which may
  /// coincide: a frame is passed once, with its most specific moment). Unset: costs nothing.
  std::function<void(const TiltFrame&)> on_frame;
  /// The state of what watches the run through on_frame (the analysis recorder), carried
  /// in each checkpoint: save_observer's bytes are written with it, and load_observer gets
  /// them back (with the checkpoint's name, for messages) when a run resumes. Unset:
  /// nothing is carried.
  std::function<std::string()> save_observer;
  std::function<void(const std::string& bytes, const std::string& source)> load_observer;
};

/// Checkpoints of a tilt test. Every `every_deg` of box tilt (rounded to whole records)
/// the test's whole state goes to `file`, atomically, and the run continues on an engine
/// rebuilt from those bytes, exactly as a run resumed from the file continues: a run killed
/// at any moment and resumed ends bitwise the same as one never interrupted.
struct CheckpointPlan {
  double every_deg = 0.0;  ///< 0: no checkpoints
  std::string file;
  /// What the run is (scene after overrides, engine, settings): a checkpoint of another
  /// run is refused.
  std::string identity;
  struct Source {
    std::string bytes;
    std::string source;  ///< its file name, for messages
  };
  std::optional<Source> resume;  ///< a checkpoint to continue from
};

/// Builds the box walls, the discs of `packing` and the scene's reinforcement in `engine`,
/// friction on, gravity at the initial box angle: the model a tilt test starts from.
ReinforcementReport build_tilt_model(const Scene& scene, Engine& engine, const Packing& packing);

/// Runs the test. Throws SimulationError (with the step and disc) when the run goes
/// unstable; records already passed to on_record stay valid.
TiltResult run_tilt_test(const Scene& scene, Engine& engine, const Packing& packing, const TiltHooks& hooks,
                         DiscSnapshot* final_state = nullptr);

/// The same with checkpoints (and resumption): engines come from `make_engine`, a fresh one
/// for each checkpoint. Throws InputError for a checkpoint of another run or a corrupt one.
TiltResult run_tilt_test(const Scene& scene, const EngineMaker& make_engine, const Packing& packing,
                         const TiltHooks& hooks, const CheckpointPlan& plan, DiscSnapshot* final_state = nullptr);

}  // namespace tiltbox
