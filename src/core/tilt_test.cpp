#include "core/tilt_test.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/binary_io.h"
#include "core/errors.h"
#include "core/outputs.h"
#include "core/tilt_checkpoint.h"
#include "core/failure_detector.h"
#include "core/slope_geometry.h"
#include "core/tilt_protocol.h"

namespace tiltbox {
namespace {

// Removes discs that have left the box over the free toe; throws on discs that cannot be
// where they are (non-finite, far above or beyond the box): the mark of an unstable run.
std::vector<int> remove_lost_discs(Engine& engine, const DiscSnapshot& s, const Scene& scene) {
  const double margin = 2.0 * scene.largest_diameter();
  std::vector<int> removed;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || s.fixed[i]) continue;
    const Vec2& p = s.position[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(s.velocity[i].x()) ||
        !std::isfinite(s.velocity[i].y())) {
      throw SimulationError("disc " + std::to_string(i) + " has a non-finite state at step " +
                            std::to_string(engine.steps_taken()));
    }
    if (p.x() > scene.box.length + margin + 0.1 || p.y() > 2.0 * scene.box.height + 0.1 || p.y() < -1.0) {
      throw SimulationError("disc " + std::to_string(i) + " escaped the box to (" + std::to_string(p.x()) + ", " +
                            std::to_string(p.y()) + ") m at step " + std::to_string(engine.steps_taken()));
    }
    if (p.x() < -margin || (p.y() < -margin && p.x() < margin)) {  // left over the free toe
      engine.remove_disc(static_cast<int>(i));
      removed.push_back(static_cast<int>(i));
    } else if (p.y() < -margin) {
      throw SimulationError("disc " + std::to_string(i) + " fell through the floor to (" + std::to_string(p.x()) + ", " +
                            std::to_string(p.y()) + ") m at step " + std::to_string(engine.steps_taken()));
    }
  }
  return removed;
}

double kinetic_energy(const DiscSnapshot& s) {
  double e = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || s.fixed[i]) continue;
    // Rotational part of a solid disc: (1/2) (m r^2 / 2) w^2.
    e += 0.5 * s.mass[i] * s.velocity[i].squaredNorm() +
         0.25 * s.mass[i] * s.radius[i] * s.radius[i] * s.angular_velocity[i] * s.angular_velocity[i];
  }
  return e;
}

std::size_t count_active(const DiscSnapshot& s) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) n += (s.active[i] && !s.fixed[i]) ? 1 : 0;
  return n;
}

}  // namespace

nlohmann::json ContactStatistics::to_json() const {
  return {{"contacts", contacts},
          {"coordination", coordination},
          {"sliding_fraction", sliding_fraction},
          {"mean_overlap_m", mean_overlap_m},
          {"max_overlap_m", max_overlap_m}};
}

ContactStatistics contact_statistics(const Engine& engine, const DiscSnapshot& discs) {
  std::vector<Contact> list;
  engine.contacts(list);
  ContactStatistics s;
  std::size_t ends_on_dynamic = 0, sliding = 0, disc_pairs = 0;
  double overlap_sum = 0.0;
  for (const Contact& c : list) {
    ++s.contacts;
    sliding += c.sliding ? 1 : 0;
    const auto a = static_cast<std::size_t>(c.a);
    ends_on_dynamic += discs.fixed[a] ? 0 : 1;
    if (c.b.kind == BodyRef::Kind::Disc) {
      const auto b = static_cast<std::size_t>(c.b.index);
      ends_on_dynamic += discs.fixed[b] ? 0 : 1;
      const double overlap = discs.radius[a] + discs.radius[b] - c.branch.norm();
      overlap_sum += overlap;
      s.max_overlap_m = std::max(s.max_overlap_m, overlap);
      ++disc_pairs;
    }
  }
  const std::size_t dynamic = count_active(discs);
  s.coordination = dynamic ? static_cast<double>(ends_on_dynamic) / static_cast<double>(dynamic) : 0.0;
  s.sliding_fraction = s.contacts ? static_cast<double>(sliding) / static_cast<double>(s.contacts) : 0.0;
  s.mean_overlap_m = disc_pairs ? overlap_sum / static_cast<double>(disc_pairs) : 0.0;
  return s;
}

