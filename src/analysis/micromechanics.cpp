#include "analysis/micromechanics.h"

#include <algorithm>
#include <cmath>

namespace tiltbox {
namespace {

int bin_of(double value, double lo, double bin_deg, std::size_t bins) {
  const auto b = static_cast<long>(std::floor((value - lo) / bin_deg));
  return static_cast<int>(std::clamp<long>(b, 0, static_cast<long>(bins) - 1));
}

std::uint64_t pair_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

std::optional<double> mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Eq. 13 over a set of contacts: tan(phi_mo) = sum f sin(theta + phi_mu) / sum f cos(theta + phi_mu).
// theta + phi_mu is the angle of the contact force on the upper disc from the outward
// surface normal, so the sums are those of the force's components along the surface
// (upslope, the resisting sense) and normal to it.
struct MobilizedSums {
  double shear = 0.0, normal = 0.0;
  std::size_t count = 0;
  void add(const Contact& c, const SlopeAxes& axes) {
    const Vec2 f_on_b = contact_force_on_b(c);
    const Vec2 on_upper = c.normal.dot(axes.outward) >= 0.0 ? f_on_b : Vec2(-f_on_b);
    shear += on_upper.dot(axes.upslope);
    normal += on_upper.dot(axes.outward);
    ++count;
  }
  std::optional<double> angle_deg() const {
    if (count == 0 || normal <= 0.0) return std::nullopt;
    return rad_to_deg(std::atan2(shear, normal));
  }
};

// F_S = tan(phi) / tan(phi_mo); none when phi_mo is missing or not positive.
std::optional<double> safety_factor_of(double internal_friction_deg, const std::optional<double>& phi_mo_deg) {
  if (!phi_mo_deg || *phi_mo_deg <= 0.0) return std::nullopt;
  return std::tan(deg_to_rad(internal_friction_deg)) / std::tan(deg_to_rad(*phi_mo_deg));
}

double displacement_of(const DiscSnapshot& now, const DiscSnapshot& start, std::size_t i) {
  return (now.position[i] - start.position[i]).norm();
}

// The strains of one reference state (where the discs were) to `now`: per cell, per row and
// over the whole band, each of the free discs whose centre lay there in `ref`.
struct GroupStrains {
  std::vector<std::optional<StrainMeasure>> cells, rows;
  std::optional<StrainMeasure> region;
};

GroupStrains group_strains(const std::vector<SlopeCell>& cells, int rows, const DiscSnapshot& ref,
                           const DiscSnapshot& now, const SurfaceLine& surface, const SlopeAxes& axes) {
  struct Group {
    std::vector<Vec2> before, after;
    void add(const Vec2& b, const Vec2& a) {
      before.push_back(b);
      after.push_back(a);
    }
  };
  std::vector<Group> by_cell(cells.size()), by_row(static_cast<std::size_t>(rows));
  Group region;
  for (std::size_t i = 0; i < ref.size() && i < now.size(); ++i) {
    if (!ref.active[i] || !now.active[i] || ref.fixed[i] || now.fixed[i]) continue;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (!cells[k].contains(surface, ref.position[i])) continue;
      by_cell[k].add(ref.position[i], now.position[i]);
      by_row[static_cast<std::size_t>(cells[k].row)].add(ref.position[i], now.position[i]);
      region.add(ref.position[i], now.position[i]);
      break;
    }
  }
  GroupStrains out;
  for (const Group& g : by_cell) out.cells.push_back(best_fit_strain(g.before, g.after, axes));
  for (const Group& g : by_row) out.rows.push_back(best_fit_strain(g.before, g.after, axes));
  out.region = best_fit_strain(region.before, region.after, axes);
  return out;
}

}  // namespace

