#include "analysis/reinforcement_loads.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/stress.h"

namespace tiltbox {
namespace {

// One external load on an inclusion: a force at a point and a pure couple.
struct Load {
  Vec2 point = Vec2::Zero();
  Vec2 force = Vec2::Zero();
  double couple = 0.0;  ///< N m per rod, counter-clockwise
  double s = 0.0;       ///< the point's position along the current axis
};

Vec2 turned(const Vec2& v, double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

}  // namespace

std::vector<InclusionRef> inclusions_of(const ReinforcementReport& report, const SurfaceLine& start_surface) {
  std::vector<InclusionRef> out;
  for (std::size_t k = 0; k < report.nails.size(); ++k) {
    const ReinforcementReport::Nail& n = report.nails[k];
    if (n.first_disc < 0 || n.discs == 0) continue;  // a void_only control puts no sheet in
    out.push_back({"nail", static_cast<int>(k), n.first_disc, n.discs, (n.tip - n.head).normalized()});
  }
  const double a = deg_to_rad(start_surface.inclination_deg);
  for (std::size_t k = 0; k < report.strips.size(); ++k) {
    const ReinforcementReport::Strip& s = report.strips[k];
    if (s.first_disc < 0 || s.rods == 0) continue;  // a strip over no rods is no body
    out.push_back({"strip", static_cast<int>(k), s.first_disc, s.rods, Vec2(std::cos(a), std::sin(a))});
  }
  return out;
}

nlohmann::json InclusionLoads::to_json() const {
  return {{"kind", ref.kind},
          {"index", ref.index},
          {"contacts", contacts},
          {"sliding_fraction", sliding_fraction},
          {"contact_force_n", {contact_force_n.x(), contact_force_n.y()}},
          {"axial_n", axial_n},
          {"normal_n", normal_n},
          {"weight_n", weight_n},
          {"net_force_n", net_force_n},
          {"max_tension_n", max_tension_n},
          {"max_compression_n", max_compression_n},
          {"max_abs_shear_n", max_abs_shear_n},
          {"max_abs_moment_nm", max_abs_moment_nm},
          {"max_moment_s_m", max_moment_s_m},
          {"max_moment_depth_m", max_moment_depth_m},
          {"displacement_m", displacement_m},
          {"rotation_deg", rotation_deg}};
}

InclusionLoads inclusion_loads(const InclusionRef& ref, const std::vector<Contact>& contacts, const DiscSnapshot& now,
                               const DiscSnapshot& start, const Vec2& gravity, const SurfaceLine& start_surface,
                               int sections) {
  if (sections < 2) throw std::invalid_argument("inclusion_loads: at least 2 sections");
  if (ref.first_disc < 0 || ref.discs == 0 || ref.first_disc + ref.discs > now.size() || now.size() != start.size()) {
    throw std::invalid_argument("inclusion_loads: the inclusion's discs are not in the snapshot");
  }
  const auto first = static_cast<std::size_t>(ref.first_disc);
  const auto member = [&](int id) { return id >= ref.first_disc && static_cast<std::size_t>(id) < first + ref.discs; };

  // Its end discs along the axis it had when tilting began; the body is rigid, so they stay
  // its ends, and the turn of the line between them is the body's rotation.
  std::size_t lo = first, hi = first;
  for (std::size_t i = first; i < first + ref.discs; ++i) {
    const double p = ref.axis.dot(start.position[i]);
    if (p < ref.axis.dot(start.position[lo])) lo = i;
    if (p > ref.axis.dot(start.position[hi])) hi = i;
  }
  InclusionLoads out;
  out.ref = ref;
  const Vec2 chord0 = start.position[hi] - start.position[lo], chord = now.position[hi] - now.position[lo];
  const double rotation = std::atan2(cross(chord0, chord), chord0.dot(chord));
  out.rotation_deg = rad_to_deg(rotation);
  const Vec2 t = turned(ref.axis, rotation), n(-t.y(), t.x());
  const Vec2 origin = now.position[lo];
  const double length = t.dot(now.position[hi] - origin);

  std::vector<Load> loads;
  double mass = 0.0;
  Vec2 moved = Vec2::Zero();
  for (std::size_t i = first; i < first + ref.discs; ++i) {
    loads.push_back({now.position[i], now.mass[i] * gravity, 0.0, t.dot(now.position[i] - origin)});
    mass += now.mass[i];
    moved += now.mass[i] * (now.position[i] - start.position[i]);
  }
  out.weight_n = mass * gravity.norm();
  out.displacement_m = mass > 0.0 ? (moved / mass).norm() : 0.0;
  std::size_t sliding = 0;
  for (const Contact& c : contacts) {
    const bool on_a = member(c.a), on_b = c.b.kind == BodyRef::Kind::Disc && member(c.b.index);
    if (on_a == on_b) continue;  // not touching it, or inside it
    const Vec2 f_on_b = contact_force_on_b(c);
    loads.push_back({c.point, on_b ? f_on_b : Vec2(-f_on_b), on_b ? -c.rolling_moment : c.rolling_moment,
                     t.dot(c.point - origin)});
    out.contact_force_n += loads.back().force;
    ++out.contacts;
    if (c.sliding) ++sliding;
  }
  out.sliding_fraction = out.contacts ? static_cast<double>(sliding) / static_cast<double>(out.contacts) : 0.0;
  out.axial_n = t.dot(out.contact_force_n);
  out.normal_n = n.dot(out.contact_force_n);
  out.net_force_n = (out.contact_force_n + mass * gravity).norm();

  // The tip side of the section at s carries the loads beyond s.
  for (int k = 1; k < sections; ++k) {
    SectionForces f;
    f.s_m = length * k / sections;
    const Vec2 centre = origin + f.s_m * t;
    f.depth_m = start_surface.depth_below(centre);
    Vec2 resultant = Vec2::Zero();
    for (const Load& l : loads) {
      if (l.s <= f.s_m) continue;
      resultant += l.force;
      f.moment_nm += cross(l.point - centre, l.force) + l.couple;
    }
    f.axial_n = t.dot(resultant);
    f.shear_n = n.dot(resultant);
    out.max_tension_n = std::max(out.max_tension_n, f.axial_n);
    out.max_compression_n = std::max(out.max_compression_n, -f.axial_n);
    out.max_abs_shear_n = std::max(out.max_abs_shear_n, std::abs(f.shear_n));
    if (std::abs(f.moment_nm) > out.max_abs_moment_nm) {
      out.max_abs_moment_nm = std::abs(f.moment_nm);
      out.max_moment_s_m = f.s_m;
      out.max_moment_depth_m = f.depth_m;
    }
    out.sections.push_back(f);
  }
  return out;
}

}  // namespace tiltbox
