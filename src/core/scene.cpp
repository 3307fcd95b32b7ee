#include "core/scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/json_reader.h"
#include "core/vec.h"

namespace tiltbox {
namespace {

WallSpec read_wall(JsonReader r) {
  WallSpec w;
  const std::string kind = r.at("kind").as_choice({"rough", "flat"});
  if (kind == "rough") {
    w.kind = WallSpec::Kind::Rough;
    w.disc_diameter = r.number("disc_diameter", Range::open_closed(0.0, 0.1));
  } else {
    w.kind = WallSpec::Kind::Flat;
    w.friction_deg = r.number("friction_deg", {0.0, 90.0, false, true});
  }
  r.finish();
  return w;
}

BoxSpec read_box(JsonReader r) {
  BoxSpec b;
  b.length = r.number("length", Range::open_closed(0.0, 100.0));
  b.height = r.number("height", Range::open_closed(0.0, 100.0));
  b.floor = read_wall(r.at("floor"));
  if (auto w = r.find("upslope_wall"); w && !w->is_null()) b.upslope_wall = read_wall(*w);
  r.finish();
  return b;
}

}  // namespace

std::vector<SizeClass> read_size_classes(JsonReader sizes) {
  std::vector<SizeClass> out;
  double fraction_sum = 0.0;
  for (auto& item : sizes.as_array(1, 8)) {
    SizeClass c;
    c.diameter = item.number("diameter", Range::open_closed(0.0, 0.1));
    c.weight_fraction = item.number("weight_fraction", Range::open_closed(0.0, 1.0));
    item.finish();
    fraction_sum += c.weight_fraction;
    out.push_back(c);
  }
  if (std::abs(fraction_sum - 1.0) > 1e-6) {
    sizes.fail("weight fractions must sum to 1 (got " + std::to_string(fraction_sum) + ")");
  }
  return out;
}

namespace {

PackingSpec read_packing(JsonReader r, const Scene& scene) {
  PackingSpec p;
  p.sizes = read_size_classes(r.at("sizes"));
  p.target_void_ratio = r.number_or("void_ratio", p.target_void_ratio, {0.05, 2.0, false, false});
  p.deposition_friction = r.number_or("deposition_friction", p.deposition_friction, Range::closed(0.0, 2.0));
  p.seed = static_cast<std::uint64_t>(r.integer_or("seed", 1, 0, (1LL << 53)));
  p.slump_time_s = r.number_or("slump_time_s", p.slump_time_s, Range::closed(0.0, 60.0));

  JsonReader region = r.at("region");
  const std::string kind = region.at("kind").as_choice({"wedge", "file"});
  if (kind == "wedge") {
    p.region = PackingSpec::Region::Wedge;
    p.crest_height = region.number("crest_height", Range::positive());
    if (p.crest_height > scene.box.height) {
      region.at("crest_height").fail("must not exceed the box height " + std::to_string(scene.box.height) +
                                     " (got " + std::to_string(p.crest_height) + ")");
    }
  } else {
    p.region = PackingSpec::Region::File;
    std::filesystem::path file = region.string("path");
    if (file.is_relative()) file = std::filesystem::path(scene.dir) / file;
    std::error_code error;  // a path the file system refuses (too long, ...) is missing too
    if (!std::filesystem::is_regular_file(file, error)) region.at("path").fail("no such file: " + file.string());
    p.file = file.string();
    p.crest_height = region.number("crest_height", Range::positive());
  }
  region.finish();
  r.finish();
  return p;
}

TiltSpec read_tilt(JsonReader r) {
  TiltSpec t;
  t.initial_box_angle_deg = r.number_or("initial_box_angle_deg", 0.0, Range::closed(-10.0, 80.0));
  t.rate_deg_per_s = r.number("rate_deg_per_s", Range::open_closed(0.0, 90.0));
  t.max_box_angle_deg = r.number("max_box_angle_deg", Range::closed(-10.0, 80.0));
  t.settle_time_s = r.number_or("settle_time_s", t.settle_time_s, Range::closed(0.0, 60.0));
  if (r.has("hold_slope_deg")) t.hold_slope_deg = r.number("hold_slope_deg", {0.0, 90.0, true, true});
  t.hold_time_s = r.number_or("hold_time_s", t.hold_time_s, Range::open_closed(0.0, 600.0));
  if (r.has("freeze_below_depth_m")) t.freeze_below_depth_m = r.number("freeze_below_depth_m", Range::open_closed(0.0, 10.0));
  if (t.max_box_angle_deg <= t.initial_box_angle_deg) {
    r.at("max_box_angle_deg").fail("must exceed initial_box_angle_deg (" + std::to_string(t.initial_box_angle_deg) +
                                   ")");
  }
  r.finish();
  return t;
}

FailureSpec read_failure(JsonReader r, double surface_length) {
  FailureSpec f;
  f.threshold_m = r.number("threshold_m", Range::open_closed(0.0, 1.0));
  f.watch_depth_m = r.number_or("watch_depth_m", 0.0, Range::closed(0.0, 1.0));
  if (auto w = r.find("window_m")) {
    auto ends = w->as_array(2, 2);
    f.window_start_m = ends[0].as_number(Range::closed(0.0, surface_length));
    f.window_end_m = ends[1].as_number(Range::closed(0.0, surface_length));
    if (f.window_end_m <= f.window_start_m) w->fail("the window's end must lie beyond its start");
  } else {
    f.window_start_m = 0.05 * surface_length;
    f.window_end_m = 0.95 * surface_length;
  }
  const std::string stat = r.choice_or("statistic", "mean", {"mean", "median", "p90", "max"});
  f.statistic = stat == "mean"     ? FailureSpec::Statistic::Mean
                : stat == "median" ? FailureSpec::Statistic::Median
                : stat == "p90"    ? FailureSpec::Statistic::P90
                                   : FailureSpec::Statistic::Max;
  f.stop_after_deg = r.number_or("stop_after_deg", f.stop_after_deg, Range::closed(0.0, 90.0));
  f.slip_threshold_m = r.number_or("slip_threshold_m", f.slip_threshold_m, Range::open_closed(0.0, 1.0));
  f.runaway_m_per_deg = r.number_or("runaway_m_per_deg", f.runaway_m_per_deg, Range::open_closed(0.0, 1.0));
  f.runaway_window_deg = r.number_or("runaway_window_deg", f.runaway_window_deg, Range::open_closed(0.0, 10.0));
  f.creep_window_deg = r.number_or("creep_window_deg", f.creep_window_deg, Range::open_closed(0.0, 10.0));
  if (auto extra = r.find("extra_thresholds_m")) {
    f.extra_thresholds_m.clear();
    for (auto& v : extra->as_array(0, 16)) f.extra_thresholds_m.push_back(v.as_number(Range::open_closed(0.0, 1.0)));
  }
  r.finish();
  return f;
}

OutputSpec read_output(JsonReader r) {
  OutputSpec o;
  o.record_every_deg = r.number_or("record_every_deg", o.record_every_deg, Range::open_closed(0.0, 10.0));
  o.series = r.boolean_or("series", o.series);
  o.final_packing = r.boolean_or("final_packing", o.final_packing);
  o.pictures = r.boolean_or("pictures", o.pictures);
  o.vtk = r.boolean_or("vtk", o.vtk);
  o.contacts_csv = r.boolean_or("contacts_csv", o.contacts_csv);
  r.finish();
  return o;
}

ReinforcementSpec read_reinforcement(JsonReader r, const Scene& s) {
  ReinforcementSpec spec;
  const double surface_length = std::hypot(s.box.length, s.packing.crest_height);
  if (auto t = r.find("tape")) {
    ReinforcementSpec::Tape tape;
    tape.strips = static_cast<int>(t->integer_or("strips", tape.strips, 1, 100));
    tape.strip_length_m = t->number_or("strip_length_m", tape.strip_length_m, Range::open_closed(0.0, 10.0));
    tape.depth_m = t->number_or("depth_m", tape.depth_m, Range::open_closed(0.0, 1.0));
    tape.gap_m = t->number_or("gap_m", tape.gap_m, Range::closed(0.0, 10.0));
    const double covered = tape.strips * tape.strip_length_m + (tape.strips - 1) * tape.gap_m;
    if (covered > surface_length) {
      t->fail("the strips cover " + std::to_string(covered) + " m, more than the surface's " +
              std::to_string(surface_length) + " m");
    }
    if (tape.depth_m < s.largest_diameter()) t->at("depth_m").fail("must be at least one large rod diameter");
    t->finish();
    spec.tape = tape;
  }
  if (auto b = r.find("toe_block")) {
    ReinforcementSpec::ToeBlock block;
    block.length_m = b->number("length_m", Range::open_closed(0.0, 0.5 * s.box.length));
    if (b->has("height_m")) block.height_m = b->number("height_m", Range::open_closed(0.0, s.box.height));
    if (b->has("friction_deg")) block.friction_deg = b->number("friction_deg", Range::closed(0.0, 89.0));
    b->finish();
    spec.toe_block = block;
  }
  if (auto n = r.find("nails")) {
    ReinforcementSpec::Nails nails;
    nails.length_m = n->number_or("length_m", nails.length_m, Range::open_closed(0.0, 1.0));
    nails.embedment_m = n->number_or("embedment_m", nails.embedment_m, Range::open_closed(0.0, nails.length_m));
    nails.angle_to_surface_deg = n->number_or("angle_to_surface_deg", nails.angle_to_surface_deg, Range::closed(0.0, 180.0));
    nails.thickness_m = n->number_or("thickness_m", nails.thickness_m, Range::open_closed(0.0, 0.02));
    if (nails.thickness_m < 0.25 * s.smallest_diameter() * (1.0 - 1e-9)) {
      // A quarter keeps a type II sheet's discs at 0.2 mm radius, within the sizes Box2D is
      // made for at its 1 mm unit, and a 10 cm sheet at 501 discs. The dem engine, whose time
      // step is chosen for the smallest rod, refuses any sheet thinner than that rod when it
      // builds the model (build_reinforcement).
      n->at("thickness_m").fail("must be at least a quarter of the smallest rod diameter (" +
                                format_number(0.25 * s.smallest_diameter()) + " m)");
    }
    nails.void_only = n->boolean_or("void_only", false);
    if (auto ins = n->find("insertion")) {
      const std::string how = ins->as_string();
      if (how == "push") {
        nails.insertion = ReinforcementSpec::Nails::Insertion::Push;
      } else if (how != "remove") {
        ins->fail("must be \"remove\" or \"push\", not \"" + how + "\"");
      }
    }
    if (n->has("insertion_speed_m_s")) {
      if (nails.insertion != ReinforcementSpec::Nails::Insertion::Push) {
        n->at("insertion_speed_m_s").fail("applies to \"insertion\": \"push\" only");
      }
      nails.insertion_speed_m_s = n->number("insertion_speed_m_s", Range::open_closed(0.0, 1.0));
    }
    if (nails.void_only && nails.insertion == ReinforcementSpec::Nails::Insertion::Push) {
      n->at("void_only").fail("is a control of \"insertion\": \"remove\" (a pushed sheet leaves no void)");
    }
    if (n->has("friction_deg")) nails.friction_deg = n->number("friction_deg", Range::closed(0.0, 89.0));
    if (auto pos = n->find("positions_along_m")) {
      for (JsonReader x : pos->as_array(1, 100)) nails.positions_along_m.push_back(x.as_number(Range::closed(0.0, surface_length)));
      nails.count = static_cast<int>(nails.positions_along_m.size());
      if (n->has("count") && n->integer("count", 1, 100) != nails.count) {
        n->at("count").fail("must equal the number of positions_along_m (or be left out)");
      }
    } else {
      nails.count = static_cast<int>(n->integer_or("count", nails.count, 1, 100));
    }
    n->finish();
    spec.nails = nails;
  }
  r.finish();
  return spec;
}

AnalysisSpec read_analysis(JsonReader r) {
  AnalysisSpec a;
  a.enabled = true;
  a.every_deg = r.number_or("every_deg", a.every_deg, Range::closed(0.0, 90.0));
  if (auto c = r.find("cells")) {
    a.cells_along_m = c->number_or("along_m", a.cells_along_m, Range::open_closed(0.0, 10.0));
    a.cell_length_m = c->number_or("length_m", a.cell_length_m, Range::open_closed(0.0, 10.0));
    a.cell_depth_m = c->number_or("depth_m", a.cell_depth_m, Range::open_closed(0.0, 1.0));
    a.rows = static_cast<int>(c->integer_or("rows", a.rows, 1, 200));
    if (a.cell_length_m > a.cells_along_m) c->fail("length_m must not exceed along_m");
    c->finish();
  }
  a.bin_deg = r.number_or("bin_deg", a.bin_deg, Range::closed(1.0, 45.0));
  if (const double bins = 180.0 / a.bin_deg; std::abs(bins - std::round(bins)) > 1e-9) {
    r.at("bin_deg").fail("must divide 180 (got " + std::to_string(a.bin_deg) + ")");
  }
  a.internal_friction_deg = r.number_or("internal_friction_deg", a.internal_friction_deg, Range::open_closed(0.0, 60.0));
  if (auto regions = r.find("regions")) {
    for (JsonReader g : regions->as_array(0, 1000)) {
      AnalysisSpec::Region region;
      region.name = g.string("name");
      if (region.name.empty() || region.name.find_first_of(",\"\n") != std::string::npos) {
        g.at("name").fail("must be a non-empty name without commas, quotes or line breaks");
      }
      auto range = [&](const std::string& key, double& lo, double& hi) {
        JsonReader v = g.at(key);
        auto ends = v.as_array(2, 2);
        lo = ends[0].as_number(Range::closed(-10.0, 10.0));
        hi = ends[1].as_number(Range::closed(-10.0, 10.0));
        if (hi <= lo) v.fail("the end must lie beyond the start (got [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
      };
      range("x_m", region.x0, region.x1);
      range("y_m", region.y0, region.y1);
      g.finish();
      a.regions.push_back(region);
    }
  }
  r.finish();
  return a;
}

Reference read_reference(JsonReader r) {
  Reference ref;
  ref.case_id = r.string_or("case", "");
  if (auto e = r.find("experiment_deg")) {
    auto ends = e->as_array(2, 2);
    const double lo = ends[0].as_number(Range::closed(0.0, 90.0));
    const double hi = ends[1].as_number(Range::closed(0.0, 90.0));
    if (hi < lo) e->fail("must be [low, high] with low <= high");
    ref.experiment_deg = std::make_pair(lo, hi);
  }
  if (auto d = r.find("paper_dem_deg")) ref.paper_dem_deg = d->as_number(Range::closed(0.0, 90.0));
  r.finish();
  return ref;
}

}  // namespace

double Scene::largest_diameter() const {
  double d = 0.0;
  for (const auto& c : packing.sizes) d = std::max(d, c.diameter);
  return d;
}

double Scene::smallest_diameter() const {
  double d = packing.sizes.empty() ? 0.0 : packing.sizes.front().diameter;
  for (const auto& c : packing.sizes) d = std::min(d, c.diameter);
  return d;
}

double Scene::bond_to_smallest_weight() const {
  const double r = 0.5 * smallest_diameter();
  const double weight = material.density * kPi * r * r * rod_length * gravity;
  return adhesion.enabled() && weight > 0.0 ? adhesion.force(0.0, r, r) / weight : 0.0;
}

std::string to_string(FailureSpec::Statistic s) {
  switch (s) {
    case FailureSpec::Statistic::Mean: return "mean";
    case FailureSpec::Statistic::Median: return "median";
    case FailureSpec::Statistic::P90: return "p90";
    case FailureSpec::Statistic::Max: return "max";
  }
  return "mean";
}

Scene read_scene(const nlohmann::json& document, const std::string& file) {
  Scene s;
  s.file = file;
  s.dir = std::filesystem::path(file).parent_path().string();
  s.document = std::make_shared<const nlohmann::json>(document);
  JsonReader root(*s.document, file, "");
  if (!root.is_object()) root.fail("a scene must be a JSON object");

  if (root.has("kind")) root.at("kind").as_choice({"tilt"});  // direct shear scenes: direct_shear.h
  s.name = root.string("name");
  if (s.name.empty()) root.at("name").fail("must not be empty");
  s.description = root.string_or("description", "");
  s.rod_length = root.number("rod_length", Range::open_closed(0.0, 10.0));
  s.gravity = root.number_or("gravity", 9.81, Range::closed(0.0, 1000.0));
  s.box = read_box(root.at("box"));
  s.material = read_material(root.at("material"), s.dir);
  s.packing = read_packing(root.at("packing"), s);
  if (auto a = root.find("adhesion")) s.adhesion = AdhesionLaw::read(*a);
  s.tilt = read_tilt(root.at("tilt"));
  const double surface_length = std::hypot(s.box.length, s.packing.crest_height);
  s.failure = read_failure(root.at("failure"), surface_length);
  if (auto o = root.find("output")) s.output = read_output(*o);
  if (auto a = root.find("analysis")) s.analysis = read_analysis(*a);
  if (auto rf = root.find("reinforcement")) s.reinforcement = read_reinforcement(*rf, s);
  if ((s.output.pictures || s.output.vtk || s.output.contacts_csv) && !s.analysis.enabled) {
    root.at("output").fail("pictures, vtk and contacts_csv need an analysis block (they show the analysed states)");
  }
  if (auto ref = root.find("reference")) s.reference = read_reference(*ref);

  // Engine settings are validated by each engine adapter (engines/engine_factory.h); the
  // core only checks the block is an object.
  if (auto e = root.find("engines")) {
    if (!e->is_object()) e->fail("must be an object of per-engine settings");
  }

  // Physical sense across fields.
  if (s.largest_diameter() * 4.0 > s.packing.crest_height) {
    root.at("packing").at("sizes").fail("the largest disc (" + std::to_string(s.largest_diameter()) +
                                        " m) must be at most a quarter of the crest height");
  }
  if (s.box.floor.kind == WallSpec::Kind::Rough && s.box.floor.disc_diameter > s.box.length / 4.0) {
    root.at("box").at("floor").at("disc_diameter").fail("must be at most a quarter of the box length");
  }
  root.finish();
  return s;
}

SceneOverride SceneOverride::parse(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || text[0] != '/') {
    throw InputError("--set", "", "expected /json/pointer=value (got \"" + text + "\")");
  }
  SceneOverride o;
  o.pointer = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  o.value = nlohmann::json::parse(value, nullptr, /*allow_exceptions=*/false);
  if (o.value.is_discarded()) o.value = value;
  return o;
}

nlohmann::json load_document(const std::string& file, const std::vector<SceneOverride>& overrides) {
  nlohmann::json doc = JsonReader::parse_file(file);
  for (const auto& o : overrides) {
    try {
      doc[nlohmann::json::json_pointer(o.pointer)] = o.value;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file, o.pointer, std::string("cannot apply --set: ") + e.what());
    }
  }
  return doc;
}

Scene load_scene(const std::string& file, const std::vector<SceneOverride>& overrides) {
  return read_scene(load_document(file, overrides), file);
}

}  // namespace tiltbox
