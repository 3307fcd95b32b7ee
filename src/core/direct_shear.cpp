#include "core/direct_shear.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/errors.h"
#include "core/json_reader.h"
#include "core/slope_geometry.h"

namespace tiltbox {
namespace {

// The sample fills both halves; the upper walls stand this much higher (the plate and a
// little room above it).
constexpr double kUpperWallExtra = 0.5;  // times h

double stress_of(double force_per_rod, double length, double rod_length) { return force_per_rod / (length * rod_length); }

// Walls of the test, by role.
struct ShearWalls {
  std::vector<int> moving;  ///< upper side walls and their flange
};

ShearWalls build_shear_box(Engine& e, const ShearBoxSpec& b, double flange) {
  const double W = b.width, h = b.half_height, top = (2.0 + kUpperWallExtra) * h;
  const double mu_side = std::tan(deg_to_rad(b.side_wall_friction_deg));
  e.add_segment({Vec2(0.0, 0.0), Vec2(W, 0.0), std::tan(deg_to_rad(b.floor_friction_deg))});
  e.add_segment({Vec2(0.0, 0.0), Vec2(0.0, h), mu_side});
  e.add_segment({Vec2(W, 0.0), Vec2(W, h), mu_side});
  e.add_segment({Vec2(W, h), Vec2(W + flange, h), mu_side});  // under the upper half's overhang
  ShearWalls walls;
  walls.moving.push_back(e.add_segment({Vec2(0.0, h), Vec2(0.0, top), mu_side}));
  walls.moving.push_back(e.add_segment({Vec2(W, h), Vec2(W, top), mu_side}));
  walls.moving.push_back(e.add_segment({Vec2(-flange, h), Vec2(0.0, h), mu_side}));  // over the lower half's
  return walls;
}

// The sample: a loose jittered grid rained into the closed box without friction (the tilt
// scenes' preparation, packing.cpp), trimmed to the height 2h.
Packing deposit_sample(const DirectShearScene& scene, const EngineMaker& make_deposition_engine,
                       PackingReport& report, const StatusSink& status) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ShearBoxSpec& b = scene.box;
  const Scene& base = scene.base;
  const double d_max = base.largest_diameter();
  const double fill_height = 2.0 * b.half_height + 2.0 * d_max;
  const double solid_area = b.width * fill_height / (1.0 + base.packing.target_void_ratio);
  const LooseGrid grid = loose_grid(base.packing.sizes, solid_area, b.width, base.packing.seed);
  const double top = (static_cast<double>(grid.rows) + 2.0) * grid.pitch;

  auto engine = make_deposition_engine();
  engine->set_preparation_friction(base.packing.deposition_friction);
  engine->add_segment({Vec2(0.0, 0.0), Vec2(b.width, 0.0), 0.0});
  engine->add_segment({Vec2(0.0, 0.0), Vec2(0.0, top), 0.0});
  engine->add_segment({Vec2(b.width, 0.0), Vec2(b.width, top), 0.0});
  for (const DiscSpec& d : grid.discs) engine->add_disc(d);
  engine->set_gravity(Vec2(0.0, -base.gravity));
  if (status) status("direct shear: depositing " + std::to_string(grid.discs.size()) + " discs (" +
                      describe_deposition_friction(base.packing.deposition_friction) + ")");
  BoxSpec region;
  region.length = b.width;
  region.height = top;
  const SettleResult rest = settle_until_at_rest(*engine, region, 1.5 * std::sqrt(2.0 * top / base.gravity) + 0.3,
                                                 10.0, 0.005, d_max, "deposition", status);
  report.deposited = grid.discs.size();
  report.deposition = {rest.at_rest, rest.sim_time_s, rest.p99_speed, rest.max_speed};
  report.generation_sim_time_s = rest.sim_time_s;

