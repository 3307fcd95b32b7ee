#pragma once
// A tilt test's checkpoint: everything the test carries from one record to the next (the
// settled surface, the watched discs, the displacement history, which discs were removed
// or frozen) plus the engine's dynamic state, so a killed run can be continued where its
// last checkpoint left it. Engine-neutral: the engine writes its own part (Engine::save_state).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/binary_io.h"
#include "core/engine.h"
#include "core/packing.h"
#include "core/slope_geometry.h"

namespace tiltbox {

/// Contact statistics of a state (tilt_test.h), repeated here as plain numbers.
struct TiltStartStatistics {
  std::uint64_t contacts = 0;
  double coordination = 0.0, sliding_fraction = 0.0, mean_overlap_m = 0.0, max_overlap_m = 0.0;
};

struct TiltState {
  // Settling (before tilting): steps done of settle_steps.
  bool settling = false;
  std::uint64_t settle_done = 0;
  // Fixed when tilting begins.
  double initial_slope_deg = 0.0;
  double nominal_slope_deg = 0.0;
  double void_ratio_at_start = 0.0;
  std::uint64_t particles = 0;
  TiltStartStatistics contacts_at_start;
  SurfaceLine surface;
  DiscSnapshot start;              ///< the displacement field is measured from it
  std::vector<int> watched;        ///< the failure detector's discs
  std::vector<int> frozen;         ///< fixed by tilt.freeze_below_depth_m, before settling
  double potential_scale_j = 0.0;  ///< the kinetic-energy bound of the stability check
  std::uint64_t settle_steps = 0;
  // Changing from record to record.
  std::vector<int> removed;                    ///< in the order they left over the toe
  std::vector<double> watched_displacement;    ///< the detector's latest value per watched disc
  std::vector<double> angles, statistics;      ///< one per record: slope angle and failure statistic
  std::uint64_t tilt_steps = 0;
  std::optional<double> failure_box_angle_deg;
  double wall_time_s = 0.0;                    ///< spent before this state, all processes
  double cpu_time_s = 0.0;                     ///< the same in CPU time (user + system, all threads)
  std::uint64_t checkpoints_written = 0;
  std::string observer_state;                  ///< TiltHooks::save_observer's bytes, if set
};

struct Checkpoint {
  std::string identity;       ///< the run it belongs to (scene, overrides, engine, settings)
  Packing packing;            ///< the packing the model was built from
  TiltState state;
  std::string engine_name;
  std::string engine_state;   ///< Engine::save_state's bytes
};

/// A disc snapshot as checkpoint bytes, and back (an InputError if the arrays disagree).
void put_snapshot(BinaryWriter& out, const DiscSnapshot& snapshot);
DiscSnapshot get_snapshot(BinaryReader& in);

/// The bytes of a checkpoint of `engine` in `state`.
std::string encode_checkpoint(const std::string& identity, const Packing& packing, const TiltState& state,
                              const Engine& engine);
/// Reads a checkpoint; a short, corrupt or foreign file is an InputError naming `source`.
/// Its disc ids are checked when a model is rebuilt from it (tilt_test.cpp): only the model
/// knows how many discs it has (the packing's, a nail's or a strip's).
Checkpoint decode_checkpoint(const std::string& bytes, const std::string& source);

}  // namespace tiltbox
