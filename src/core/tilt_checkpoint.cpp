#include "core/tilt_checkpoint.h"

#include "core/binary_io.h"

namespace tiltbox {
namespace {

// The format's name and version; a file without it is not a tiltbox checkpoint, and one
// of another version is refused rather than misread.
constexpr char kMagic[] = "tiltbox-checkpoint-4";

}  // namespace

void put_snapshot(BinaryWriter& out, const DiscSnapshot& s) {
  out.put_vector(s.position);
  out.put_vector(s.velocity);
  out.put_vector(s.angular_velocity);
  out.put_vector(s.radius);
  out.put_vector(s.mass);
  out.put_vector(s.active);
  out.put_vector(s.fixed);
}

DiscSnapshot get_snapshot(BinaryReader& in) {
  DiscSnapshot s;
  s.position = in.get_vector<Vec2>();
  s.velocity = in.get_vector<Vec2>();
  s.angular_velocity = in.get_vector<double>();
  s.radius = in.get_vector<double>();
  s.mass = in.get_vector<double>();
  s.active = in.get_vector<std::uint8_t>();
  s.fixed = in.get_vector<std::uint8_t>();
  const std::size_t n = s.position.size();
  if (s.velocity.size() != n || s.angular_velocity.size() != n || s.radius.size() != n || s.mass.size() != n ||
      s.active.size() != n || s.fixed.size() != n) {
    in.fail("disc arrays of unequal length");
  }
  return s;
}

std::string encode_checkpoint(const std::string& identity, const Packing& packing, const TiltState& s,
                              const Engine& engine) {
  BinaryWriter out;
  out.put_string(kMagic);
  out.put_string(identity);
  out.put_vector(packing.centre);
  out.put_vector(packing.radius);

  out.put(static_cast<std::uint8_t>(s.settling));
  out.put(s.settle_done);
  out.put(s.initial_slope_deg);
  out.put(s.nominal_slope_deg);
  out.put(s.void_ratio_at_start);
  out.put(s.particles);
  out.put(s.contacts_at_start);
  out.put(s.surface.height_at_toe);
  out.put(s.surface.inclination_deg);
  put_snapshot(out, s.start);
  out.put_vector(s.watched);
  out.put_vector(s.frozen);
  out.put(s.potential_scale_j);
  out.put(s.settle_steps);
  out.put_vector(s.removed);
  out.put_vector(s.watched_displacement);
  out.put_vector(s.angles);
  out.put_vector(s.statistics);
  out.put(s.tilt_steps);
  out.put(static_cast<std::uint8_t>(s.failure_box_angle_deg.has_value()));
  out.put(s.failure_box_angle_deg.value_or(0.0));
  out.put(s.wall_time_s);
  out.put(s.cpu_time_s);
  out.put(s.checkpoints_written);
  out.put_string(s.observer_state);

  out.put_string(engine.name());
  BinaryWriter engine_out;
  engine.save_state(engine_out);
  out.put_string(engine_out.bytes());
  return out.bytes();
}

Checkpoint decode_checkpoint(const std::string& bytes, const std::string& source) {
  BinaryReader in(bytes, source);
  if (bytes.size() < sizeof(std::uint64_t) + sizeof(kMagic) - 1 || in.get_string() != kMagic) {
    in.fail("not a tiltbox checkpoint of this version (" + std::string(kMagic) + ")");
  }
  Checkpoint c;
  c.identity = in.get_string();
  c.packing.centre = in.get_vector<Vec2>();
  c.packing.radius = in.get_vector<double>();
  if (c.packing.centre.size() != c.packing.radius.size()) in.fail("a packing with unequal arrays");

  TiltState& s = c.state;
  s.settling = in.get<std::uint8_t>() != 0;
  s.settle_done = in.get<std::uint64_t>();
  s.initial_slope_deg = in.get<double>();
  s.nominal_slope_deg = in.get<double>();
  s.void_ratio_at_start = in.get<double>();
  s.particles = in.get<std::uint64_t>();
  s.contacts_at_start = in.get<TiltStartStatistics>();
  s.surface.height_at_toe = in.get<double>();
  s.surface.inclination_deg = in.get<double>();
  s.start = get_snapshot(in);
  s.watched = in.get_vector<int>();
  s.frozen = in.get_vector<int>();
  s.potential_scale_j = in.get<double>();
  s.settle_steps = in.get<std::uint64_t>();
  s.removed = in.get_vector<int>();
  s.watched_displacement = in.get_vector<double>();
  s.angles = in.get_vector<double>();
  s.statistics = in.get_vector<double>();
  s.tilt_steps = in.get<std::uint64_t>();
  const bool failed = in.get<std::uint8_t>() != 0;
  const double failure = in.get<double>();
  if (failed) s.failure_box_angle_deg = failure;
  s.wall_time_s = in.get<double>();
  s.cpu_time_s = in.get<double>();
  s.checkpoints_written = in.get<std::uint64_t>();
  s.observer_state = in.get_string();
  c.engine_name = in.get_string();
  c.engine_state = in.get_string();
  if (!in.at_end()) in.fail("bytes after the engine state");

  if (s.watched_displacement.size() != s.watched.size()) in.fail("a displacement per watched disc missing");
  if (s.angles.size() != s.statistics.size()) in.fail("records of unequal length");
  if (s.settle_done > s.settle_steps) in.fail("more settling done than the run has");
  return c;
}

}  // namespace tiltbox
