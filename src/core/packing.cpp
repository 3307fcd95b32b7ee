#include "core/packing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "core/errors.h"

namespace tiltbox {
namespace {

// Bumped whenever the generator's algorithm changes, so older caches are never used.
// 2: at rest by the 99th-percentile speed (rattlers and a creeping disc or two no longer
//    hold a 50,000-disc deposition to its time cap).
constexpr int kGeneratorVersion = 2;

// Deterministic across standard libraries: mt19937_64's sequence is fixed by the standard,
// the conversions below are ours (std::uniform_*_distribution are implementation-defined).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(uniform() * static_cast<double>(n)); }

 private:
  std::mt19937_64 engine_;
};

struct Motion {
  double kinetic_energy = 0.0;
  double max_speed = 0.0;
  double p99_speed = 0.0;  ///< 99 % of the moving discs are slower
};

Motion measure_motion(const DiscSnapshot& s, std::vector<double>& speeds) {
  Motion m;
  speeds.clear();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.active[i] || s.fixed[i]) continue;
    const double v2 = s.velocity[i].squaredNorm();
    m.kinetic_energy += 0.5 * s.mass[i] * v2;
    speeds.push_back(std::sqrt(v2));
  }
  if (speeds.empty()) return m;
  const auto p99 = speeds.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(speeds.size() - 1));
  std::nth_element(speeds.begin(), p99, speeds.end());
  m.p99_speed = *p99;
  m.max_speed = *std::max_element(p99, speeds.end());
  return m;
}

}  // namespace

SettleResult settle_until_at_rest(Engine& engine, const BoxSpec& box, double min_time_s, double max_time_s,
                                  double speed_tolerance, double margin, const std::string& stage,
                                  const StatusSink& status) {
  const double dt = engine.time_step();
  const auto check_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::lround(0.05 / dt)));
  SettleResult result;
  DiscSnapshot snap;
  std::vector<double> speeds;
  std::uint64_t steps = 0;
  while (static_cast<double>(steps) * dt < max_time_s) {
    for (std::uint64_t k = 0; k < check_every; ++k) engine.step();
    steps += check_every;
    engine.snapshot(snap);
    for (std::size_t i = 0; i < snap.size(); ++i) {
      if (!snap.active[i] || snap.fixed[i]) continue;
      const Vec2& p = snap.position[i];
      if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
        throw SimulationError("packing: disc " + std::to_string(i) + " has a non-finite position after " +
                              std::to_string(engine.steps_taken()) + " steps");
      }
      if (p.y() < -margin || p.x() < -margin || p.x() > box.length + margin) {
        engine.remove_disc(static_cast<int>(i));
        ++result.removed;
      }
    }
    const Motion m = measure_motion(snap, speeds);
    result.p99_speed = m.p99_speed;
    result.max_speed = m.max_speed;
    if (status && steps % (10 * check_every) == 0) {
      char line[160];
      std::snprintf(line, sizeof line, "packing: %s t = %.1f s, 99th-percentile speed %.2g m/s (at rest below %.2g)",
                    stage.c_str(), static_cast<double>(steps) * dt, m.p99_speed, speed_tolerance);
      status(line);
    }
    if (static_cast<double>(steps) * dt >= min_time_s && m.p99_speed < speed_tolerance) {
      result.at_rest = true;
      break;
    }
  }
  result.sim_time_s = static_cast<double>(steps) * dt;
  return result;
}


Packing packing_from(const DiscSnapshot& snap) {
  Packing p;
  for (std::size_t i = 0; i < snap.size(); ++i) {
    if (!snap.active[i] || snap.fixed[i]) continue;
    p.centre.push_back(snap.position[i]);
    p.radius.push_back(snap.radius[i]);
  }
  return p;
}

nlohmann::json PackingReport::Stage::to_json() const {
  return {{"at_rest", at_rest},
          {"sim_time_s", sim_time_s},
          {"p99_speed_m_per_s", p99_speed_m_per_s},
          {"max_speed_m_per_s", max_speed_m_per_s}};
}

