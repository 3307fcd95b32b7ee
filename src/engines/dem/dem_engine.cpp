#include "engines/dem/dem_engine.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/binary_io.h"
#include "core/errors.h"
#include "core/json_reader.h"

namespace tiltbox {
namespace {

// A contact that begins during this step: only the part of the step's increment after the
// discs touched belongs to it. The normal increment is the overlap reached, the tangential
// one is scaled by the same fraction of the step. (Taking the whole step's v dt instead
// starts every spring ahead of the geometry and adds energy at each impact.)
inline void start_of_contact(double overlap, double& du_n, double& du_s) {
  if (du_n > overlap && du_n > 0.0) du_s *= overlap / du_n;
  du_n = overlap;
}

// Force of contact p on its side-i disc: pushed away from j along -e, slip resisted along
// -t (t = e turned +90 deg); side j gets the opposite. Both sides: moment -r f_S (eq. 7).
// A pair that carries nothing (apart, no bridge) holds zero forces and gives signed zeros:
// the sums add them rather than test for them. Whether a candidate touches is close to
// random from one pair to the next, a mispredicted test costs more than the additions, and
// adding a zero to a sum begun at +0 (so never -0) changes no bit.
inline Vec2 force_on_i(const auto& p) {
  const Vec2 t(-p.normal.y(), p.normal.x());
  return (p.adhesion - p.force.fn) * p.normal - p.force.fs * t;  // adhesion pulls i towards j
}

// The rolling law's 1 / I_R = 1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2) for solid discs,
// whose terms are a third of their 1 / I (zero for a fixed disc; a wall has no term). A
// rigid body's disc counts as the disc alone.
inline double inv_rolling_inertia(double inv_inertia_i, double inv_inertia_j = 0.0) {
  return (inv_inertia_i + inv_inertia_j) / 3.0;
}

// What inertia scaling with rolling resistance was measured to do, for the refusal and,
// when allowed, the caveat.
std::string inertia_rolling_bias(double inertia_scale, double mu_r) {
  return "inertia_scale " + format_number(inertia_scale) + " with rolling resistance (mu_r " + format_number(mu_r) +
         "): on A1 rods-calibrated, seed 1, inertia_scale 100 with the time scale restored failed 1.62 deg below "
         "inertia_scale 1; the scaling is validated only without rolling resistance (docs/dem-engine.md)";
}

// Above kStrongBondWeights (core/adhesion.h) the angle depends on the contact stiffness: x0.01
// held within 0.5 deg on A1, A2 (7.7 weights) and B1, but at B2's 25 weights softer
// contacts read degrees lower (docs/results-session23.md), touching only or with bridges across
// 0.01 mm gaps, and at either tilt rate: the strength itself depends on the stiffness
// (docs/results-session24.md); with the bridges each tripling adds less, +0.54 deg from x0.01
// to x0.03 (docs/results-session25.md).
std::string softened_strong_bond_bias(double stiffness_scale, double weights) {
  return "stiffness_scale " + format_number(stiffness_scale) + " with bonds of " + format_number(std::round(weights)) +
         " weights of the lightest disc (above " + format_number(kStrongBondWeights) +
         "): on a B2 at 0.31 scale with bonds of 25 weights the angle read "
         "54.60, 57.80 and 60.76 deg at stiffness_scale 0.001, 0.003 and 0.01, about 3 deg higher "
         "for each tripling, so it has not converged in the stiffness there (docs/results-session23.md); with "
         "bridges spanning gaps of 0.01 mm it read 59.07, 61.26, 62.52 and 63.06 deg at 0.001, 0.003, 0.01 and "
         "0.03, each tripling adding less (+2.19, +1.26, +0.54 deg), so the shipped 0.01 reads 0.54 deg below 0.03 "
         "there (docs/results-session24.md, docs/results-session25.md)";
}

}  // namespace

DemSettings DemSettings::read(JsonReader& r) {
  DemSettings s;
  s.time_step_fraction = r.number_or("time_step_fraction", s.time_step_fraction, Range::open_closed(0.0, 10.0));
  if (auto dt = r.find("time_step_s")) s.time_step_s = dt->as_number(Range::open_closed(0.0, 1.0));
  s.allow_unstable_time_step = r.boolean_or("allow_unstable_time_step", false);
  s.stiffness_scale = r.number_or("stiffness_scale", s.stiffness_scale, Range::closed(1e-8, 1e4));
  s.inertia_scale = r.number_or("inertia_scale", s.inertia_scale, Range::closed(1.0, 1e6));
  s.restore_time_scale = r.boolean_or("restore_time_scale", s.restore_time_scale);
  s.allow_biased_inertia_scaling = r.boolean_or("allow_biased_inertia_scaling", s.allow_biased_inertia_scaling);
  s.rolling_damping_ratio = r.number_or("rolling_damping_ratio", s.rolling_damping_ratio, Range::closed(0.0, 10.0));
  s.skin_fraction = r.number_or("skin_fraction", s.skin_fraction, Range::closed(0.01, 2.0));
  s.threads = static_cast<int>(r.integer_or("threads", 0, 0, 1024));
  r.finish();
  return s;
}

nlohmann::json DemSettings::to_json() const {
  return {{"time_step_fraction", time_step_fraction},
          {"time_step_s", time_step_s ? nlohmann::json(*time_step_s) : nlohmann::json()},
          {"allow_unstable_time_step", allow_unstable_time_step},
          {"stiffness_scale", stiffness_scale},
          {"inertia_scale", inertia_scale},
          {"restore_time_scale", restore_time_scale},
          {"allow_biased_inertia_scaling", allow_biased_inertia_scaling},
          {"skin_fraction", skin_fraction},
          {"threads", threads}};
}

DemEngine::DemEngine(const ContactModel& model, const DemSettings& settings, double smallest_radius)
    : model_(model), settings_(settings), smallest_radius_(smallest_radius) {
  if (!(smallest_radius > 0.0)) throw std::invalid_argument("DemEngine: smallest radius must be > 0");
  if (!(settings.inertia_scale >= 1.0)) throw std::invalid_argument("DemEngine: inertia scale must be >= 1");
  if (settings.inertia_scale > 1.0 && model.rolling_friction > 0.0 && !settings.allow_biased_inertia_scaling) {
    throw std::invalid_argument(inertia_rolling_bias(settings.inertia_scale, model.rolling_friction) +
                                ". It is refused: set inertia_scale to 1, or allow_biased_inertia_scaling to "
                                "run it anyway");
  }
  const double L = model.rod_length;
  const double s = settings.stiffness_scale;
  law_.kn = model.kn * L * s;
  law_.ks = model.ks * L * s;
  law_.eta_n = model.eta_n * L * std::sqrt(s);
  law_.eta_s = model.eta_s * L * std::sqrt(s);
  law_.mu = model.friction;
  law_.mu_r = model.rolling_friction;
  law_.rolling_damping_ratio = settings.rolling_damping_ratio;

  // The lightest disc against a wall: normal mode (mass m) and tangential-rotational mode
  // (effective mass m/3 for a solid disc: 1/m + r^2/I = 3/m), with the scaled inertia.
  const double m = model.density * kPi * smallest_radius * smallest_radius * L * settings.inertia_scale;
  dt_critical_ = std::min(dem::critical_time_step(m, law_.kn, law_.eta_n),
                          dem::critical_time_step(m / 3.0, law_.ks, law_.eta_s));
  dt_ = settings.time_step_s ? *settings.time_step_s : settings.time_step_fraction * dt_critical_;
  if (dt_ > dt_critical_ && !settings.allow_unstable_time_step) {
    throw std::invalid_argument("time step " + std::to_string(dt_) + " s exceeds the critical time step " +
                                std::to_string(dt_critical_) +
                                " s of the lightest disc (set allow_unstable_time_step to force it)");
  }
  skin_ = settings.skin_fraction * 2.0 * smallest_radius;
  list_reach_ = skin_;
}

std::vector<std::string> DemEngine::caveats() const {
  std::vector<std::string> out;
  // Inertia scaling keeps statics exact and is validated on frictional discs only. With the
  // time scale restored it is the paper's model with both absolute dashpots divided by
  // sqrt(S) (the rolling law is invariant), and rolling-resisted discs fail earlier with
  // weaker dashpots: 1.6 deg on A1 at S = 100 (docs/dem-engine.md).
  if (settings_.inertia_scale > 1.0 && law_.mu_r > 0.0) {
    out.push_back(inertia_rolling_bias(settings_.inertia_scale, law_.mu_r));
  }
  if (bond_to_weight_ > kStrongBondWeights && settings_.stiffness_scale < 1.0) {
    out.push_back(softened_strong_bond_bias(settings_.stiffness_scale, bond_to_weight_));
  }
  return out;
}

double DemEngine::time_dilation() const {
  return settings_.restore_time_scale ? std::sqrt(settings_.inertia_scale) : 1.0;
}

nlohmann::json DemEngine::settings() const {
  nlohmann::json j = settings_.to_json();
  j["time_step_used_s"] = dt_;
  j["critical_time_step_s"] = dt_critical_;
  j["threads_used"] = team_;
  j["kn_per_rod_N_per_m"] = law_.kn;
  j["ks_per_rod_N_per_m"] = law_.ks;
  j["eta_n_per_rod_Ns_per_m"] = law_.eta_n;
  j["eta_s_per_rod_Ns_per_m"] = law_.eta_s;
  // Only where it acts: the paper's material has no rolling law, so its packings and
  // checkpoints, keyed by these settings, stay valid.
  if (law_.mu_r > 0.0) j["rolling_damping_ratio"] = law_.rolling_damping_ratio;
  return j;
}

int DemEngine::add_disc(const DiscSpec& disc) {
  if (!(disc.radius > 0.0) || !std::isfinite(disc.position.x()) || !std::isfinite(disc.position.y())) {
    throw std::invalid_argument("DemEngine::add_disc: radius must be > 0 and the position finite");
  }
  if (!disc.fixed && disc.radius < smallest_radius_ * (1.0 - 1e-9)) {
    throw std::invalid_argument("DemEngine::add_disc: radius " + std::to_string(disc.radius) +
                                " m is below the smallest radius the time step was chosen for");
  }
  const double m = model_.density * kPi * disc.radius * disc.radius * model_.rod_length;
  x_.push_back(disc.position);
  v_.push_back(Vec2::Zero());
  force_.push_back(Vec2::Zero());
  phi_dot_.push_back(0.0);
  torque_.push_back(0.0);
  r_.push_back(disc.radius);
  const double inertial_m = m * settings_.inertia_scale;
  mass_.push_back(disc.fixed ? 0.0 : m);
  inv_mass_.push_back(disc.fixed ? 0.0 : 1.0 / inertial_m);
  inv_inertia_.push_back(disc.fixed ? 0.0 : 2.0 / (inertial_m * disc.radius * disc.radius));
  active_.push_back(1);
  fixed_.push_back(disc.fixed ? 1 : 0);
  fresh_.push_back(1);
  any_fresh_ = true;
  body_of_.push_back(-1);
  own_friction_.push_back(kNoOwnFriction);
  x_at_build_.push_back(disc.position);
  rebuild_pending_ = true;
  return static_cast<int>(x_.size() - 1);
}

int DemEngine::add_rigid_body(const RigidBodySpec& spec) {
  if (spec.discs.empty()) throw std::invalid_argument("DemEngine::add_rigid_body: no discs");
  Body b;
  b.first = static_cast<int>(x_.size());
  b.count = static_cast<int>(spec.discs.size());
  double mass = 0.0;
  Vec2 com = Vec2::Zero();
  for (const auto& d : spec.discs) {
    DiscSpec member = d;
    member.fixed = false;
    add_disc(member);
    const double m = mass_.back();
    mass += m;
    com += m * d.position;
  }
  com /= mass;
  double inertia = 0.0;  // sum of the discs' own m r^2 / 2 and m d^2 (parallel axes)
  for (const auto& d : spec.discs) {
    const double m = model_.density * kPi * d.radius * d.radius * model_.rod_length;
    inertia += 0.5 * m * d.radius * d.radius + m * (d.position - com).squaredNorm();
    b.offset.push_back(d.position - com);
  }
  b.x = com;
  b.inv_mass = 1.0 / (mass * settings_.inertia_scale);
  b.inv_inertia = 1.0 / (inertia * settings_.inertia_scale);
  const int body_id = static_cast<int>(bodies_.size());
  for (int k = 0; k < b.count; ++k) body_of_[static_cast<std::size_t>(b.first + k)] = body_id;
  if (spec.friction) {
    if (!(*spec.friction >= 0.0)) throw std::invalid_argument("DemEngine::add_rigid_body: friction must be >= 0");
    for (int k = 0; k < b.count; ++k) own_friction_[static_cast<std::size_t>(b.first + k)] = *spec.friction;
    any_own_friction_ = true;
  }
  bodies_.push_back(std::move(b));
  return bodies_.back().first;
}

int DemEngine::add_segment(const SegmentSpec& segment) {
  segments_.push_back({segment.a, segment.b, segment.friction, true});
  rebuild_pending_ = true;
  return static_cast<int>(segments_.size() - 1);
}

void DemEngine::remove_disc(int id) {
  active_.at(static_cast<std::size_t>(id)) = 0;
  rebuild_pending_ = true;
}

void DemEngine::fix_disc(int id) {
  const auto i = static_cast<std::size_t>(id);
  if (body_of_.at(i) >= 0) throw std::invalid_argument("DemEngine::fix_disc: disc " + std::to_string(id) + " belongs to a rigid body");
  if (fixed_[i]) return;
  fixed_[i] = 1;
  v_[i] = Vec2::Zero();
  phi_dot_[i] = 0.0;
  rebuild_pending_ = true;  // pairs between two fixed discs leave the lists
}

void DemEngine::remove_segment(int id) {
  segments_.at(static_cast<std::size_t>(id)).active = false;
  rebuild_pending_ = true;
}

void DemEngine::set_preparation_friction(std::optional<double> mu) { preparation_friction_ = mu; }

void DemEngine::set_segment_velocity(int id, const Vec2& velocity) {
  segments_.at(static_cast<std::size_t>(id)).velocity = velocity;
  any_moving_segment_ = false;
  for (const Segment& s : segments_) any_moving_segment_ |= s.active && s.velocity != Vec2::Zero();
}

void DemEngine::set_adhesion(const AdhesionLaw& law) {
  adhesion_ = law;
  list_reach_ = skin_ + law.range();  // pairs must enter the list before a bridge can form
  rebuild_pending_ = true;
  if (!law.enabled()) {
    for (Pair& p : disc_pairs_) p.adhesion = 0.0;
  }
}

DemEngine::Body& DemEngine::rigid_body_of(int id, const char* caller) {
  const int body = body_of_.at(static_cast<std::size_t>(id));
  if (body < 0) {
    throw std::invalid_argument(std::string("DemEngine::") + caller + ": disc " + std::to_string(id) + " is not in a rigid body");
  }
  return bodies_[static_cast<std::size_t>(body)];
}

void DemEngine::set_body_force(int id, const Vec2& force) { rigid_body_of(id, "set_body_force").external_force = force; }

void DemEngine::set_body_velocity(int id, std::optional<Vec2> velocity) {
  Body& b = rigid_body_of(id, "set_body_velocity");
  b.driven = velocity;
  b.v = velocity.value_or(Vec2::Zero());  // freed: at rest
  b.omega = 0.0;
  for (int k = 0; k < b.count; ++k) {
    const auto i = static_cast<std::size_t>(b.first + k);
    v_[i] = b.v;
    phi_dot_[i] = 0.0;
  }
}

void DemEngine::move_segments() {
  double farthest = 0.0;
  for (Segment& s : segments_) {
    if (!s.active || s.velocity == Vec2::Zero()) continue;
    s.a += s.velocity * dt_;
    s.b += s.velocity * dt_;
    farthest = std::max(farthest, s.velocity.norm() * dt_);
  }
  wall_drift_ += farthest;
}

void DemEngine::set_velocity(int id, const Vec2& v, double omega) {
  v_.at(static_cast<std::size_t>(id)) = v;
  phi_dot_.at(static_cast<std::size_t>(id)) = omega;
}

dem::ContactLaw DemEngine::law_for_wall(const Segment& s) const {
  dem::ContactLaw law = law_;
  law.mu = preparation_friction_.value_or(s.friction);
  if (preparation_friction_) law.mu_r = 0.0;
  return law;
}

void DemEngine::carry_history(std::vector<Pair>& pairs, const std::vector<Pair>& old) {
  // Both lists are sorted by (i, j): one merge pass.
  std::size_t k = 0;
  for (Pair& p : pairs) {
    while (k < old.size() && (old[k].i < p.i || (old[k].i == p.i && old[k].j < p.j))) ++k;
    if (k < old.size() && old[k].i == p.i && old[k].j == p.j) {
      p.spring = old[k].spring;
      p.force = old[k].force;
      p.normal = old[k].normal;
      p.touching = old[k].touching;
      p.born_step = old[k].born_step;
    }
  }
}

int DemEngine::resolve_team_size() const {
#ifdef _OPENMP
  if (settings_.threads > 0) return settings_.threads;
  const auto discs = static_cast<std::size_t>(std::count(active_.begin(), active_.end(), std::uint8_t{1}));
  return discs >= DemSettings::kParallelFrom ? omp_get_max_threads() : 1;
#else
  return 1;
#endif
}

void DemEngine::rebuild_neighbour_list() {
  ++builds_;
  team_ = resolve_team_size();
  wall_drift_ = 0.0;
  rebuild_pending_ = false;
  max_drift2_ = 0.0;
  const std::size_t n = x_.size();
  for (std::size_t i = 0; i < n; ++i) x_at_build_[i] = x_[i];

  // Cell grid over the active discs' bounding box, cells of the largest interaction range.
  double r_max = 0.0;
  Vec2 lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (std::size_t i = 0; i < n; ++i) {
    if (!active_[i]) continue;
    r_max = std::max(r_max, r_[i]);
    lo = lo.cwiseMin(x_[i]);
    hi = hi.cwiseMax(x_[i]);
  }
  std::swap(old_pairs_, disc_pairs_);
  disc_pairs_.clear();
  std::vector<Pair> old_walls;
  std::swap(old_walls, wall_pairs_);
  wall_pairs_.clear();
  if (r_max > 0.0) {
    const double cell = 2.0 * r_max + list_reach_;
    // An exploding integration flings discs far away, and a grid over their bounding box
    // would grow without bound (the run would grind, not fail): stop with a diagnosis.
    const double grid_cells = ((hi.x() - lo.x()) / cell + 1.0) * ((hi.y() - lo.y()) / cell + 1.0);
    if (!std::isfinite(grid_cells) || grid_cells > 64.0 * static_cast<double>(n) + 1e6) {
      // Name the first disc with a non-finite position, else the one farthest out.
      std::size_t far = 0;
      double far_d = -1.0;
      const Vec2 mid = 0.5 * (lo + hi);
      for (std::size_t i = 0; i < n; ++i) {
        if (!active_[i]) continue;
        const double d = (x_[i] - mid).norm();
        if (!std::isfinite(d)) {
          far = i;
          break;
        }
        if (d > far_d) {
          far = i;
          far_d = d;
        }
      }
      throw SimulationError("dem: disc " + std::to_string(far) + " flew to (" + std::to_string(x_[far].x()) + ", " +
                            std::to_string(x_[far].y()) + ") m by step " + std::to_string(steps_) +
                            ": the integration is unstable (time step too large?)");
    }
    const int nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1);
    const int ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1);
    cell_head_.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), -1);
    cell_next_.assign(n, -1);
    auto cell_of = [&](const Vec2& p, int& cx, int& cy) {
      cx = std::clamp(static_cast<int>((p.x() - lo.x()) / cell), 0, nx - 1);
      cy = std::clamp(static_cast<int>((p.y() - lo.y()) / cell), 0, ny - 1);
    };
    // Insert in descending id order so each cell's list runs in ascending id order.
    for (std::size_t k = n; k-- > 0;) {
      if (!active_[k]) continue;
      int cx, cy;
      cell_of(x_[k], cx, cy);
      const std::size_t c = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(cx);
      cell_next_[k] = cell_head_[c];
      cell_head_[c] = static_cast<int>(k);
    }
    std::vector<int> partners;
    for (std::size_t i = 0; i < n; ++i) {
      if (!active_[i]) continue;
      int cx, cy;
      cell_of(x_[i], cx, cy);
      partners.clear();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int ex = cx + dx, ey = cy + dy;
          if (ex < 0 || ey < 0 || ex >= nx || ey >= ny) continue;
          for (int j = cell_head_[static_cast<std::size_t>(ey) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ex)];
               j >= 0; j = cell_next_[static_cast<std::size_t>(j)]) {
            if (static_cast<std::size_t>(j) <= i) continue;
            if (fixed_[i] && fixed_[static_cast<std::size_t>(j)]) continue;
            if (body_of_[i] >= 0 && body_of_[i] == body_of_[static_cast<std::size_t>(j)]) continue;
            const double reach = r_[i] + r_[static_cast<std::size_t>(j)] + list_reach_;
            if ((x_[static_cast<std::size_t>(j)] - x_[i]).squaredNorm() < reach * reach) partners.push_back(j);
          }
        }
      }
      std::sort(partners.begin(), partners.end());
      for (int j : partners) {
        Pair p;
        p.i = static_cast<int>(i);
        p.j = j;
        disc_pairs_.push_back(p);
      }
    }
  }
  carry_history(disc_pairs_, old_pairs_);
  // A pair that already overlaps when one of its discs is added is an existing contact of
  // a given assembly (an imported packing): its springs start at zero, as the incremental
  // law starts, and only later increments load it. Treating the overlap as an impact would
  // load a 5 um Box2D overlap with 2 kN at the paper's stiffness.
  for (Pair& p : disc_pairs_) {
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    if (!p.touching && (fresh_[i] || fresh_[j]) && (x_[j] - x_[i]).norm() <= r_[i] + r_[j]) {
      p.touching = true;
      p.born_step = steps_;
    }
  }
  // Disc-wall candidates, sorted by (disc, segment).
  for (std::size_t i = 0; i < n; ++i) {
    if (!active_[i] || fixed_[i]) continue;
    for (std::size_t s = 0; s < segments_.size(); ++s) {
      if (!segments_[s].active) continue;
      const Vec2 q = closest_point_on_segment(x_[i], segments_[s].a, segments_[s].b);
      const double reach = r_[i] + skin_;
      if ((q - x_[i]).squaredNorm() < reach * reach) {
        Pair p;
        p.i = static_cast<int>(i);
        p.j = static_cast<int>(s);
        wall_pairs_.push_back(p);
      }
    }
  }
  carry_history(wall_pairs_, old_walls);
  for (Pair& p : wall_pairs_) {
    if (!p.touching && fresh_[static_cast<std::size_t>(p.i)]) {
      const Segment& seg = segments_[static_cast<std::size_t>(p.j)];
      const auto i = static_cast<std::size_t>(p.i);
      if ((closest_point_on_segment(x_[i], seg.a, seg.b) - x_[i]).norm() <= r_[i]) {
        p.touching = true;
        p.born_step = steps_;
      }
    }
  }

  cut_pairs_into_runs();
}