double contact_angle_deg(const Vec2& normal, const SlopeAxes& axes) {
  const Vec2 n = normal.dot(axes.outward) >= 0.0 ? normal : Vec2(-normal);
  const double theta = rad_to_deg(std::atan2(n.dot(axes.upslope), n.dot(axes.outward)));
  return theta >= 90.0 ? theta - 180.0 : theta;
}

double normal_direction_deg(const Vec2& normal, const SlopeAxes& axes) {
  double alpha = rad_to_deg(std::atan2(normal.dot(axes.outward), normal.dot(axes.upslope)));
  if (alpha < 0.0) alpha += 180.0;
  return alpha >= 180.0 ? alpha - 180.0 : alpha;
}

StateAnalysis analyse_state(const AnalysisSpec& spec, const AnalysisInputs& in) {
  StateAnalysis out;
  const SlopeAxes axes(in.surface);
  const std::vector<SlopeCell> cells = measurement_cells(spec, in.surface, in.box_length);
  const auto theta_bins = static_cast<std::size_t>(std::lround(180.0 / spec.bin_deg));
  out.fabric.bin_deg = spec.bin_deg;
  out.fabric.alpha_counts.assign(theta_bins, 0.0);
  out.fabric.theta_counts.assign(theta_bins, 0.0);

  // The analysed region is the union of the cells: a band along the surface.
  const double along0 = cells.front().along0, along1 = cells.back().along1;
  const double depth1 = cells.back().depth1;
  auto in_region = [&](const Vec2& p) {
    const double s = in.surface.along(p), d = in.surface.depth_below(p);
    return s >= along0 && s < along1 && d >= 0.0 && d < depth1;
  };
  auto cell_index = [&](const Vec2& p) -> int {
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (cells[k].contains(in.surface, p)) return static_cast<int>(k);
    }
    return -1;
  };

  std::vector<MobilizedSums> sums(cells.size());
  for (const Contact& c : in.contacts) {
    if (c.b.kind != BodyRef::Kind::Disc) continue;
    const auto a = static_cast<std::size_t>(c.a), b = static_cast<std::size_t>(c.b.index);
    if (in.now.fixed[a] && in.now.fixed[b]) continue;
    if (!in_region(c.point)) continue;
    const double theta = contact_angle_deg(c.normal, axes);
    out.fabric.theta_counts[static_cast<std::size_t>(bin_of(theta, -90.0, spec.bin_deg, theta_bins))] += 1.0;
    out.fabric.alpha_counts[static_cast<std::size_t>(
        bin_of(normal_direction_deg(c.normal, axes), 0.0, spec.bin_deg, theta_bins))] += 1.0;
    out.region_contacts.push_back({pair_key(c.a, c.b.index), theta});
    if (const int k = cell_index(c.point); k >= 0) sums[static_cast<std::size_t>(k)].add(c, axes);
  }
  std::sort(out.region_contacts.begin(), out.region_contacts.end());

  const double region_area = (along1 - along0) * depth1;
  out.region = region_stress(in.contacts, in.now, in_region, region_area, in.rod_length);
  out.region_sigma1_to_surface_deg = axial_difference_deg(out.region.sigma1_direction_deg, in.surface.inclination_deg);
  for (std::size_t b = 0; b < theta_bins; ++b) {
    const double theta = deg_to_rad(-90.0 + (static_cast<double>(b) + 0.5) * spec.bin_deg);
    const Vec2 n = std::cos(theta) * axes.outward + std::sin(theta) * axes.upslope;
    const Vec2 t = std::cos(theta) * axes.upslope - std::sin(theta) * axes.outward;
    const double sn = out.region.normal_on(n);
    out.fabric.theta_stress_ratio.push_back(sn != 0.0 ? out.region.shear_on(n, t) / sn : 0.0);
  }

  const GroupStrains since_start = group_strains(cells, spec.rows, in.start, in.now, in.surface, axes);
  std::optional<GroupStrains> increment;
  if (in.before) increment = group_strains(cells, spec.rows, *in.before, in.now, in.surface, axes);
  out.region_strain_since_start = since_start.region;
  if (increment) out.region_strain_increment = increment->region;

  std::vector<double> deformed, top_row;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    CellMeasure m;
    m.cell = cells[k];
    m.strain_since_start = since_start.cells[k];
    if (increment) m.strain_increment = increment->cells[k];
    const SlopeCell& cell = cells[k];
    m.stress = region_stress(in.contacts, in.now, [&](const Vec2& p) { return cell.contains(in.surface, p); },
                             cell.area(), in.rod_length);
    m.sigma1_to_surface_deg = axial_difference_deg(m.stress.sigma1_direction_deg, in.surface.inclination_deg);
    const double sn = m.stress.normal_on(axes.outward);
    m.stress_ratio_surface_plane = sn != 0.0 ? m.stress.shear_on(axes.outward, axes.upslope) / sn : 0.0;
    m.contacts = sums[k].count;
    m.mobilized_friction_deg = sums[k].angle_deg();
    double moved = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < in.now.size(); ++i) {
      if (!in.now.active[i] || in.now.fixed[i] || !cell.contains(in.surface, in.now.position[i])) continue;
      moved += displacement_of(in.now, in.start, i);
      ++n;
    }
    m.mean_displacement_m = n ? moved / static_cast<double>(n) : 0.0;
    if (m.mobilized_friction_deg) {
      if (n && m.mean_displacement_m >= in.deformed_threshold_m) deformed.push_back(*m.mobilized_friction_deg);
      if (cell.row == 0) top_row.push_back(*m.mobilized_friction_deg);
    }
    out.cells.push_back(m);
  }
  for (int row = 0; row < spec.rows; ++row) {
    RowMeasure r;
    r.row = row;
    r.strain_since_start = since_start.rows[static_cast<std::size_t>(row)];
    if (increment) r.strain_increment = increment->rows[static_cast<std::size_t>(row)];
    MobilizedSums pooled;
    StressState mean_stress;
    std::vector<double> angles;
    std::size_t n = 0;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      const CellMeasure& m = out.cells[k];
      if (m.cell.row != row) continue;
      r.depth0 = m.cell.depth0;
      r.depth1 = m.cell.depth1;
      pooled.shear += sums[k].shear;
      pooled.normal += sums[k].normal;
      pooled.count += sums[k].count;
      if (m.mobilized_friction_deg) angles.push_back(*m.mobilized_friction_deg);
      mean_stress.sigma += m.stress.sigma;  // equal areas: the row's stress is the mean
      r.mean_displacement_m += m.mean_displacement_m;
      ++n;
    }
    compute_principal(mean_stress);
    r.sigma1_to_surface_deg = axial_difference_deg(mean_stress.sigma1_direction_deg, in.surface.inclination_deg);
    r.mean_displacement_m /= static_cast<double>(std::max<std::size_t>(n, 1));
    r.mean_mobilized_friction_deg = mean_of(angles);
    r.pooled_mobilized_friction_deg = pooled.angle_deg();
    out.rows.push_back(r);
  }
  for (const AnalysisSpec::Region& g : spec.regions) {
    out.scene_regions.push_back(region_stress(
        in.contacts, in.now,
        [&](const Vec2& p) { return p.x() >= g.x0 && p.x() < g.x1 && p.y() >= g.y0 && p.y() < g.y1; },
        (g.x1 - g.x0) * (g.y1 - g.y0), in.rod_length));
  }
  out.deformed_cells = deformed.size();
  out.mean_mobilized_friction_deg = mean_of(deformed);
  out.top_row_mobilized_friction_deg = mean_of(top_row);
  out.safety_factor = safety_factor_of(spec.internal_friction_deg, out.mean_mobilized_friction_deg);
  return out;
}