  DiscSnapshot snap;
  engine->snapshot(snap);
  Packing p;
  for (std::size_t i = 0; i < snap.size(); ++i) {
    if (!snap.active[i] || snap.fixed[i]) continue;
    if (snap.position[i].y() > 2.0 * b.half_height) {
      ++report.carved;
      continue;
    }
    p.centre.push_back(snap.position[i]);
    p.radius.push_back(snap.radius[i]);
  }
  report.target_void_ratio = base.packing.target_void_ratio;
  report.deposition_friction = base.packing.deposition_friction;
  report.count_per_size = count_per_size(p, base.packing.sizes);
  report.mass_fraction_per_size = mass_fraction_per_size(p, base.packing.sizes);
  report.generation_wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return p;
}

// Traction across y = h from the contacts whose branch vectors cross it, on the lower side.
Vec2 traction_on_lower_half(const std::vector<Contact>& contacts, const DiscSnapshot& snap, double h) {
  Vec2 f = Vec2::Zero();
  for (const Contact& c : contacts) {
    if (c.b.kind != BodyRef::Kind::Disc) continue;
    const double ya = snap.position[static_cast<std::size_t>(c.a)].y();
    const double yb = snap.position[static_cast<std::size_t>(c.b.index)].y();
    if ((ya < h) == (yb < h)) continue;
    const Vec2 t(c.normal.y(), -c.normal.x());
    const Vec2 on_b = c.normal_force * c.normal + c.tangential_force * t;
    f += yb < h ? on_b : Vec2(-on_b);  // on whichever disc is below
  }
  return f;
}

// Horizontal force the discs exert on the given segments.
double force_on_segments_x(const std::vector<Contact>& contacts, const std::vector<int>& segments) {
  double fx = 0.0;
  for (const Contact& c : contacts) {
    if (c.b.kind != BodyRef::Kind::Segment) continue;
    if (std::find(segments.begin(), segments.end(), c.b.index) == segments.end()) continue;
    const Vec2 t(c.normal.y(), -c.normal.x());
    fx += (c.normal_force * c.normal + c.tangential_force * t).x();
  }
  return fx;
}

void check_sample(const DiscSnapshot& snap, const ShearBoxSpec& b, double flange, std::uint64_t step) {
  for (std::size_t i = 0; i < snap.size(); ++i) {
    if (!snap.active[i]) continue;
    const Vec2& p = snap.position[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      throw SimulationError("direct shear: disc " + std::to_string(i) + " has a non-finite position at step " +
                            std::to_string(step));
    }
    if (p.x() < -flange || p.x() > b.width + 2.0 * flange || p.y() < -b.half_height ||
        p.y() > (3.0 + kUpperWallExtra) * b.half_height) {
      throw SimulationError("direct shear: disc " + std::to_string(i) + " escaped the box at step " +
                            std::to_string(step) + " (x = " + std::to_string(p.x()) + ", y = " +
                            std::to_string(p.y()) + " m)");
    }
  }
}

ShearTestResult shear_one(const DirectShearScene& scene, Engine& engine, const Packing& sample, double sigma_n,
                          const StatusSink& status) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ShearBoxSpec& b = scene.box;
  const ShearLoadingSpec& load = scene.loading;
  const Scene& base = scene.base;
  const double h = b.half_height, L = base.rod_length;
  const double flange = load.max_displacement_m + 2.0 * base.largest_diameter();
  ShearTestResult out;
  out.applied_normal_stress_Pa = sigma_n;

  const ShearWalls walls = build_shear_box(engine, b, flange);
  for (std::size_t i = 0; i < sample.size(); ++i) engine.add_disc({sample.centre[i], sample.radius[i], false});
  out.discs = sample.size();

  // Loading plate: a row of the smallest discs just clear of the side walls, resting on the
  // highest disc; the dead load tops its own weight up to sigma_n W L.
  const double rp = 0.5 * base.smallest_diameter();
  double y_top = 0.0;
  for (std::size_t i = 0; i < sample.size(); ++i) y_top = std::max(y_top, sample.centre[i].y() + sample.radius[i]);
  RigidBodySpec plate;
  const auto plate_discs = static_cast<int>(std::floor((b.width - 0.2 * rp) / (2.0 * rp)));
  const double x0 = 0.5 * (b.width - 2.0 * rp * plate_discs) + rp;
  for (int k = 0; k < plate_discs; ++k) plate.discs.push_back({Vec2(x0 + 2.0 * rp * k, y_top + rp), rp, false});
  const int plate_first = engine.add_rigid_body(plate);
  const double plate_weight = base.material.density * kPi * rp * rp * L * base.gravity * plate_discs;
  const double load_force = sigma_n * b.width * L;
  if (load_force < plate_weight) {
    throw InputError(base.file, "/loading/normal_stress_Pa",
                     "must be at least the loading plate's own weight over the box, " +
                         std::to_string(plate_weight / (b.width * L)) + " Pa (got " + std::to_string(sigma_n) + ")");
  }
  engine.set_body_force(plate_first, Vec2(0.0, -(load_force - plate_weight)));
  engine.set_preparation_friction(std::nullopt);
  engine.set_gravity(Vec2(0.0, -base.gravity));