void DemEngine::cut_pairs_into_runs() {
  // About equal counts of pairs per thread, cut between discs; then the pairs whose j lies
  // beyond their run's discs.
  const std::size_t n = x_.size();
  const auto team = static_cast<std::size_t>(team_);
  run_begin_.assign(team + 1, disc_pairs_.size());
  run_disc_end_.assign(team, static_cast<int>(n));
  run_begin_[0] = 0;
  for (std::size_t t = 1; t < team; ++t) {
    std::size_t k = std::max(run_begin_[t - 1], disc_pairs_.size() * t / team);
    while (k > 0 && k < disc_pairs_.size() && disc_pairs_[k].i == disc_pairs_[k - 1].i) ++k;
    run_begin_[t] = k;
  }
  crossing_pairs_.clear();
  for (std::size_t t = 0; t < team; ++t) {
    if (run_begin_[t + 1] < disc_pairs_.size()) run_disc_end_[t] = disc_pairs_[run_begin_[t + 1]].i;
    for (std::size_t k = run_begin_[t]; k < run_begin_[t + 1]; ++k) {
      if (disc_pairs_[k].j >= run_disc_end_[t]) crossing_pairs_.push_back(k);
    }
  }
}

void DemEngine::compute_disc_pairs() {
  // The loop reads the disc arrays through local pointers, private to each thread: the
  // compiler can then keep them in registers rather than reload every array's address from
  // `this` after each store into a pair (it cannot prove a pair does not alias them).
  // Measured: 6 % of the step on A1 and on B1.
  const double dt = dt_;
  dem::ContactLaw law = law_;
  law.mu = mu_between_discs();
  if (preparation_friction_) law.mu_r = 0.0;
  const bool rolling = law.mu_r > 0.0;
  const bool bridges = adhesion_.enabled();
  // Bodies with a friction of their own (rough sheets); not while a packing is prepared,
  // when every contact slides alike. A scene without them never takes the branch.
  const bool own_friction = any_own_friction_ && !preparation_friction_;
  const double* const own = own_friction_.data();
  const AdhesionLaw* const adhesion = &adhesion_;
  const Vec2* const x = x_.data();
  const Vec2* const v = v_.data();
  const double* const r = r_.data();
  const double* const w = phi_dot_.data();
  const double* const inv_inertia = inv_inertia_.data();
  Pair* const pairs = disc_pairs_.data();
  const std::uint64_t step = steps_;
  const auto count = static_cast<std::ptrdiff_t>(disc_pairs_.size());
#pragma omp parallel for schedule(static) num_threads(team_) if (team_ > 1) \
    firstprivate(dt, law, rolling, bridges, own_friction, own, adhesion, x, v, r, w, inv_inertia, pairs, step)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    Pair& p = pairs[k];
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const Vec2 d = x[j] - x[i];
    const double reach = r[i] + r[j];
    const double dist2 = d.squaredNorm();
    if (dist2 > reach * reach || dist2 == 0.0) {  // apart: the contact and its history end
      if (p.touching) {
        p.spring = {};
        p.force = {};
        p.touching = false;
      }
      p.adhesion = 0.0;
      if (bridges && dist2 > 0.0) {  // a bridge may span the gap
        const double dist = std::sqrt(dist2);
        p.adhesion = adhesion->force(dist - reach, r[i], r[j]);
        if (p.adhesion != 0.0) p.normal = d / dist;
      }
      continue;
    }
    const double dist = std::sqrt(dist2);
    const Vec2 e = d / dist;
    if (bridges) p.adhesion = adhesion->force(dist - reach, r[i], r[j]);
    const Vec2 t(-e.y(), e.x());
    // Displacement increments of the last step: v (half-step velocity) times dt.
    const Vec2 dv = (v[i] - v[j]) * dt;
    double du_n = dv.dot(e);
    double du_s = dv.dot(t) + (r[i] * w[i] + r[j] * w[j]) * dt;
    if (!p.touching) {
      start_of_contact(r[i] + r[j] - dist, du_n, du_s);
      p.born_step = step;
    }
    dem::ContactLaw pair_law = law;
    if (own_friction) pair_law.mu = disc_pair_friction(own[i], own[j], law.mu);
    p.force = dem::apply_contact_law(pair_law, p.spring, du_n, du_s, dt);
    if (rolling && p.spring.en > 0.0) {
      const double r_eff = r[i] * r[j] / (r[i] + r[j]);
      dem::apply_rolling_law(pair_law, p.spring, p.force, (w[i] - w[j]) * dt, r_eff,
                             inv_rolling_inertia(inv_inertia[i], inv_inertia[j]), dt);
    }
    p.normal = e;
    p.touching = true;
  }
}