SlidLayer slid_layer(const StateAnalysis& state, double slip_depth_m, double internal_friction_deg) {
  SlidLayer layer;
  layer.depth_m = slip_depth_m;
  std::vector<double> angles, ratios;
  for (const CellMeasure& m : state.cells) {
    if (m.cell.row != 0 && m.cell.depth0 >= slip_depth_m) continue;
    if (m.mobilized_friction_deg) angles.push_back(*m.mobilized_friction_deg);
    ratios.push_back(m.stress_ratio_surface_plane);
  }
  layer.mean_mobilized_friction_deg = mean_of(angles);
  layer.safety_factor = safety_factor_of(internal_friction_deg, layer.mean_mobilized_friction_deg);
  if (const auto ratio = mean_of(ratios)) layer.stress_ratio_friction_deg = rad_to_deg(std::atan(*ratio));
  return layer;
}

nlohmann::json SlidLayer::to_json() const {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  return {{"slid_layer_depth_m", depth_m},
          {"mean_mobilized_friction_slid_layer_deg", opt(mean_mobilized_friction_deg)},
          {"safety_factor_slid_layer", opt(safety_factor)},
          {"stress_ratio_friction_slid_layer_deg", opt(stress_ratio_friction_deg)}};
}

ContactTurnover contact_turnover(const std::vector<KeyedAngle>& before, const std::vector<KeyedAngle>& now,
                                 double bin_deg) {
  const auto bins = static_cast<std::size_t>(std::lround(180.0 / bin_deg));
  ContactTurnover t;
  t.generated.assign(bins, 0.0);
  t.lost.assign(bins, 0.0);
  // Both lists are sorted by key: one merge pass.
  std::size_t i = 0, j = 0;
  while (i < before.size() || j < now.size()) {
    if (j == now.size() || (i < before.size() && before[i].key < now[j].key)) {
      t.lost[static_cast<std::size_t>(bin_of(before[i].theta_deg, -90.0, bin_deg, bins))] += 1.0;
      ++i;
    } else if (i == before.size() || now[j].key < before[i].key) {
      t.generated[static_cast<std::size_t>(bin_of(now[j].theta_deg, -90.0, bin_deg, bins))] += 1.0;
      ++j;
    } else {
      ++i;
      ++j;
    }
  }
  return t;
}