nlohmann::json PackingReport::to_json() const {
  const bool measured = void_ratio > 0.0;  // a packing file's is not
  return {{"target_void_ratio", target_void_ratio},
          {"void_ratio", void_ratio},
          {"void_ratio_on_target", measured ? nlohmann::json(std::abs(void_ratio - target_void_ratio) <= kVoidRatioTolerance)
                                            : nlohmann::json()},
          {"deposition_friction", deposition_friction},
          {"count_per_size", count_per_size},
          {"mass_fraction_per_size", mass_fraction_per_size},
          {"deposited", deposited},
          {"carved", carved},
          {"lost_in_slump", lost_in_slump},
          {"deposition", deposition.to_json()},
          {"slump", slump.to_json()},
          {"generation_wall_time_s", generation_wall_time_s},
          {"generation_sim_time_s", generation_sim_time_s},
          {"from_cache", from_cache},
          {"source", source}};
}

nlohmann::json packing_key(const Scene& scene, const Engine& deposition_engine) {
  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& c : scene.packing.sizes) sizes.push_back({c.diameter, c.weight_fraction});
  auto wall = [](const WallSpec& w) {
    return w.kind == WallSpec::Kind::Rough ? nlohmann::json{{"rough", w.disc_diameter}}
                                           : nlohmann::json{{"flat", w.friction_deg}};
  };
  nlohmann::json key = {{"generator_version", kGeneratorVersion},
                        {"box", {scene.box.length, scene.box.height, wall(scene.box.floor),
                                 scene.box.upslope_wall ? wall(*scene.box.upslope_wall) : nlohmann::json(nullptr)}},
                        {"sizes", sizes},
                        {"target_void_ratio", scene.packing.target_void_ratio},
                        {"seed", scene.packing.seed},
                        {"crest_height", scene.packing.crest_height},
                        {"slump_time_s", scene.packing.slump_time_s},
                        {"rod_length", scene.rod_length},
                        {"gravity", scene.gravity},
                        {"material", scene.material.to_json()},
                        {"engine", deposition_engine.name()},
                        {"engine_settings", deposition_engine.settings()}};
  // Only when set, so the frictionless packings cached before the key existed stay valid.
  if (scene.packing.deposition_friction > 0.0) key["deposition_friction"] = scene.packing.deposition_friction;
  return key;
}

std::string describe_deposition_friction(double mu) {
  if (mu <= 0.0) return "frictionless";
  char buf[48];
  std::snprintf(buf, sizeof buf, "friction %.4g", mu);
  return buf;
}

LooseGrid loose_grid(const std::vector<SizeClass>& sizes, double solid_area, double width, std::uint64_t seed) {
  std::vector<double> radii;
  double d_max = 0.0;
  for (const auto& c : sizes) {
    const double r = 0.5 * c.diameter;
    const auto n = static_cast<std::size_t>(std::lround(c.weight_fraction * solid_area / (kPi * r * r)));
    radii.insert(radii.end(), n, r);
    d_max = std::max(d_max, c.diameter);
  }
  Random rng(seed);
  for (std::size_t i = radii.size(); i > 1; --i) std::swap(radii[i - 1], radii[rng.below(i)]);

  LooseGrid grid;
  grid.pitch = 1.1 * d_max;
  const auto columns = static_cast<std::size_t>(std::floor(width / grid.pitch));
  const double column_width = width / static_cast<double>(columns);
  grid.rows = (radii.size() + columns - 1) / columns;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const std::size_t row = i / columns, col = i % columns;
    const double slack = 0.5 * column_width - radii[i];
    const double x = (static_cast<double>(col) + 0.5) * column_width + 0.9 * slack * (2.0 * rng.uniform() - 1.0);
    const double y = 0.5 * grid.pitch + static_cast<double>(row) * grid.pitch;
    grid.discs.push_back({Vec2(x, y), radii[i], false});
  }
  return grid;
}