void DemEngine::compute_wall_pairs() {
  const double dt = dt_;
  const auto count = static_cast<std::ptrdiff_t>(wall_pairs_.size());
#pragma omp parallel for schedule(static) num_threads(team_) if (team_ > 1)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    Pair& p = wall_pairs_[static_cast<std::size_t>(k)];
    const auto i = static_cast<std::size_t>(p.i);
    const Segment& s = segments_[static_cast<std::size_t>(p.j)];
    const Vec2 q = closest_point_on_segment(x_[i], s.a, s.b);
    const Vec2 d = q - x_[i];
    const double dist = d.norm();
    if (dist > r_[i] || dist == 0.0) {
      p.spring = {};
      p.force = {};
      p.touching = false;
      continue;
    }
    const Vec2 e = d / dist;
    const Vec2 t(-e.y(), e.x());
    const Vec2 dv = (v_[i] - s.velocity) * dt;
    double du_n = dv.dot(e);
    double du_s = dv.dot(t) + r_[i] * phi_dot_[i] * dt;
    if (!p.touching) {
      start_of_contact(r_[i] - dist, du_n, du_s);
      p.born_step = steps_;
    }
    const dem::ContactLaw law = law_for_wall(s);
    p.force = dem::apply_contact_law(law, p.spring, du_n, du_s, dt);
    if (law.mu_r > 0.0 && p.spring.en > 0.0) {
      dem::apply_rolling_law(law, p.spring, p.force, phi_dot_[i] * dt, r_[i], inv_rolling_inertia(inv_inertia_[i]), dt);
    }
    p.normal = e;
    p.touching = true;
  }
}