nlohmann::json TiltResult::to_json() const {
  nlohmann::json by_threshold = nlohmann::json::array();
  for (const auto& [t, a] : failure_angle_by_threshold) {
    by_threshold.push_back({{"threshold_m", t}, {"failure_angle_deg", a ? nlohmann::json(*a) : nlohmann::json()}});
  }
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  return {{"failure_angle_deg", opt(failure_angle_deg)},
          {"failure_box_angle_deg", opt(failure_box_angle_deg)},
          {"runaway_angle_deg", opt(runaway_angle_deg)},
          {"initial_slope_deg", initial_slope_deg},
          {"nominal_slope_deg", nominal_slope_deg},
          {"void_ratio", void_ratio_at_start},
          {"failure_angle_by_threshold", by_threshold},
          {"particles", particles},
          {"watched_discs", watched},
          {"removed_discs", removed},
          {"frozen_discs", frozen},
          {"checkpoints_written", checkpoints_written},
          {"reinforcement", reinforcement},
          {"resumed_at_record", resumed_at_record ? nlohmann::json(*resumed_at_record) : nlohmann::json()},
          {"steps", steps},
          {"sim_time_s", sim_time_s},
          {"wall_time_s", wall_time_s},
          {"final_box_angle_deg", final_box_angle_deg},
          {"contacts_at_start", contacts_at_start.to_json()},
          {"contacts_at_end", contacts_at_end.to_json()},
          {"slip_surface", slip_surface.to_json()},
          {"hold", hold_slope_deg ? nlohmann::json{{"slope_deg", *hold_slope_deg},
                                                   {"watched_displacement_m", opt(hold_displacement_m)}}
                                  : nlohmann::json()}};
}

ReinforcementReport build_tilt_model(const Scene& scene, Engine& engine, const Packing& packing) {
  const double wall_friction = scene.material.friction_coefficient();
  build_box_walls(engine, scene.box, wall_friction);
  for (std::size_t i = 0; i < packing.size(); ++i) engine.add_disc({packing.centre[i], packing.radius[i], false});
  ReinforcementReport reinforcement;
  if (scene.reinforcement.any()) {
    DiscSnapshot s;
    engine.snapshot(s);
    const double d_max = scene.largest_diameter();
    const SurfaceLine surface = fit_surface(s, 2.0 * d_max, 2.0 * d_max, scene.box.length - 2.0 * d_max);
    reinforcement = build_reinforcement(scene, engine, surface, wall_friction);
  }
  engine.set_friction_enabled(true);
  // Packings are prepared dry; the menisci form in the settled packing (adhesion.h).
  engine.set_adhesion(scene.adhesion);
  engine.set_gravity(gravity_in_box_frame(scene.gravity, scene.tilt.initial_box_angle_deg));
  return reinforcement;
}

namespace {

TiltStartStatistics plain(const ContactStatistics& c) {
  return {c.contacts, c.coordination, c.sliding_fraction, c.mean_overlap_m, c.max_overlap_m};
}
ContactStatistics from_plain(const TiltStartStatistics& c) {
  ContactStatistics s;
  s.contacts = static_cast<std::size_t>(c.contacts);
  s.coordination = c.coordination;
  s.sliding_fraction = c.sliding_fraction;
  s.mean_overlap_m = c.mean_overlap_m;
  s.max_overlap_m = c.max_overlap_m;
  return s;
}

// The engine of a run: the caller's, or (with checkpoints) one rebuilt from each checkpoint.
class EngineSlot {
 public:
  explicit EngineSlot(Engine& given) : current_(&given) {}
  explicit EngineSlot(const EngineMaker& make) : make_(&make), owned_(make()), current_(owned_.get()) {}
  Engine& operator*() const { return *current_; }
  Engine* operator->() const { return current_; }
  bool can_rebuild() const { return make_ != nullptr; }

  /// A fresh engine with the tilt model rebuilt by the calls that made the checkpointed
  /// one (build, freeze, removals), then the checkpoint's dynamic state.
  ReinforcementReport rebuild(const Scene& scene, const Packing& packing, const Checkpoint& c, const std::string& source) {
    if (!make_) throw std::logic_error("EngineSlot::rebuild: no engine maker");
    std::unique_ptr<Engine> e = (*make_)();
    if (e->name() != c.engine_name) {
      throw InputError(source, "", "was written by engine " + c.engine_name + ", not " + e->name());
    }
    ReinforcementReport reinforcement = build_tilt_model(scene, *e, packing);
    for (int id : c.state.frozen) e->fix_disc(id);
    for (int id : c.state.removed) e->remove_disc(id);
    BinaryReader in(c.engine_state, source);
    e->load_state(in);
    owned_ = std::move(e);
    current_ = owned_.get();
    return reinforcement;
  }