nlohmann::json StateAnalysis::summary_json() const {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  auto strain = [](const std::optional<StrainMeasure>& v) { return v ? v->to_json() : nlohmann::json(); };
  nlohmann::json row_profile = nlohmann::json::array();
  for (const RowMeasure& r : rows) {
    row_profile.push_back({{"row", r.row},
                           {"depth_m", {r.depth0, r.depth1}},
                           {"mean_mobilized_friction_deg", opt(r.mean_mobilized_friction_deg)},
                           {"pooled_mobilized_friction_deg", opt(r.pooled_mobilized_friction_deg)},
                           {"sigma1_to_surface_deg", r.sigma1_to_surface_deg},
                           {"mean_displacement_m", r.mean_displacement_m},
                           {"strain_since_start", strain(r.strain_since_start)},
                           {"strain_increment", strain(r.strain_increment)}});
  }
  return {{"label", label},
          {"rows", row_profile},
          {"slope_deg", slope_deg},
          {"box_deg", box_deg},
          {"mean_mobilized_friction_deformed_deg", opt(mean_mobilized_friction_deg)},
          {"deformed_cells", deformed_cells},
          {"cells", cells.size()},
          {"safety_factor", opt(safety_factor)},
          {"top_row_mobilized_friction_deg", opt(top_row_mobilized_friction_deg)},
          {"region_sigma1_to_surface_deg", region_sigma1_to_surface_deg},
          {"region_sigma1_pa", region.sigma1},
          {"region_sigma2_pa", region.sigma2},
          {"region_strain_since_start", strain(region_strain_since_start)},
          {"region_strain_increment", strain(region_strain_increment)},
          {"region_contacts", region_contacts.size()}};
}

}  // namespace tiltbox