void DemEngine::sum_contact_forces() {
  // Every disc adds its contacts in pair order, (i, j) sorted, disc pairs before wall
  // pairs, whatever the thread count: so the sums are bitwise those of one thread. Each
  // thread takes a run of pairs cut between discs, and adds into its own discs. A pair
  // whose j lies beyond its run's discs comes before every pair of j's run, so those sides
  // j are added first, one thread, in pair order; then the runs go in parallel.
  std::fill(force_.begin(), force_.end(), Vec2::Zero());
  std::fill(torque_.begin(), torque_.end(), 0.0);
  Vec2* const force = force_.data();
  double* const torque = torque_.data();
  const double* const r = r_.data();
  const Pair* const pairs = disc_pairs_.data();
  const auto add_side_i = [force, torque, r](const Pair& p, const Vec2& on_i) {
    const auto i = static_cast<std::size_t>(p.i);
    force[i] += on_i;
    torque[i] -= r[i] * p.force.fs;
    torque[i] += -p.force.mr;  // rolling moment: -m_R on i, +m_R on j
  };
  const auto add_side_j = [force, torque, r](const Pair& p, const Vec2& on_i) {
    const auto j = static_cast<std::size_t>(p.j);
    force[j] += Vec2(-on_i);
    torque[j] -= r[j] * p.force.fs;
    torque[j] += p.force.mr;
  };
  for (std::size_t k : crossing_pairs_) add_side_j(pairs[k], force_on_i(pairs[k]));
  const std::size_t* const run_begin = run_begin_.data();
  const int* const run_disc_end = run_disc_end_.data();
#pragma omp parallel num_threads(team_) if (team_ > 1)
  {
#ifdef _OPENMP
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
#else
    const std::size_t t = 0;
#endif
    const int disc_end = run_disc_end[t];
    for (std::size_t k = run_begin[t]; k < run_begin[t + 1]; ++k) {
      const Pair& p = pairs[k];
      const Vec2 on_i = force_on_i(p);
      add_side_i(p, on_i);
      if (p.j < disc_end) add_side_j(p, on_i);
    }
  }
  for (const Pair& p : wall_pairs_) add_side_i(p, force_on_i(p));
}

