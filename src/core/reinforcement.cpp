#include "core/reinforcement.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/errors.h"
#include "core/json_reader.h"

namespace tiltbox {
namespace {

// Distance from p to the rectangle [x0, x1] x [y0, y1] (0 inside).
double distance_to_box(const Vec2& p, double x0, double x1, double y0, double y1) {
  const double dx = std::max({x0 - p.x(), 0.0, p.x() - x1});
  const double dy = std::max({y0 - p.y(), 0.0, p.y() - y1});
  return std::hypot(dx, dy);
}

struct SurfaceFrame {
  Vec2 origin;   ///< the surface above x = 0
  Vec2 tangent;  ///< unit, upslope
  Vec2 inward;   ///< unit, normal to the surface, into the slope
  Vec2 at(double along) const { return origin + along * tangent; }
};

SurfaceFrame frame_of(const SurfaceLine& s) {
  const double a = deg_to_rad(s.inclination_deg);
  return {Vec2(0.0, s.height_at_toe), Vec2(std::cos(a), std::sin(a)), Vec2(std::sin(a), -std::cos(a))};
}

bool is_free_rod(const DiscSnapshot& s, std::size_t i) { return s.active[i] && !s.fixed[i]; }

}  // namespace

nlohmann::json ReinforcementReport::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  if (!strips.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const Strip& s : strips) list.push_back({{"along_m", {s.along_from_m, s.along_to_m}}, {"rods", s.rods}});
    j["tape_strips"] = list;
  }
  if (toe_block) {
    j["toe_block"] = {{"length_m", toe_block_length_m},
                      {"height_m", toe_block_height_m},
                      {"rods_removed", toe_block_rods_removed}};
  }
  if (!nails.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const Nail& n : nails) {
      list.push_back({{"head_along_m", n.head_along_m},
                      {"head_m", {n.head.x(), n.head.y()}},
                      {"tip_m", {n.tip.x(), n.tip.y()}},
                      {"discs", n.discs},
                      {"rods_removed", n.rods_removed}});
    }
    j["nails"] = list;
    if (drive.steps > 0) {
      j["nail_drive"] = {{"steps", drive.steps}, {"velocity_m_s", {drive.velocity.x(), drive.velocity.y()}}};
    }
  }
  return j;
}

std::vector<double> default_nail_positions(const ReinforcementSpec::Nails& nails, const SurfaceLine& surface,
                                           double surface_length, double margin) {
  const double a = deg_to_rad(surface.inclination_deg);
  // Straight down is the deepest any angle takes a nail: its embedment plus a margin.
  const double from = std::max(0.0, (nails.embedment_m + margin - surface.height_at_toe) / std::sin(a));
  // Lying along the surface upslope is the farthest towards the crest it can reach.
  const double to = surface_length - nails.length_m - margin;
  std::vector<double> positions;
  if (!(to > from)) return positions;
  for (int k = 0; k < nails.count; ++k) positions.push_back(from + (k + 0.5) * (to - from) / nails.count);
  return positions;
}