  const double dt = engine.time_step();
  DiscSnapshot snap;
  std::vector<Contact> contacts;
  auto plate_height = [&] {
    double y = 0.0;
    for (int k = 0; k < plate_discs; ++k) y += snap.position[static_cast<std::size_t>(plate_first + k)].y();
    return y / plate_discs;
  };
  const auto consolidation_steps = static_cast<std::uint64_t>(std::llround(load.consolidation_time_s / dt));
  for (std::uint64_t k = 0; k < consolidation_steps; ++k) engine.step();
  engine.snapshot(snap);
  check_sample(snap, b, flange, engine.steps_taken());
  const double plate_start = plate_height();

  for (int id : walls.moving) engine.set_segment_velocity(id, Vec2(load.shear_velocity_m_per_s, 0.0));
  const auto record_steps =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(scene.record_every_m / load.shear_velocity_m_per_s / dt)));
  const auto total_steps = static_cast<std::uint64_t>(std::llround(load.max_displacement_m / load.shear_velocity_m_per_s / dt));
  // Stresses are averaged over each record interval from about fifty samples: single
  // instants carry the noise of force chains breaking (and, on the dem engine, the paper's
  // overdamped dashpots, whose normal force turns tensile while a contact opens fast).
  const std::uint64_t sample_steps = std::max<std::uint64_t>(1, record_steps / 50);
  Vec2 traction_sum = Vec2::Zero();
  double boundary_sum = 0.0;
  int samples = 0;
  for (std::uint64_t k = 1; k <= total_steps; ++k) {
    engine.step();
    if (k % sample_steps == 0) {
      engine.snapshot(snap);
      engine.contacts(contacts);
      traction_sum += traction_on_lower_half(contacts, snap, h);
      boundary_sum += force_on_segments_x(contacts, walls.moving);
      ++samples;
    }
    if ((k % record_steps != 0 && k != total_steps) || samples == 0) continue;
    engine.snapshot(snap);
    check_sample(snap, b, flange, engine.steps_taken());
    ShearRecord rec;
    rec.displacement_m = static_cast<double>(k) * dt * load.shear_velocity_m_per_s;
    const double overlap = b.width - rec.displacement_m;
    const Vec2 t = traction_sum / samples;
    rec.shear_stress_Pa = stress_of(t.x(), overlap, L);
    rec.normal_stress_Pa = stress_of(-t.y(), overlap, L);
    rec.boundary_shear_stress_Pa = stress_of(-boundary_sum / samples, overlap, L);
    rec.dilation_m = plate_height() - plate_start;
    traction_sum = Vec2::Zero();
    boundary_sum = 0.0;
    samples = 0;
    out.curve.push_back(rec);
    if (status && out.curve.size() % 20 == 0) {
      char line[160];
      std::snprintf(line, sizeof line, "direct shear %.0f Pa: displacement %.1f mm, mobilized %.1f deg", sigma_n,
                    rec.displacement_m * 1e3, rec.mobilized_friction_deg());
      status(line);
    }
  }
  out.steps = engine.steps_taken();

  summarize_shear_curve(out, scene.record_every_m, 0.5 * scene.peak_window_m);
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return out;
}

// The mobilized friction angle of rows [lo, hi) of a curve taken together.
double friction_over_rows(const std::vector<ShearRecord>& curve, std::size_t lo, std::size_t hi) {
  double tau = 0.0, sigma = 0.0;
  for (std::size_t j = lo; j < hi; ++j) {
    tau += curve[j].shear_stress_Pa;
    sigma += curve[j].normal_stress_Pa;
  }
  return sigma > 0.0 ? rad_to_deg(std::atan(tau / sigma)) : 0.0;
}