void DemEngine::integrate_discs() {
  // Local pointers, private to each thread, as in compute_disc_pairs.
  const double dt = dt_;
  const Vec2 g = gravity_accel_;
  Vec2* const x = x_.data();
  Vec2* const v = v_.data();
  double* const w = phi_dot_.data();
  const Vec2* const force = force_.data();
  const double* const torque = torque_.data();
  const double* const inv_mass = inv_mass_.data();
  const double* const inv_inertia = inv_inertia_.data();
  const Vec2* const x_at_build = x_at_build_.data();
  const std::uint8_t* const active = active_.data();
  const std::uint8_t* const fixed = fixed_.data();
  const int* const body_of = body_of_.data();
  const auto n = static_cast<std::ptrdiff_t>(x_.size());
  double drift2 = max_drift2_;
#pragma omp parallel for schedule(static) reduction(max : drift2) num_threads(team_) if (team_ > 1) \
    firstprivate(dt, g, x, v, w, force, torque, inv_mass, inv_inertia, x_at_build, active, fixed, body_of)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (!active[i] || fixed[i] || body_of[i] >= 0) continue;  // body members move with their body
    // Central differences: v(n+1/2) = v(n-1/2) + a dt; x(n+1) = x(n) + v(n+1/2) dt.
    v[i] += (force[i] * inv_mass[i] + g) * dt;
    w[i] += torque[i] * inv_inertia[i] * dt;
    x[i] += v[i] * dt;
    drift2 = std::max(drift2, (x[i] - x_at_build[i]).squaredNorm());
  }
  max_drift2_ = drift2;
}