ReinforcementReport build_reinforcement(const Scene& scene, Engine& engine, const SurfaceLine& surface,
                                        double wall_friction) {
  ReinforcementReport report;
  const ReinforcementSpec& spec = scene.reinforcement;
  if (!spec.any()) return report;
  const SurfaceFrame f = frame_of(surface);
  const double surface_length = scene.box.length / std::cos(deg_to_rad(surface.inclination_deg));
  const double margin = 2.0 * scene.largest_diameter();
  DiscSnapshot s;
  engine.snapshot(s);

  // Toe block first: the rods inside it go, the block's faces become fixed walls.
  if (spec.toe_block) {
    const double L = spec.toe_block->length_m;
    const double H = spec.toe_block->height_m.value_or(surface.height_at(L));
    if (!(H > 0.0) || H > scene.box.height) {
      throw InputError(scene.file, "/reinforcement/toe_block", "the block's height " + std::to_string(H) +
                                                                   " m does not fit the box");
    }
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (is_free_rod(s, i) && distance_to_box(s.position[i], 0.0, L, 0.0, H) < s.radius[i]) {
        engine.remove_disc(static_cast<int>(i));
        s.active[i] = 0;
        ++report.toe_block_rods_removed;
      }
    }
    const double mu = spec.toe_block->friction_deg ? std::tan(deg_to_rad(*spec.toe_block->friction_deg)) : wall_friction;
    engine.add_segment({Vec2(0.0, 0.0), Vec2(0.0, H), mu});
    engine.add_segment({Vec2(0.0, H), Vec2(L, H), mu});
    engine.add_segment({Vec2(L, H), Vec2(L, 0.0), mu});
    report.toe_block = true;
    report.toe_block_length_m = L;
    report.toe_block_height_m = H;
  }

  // Nails: free rigid rows of discs. Removed: each is placed where it ends and the rods it
  // overlaps go. Pushed: each starts lifted out of the slope along its own axis (the rods
  // it would overlap there, poking above the fitted surface, go); the tilt run drives it
  // in (ReinforcementReport::Drive).
  if (spec.nails) {
    const ReinforcementSpec::Nails& n = *spec.nails;
    const bool push = n.insertion == ReinforcementSpec::Nails::Insertion::Push;
    std::vector<double> positions = n.positions_along_m;
    if (positions.empty()) {
      positions = default_nail_positions(n, surface, surface_length, margin);
      if (positions.empty()) {
        throw InputError(scene.file, "/reinforcement/nails", "the slope is too shallow or short for nails of this length");
      }
    }
    const double theta = deg_to_rad(n.angle_to_surface_deg);
    const Vec2 dir = std::cos(theta) * f.tangent + std::sin(theta) * f.inward;
    const double r_nail = 0.5 * n.thickness_m;
    if (!n.void_only && r_nail < engine.smallest_disc_radius() * (1.0 - 1e-9)) {
      throw InputError(scene.file, "/reinforcement/nails/thickness_m",
                       "a sheet " + format_number(n.thickness_m) + " m thick is thinner than the smallest rod (" +
                           format_number(2.0 * engine.smallest_disc_radius()) + " m), which fixes the " +
                           engine.name() + " engine's time step; run it on box2d, or make it at least that thick");
    }
    // A pushed sheet's tip starts one large rod clear of the fitted surface.
    const double travel = push ? n.embedment_m + scene.largest_diameter() : 0.0;
    for (std::size_t k = 0; k < positions.size(); ++k) {
      ReinforcementReport::Nail nail;
      nail.head_along_m = positions[k];
      nail.head = f.at(positions[k]);
      const Vec2 out = nail.head - (n.length_m - n.embedment_m) * dir;
      nail.tip = nail.head + n.embedment_m * dir;
      const Vec2 start_out = out - travel * dir, start_tip = nail.tip - travel * dir;
      for (const Vec2& end : {out, nail.tip, start_out}) {
        if (end.y() < r_nail || end.x() < r_nail || end.x() > scene.box.length - r_nail) {
          throw InputError(scene.file, "/reinforcement/nails",
                           "nail " + std::to_string(k) + " at " + std::to_string(positions[k]) + " m along the surface, " +
                               std::to_string(n.angle_to_surface_deg) + " deg, would reach out of the box to (" +
                               std::to_string(end.x()) + ", " + std::to_string(end.y()) + ") m");
        }
      }
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (!is_free_rod(s, i)) continue;
        if ((s.position[i] - closest_point_on_segment(s.position[i], start_out, start_tip)).norm() < s.radius[i] + r_nail) {
          engine.remove_disc(static_cast<int>(i));
          s.active[i] = 0;
          ++nail.rods_removed;
        }
      }
      if (n.void_only) {  // the control: the void without the sheet (no discs, first_disc -1)
        report.nails.push_back(nail);
        continue;
      }
      // Discs one radius apart: a sheet with a bumpy surface (its roughness), rubbing with
      // the rods' mu unless the scene makes it rougher (or smoother).
      RigidBodySpec body;
      if (n.friction_deg) body.friction = std::tan(deg_to_rad(*n.friction_deg));
      const auto intervals = static_cast<int>(std::ceil(n.length_m / r_nail));
      for (int m = 0; m <= intervals; ++m) {
        body.discs.push_back({start_out + (n.length_m * m / intervals) * dir, r_nail, false});
      }
      const int first = engine.add_rigid_body(body);
      for (int m = 0; m <= intervals; ++m) report.rigid_discs.push_back(first + m);
      nail.discs = body.discs.size();
      nail.first_disc = first;
      if (push) report.drive.bodies.push_back(first);
      report.nails.push_back(nail);
    }
    if (!report.drive.bodies.empty()) {
      // A speed that makes the travel a whole number of steps, so each sheet stops flush;
      // in the scene's seconds, which an engine that slows its dynamics (time_dilation)
      // stretches as it stretches the tilt.
      const double dt = engine.time_step();
      const double model_speed = n.insertion_speed_m_s / engine.time_dilation();
      report.drive.steps = static_cast<std::uint64_t>(std::ceil(travel / (model_speed * dt)));
      report.drive.velocity = (travel / (static_cast<double>(report.drive.steps) * dt)) * dir;
    }
  }

  // Tape strips from the crest side: each glues the rods of its band into a rigid cluster.
  if (spec.tape) {
    const ReinforcementSpec::Tape& t = *spec.tape;
    for (int k = 0; k < t.strips; ++k) {
      ReinforcementReport::Strip strip;
      strip.along_to_m = surface_length - k * (t.strip_length_m + t.gap_m);
      strip.along_from_m = strip.along_to_m - t.strip_length_m;
      RigidBodySpec body;
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (!is_free_rod(s, i)) continue;
        const Vec2& p = s.position[i];
        const double along = surface.along(p);
        if (surface.depth_below(p) <= t.depth_m && along >= strip.along_from_m && along < strip.along_to_m) {
          engine.remove_disc(static_cast<int>(i));
          s.active[i] = 0;
          body.discs.push_back({p, s.radius[i], false});
        }
      }
      strip.rods = body.discs.size();
      if (!body.discs.empty()) {
        const int first = engine.add_rigid_body(body);
        strip.first_disc = first;
        for (std::size_t m = 0; m < body.discs.size(); ++m) report.rigid_discs.push_back(first + static_cast<int>(m));
      }
      report.strips.push_back(strip);
    }
  }
  return report;
}

}  // namespace tiltbox