double envelope_deg(const std::vector<ShearTestResult>& tests, bool peak) {
  double ts = 0.0, ss = 0.0;
  for (const auto& t : tests) {
    // The state's own sigma on the plane (the applied load plus the upper half's weight).
    double sigma = 0.0;
    for (const auto& r : t.curve) sigma += r.normal_stress_Pa;
    sigma /= static_cast<double>(t.curve.size());
    const double tau = sigma * std::tan(deg_to_rad(peak ? t.peak_friction_deg : t.residual_friction_deg));
    ts += tau * sigma;
    ss += sigma * sigma;
  }
  return ss > 0.0 ? rad_to_deg(std::atan(ts / ss)) : 0.0;
}

}  // namespace

void summarize_shear_curve(ShearTestResult& test, double record_every_m, double half_window_m) {
  const std::vector<ShearRecord>& curve = test.curve;
  const std::size_t n = curve.size();
  test.peak_friction_deg = 0.0;
  test.peak_displacement_m = 0.0;
  test.max_dilation_m = 0.0;
  test.residual_friction_deg = 0.0;
  test.peak_at_end_of_travel = false;
  if (n == 0) return;
  const auto half_window = static_cast<std::size_t>(std::max(1.0, std::round(half_window_m / record_every_m)));
  std::size_t peak_row = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half_window ? i - half_window : 0, hi = std::min(n, i + half_window + 1);
    const double phi = friction_over_rows(curve, lo, hi);
    if (phi > test.peak_friction_deg) {
      test.peak_friction_deg = phi;
      test.peak_displacement_m = curve[i].displacement_m;
      peak_row = i;
    }
    test.max_dilation_m = std::max(test.max_dilation_m, curve[i].dilation_m);
  }
  test.peak_at_end_of_travel = peak_row + half_window >= n - 1;
  test.residual_friction_deg = friction_over_rows(curve, n - std::max<std::size_t>(1, n / 4), n);
}

double ShearRecord::mobilized_friction_deg() const {
  return normal_stress_Pa > 0.0 ? rad_to_deg(std::atan(shear_stress_Pa / normal_stress_Pa)) : 0.0;
}

nlohmann::json ShearTestResult::to_json() const {
  return {{"normal_stress_Pa", applied_normal_stress_Pa},
          {"peak_friction_deg", peak_friction_deg},
          {"peak_displacement_m", peak_displacement_m},
          {"peak_at_end_of_travel", peak_at_end_of_travel},
          {"residual_friction_deg", residual_friction_deg},
          {"max_dilation_m", max_dilation_m},
          {"discs", discs},
          {"steps", steps},
          {"wall_time_s", wall_time_s}};
}

bool is_direct_shear_document(const nlohmann::json& document) {
  return document.is_object() && document.contains("kind") && document["kind"] == "direct_shear";
}