void DemEngine::integrate_bodies() {
  const double dt = dt_;
  for (Body& b : bodies_) {
    Vec2 f = Vec2::Zero();
    double torque = 0.0;
    bool any = false;
    for (int k = 0; k < b.count; ++k) {
      const auto i = static_cast<std::size_t>(b.first + k);
      if (!active_[i]) continue;
      any = true;
      f += force_[i];
      torque += torque_[i] + cross(x_[i] - b.x, force_[i]);
    }
    if (!any) continue;
    if (b.driven) {  // kinematic: the contact forces act on what it pushes, not on it
      b.v = *b.driven;
      b.omega = 0.0;
    } else {
      b.v += ((f + b.external_force) * b.inv_mass + gravity_accel_) * dt;
      b.omega += torque * b.inv_inertia * dt;
    }
    b.x += b.v * dt;
    b.angle += b.omega * dt;
    const double c = std::cos(b.angle), s = std::sin(b.angle);
    for (int k = 0; k < b.count; ++k) {
      const auto i = static_cast<std::size_t>(b.first + k);
      const Vec2& o = b.offset[static_cast<std::size_t>(k)];
      const Vec2 arm(c * o.x() - s * o.y(), s * o.x() + c * o.y());
      x_[i] = b.x + arm;
      v_[i] = b.v + b.omega * Vec2(-arm.y(), arm.x());
      phi_dot_[i] = b.omega;
      max_drift2_ = std::max(max_drift2_, (x_[i] - x_at_build_[i]).squaredNorm());
    }
  }
}