 private:
  const EngineMaker* make_ = nullptr;
  std::unique_ptr<Engine> owned_;
  Engine* current_ = nullptr;
};

TiltResult run(const Scene& scene, EngineSlot engine, const Packing& packing, const TiltHooks& hooks,
               const CheckpointPlan& plan, DiscSnapshot* final_state) {
  const auto wall_start = std::chrono::steady_clock::now();
  TiltResult result;
  TiltState st;
  const double d_max = scene.largest_diameter();
  const double dt = engine->time_step();
  const TiltSchedule schedule(scene.tilt);
  DiscSnapshot snap;

  auto check_energy = [&](const DiscSnapshot& s, const char* phase) {
    // The kinetic energy can never honestly exceed the whole wedge falling the box height:
    // beyond that the integration is unstable, in settling as in tilting.
    const double e = kinetic_energy(s);
    if (!std::isfinite(e) || e > st.potential_scale_j) {
      throw SimulationError("kinetic energy " + std::to_string(e) + " J exceeds the potential energy of the whole wedge " +
                            "falling the box height (" + std::to_string(st.potential_scale_j) + " J) at step " +
                            std::to_string(engine->steps_taken()) + " while " + phase +
                            ": the run is unstable (time step too large?)");
    }
    return e;
  };
  auto remove_lost = [&](const DiscSnapshot& s) {
    for (int id : remove_lost_discs(*engine, s, scene)) st.removed.push_back(id);
  };

  // Checkpoints fall on records while tilting and, while settling, as often in simulated
  // time (every_deg / rate), so where they fall depends on the scene alone, never on the
  // wall clock.
  const auto record_every = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(scene.output.record_every_deg / schedule.rate() / dt)));
  const auto checkpoint_every_records =
      plan.every_deg > 0.0
          ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(plan.every_deg / scene.output.record_every_deg)))
          : 0;
  const std::uint64_t checkpoint_every_settle_steps = checkpoint_every_records * record_every;
  double wall_before = 0.0;
  auto wall_now = [&] {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  auto write_checkpoint = [&] {
    st.wall_time_s = wall_now();
    ++st.checkpoints_written;
    const std::string bytes = encode_checkpoint(plan.identity, packing, st, *engine);
    write_file_atomically(plan.file, bytes);
    // Continue exactly as a run resumed from this file would.
    engine.rebuild(scene, packing, decode_checkpoint(bytes, plan.file), plan.file);
    if (hooks.status) hooks.status("checkpoint " + std::to_string(st.checkpoints_written) + " written");
  };

  if (plan.resume) {
    // Continue from a checkpoint: what was settled and tilted before is in its state.
    const Checkpoint c = decode_checkpoint(plan.resume->bytes, plan.resume->source);
    if (c.identity != plan.identity) {
      throw InputError(plan.resume->source, "", "belongs to another run (scene, overrides, engine or settings differ)");
    }
    if (c.packing.centre != packing.centre || c.packing.radius != packing.radius) {
      throw InputError(plan.resume->source, "", "was made from another packing than this run's");
    }
    result.reinforcement = engine.rebuild(scene, packing, c, plan.resume->source).to_json();
    st = c.state;
    wall_before = st.wall_time_s;
    result.resumed_at_record = st.angles.size();
    engine->snapshot(snap);
    if (hooks.status) {
      hooks.status(st.settling ? "resumed settling at step " + std::to_string(st.settle_done)
                               : "resumed tilting at record " + std::to_string(st.angles.size()));
    }
  } else {
    const ReinforcementReport reinforcement = build_tilt_model(scene, *engine, packing);
    result.reinforcement = reinforcement.to_json();
    if (scene.tilt.freeze_below_depth_m) {
      engine->snapshot(snap);
      std::vector<std::uint8_t> rigid(snap.size(), 0);  // a nail or a strip moves as a whole: never frozen
      for (int id : reinforcement.rigid_discs) rigid[static_cast<std::size_t>(id)] = 1;
      const SurfaceLine packed = fit_surface(snap, 2.0 * d_max, 2.0 * d_max, scene.box.length - 2.0 * d_max);
      for (std::size_t i = 0; i < snap.size(); ++i) {
        if (snap.active[i] && !snap.fixed[i] && !rigid[i] &&
            packed.depth_below(snap.position[i]) > *scene.tilt.freeze_below_depth_m) {
          engine->fix_disc(static_cast<int>(i));
          st.frozen.push_back(static_cast<int>(i));
        }
      }
    }
    if (hooks.status) hooks.status("settling " + std::to_string(packing.size() - st.frozen.size()) + " free discs");
    engine->snapshot(snap);
    for (std::size_t i = 0; i < snap.size(); ++i) {
      st.potential_scale_j += (snap.active[i] && !snap.fixed[i]) ? snap.mass[i] : 0.0;
    }
    st.potential_scale_j *= scene.gravity * scene.box.height;
    st.settle_steps = static_cast<std::uint64_t>(std::llround(scene.tilt.settle_time_s / dt));
    st.settling = true;
  }

  if (st.settling) {
    // Settle at the initial angle: the packing was made on another engine or read from a file.
    const auto check_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(0.05 / dt)));
    while (st.settle_done < st.settle_steps) {
      engine->step();
      const std::uint64_t k = ++st.settle_done;
      if (k % check_every == 0 || k == st.settle_steps) {
        engine->snapshot(snap);
        remove_lost(snap);
        check_energy(snap, "settling");
      }
      if (checkpoint_every_settle_steps && k % checkpoint_every_settle_steps == 0 && k < st.settle_steps) {
        write_checkpoint();
      }
    }
    engine->snapshot(snap);
    st.settling = false;

    // The settled surface defines the initial inclination and the watched discs.
    st.nominal_slope_deg = nominal_surface(scene).inclination_deg;
    st.surface = fit_surface(snap, 2.0 * d_max, 2.0 * d_max, scene.box.length - 2.0 * d_max);
    st.initial_slope_deg = st.surface.inclination_deg;
    const double depth = scene.failure.watch_depth_m > 0.0 ? scene.failure.watch_depth_m : d_max;
    st.watched = select_watched_discs(snap, st.surface, depth, scene.failure.window_start_m, scene.failure.window_end_m);
    if (st.watched.empty()) throw SimulationError("no disc lies in the failure window near the surface");
    st.watched_displacement.assign(st.watched.size(), 0.0);
    st.particles = count_active(snap);
    st.contacts_at_start = plain(contact_statistics(*engine, snap));
    st.start = snap;
    {
      Packing slope = packing_from(snap);
      for (int id : st.frozen) {
        slope.centre.push_back(snap.position[static_cast<std::size_t>(id)]);
        slope.radius.push_back(snap.radius[static_cast<std::size_t>(id)]);
      }
      const double phi = measure_solid_fraction(slope, scene.box, st.surface, d_max, scene.smallest_diameter() / 6.0);
      st.void_ratio_at_start = phi > 0.0 ? (1.0 - phi) / phi : 0.0;
    }
    if (hooks.on_frame) {
      TiltRecord rec;
      rec.box_angle_deg = schedule.initial();
      rec.slope_angle_deg = st.initial_slope_deg + rec.box_angle_deg;
      rec.contacts = engine->touching_contact_count();
      rec.active_discs = static_cast<std::size_t>(st.particles);
      rec.steps = engine->steps_taken();
      hooks.on_frame({TiltFrame::Moment::Start, rec, *engine, snap, st.start, st.surface});
    }
    if (hooks.status) hooks.status("tilting, watching " + std::to_string(st.watched.size()) + " surface discs");
  }
  const DiscSnapshot& start = st.start;
  FailureDetector detector(scene.failure, st.watched, start);
  detector.restore_displacements(st.watched_displacement);
  result.initial_slope_deg = st.initial_slope_deg;
  result.nominal_slope_deg = st.nominal_slope_deg;
  result.void_ratio_at_start = st.void_ratio_at_start;
  result.particles = static_cast<std::size_t>(st.particles);
  result.watched = st.watched.size();
  result.frozen = st.frozen.size();
  result.contacts_at_start = from_plain(st.contacts_at_start);

  // Tilt.
  double largest_threshold = scene.failure.threshold_m;
  for (double t : scene.failure.extra_thresholds_m) largest_threshold = std::max(largest_threshold, t);
  // A hold caps the box angle where the slope reaches the held inclination.
  const double hold_box = scene.tilt.hold_slope_deg ? *scene.tilt.hold_slope_deg - st.initial_slope_deg : INFINITY;
  if (scene.tilt.hold_slope_deg && hold_box < schedule.initial()) {
    throw SimulationError("the held slope " + std::to_string(*scene.tilt.hold_slope_deg) +
                          " deg lies below the settled slope at the initial box angle");
  }
  const double hold_until = scene.tilt.hold_slope_deg
                                ? std::min(schedule.time_to_reach(std::min(hold_box, schedule.maximum())), 1e9) +
                                      scene.tilt.hold_time_s
                                : INFINITY;
  auto box_angle = [&](double t) { return std::min(schedule.box_angle_at(t), hold_box); };
  while (true) {
    for (std::uint64_t k = 0; k < record_every; ++k) {
      ++st.tilt_steps;
      engine->set_gravity(gravity_in_box_frame(scene.gravity, box_angle(static_cast<double>(st.tilt_steps) * dt)));
      engine->step();
    }
    engine->snapshot(snap);
    remove_lost(snap);
    TiltRecord rec;
    rec.time_s = static_cast<double>(st.tilt_steps) * dt;
    rec.box_angle_deg = box_angle(rec.time_s);
    rec.slope_angle_deg = st.initial_slope_deg + rec.box_angle_deg;
    rec.watched_displacement_m = detector.measure(snap);
    rec.watched_max_displacement_m = detector.last_max();
    rec.kinetic_energy_j = check_energy(snap, "tilting");
    rec.contacts = engine->touching_contact_count();
    rec.active_discs = count_active(snap);
    rec.removed_discs = st.removed.size();
    rec.steps = engine->steps_taken();
    st.angles.push_back(rec.slope_angle_deg);
    st.statistics.push_back(rec.watched_displacement_m);
    if (hooks.on_record) hooks.on_record(rec);

    bool failure_now = false;
    if (!st.failure_box_angle_deg) {
      if (auto a = first_crossing(st.angles, st.statistics, scene.failure.threshold_m)) {
        st.failure_box_angle_deg = *a - st.initial_slope_deg;
        failure_now = true;
      }
    }
    // Past failure: at least stop_after_deg beyond it and beyond the largest reported
    // threshold, so a slip that arrests (stick-slip) shows in the threshold sensitivity.
    // A hold runs to its end whatever happens: its displacement is the result.
    const bool past_failure = !scene.tilt.hold_slope_deg && st.failure_box_angle_deg &&
                              rec.box_angle_deg >= *st.failure_box_angle_deg + scene.failure.stop_after_deg &&
                              rec.watched_displacement_m >= largest_threshold;
    const bool hold_over = rec.time_s >= hold_until;
    if (hold_over) {
      result.hold_slope_deg = rec.slope_angle_deg;
      result.hold_displacement_m = rec.watched_displacement_m;
    }
    const bool last = past_failure || hold_over || rec.box_angle_deg >= schedule.maximum();
    if (hooks.on_frame) {
      const auto moment = failure_now ? TiltFrame::Moment::Failure
                                      : (last ? TiltFrame::Moment::End : TiltFrame::Moment::Tilting);
      hooks.on_frame({moment, rec, *engine, snap, start, st.surface});
    }
    if (last) {
      result.final_box_angle_deg = rec.box_angle_deg;
      break;
    }
    if (checkpoint_every_records && st.angles.size() % checkpoint_every_records == 0) {
      st.watched_displacement = detector.displacements();
      write_checkpoint();
    }
  }

  if (st.failure_box_angle_deg) {
    result.failure_box_angle_deg = st.failure_box_angle_deg;
    result.failure_angle_deg = st.initial_slope_deg + *st.failure_box_angle_deg;
  }
  std::vector<double> thresholds{scene.failure.threshold_m};
  thresholds.insert(thresholds.end(), scene.failure.extra_thresholds_m.begin(), scene.failure.extra_thresholds_m.end());
  std::sort(thresholds.begin(), thresholds.end());
  for (double t : thresholds) result.failure_angle_by_threshold.emplace_back(t, first_crossing(st.angles, st.statistics, t));
  result.runaway_angle_deg =
      first_runaway(st.angles, st.statistics, scene.failure.runaway_m_per_deg, scene.failure.runaway_window_deg);

  result.removed = st.removed.size();
  result.contacts_at_end = contact_statistics(*engine, snap);
  result.slip_surface = find_slip_surface(start, snap, st.surface, scene.failure.slip_threshold_m, 0.05);
  result.steps = engine->steps_taken();
  result.sim_time_s = static_cast<double>(st.settle_steps + st.tilt_steps) * dt;
  result.wall_time_s = wall_now();
  result.checkpoints_written = st.checkpoints_written;
  if (final_state) *final_state = snap;
  return result;
}

}  // namespace

TiltResult run_tilt_test(const Scene& scene, Engine& engine, const Packing& packing, const TiltHooks& hooks,
                         DiscSnapshot* final_state) {
  return run(scene, EngineSlot(engine), packing, hooks, CheckpointPlan{}, final_state);
}

TiltResult run_tilt_test(const Scene& scene, const EngineMaker& make_engine, const Packing& packing,
                         const TiltHooks& hooks, const CheckpointPlan& plan, DiscSnapshot* final_state) {
  if (plan.every_deg < 0.0 || (plan.every_deg > 0.0 && plan.file.empty())) {
    throw std::invalid_argument("run_tilt_test: checkpoints need a positive interval and a file");
  }
  return run(scene, EngineSlot(make_engine), packing, hooks, plan, final_state);
}

}  // namespace tiltbox