DirectShearScene read_direct_shear_scene(const nlohmann::json& document, const std::string& file) {
  DirectShearScene s;
  Scene& base = s.base;
  base.file = file;
  base.dir = std::filesystem::path(file).parent_path().string();
  base.document = std::make_shared<const nlohmann::json>(document);
  JsonReader root(*base.document, file, "");
  if (!root.is_object()) root.fail("a scene must be a JSON object");
  root.at("kind").as_choice({"direct_shear"});
  base.name = root.string("name");
  if (base.name.empty()) root.at("name").fail("must not be empty");
  base.description = root.string_or("description", "");
  base.rod_length = root.number("rod_length", Range::open_closed(0.0, 10.0));
  base.gravity = root.number_or("gravity", 9.81, Range::closed(0.0, 1000.0));
  base.material = read_material(root.at("material"), base.dir);

  JsonReader packing = root.at("packing");
  base.packing.sizes = read_size_classes(packing.at("sizes"));
  base.packing.target_void_ratio = packing.number_or("void_ratio", 0.201, {0.05, 2.0, false, false});
  base.packing.deposition_friction = packing.number_or("deposition_friction", 0.0, Range::closed(0.0, 2.0));
  base.packing.seed = static_cast<std::uint64_t>(packing.integer_or("seed", 1, 0, (1LL << 53)));
  packing.finish();

  JsonReader box = root.at("shear_box");
  s.box.width = box.number("width", Range::open_closed(0.0, 10.0));
  s.box.half_height = box.number("half_height", Range::open_closed(0.0, 10.0));
  s.box.side_wall_friction_deg = box.number_or("side_wall_friction_deg", 0.0, {0.0, 90.0, false, true});
  s.box.floor_friction_deg = box.number_or("floor_friction_deg", 45.0, {0.0, 90.0, false, true});
  box.finish();
  const double d_max = base.largest_diameter();
  if (s.box.half_height < 4.0 * d_max) {
    root.at("shear_box").at("half_height").fail("must hold at least four of the largest discs (" +
                                                std::to_string(4.0 * d_max) + " m)");
  }
  if (s.box.width < 20.0 * d_max) {
    root.at("shear_box").at("width").fail("must be at least twenty of the largest discs (" +
                                          std::to_string(20.0 * d_max) + " m)");
  }

  JsonReader load = root.at("loading");
  for (auto& v : load.at("normal_stress_Pa").as_array(1, 16)) s.loading.normal_stress_Pa.push_back(v.as_number(Range::positive()));
  s.loading.consolidation_time_s = load.number_or("consolidation_time_s", 0.5, Range::open_closed(0.0, 60.0));
  s.loading.shear_velocity_m_per_s = load.number("shear_velocity_m_per_s", Range::open_closed(0.0, 1.0));
  s.loading.max_displacement_m = load.number("max_displacement_m", Range::positive());
  if (s.loading.max_displacement_m > 0.5 * s.box.width) {
    load.at("max_displacement_m").fail("must be at most half the box width (got " +
                                       std::to_string(s.loading.max_displacement_m) + ")");
  }
  load.finish();
  if (auto o = root.find("output")) {
    s.record_every_m = o->number_or("record_every_m", s.record_every_m, Range::positive());
    s.peak_window_m = o->number_or("peak_window_m", s.peak_window_m, Range::positive());
    if (s.peak_window_m > 0.5 * s.loading.max_displacement_m) {
      o->at("peak_window_m").fail("must be at most half the shear travel (loading.max_displacement_m = " +
                                  std::to_string(s.loading.max_displacement_m) + " m)");
    }
    o->finish();
  }
  if (auto ref = root.find("reference")) {
    auto range = ref->at("friction_angle_deg").as_array(2, 2);
    s.reference_friction_deg = {{range[0].as_number({0.0, 90.0}), range[1].as_number({0.0, 90.0})}};
    ref->finish();
  }
  if (auto e = root.find("engines")) {
    if (!e->is_object()) e->fail("must be an object of per-engine settings");
  }
  root.finish();
  return s;
}

DirectShearResult run_direct_shear(const DirectShearScene& scene, const EngineMaker& make_engine,
                                   const EngineMaker& make_deposition_engine, const StatusSink& status) {
  // A slowed clock (Engine::time_dilation) is a tilt protocol's; the shear loading is
  // written in the rods' time and would be run too fast for the scaled inertia.
  if (const auto probe = make_engine(); probe->time_dilation() != 1.0) {
    throw InputError(scene.base.file, "/engines/" + probe->name() + "/restore_time_scale",
                     "slows the tilt protocol; a direct shear test has no tilt (leave it false)");
  }
  DirectShearResult result;
  result.packing = deposit_sample(scene, make_deposition_engine, result.packing_report, status);
  BoxSpec region;
  region.length = scene.box.width;
  region.height = 2.0 * scene.box.half_height;
  const double d_max = scene.base.largest_diameter();
  const double phi = measure_solid_fraction(result.packing, region, SurfaceLine{region.height, 0.0}, d_max,
                                            scene.base.smallest_diameter() / 6.0);
  result.void_ratio = (1.0 - phi) / phi;
  result.packing_report.void_ratio = result.void_ratio;
  for (double sigma : scene.loading.normal_stress_Pa) {
    auto engine = make_engine();
    result.tests.push_back(shear_one(scene, *engine, result.packing, sigma, status));
  }
  result.envelope_peak_deg = envelope_deg(result.tests, true);
  result.envelope_residual_deg = envelope_deg(result.tests, false);
  return result;
}

}  // namespace tiltbox