void DemEngine::step() {
  // Verlet criterion: rebuild once any disc has moved half the skin since the last build.
  // A moving wall takes the other half: a pair's gap shrinks by at most the skin.
  if (rebuild_pending_ || max_drift2_ > 0.25 * skin_ * skin_ || wall_drift_ > 0.5 * skin_) rebuild_neighbour_list();
  if (any_fresh_) {  // only after discs were added, not every step
    std::fill(fresh_.begin(), fresh_.end(), 0);
    any_fresh_ = false;
  }
  compute_disc_pairs();
  compute_wall_pairs();
  sum_contact_forces();
  integrate_discs();
  if (!bodies_.empty()) integrate_bodies();
  if (any_moving_segment_) move_segments();
  ++steps_;
}

void DemEngine::snapshot(DiscSnapshot& out) const {
  out.position = x_;
  out.velocity = v_;
  out.angular_velocity = phi_dot_;
  out.radius = r_;
  out.mass = mass_;
  out.active = active_;
  out.fixed = fixed_;
}

void DemEngine::contacts(std::vector<Contact>& out) const {
  out.clear();
  for (const Pair& p : disc_pairs_) {
    if (!p.touching || !active_[static_cast<std::size_t>(p.i)] || !active_[static_cast<std::size_t>(p.j)]) continue;
    Contact c;
    c.a = p.i;
    c.b = {BodyRef::Kind::Disc, p.j};
    c.normal = p.normal;
    c.branch = x_[static_cast<std::size_t>(p.j)] - x_[static_cast<std::size_t>(p.i)];
    c.point = x_[static_cast<std::size_t>(p.i)] + r_[static_cast<std::size_t>(p.i)] * p.normal;
    c.normal_force = p.force.fn;
    // The interface's tangent is the normal turned by -90 deg, ours by +90 deg; the force on
    // j along ours is +f_S.
    c.tangential_force = -p.force.fs;
    c.sliding = p.force.sliding;
    c.rolling_moment = -p.force.mr;
    c.adhesion_force = p.adhesion;
    c.age_s = static_cast<double>(steps_ - p.born_step) * dt_;
    out.push_back(c);
  }
  for (const Pair& p : wall_pairs_) {
    if (!p.touching || !active_[static_cast<std::size_t>(p.i)]) continue;
    Contact c;
    c.a = p.i;
    c.b = {BodyRef::Kind::Segment, p.j};
    c.normal = p.normal;
    c.point = x_[static_cast<std::size_t>(p.i)] + r_[static_cast<std::size_t>(p.i)] * p.normal;
    c.branch = c.point - x_[static_cast<std::size_t>(p.i)];
    c.normal_force = p.force.fn;
    c.tangential_force = -p.force.fs;
    c.sliding = p.force.sliding;
    c.rolling_moment = -p.force.mr;
    c.age_s = static_cast<double>(steps_ - p.born_step) * dt_;
    out.push_back(c);
  }
}

