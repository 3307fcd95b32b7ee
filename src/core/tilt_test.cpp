#include "core/tilt_test.h"

#include <sys/resource.h>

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

// User + system CPU time of this process so far, every thread.
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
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
          {"failed_as_tilt_began", failed_as_tilt_began},
          {"creep_at_start_m_per_deg", opt(creep_at_start_m_per_deg)},
          {"creep_at_start_m_per_s", opt(creep_at_start_m_per_s)},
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
          {"cpu_time_s", cpu_time_s},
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
  engine.set_preparation_friction(std::nullopt);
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

// Every disc id a checkpoint lists (watched, frozen, removed) must be one of the rebuilt
// model's. Checked here, not when decoding: a settling checkpoint may already list frozen
// discs while its start snapshot, the only disc count the file holds, is still empty.
void check_disc_ids(const Checkpoint& c, std::size_t discs, const std::string& source) {
  const auto check = [&](const std::vector<int>& ids, const char* what) {
    for (int id : ids) {
      if (id < 0 || static_cast<std::size_t>(id) >= discs) {
        throw InputError(source, "", std::string("corrupt or incompatible checkpoint: a ") + what +
                                         " disc id out of range (" + std::to_string(id) + " of " +
                                         std::to_string(discs) + " discs)");
      }
    }
  };
  check(c.state.watched, "watched");
  check(c.state.frozen, "frozen");
  check(c.state.removed, "removed");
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
    check_disc_ids(c, e->disc_count(), source);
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

// One tilt test from its first step (or a checkpoint) to its result, phase by phase:
// start (or resume), settle, begin tilting, tilt, finish. Everything a checkpoint must
// carry lives in `st_`; the rest is derived from the scene.
class TiltRun {
 public:
  TiltRun(const Scene& scene, EngineSlot engine, const Packing& packing, const TiltHooks& hooks,
          const CheckpointPlan& plan)
      : scene_(scene),
        engine_(std::move(engine)),
        packing_(packing),
        hooks_(hooks),
        plan_(plan),
        schedule_(scene.tilt),
        d_max_(scene.largest_diameter()),
        dt_(engine_->time_step()),
        record_every_(std::max<std::uint64_t>(
            1, static_cast<std::uint64_t>(std::llround(scene.output.record_every_deg / schedule_.rate() / dt_)))),
        // Checkpoints fall on records while tilting and, while settling, as often in
        // simulated time (every_deg / rate): where they fall depends on the scene alone.
        checkpoint_every_records_(plan.every_deg > 0.0 ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(
                                                                                        plan.every_deg / scene.output.record_every_deg)))
                                                       : 0) {}

  TiltResult run(DiscSnapshot* final_state) {
    if (plan_.resume) {
      resume();
    } else {
      start();
    }
    if (st_.settling) {
      settle();
      begin_tilting();
    }
    tilt();
    return finish(final_state);
  }

 private:
  double wall_now() const {
    return wall_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }
  double cpu_now() const { return cpu_before_ + process_cpu_seconds() - cpu_start_; }

  // The kinetic energy can never honestly exceed the whole wedge falling the box height:
  // beyond that the integration is unstable, in settling as in tilting.
  double check_energy(const char* phase) const {
    const double e = kinetic_energy(snap_);
    if (!std::isfinite(e) || e > st_.potential_scale_j) {
      throw SimulationError("kinetic energy " + std::to_string(e) + " J exceeds the potential energy of the whole wedge " +
                            "falling the box height (" + std::to_string(st_.potential_scale_j) + " J) at step " +
                            std::to_string(engine_->steps_taken()) + " while " + phase +
                            ": the run is unstable (time step too large?)");
    }
    return e;
  }

  void remove_lost() {
    for (int id : remove_lost_discs(*engine_, snap_, scene_)) st_.removed.push_back(id);
  }

  void write_checkpoint() {
    st_.wall_time_s = wall_now();
    st_.cpu_time_s = cpu_now();
    ++st_.checkpoints_written;
    if (hooks_.save_observer) st_.observer_state = hooks_.save_observer();
    const std::string bytes = encode_checkpoint(plan_.identity, packing_, st_, *engine_);
    write_file_atomically(plan_.file, bytes);
    // Continue exactly as a run resumed from this file would.
    engine_.rebuild(scene_, packing_, decode_checkpoint(bytes, plan_.file), plan_.file);
    drive_sheets();
    if (hooks_.status) hooks_.status("checkpoint " + std::to_string(st_.checkpoints_written) + " written");
  }

  // A fresh model: build it, freeze the deep discs if asked, prepare the settling.
  void start() {
    reinforcement_ = build_tilt_model(scene_, *engine_, packing_);
    result_.reinforcement = reinforcement_.to_json();
    if (scene_.tilt.freeze_below_depth_m) {
      engine_->snapshot(snap_);
      std::vector<std::uint8_t> rigid(snap_.size(), 0);  // a nail or a strip moves as a whole: never frozen
      for (int id : reinforcement_.rigid_discs) rigid[static_cast<std::size_t>(id)] = 1;
      const SurfaceLine packed = fit_surface(snap_, 2.0 * d_max_, 2.0 * d_max_, scene_.box.length - 2.0 * d_max_);
      for (std::size_t i = 0; i < snap_.size(); ++i) {
        if (snap_.active[i] && !snap_.fixed[i] && !rigid[i] &&
            packed.depth_below(snap_.position[i]) > *scene_.tilt.freeze_below_depth_m) {
          engine_->fix_disc(static_cast<int>(i));
          st_.frozen.push_back(static_cast<int>(i));
        }
      }
    }
    if (hooks_.status) hooks_.status("settling " + std::to_string(packing_.size() - st_.frozen.size()) + " free discs");
    engine_->snapshot(snap_);
    for (std::size_t i = 0; i < snap_.size(); ++i) {
      st_.potential_scale_j += (snap_.active[i] && !snap_.fixed[i]) ? snap_.mass[i] : 0.0;
    }
    st_.potential_scale_j *= scene_.gravity * scene_.box.height;
    // Pushed nails go in first; the settling time proper follows once they are in.
    st_.settle_steps = reinforcement_.drive.steps + static_cast<std::uint64_t>(std::llround(scene_.tilt.settle_time_s / dt_));
    st_.settling = true;
    drive_sheets();
  }

  // Pushed nails are driven, kinematic, through the first drive.steps steps of the settling:
  // at the start, and again on an engine rebuilt from a checkpoint taken meanwhile.
  void drive_sheets() {
    const ReinforcementReport::Drive& d = reinforcement_.drive;
    if (!st_.settling || st_.settle_done >= d.steps) return;
    for (int id : d.bodies) engine_->set_body_velocity(id, d.velocity);
  }

  // Continue from a checkpoint: what was settled and tilted before is in its state.
  void resume() {
    const Checkpoint c = decode_checkpoint(plan_.resume->bytes, plan_.resume->source);
    if (c.identity != plan_.identity) {
      throw InputError(plan_.resume->source, "", "belongs to another run (scene, overrides, engine or settings differ)");
    }
    if (c.packing.centre != packing_.centre || c.packing.radius != packing_.radius) {
      throw InputError(plan_.resume->source, "", "was made from another packing than this run's");
    }
    reinforcement_ = engine_.rebuild(scene_, packing_, c, plan_.resume->source);
    result_.reinforcement = reinforcement_.to_json();
    st_ = c.state;
    drive_sheets();
    if (hooks_.load_observer) hooks_.load_observer(st_.observer_state, plan_.resume->source);
    wall_before_ = st_.wall_time_s;
    cpu_before_ = st_.cpu_time_s;
    result_.resumed_at_record = st_.angles.size();
    engine_->snapshot(snap_);
    if (hooks_.status) {
      hooks_.status(st_.settling ? "resumed settling at step " + std::to_string(st_.settle_done)
                                 : "resumed tilting at record " + std::to_string(st_.angles.size()));
    }
  }

  // Settle at the initial angle: the packing was made on another engine or read from a file.
  void settle() {
    const auto check_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(0.05 / dt_)));
    const std::uint64_t checkpoint_every_steps = checkpoint_every_records_ * record_every_;
    while (st_.settle_done < st_.settle_steps) {
      engine_->step();
      const std::uint64_t k = ++st_.settle_done;
      if (k == reinforcement_.drive.steps) {  // the pushed nails are in: free them
        for (int id : reinforcement_.drive.bodies) engine_->set_body_velocity(id, std::nullopt);
      }
      if (k % check_every == 0 || k == st_.settle_steps) {
        engine_->snapshot(snap_);
        remove_lost();
        check_energy("settling");
      }
      if (checkpoint_every_steps && k % checkpoint_every_steps == 0 && k < st_.settle_steps) write_checkpoint();
    }
    engine_->snapshot(snap_);
    st_.settling = false;
  }

  // The settled surface defines the initial inclination and the watched discs.
  void begin_tilting() {
    st_.nominal_slope_deg = nominal_surface(scene_).inclination_deg;
    st_.surface = fit_surface(snap_, 2.0 * d_max_, 2.0 * d_max_, scene_.box.length - 2.0 * d_max_);
    st_.initial_slope_deg = st_.surface.inclination_deg;
    const double depth = scene_.failure.watch_depth_m > 0.0 ? scene_.failure.watch_depth_m : d_max_;
    st_.watched =
        select_watched_discs(snap_, st_.surface, depth, scene_.failure.window_start_m, scene_.failure.window_end_m);
    if (st_.watched.empty()) throw SimulationError("no disc lies in the failure window near the surface");
    st_.watched_displacement.assign(st_.watched.size(), 0.0);
    st_.particles = count_active(snap_);
    st_.contacts_at_start = plain(contact_statistics(*engine_, snap_));
    st_.start = snap_;
    Packing slope = packing_from(snap_);
    for (int id : st_.frozen) {  // frozen discs are still part of the slope
      slope.centre.push_back(snap_.position[static_cast<std::size_t>(id)]);
      slope.radius.push_back(snap_.radius[static_cast<std::size_t>(id)]);
    }
    const double phi = measure_solid_fraction(slope, scene_.box, st_.surface, d_max_, scene_.smallest_diameter() / 6.0);
    st_.void_ratio_at_start = phi > 0.0 ? (1.0 - phi) / phi : 0.0;
    if (hooks_.on_frame) {
      TiltRecord rec;
      rec.box_angle_deg = schedule_.initial();
      rec.slope_angle_deg = st_.initial_slope_deg + rec.box_angle_deg;
      rec.contacts = engine_->touching_contact_count();
      rec.active_discs = static_cast<std::size_t>(st_.particles);
      rec.steps = engine_->steps_taken();
      hooks_.on_frame({TiltFrame::Moment::Start, rec, *engine_, snap_, st_.start, st_.surface, reinforcement_});
    }
    if (hooks_.status) hooks_.status("tilting, watching " + std::to_string(st_.watched.size()) + " surface discs");
  }

  // Rotate gravity at the scene's rate, a record every record_every_ steps, until shortly
  // after failure, the end of a hold, or the maximum angle.
  void tilt() {
    FailureDetector detector(scene_.failure, st_.watched, st_.start);
    detector.restore_displacements(st_.watched_displacement);
    double largest_threshold = scene_.failure.threshold_m;
    for (double t : scene_.failure.extra_thresholds_m) largest_threshold = std::max(largest_threshold, t);
    // A hold caps the box angle where the slope reaches the held inclination.
    const double hold_box = scene_.tilt.hold_slope_deg ? *scene_.tilt.hold_slope_deg - st_.initial_slope_deg : INFINITY;
    if (scene_.tilt.hold_slope_deg && hold_box < schedule_.initial()) {
      throw SimulationError("the held slope " + std::to_string(*scene_.tilt.hold_slope_deg) +
                            " deg lies below the settled slope at the initial box angle");
    }
    const double hold_until = scene_.tilt.hold_slope_deg
                                  ? std::min(schedule_.time_to_reach(std::min(hold_box, schedule_.maximum())), 1e9) +
                                        scene_.tilt.hold_time_s
                                  : INFINITY;
    auto box_angle = [&](double t) { return std::min(schedule_.box_angle_at(t), hold_box); };
    while (true) {
      for (std::uint64_t k = 0; k < record_every_; ++k) {
        ++st_.tilt_steps;
        engine_->set_gravity(gravity_in_box_frame(scene_.gravity, box_angle(static_cast<double>(st_.tilt_steps) * dt_)));
        engine_->step();
      }
      engine_->snapshot(snap_);
      remove_lost();
      TiltRecord rec;
      rec.time_s = static_cast<double>(st_.tilt_steps) * dt_;
      rec.box_angle_deg = box_angle(rec.time_s);
      rec.slope_angle_deg = st_.initial_slope_deg + rec.box_angle_deg;
      rec.watched_displacement_m = detector.measure(snap_);
      rec.watched_max_displacement_m = detector.last_max();
      rec.kinetic_energy_j = check_energy("tilting");
      rec.contacts = engine_->touching_contact_count();
      rec.active_discs = count_active(snap_);
      rec.removed_discs = st_.removed.size();
      rec.steps = engine_->steps_taken();
      st_.angles.push_back(rec.slope_angle_deg);
      st_.statistics.push_back(rec.watched_displacement_m);
      if (hooks_.on_record) hooks_.on_record(rec);

      bool failure_now = false;
      if (!st_.failure_box_angle_deg) {
        if (auto a = first_crossing(st_.angles, st_.statistics, scene_.failure.threshold_m)) {
          st_.failure_box_angle_deg = *a - st_.initial_slope_deg;
          failure_now = true;
        }
      }
      // Past failure: at least stop_after_deg beyond it and beyond the largest reported
      // threshold, so a slip that arrests (stick-slip) shows in the threshold sensitivity.
      // A hold runs to its end whatever happens: its displacement is the result.
      const bool past_failure = !scene_.tilt.hold_slope_deg && st_.failure_box_angle_deg &&
                                rec.box_angle_deg >= *st_.failure_box_angle_deg + scene_.failure.stop_after_deg &&
                                rec.watched_displacement_m >= largest_threshold;
      const bool hold_over = rec.time_s >= hold_until;
      if (hold_over) {
        result_.hold_slope_deg = rec.slope_angle_deg;
        result_.hold_displacement_m = rec.watched_displacement_m;
      }
      const bool last = past_failure || hold_over || rec.box_angle_deg >= schedule_.maximum();
      if (hooks_.on_frame) {
        const auto moment = failure_now ? TiltFrame::Moment::Failure
                                        : (last ? TiltFrame::Moment::End : TiltFrame::Moment::Tilting);
        hooks_.on_frame({moment, rec, *engine_, snap_, st_.start, st_.surface, reinforcement_});
      }
      if (last) {
        result_.final_box_angle_deg = rec.box_angle_deg;
        return;
      }
      if (checkpoint_every_records_ && st_.angles.size() % checkpoint_every_records_ == 0) {
        st_.watched_displacement = detector.displacements();
        write_checkpoint();
      }
    }
  }

  TiltResult finish(DiscSnapshot* final_state) {
    TiltResult& r = result_;
    r.initial_slope_deg = st_.initial_slope_deg;
    r.nominal_slope_deg = st_.nominal_slope_deg;
    r.void_ratio_at_start = st_.void_ratio_at_start;
    r.particles = static_cast<std::size_t>(st_.particles);
    r.watched = st_.watched.size();
    r.frozen = st_.frozen.size();
    r.contacts_at_start = from_plain(st_.contacts_at_start);
    if (st_.failure_box_angle_deg) {
      r.failure_box_angle_deg = st_.failure_box_angle_deg;
      r.failure_angle_deg = st_.initial_slope_deg + *st_.failure_box_angle_deg;
      r.failed_as_tilt_began =
          *st_.failure_box_angle_deg - scene_.tilt.initial_box_angle_deg <= scene_.failure.creep_window_deg;
    }
    std::vector<double> thresholds{scene_.failure.threshold_m};
    thresholds.insert(thresholds.end(), scene_.failure.extra_thresholds_m.begin(), scene_.failure.extra_thresholds_m.end());
    std::sort(thresholds.begin(), thresholds.end());
    for (double t : thresholds) r.failure_angle_by_threshold.emplace_back(t, first_crossing(st_.angles, st_.statistics, t));
    r.runaway_angle_deg =
        first_runaway(st_.angles, st_.statistics, scene_.failure.runaway_m_per_deg, scene_.failure.runaway_window_deg);
    r.creep_at_start_m_per_deg =
        initial_growth_rate(st_.initial_slope_deg + scene_.tilt.initial_box_angle_deg, st_.angles, st_.statistics,
                            scene_.failure.creep_window_deg);
    if (r.creep_at_start_m_per_deg) r.creep_at_start_m_per_s = *r.creep_at_start_m_per_deg * scene_.tilt.rate_deg_per_s;
    r.removed = st_.removed.size();
    r.contacts_at_end = contact_statistics(*engine_, snap_);
    r.slip_surface = find_slip_surface(st_.start, snap_, st_.surface, scene_.failure.slip_threshold_m, 0.05);
    r.steps = engine_->steps_taken();
    r.sim_time_s = static_cast<double>(st_.settle_steps + st_.tilt_steps) * dt_;
    r.wall_time_s = wall_now();
    r.cpu_time_s = cpu_now();
    r.checkpoints_written = st_.checkpoints_written;
    if (final_state) *final_state = snap_;
    return r;
  }

  const Scene& scene_;
  EngineSlot engine_;
  const Packing& packing_;
  const TiltHooks& hooks_;
  const CheckpointPlan& plan_;
  const TiltSchedule schedule_;
  const double d_max_, dt_;
  const std::uint64_t record_every_;            ///< steps per record while tilting
  const std::uint64_t checkpoint_every_records_;  ///< 0: no checkpoints
  const std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  double wall_before_ = 0.0;  ///< wall time of the processes before a resumed one
  const double cpu_start_ = process_cpu_seconds();
  double cpu_before_ = 0.0;
  TiltState st_;
  DiscSnapshot snap_;  ///< the latest state read back from the engine
  TiltResult result_;
  ReinforcementReport reinforcement_;  ///< of the model being run (ids are the same after a rebuild)
};

}  // namespace

TiltResult run_tilt_test(const Scene& scene, Engine& engine, const Packing& packing, const TiltHooks& hooks,
                         DiscSnapshot* final_state) {
  const CheckpointPlan none;
  return TiltRun(scene, EngineSlot(engine), packing, hooks, none).run(final_state);
}

TiltResult run_tilt_test(const Scene& scene, const EngineMaker& make_engine, const Packing& packing,
                         const TiltHooks& hooks, const CheckpointPlan& plan, DiscSnapshot* final_state) {
  if (plan.every_deg < 0.0 || (plan.every_deg > 0.0 && plan.file.empty())) {
    throw std::invalid_argument("run_tilt_test: checkpoints need a positive interval and a file");
  }
  return TiltRun(scene, EngineSlot(make_engine), packing, hooks, plan).run(final_state);
}

}  // namespace tiltbox