Packing generate_wedge_packing(const Scene& scene, const EngineMaker& make_engine, PackingReport& report,
                               const StatusSink& status) {
  const auto wall_start = std::chrono::steady_clock::now();
  const BoxSpec& box = scene.box;
  const double d_max = scene.largest_diameter();
  const double target_fraction = 1.0 / (1.0 + scene.packing.target_void_ratio);

  // Enough discs for a dense bed a little deeper than the crest, so carving leaves a full wedge.
  const double bed_height = scene.packing.crest_height + 2.0 * d_max;
  const double solid_area = target_fraction * box.length * bed_height;
  const LooseGrid grid = loose_grid(scene.packing.sizes, solid_area, box.length, scene.packing.seed);
  const double top = (static_cast<double>(grid.rows) + 1.0) * grid.pitch;

  auto engine = make_engine();
  engine->set_preparation_friction(scene.packing.deposition_friction);
  build_box_walls(*engine, box, scene.material.friction_coefficient());
  const BoxWalls temporary = build_deposition_walls(*engine, box, top + grid.pitch);
  for (const DiscSpec& d : grid.discs) engine->add_disc(d);
  engine->set_gravity(Vec2(0.0, -scene.gravity));
  report.deposited = grid.discs.size();
  if (status) status("packing: depositing " + std::to_string(grid.discs.size()) + " discs (" +
                      describe_deposition_friction(scene.packing.deposition_friction) + ")");

  const double fall_time = std::sqrt(2.0 * top / scene.gravity);
  SettleResult deposition =
      settle_until_at_rest(*engine, box, 1.5 * fall_time + 0.3, 10.0, 0.005, d_max, "deposition", status);
  report.deposition = {deposition.at_rest, deposition.sim_time_s, deposition.p99_speed, deposition.max_speed};
  report.generation_sim_time_s += deposition.sim_time_s;

  // Carve: remove every disc whose centre lies above the wedge surface or the box.
  const SurfaceLine surface = nominal_surface(scene);
  DiscSnapshot snap;
  engine->snapshot(snap);
  for (std::size_t i = 0; i < snap.size(); ++i) {
    if (!snap.active[i] || snap.fixed[i]) continue;
    const Vec2& p = snap.position[i];
    if (p.y() > surface.height_at(p.x()) || p.y() > box.height) {
      engine->remove_disc(static_cast<int>(i));
      ++report.carved;
    }
  }
  for (int id : temporary.segments) engine->remove_segment(id);

  // Slump with friction, free toe.
  if (status) status("packing: carved " + std::to_string(report.carved) + ", slumping with friction");
  engine->set_preparation_friction(std::nullopt);
  SettleResult slump = settle_until_at_rest(*engine, box, scene.packing.slump_time_s, scene.packing.slump_time_s + 5.0, 5e-4,
                              d_max, "slump", status);
  report.slump = {slump.at_rest, slump.sim_time_s, slump.p99_speed, slump.max_speed};
  report.generation_sim_time_s += slump.sim_time_s;
  report.lost_in_slump = slump.removed + deposition.removed;

  engine->snapshot(snap);
  Packing packing = packing_from(snap);
  report.target_void_ratio = scene.packing.target_void_ratio;
  report.deposition_friction = scene.packing.deposition_friction;
  const SurfaceLine fitted = fit_surface(snap, 2.0 * d_max, 2.0 * d_max, box.length - 2.0 * d_max);
  const double phi = measure_solid_fraction(packing, box, fitted, d_max, scene.smallest_diameter() / 6.0);
  report.void_ratio = (1.0 - phi) / phi;
  report.count_per_size = count_per_size(packing, scene.packing.sizes);
  report.mass_fraction_per_size = mass_fraction_per_size(packing, scene.packing.sizes);
  report.generation_wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return packing;
}