std::size_t DemEngine::touching_contact_count() const {
  std::size_t n = 0;
  for (const Pair& p : disc_pairs_) n += p.touching ? 1 : 0;
  for (const Pair& p : wall_pairs_) n += p.touching ? 1 : 0;
  return n;
}

}  // namespace tiltbox

namespace tiltbox {
namespace {

void put_pairs(BinaryWriter& out, const auto& pairs) {
  out.put(static_cast<std::uint64_t>(pairs.size()));
  for (const auto& p : pairs) {
    out.put(p.i);
    out.put(p.j);
    out.put(p.spring);
    out.put(p.force.fn);  // field by field: the struct's padding is not state
    out.put(p.force.fs);
    out.put(p.force.mr);
    out.put(static_cast<std::uint8_t>(p.force.sliding));
    out.put(static_cast<std::uint8_t>(p.force.rolling));
    out.put(p.normal);
    out.put(p.adhesion);
    out.put(static_cast<std::uint8_t>(p.touching));
    out.put(p.born_step);
  }
}

template <class Pair>
std::vector<Pair> get_pairs(BinaryReader& in, std::size_t n_discs, std::size_t n_j) {
  const auto n = in.get<std::uint64_t>();
  std::vector<Pair> pairs;
  for (std::uint64_t k = 0; k < n; ++k) {
    Pair p;
    p.i = in.get<int>();
    p.j = in.get<int>();
    if (p.i < 0 || p.j < 0 || static_cast<std::size_t>(p.i) >= n_discs || static_cast<std::size_t>(p.j) >= n_j) {
      in.fail("a contact between discs or walls the model does not have");
    }
    p.spring = in.get<dem::SpringState>();
    p.force.fn = in.get<double>();
    p.force.fs = in.get<double>();
    p.force.mr = in.get<double>();
    p.force.sliding = in.get<std::uint8_t>() != 0;
    p.force.rolling = in.get<std::uint8_t>() != 0;
    p.normal = in.get_vec2();
    p.adhesion = in.get<double>();
    p.touching = in.get<std::uint8_t>() != 0;
    p.born_step = in.get<std::uint64_t>();
    pairs.push_back(p);
  }
  return pairs;
}

}  // namespace

// The state is every array the step reads, the pairs with their history and the step
// count. The pairs are handed to the next neighbour-list build as its old list, which
// carries their history over: each disc sums its contacts in (i, j) order whichever
// candidates a build found, so a restored engine continues bitwise as the saved one would.
void DemEngine::save_state(BinaryWriter& out) const {
  out.put(steps_);
  out.put(static_cast<std::uint64_t>(x_.size()));
  out.put_vector(active_);
  out.put_vector(fixed_);
  out.put_vector(x_);
  out.put_vector(v_);
  out.put_vector(phi_dot_);
  out.put(static_cast<std::uint64_t>(bodies_.size()));
  for (const Body& b : bodies_) {
    out.put(b.x);
    out.put(b.v);
    out.put(b.angle);
    out.put(b.omega);
  }
  out.put(static_cast<std::uint64_t>(segments_.size()));
  for (const Segment& s : segments_) {
    out.put(s.a);
    out.put(s.b);
    out.put(s.velocity);
  }
  put_pairs(out, disc_pairs_);
  put_pairs(out, wall_pairs_);
}

void DemEngine::load_state(BinaryReader& in) {
  steps_ = in.get<std::uint64_t>();
  const std::size_t n = x_.size();
  if (in.get<std::uint64_t>() != n) in.fail("a different number of discs");
  if (in.get_vector<std::uint8_t>() != active_) in.fail("discs removed differently");
  if (in.get_vector<std::uint8_t>() != fixed_) in.fail("discs fixed differently");
  auto x = in.get_vector<Vec2>(), v = in.get_vector<Vec2>();
  auto w = in.get_vector<double>();
  if (x.size() != n || v.size() != n || w.size() != n) in.fail("disc arrays of the wrong length");
  x_ = std::move(x);
  v_ = std::move(v);
  phi_dot_ = std::move(w);
  if (in.get<std::uint64_t>() != bodies_.size()) in.fail("a different number of rigid bodies");
  for (Body& b : bodies_) {
    b.x = in.get_vec2();
    b.v = in.get_vec2();
    b.angle = in.get<double>();
    b.omega = in.get<double>();
  }
  if (in.get<std::uint64_t>() != segments_.size()) in.fail("a different number of wall segments");
  for (Segment& s : segments_) {
    s.a = in.get_vec2();
    s.b = in.get_vec2();
    s.velocity = in.get_vec2();
  }
  any_moving_segment_ = false;
  for (const Segment& s : segments_) any_moving_segment_ |= s.active && s.velocity != Vec2::Zero();
  disc_pairs_ = get_pairs<Pair>(in, n, n);
  wall_pairs_ = get_pairs<Pair>(in, n, segments_.size());
  // The state continues a run: nothing is freshly added, and the next step rebuilds the
  // lists from the restored positions, carrying the restored histories.
  std::fill(fresh_.begin(), fresh_.end(), 0);
  any_fresh_ = false;
  rebuild_pending_ = true;
}

}  // namespace tiltbox