double measure_solid_fraction(const Packing& packing, const BoxSpec& box, const SurfaceLine& surface, double inset,
                              double spacing) {
  double r_max = 0.0;
  for (double r : packing.radius) r_max = std::max(r_max, r);
  const double cell = 2.0 * r_max;
  const int nx = static_cast<int>(std::ceil(box.length / cell)) + 1;
  const int ny = static_cast<int>(std::ceil(box.height / cell)) + 1;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(nx * ny));
  auto cell_of = [&](double v, int n) { return std::clamp(static_cast<int>(std::floor(v / cell)), 0, n - 1); };
  for (std::size_t i = 0; i < packing.size(); ++i) {
    grid[static_cast<std::size_t>(cell_of(packing.centre[i].y(), ny) * nx + cell_of(packing.centre[i].x(), nx))]
        .push_back(i);
  }
  std::size_t inside = 0, covered = 0;
  const double surface_cos = std::cos(deg_to_rad(surface.inclination_deg));
  for (double x = inset + 0.5 * spacing; x < box.length - inset; x += spacing) {
    const double y_top = surface.height_at(x) - inset / surface_cos;
    for (double y = inset + 0.5 * spacing; y < std::min(y_top, box.height); y += spacing) {
      ++inside;
      const int cx = cell_of(x, nx), cy = cell_of(y, ny);
      bool hit = false;
      for (int j = std::max(0, cy - 1); j <= std::min(ny - 1, cy + 1) && !hit; ++j) {
        for (int i = std::max(0, cx - 1); i <= std::min(nx - 1, cx + 1) && !hit; ++i) {
          for (std::size_t k : grid[static_cast<std::size_t>(j * nx + i)]) {
            if ((packing.centre[k] - Vec2(x, y)).squaredNorm() <= packing.radius[k] * packing.radius[k]) {
              hit = true;
              break;
            }
          }
        }
      }
      if (hit) ++covered;
    }
  }
  return inside ? static_cast<double>(covered) / static_cast<double>(inside) : 0.0;
}

namespace {

std::size_t nearest_class(double radius, const std::vector<SizeClass>& sizes) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < sizes.size(); ++c) {
    if (std::abs(sizes[c].diameter - 2.0 * radius) < std::abs(sizes[best].diameter - 2.0 * radius)) best = c;
  }
  return best;
}

}  // namespace

std::vector<std::size_t> count_per_size(const Packing& packing, const std::vector<SizeClass>& sizes) {
  std::vector<std::size_t> counts(sizes.size(), 0);
  if (sizes.empty()) return counts;
  for (double r : packing.radius) ++counts[nearest_class(r, sizes)];
  return counts;
}

std::vector<double> mass_fraction_per_size(const Packing& packing, const std::vector<SizeClass>& sizes) {
  std::vector<double> area(sizes.size(), 0.0);
  if (sizes.empty()) return area;
  double total = 0.0;
  for (double r : packing.radius) {
    area[nearest_class(r, sizes)] += r * r;
    total += r * r;
  }
  for (double& a : area) a = total > 0.0 ? a / total : 0.0;
  return area;
}

Packing read_packing_file(const std::string& file, const Scene& scene) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot open packing file");
  return read_packing_stream(in, file, scene);
}

Packing read_packing_stream(std::istream& in, const std::string& file, const Scene& scene) {
  Packing p;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    if (tokens.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    if (p.size() == 0 && tokens.size() == 3 && tokens[0] == "x" && tokens[1] == "y" && tokens[2] == "r") continue;
    if (tokens.size() != 3) {
      throw InputError(file, where, "expected 3 values x, y, r (got " + std::to_string(tokens.size()) + ")");
    }
    double v[3];
    for (int k = 0; k < 3; ++k) {
      std::size_t used = 0;
      try {
        v[k] = std::stod(tokens[static_cast<std::size_t>(k)], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != tokens[static_cast<std::size_t>(k)].size() || !std::isfinite(v[k])) {
        throw InputError(file, where, "not a finite number: \"" + tokens[static_cast<std::size_t>(k)] + "\"");
      }
    }
    if (!(v[2] > 0.0)) throw InputError(file, where, "radius must be > 0 (got " + tokens[2] + ")");
    if (v[0] < 0.0 || v[0] > scene.box.length || v[1] < 0.0 || v[1] > scene.box.height) {
      throw InputError(file, where, "disc centre (" + tokens[0] + ", " + tokens[1] + ") lies outside the box");
    }
    p.centre.emplace_back(v[0], v[1]);
    p.radius.push_back(v[2]);
  }
  if (p.size() == 0) throw InputError(file, "", "packing file holds no discs");
  return p;
}

}  // namespace tiltbox
