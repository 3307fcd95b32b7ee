#include "analysis/analysis_recorder.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "analysis/pictures.h"
#include "analysis/reinforcement_loads.h"
#include "analysis/vtk_writer.h"
#include "core/binary_io.h"
#include "core/tilt_checkpoint.h"
#include "core/tilt_protocol.h"

namespace tiltbox {
namespace {

std::string fixed2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string opt_csv(const std::optional<double>& v) { return v ? exact(*v) : ""; }

// A cell's strain columns: the greatest extension's axis as a nail angle, the shear and the
// volumetric strain; blank where too few discs fix a strain.
std::string strain_csv(const std::optional<StrainMeasure>& e) {
  if (!e) return ",,";
  return exact(e->extension_nail_angle_deg) + "," + exact(e->shear_strain()) + "," + exact(e->volumetric_strain());
}

std::vector<double> normalised_by_max(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  std::vector<double> out(v);
  if (m > 0.0) {
    for (double& x : out) x /= m;
  }
  return out;
}

void write_contacts_csv(const std::string& path, const std::vector<Contact>& contacts) {
  std::string rows =
      "a,b_kind,b,point_x_m,point_y_m,normal_x,normal_y,branch_x_m,branch_y_m,normal_force_n,tangential_force_n,"
      "adhesion_force_n,rolling_moment_nm,sliding,age_s\n";
  for (const Contact& c : contacts) {
    rows += std::to_string(c.a) + "," + (c.b.kind == BodyRef::Kind::Disc ? "disc" : "wall") + "," +
            std::to_string(c.b.index) + "," + exact(c.point.x()) + "," + exact(c.point.y()) + "," +
            exact(c.normal.x()) + "," + exact(c.normal.y()) + "," + exact(c.branch.x()) + "," + exact(c.branch.y()) +
            "," + exact(c.normal_force) + "," + exact(c.tangential_force) + "," + exact(c.adhesion_force) + "," +
            exact(c.rolling_moment) + "," + (c.sliding ? "1" : "0") + "," + exact(c.age_s) + "\n";
  }
  write_file_atomically(path, rows);
}

const char* const kCellsHeader =
    "state,slope_deg,column,row,along0_m,along1_m,depth0_m,depth1_m,discs,contacts,sigma_xx_pa,sigma_yy_pa,"
    "sigma_xy_pa,sigma1_pa,sigma2_pa,sigma1_to_surface_deg,tau_over_sigma_surface_plane,mobilized_friction_deg,"
    "mean_displacement_m,extension_nail_angle_deg,shear_strain,volumetric_strain,increment_extension_nail_angle_deg,"
    "increment_shear_strain,increment_volumetric_strain";
const char* const kFabricHeader =
    "state,slope_deg,bin_deg,alpha_lo_deg,m_alpha,theta_lo_deg,n_theta,n_theta_over_max,tau_over_sigma_theta";
const char* const kTurnoverHeader = "from_state,to_state,theta_lo_deg,theta_hi_deg,generated,lost";
const char* const kRegionsHeader =
    "state,slope_deg,region,discs,sigma_xx_pa,sigma_yy_pa,sigma_xy_pa,sigma1_pa,sigma2_pa,sigma1_direction_deg,"
    "sigma1_to_surface_deg";
const char* const kReinforcementHeader =
    "state,slope_deg,kind,index,contacts,sliding_fraction,contact_force_x_n,contact_force_y_n,axial_n,normal_n,"
    "weight_n,net_force_n,max_tension_n,max_compression_n,max_abs_shear_n,max_abs_moment_nm,max_moment_s_m,"
    "max_moment_depth_m,displacement_m,rotation_deg";
const char* const kSectionsHeader = "state,slope_deg,kind,index,s_m,depth_m,axial_n,shear_n,moment_nm";
// Sections across a nail or strip at which its internal forces are tabled: every 1/20 of
// its length (5 mm on the D cases' 10 cm sheets, 7.5 mm on a 15 cm strip).
constexpr int kInclusionSections = 20;
// Names the recorder's part of a checkpoint, so bytes of anything else are refused.
const char* const kStateTag = "analysis-recorder-2";

void put_contacts(BinaryWriter& out, const std::vector<Contact>& contacts) {
  out.put(static_cast<std::uint64_t>(contacts.size()));
  for (const Contact& c : contacts) {
    out.put(c.a);
    out.put(static_cast<std::uint8_t>(c.b.kind));
    out.put(c.b.index);
    out.put(c.point);
    out.put(c.normal);
    out.put(c.branch);
    out.put(c.normal_force);
    out.put(c.tangential_force);
    out.put(static_cast<std::uint8_t>(c.sliding));
    out.put(c.rolling_moment);
    out.put(c.adhesion_force);
    out.put(c.age_s);
  }
}

std::vector<Contact> get_contacts(BinaryReader& in) {
  const auto n = in.get<std::uint64_t>();
  std::vector<Contact> contacts;
  for (std::uint64_t k = 0; k < n; ++k) {  // a corrupt count runs into the end of the bytes
    Contact c;
    c.a = in.get<int>();
    const auto kind = in.get<std::uint8_t>();
    if (kind > static_cast<std::uint8_t>(BodyRef::Kind::Segment)) in.fail("a contact with an unknown body kind");
    c.b.kind = static_cast<BodyRef::Kind>(kind);
    c.b.index = in.get<int>();
    c.point = in.get_vec2();
    c.normal = in.get_vec2();
    c.branch = in.get_vec2();
    c.normal_force = in.get<double>();
    c.tangential_force = in.get<double>();
    c.sliding = in.get<std::uint8_t>() != 0;
    c.rolling_moment = in.get<double>();
    c.adhesion_force = in.get<double>();
    c.age_s = in.get<double>();
    contacts.push_back(c);
  }
  return contacts;
}

}  // namespace

AnalysisRecorder::AnalysisRecorder(const Scene& scene, const std::string& out_dir)
    : scene_(scene), dir_(out_dir + "/analysis") {
  std::filesystem::create_directories(dir_);
  files_ = {"analysis/cells.csv", "analysis/fabric.csv", "analysis/turnover.csv"};
  if (!scene.analysis.regions.empty()) files_.push_back("analysis/regions.csv");
  has_inclusions_ = scene.reinforcement.nails || scene.reinforcement.tape;
  if (has_inclusions_) {
    files_.push_back("analysis/reinforcement.csv");
    files_.push_back("analysis/reinforcement-sections.csv");
  }
  next_analysis_box_deg_ = scene.tilt.initial_box_angle_deg + scene.analysis.every_deg;
}

// Opened when tilting begins (fresh) or when a run resumes (keeping the rows the
// checkpoint counted), never at construction: a resumed run must not truncate them first.
void AnalysisRecorder::open_tables(const std::vector<std::size_t>* keep_rows) {
  std::size_t t = 0;
  auto open = [&](const char* file, const char* header) {
    const std::string path = dir_ + "/" + file;
    return keep_rows ? std::make_unique<CsvWriter>(path, header, (*keep_rows)[t++]) : std::make_unique<CsvWriter>(path, header);
  };
  cells_csv_ = open("cells.csv", kCellsHeader);
  fabric_csv_ = open("fabric.csv", kFabricHeader);
  turnover_csv_ = open("turnover.csv", kTurnoverHeader);
  if (!scene_.analysis.regions.empty()) regions_csv_ = open("regions.csv", kRegionsHeader);
  if (has_inclusions_) {
    reinforcement_csv_ = open("reinforcement.csv", kReinforcementHeader);
    sections_csv_ = open("reinforcement-sections.csv", kSectionsHeader);
  }
  started_ = true;
}

// Every table, in the order a checkpoint counts their rows (open or not).
std::vector<const std::unique_ptr<CsvWriter>*> AnalysisRecorder::tables() const {
  return {&cells_csv_, &fabric_csv_, &turnover_csv_, &regions_csv_, &reinforcement_csv_, &sections_csv_};
}

nlohmann::json AnalysisRecorder::record_inclusions(const TiltFrame& frame, const std::vector<Contact>& contacts,
                                                   const std::string& name) {
  nlohmann::json list = nlohmann::json::array();
  const Vec2 gravity = gravity_in_box_frame(scene_.gravity, frame.record.box_angle_deg);
  const std::string slope = exact(frame.record.slope_angle_deg);
  for (const InclusionRef& ref : inclusions_of(frame.reinforcement, surface_)) {
    const InclusionLoads l = inclusion_loads(ref, contacts, frame.now, start_discs_, gravity, surface_, kInclusionSections);
    const std::string who = name + "," + slope + "," + ref.kind + "," + std::to_string(ref.index);
    reinforcement_csv_->row(who + "," + std::to_string(l.contacts) + "," + exact(l.sliding_fraction) + "," +
                            exact(l.contact_force_n.x()) + "," + exact(l.contact_force_n.y()) + "," + exact(l.axial_n) +
                            "," + exact(l.normal_n) + "," + exact(l.weight_n) + "," + exact(l.net_force_n) + "," +
                            exact(l.max_tension_n) + "," + exact(l.max_compression_n) + "," + exact(l.max_abs_shear_n) +
                            "," + exact(l.max_abs_moment_nm) + "," + exact(l.max_moment_s_m) + "," +
                            exact(l.max_moment_depth_m) + "," + exact(l.displacement_m) + "," + exact(l.rotation_deg));
    for (const SectionForces& f : l.sections) {
      sections_csv_->row(who + "," + exact(f.s_m) + "," + exact(f.depth_m) + "," + exact(f.axial_n) + "," +
                         exact(f.shear_n) + "," + exact(f.moment_nm));
    }
    list.push_back(l.to_json());
  }
  return list;
}

std::string AnalysisRecorder::state_name(const std::string& label, double slope_deg) const {
  return label == "tilt" ? "tilt-" + fixed2(slope_deg) : label;
}

void AnalysisRecorder::on_frame(const TiltFrame& frame) {
  if (frame.moment != TiltFrame::Moment::Start) {
    slope_deg_.push_back(frame.record.slope_angle_deg);
    displacement_m_.push_back(frame.record.watched_displacement_m);
  }
  switch (frame.moment) {
    case TiltFrame::Moment::Start:
      surface_ = frame.surface;
      start_discs_ = frame.start;
      open_tables(nullptr);
      analyse(frame, "start");
      break;
    case TiltFrame::Moment::Failure:
      analyse(frame, "failure");
      break;
    case TiltFrame::Moment::End:
      analyse(frame, "end");
      break;
    case TiltFrame::Moment::Tilting:
      if (scene_.analysis.every_deg > 0.0 && frame.record.box_angle_deg >= next_analysis_box_deg_ - 1e-9) {
        analyse(frame, "tilt");
      }
      break;
  }
  if (scene_.analysis.every_deg > 0.0) {
    while (next_analysis_box_deg_ <= frame.record.box_angle_deg + 1e-9) next_analysis_box_deg_ += scene_.analysis.every_deg;
  }
}

StateAnalysis AnalysisRecorder::analysed(const std::vector<Contact>& contacts, const DiscSnapshot& now,
                                         const DiscSnapshot* before, const std::string& label, double slope_deg,
                                         double box_deg) const {
  const AnalysisInputs in{contacts, now, start_discs_, surface_, scene_.box.length, scene_.rod_length,
                          scene_.failure.threshold_m, before};
  StateAnalysis a = analyse_state(scene_.analysis, in);
  a.label = label;
  a.slope_deg = slope_deg;
  a.box_deg = box_deg;
  return a;
}

void AnalysisRecorder::analyse(const TiltFrame& frame, const std::string& label) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<Contact> contacts;
  frame.engine.contacts(contacts);
  std::optional<DiscSnapshot> before;
  if (previous_) before = previous_->discs;
  StateAnalysis a = analysed(contacts, frame.now, before ? &*before : nullptr, label, frame.record.slope_angle_deg,
                             frame.record.box_angle_deg);
  const std::string name = state_name(label, a.slope_deg);

  for (const CellMeasure& m : a.cells) {
    cells_csv_->row(name + "," + exact(a.slope_deg) + "," + std::to_string(m.cell.column) + "," +
                    std::to_string(m.cell.row) + "," + exact(m.cell.along0) + "," + exact(m.cell.along1) + "," +
                    exact(m.cell.depth0) + "," + exact(m.cell.depth1) + "," + std::to_string(m.stress.discs) + "," +
                    std::to_string(m.contacts) + "," + exact(m.stress.sigma(0, 0)) + "," +
                    exact(m.stress.sigma(1, 1)) + "," + exact(0.5 * (m.stress.sigma(0, 1) + m.stress.sigma(1, 0))) +
                    "," + exact(m.stress.sigma1) + "," + exact(m.stress.sigma2) + "," +
                    exact(m.sigma1_to_surface_deg) + "," + exact(m.stress_ratio_surface_plane) + "," +
                    opt_csv(m.mobilized_friction_deg) + "," + exact(m.mean_displacement_m) + "," +
                    strain_csv(m.strain_since_start) + "," + strain_csv(m.strain_increment));
  }
  for (std::size_t g = 0; g < a.scene_regions.size(); ++g) {
    const StressState& st = a.scene_regions[g];
    regions_csv_->row(name + "," + exact(a.slope_deg) + "," + scene_.analysis.regions[g].name + "," +
                      std::to_string(st.discs) + "," + exact(st.sigma(0, 0)) + "," + exact(st.sigma(1, 1)) + "," +
                      exact(0.5 * (st.sigma(0, 1) + st.sigma(1, 0))) + "," + exact(st.sigma1) + "," +
                      exact(st.sigma2) + "," + exact(st.sigma1_direction_deg) + "," +
                      exact(axial_difference_deg(st.sigma1_direction_deg, frame.surface.inclination_deg)));
  }
  const std::vector<double> n_over_max = normalised_by_max(a.fabric.theta_counts);
  for (std::size_t b = 0; b < a.fabric.theta_counts.size(); ++b) {
    const double alpha_lo = static_cast<double>(b) * a.fabric.bin_deg, theta_lo = alpha_lo - 90.0;
    fabric_csv_->row(name + "," + exact(a.slope_deg) + "," + exact(a.fabric.bin_deg) + "," + exact(alpha_lo) + "," +
                     exact(a.fabric.alpha_counts[b]) + "," + exact(theta_lo) + "," + exact(a.fabric.theta_counts[b]) +
                     "," + exact(n_over_max[b]) + "," + exact(a.fabric.theta_stress_ratio[b]));
  }
  if (previous_) {
    const ContactTurnover t = contact_turnover(previous_->analysis.region_contacts, a.region_contacts, a.fabric.bin_deg);
    for (std::size_t b = 0; b < t.generated.size(); ++b) {
      const double lo = -90.0 + static_cast<double>(b) * a.fabric.bin_deg;
      turnover_csv_->row(previous_name_ + "," + name + "," + exact(lo) + "," + exact(lo + a.fabric.bin_deg) + "," +
                         exact(t.generated[b]) + "," + exact(t.lost[b]));
    }
  }
  if (scene_.output.contacts_csv) {
    write_contacts_csv(dir_ + "/contacts-" + name + ".csv", contacts);
    files_.push_back("analysis/contacts-" + name + ".csv");
  }
  if (scene_.output.vtk) {
    write_discs_vtp(dir_ + "/discs-" + name + ".vtp", frame.now, frame.start);
    write_contacts_vtp(dir_ + "/contacts-" + name + ".vtp", contacts, frame.now);
    files_.push_back("analysis/discs-" + name + ".vtp");
    files_.push_back("analysis/contacts-" + name + ".vtp");
  }
  if (scene_.output.pictures && label != "tilt") {
    const std::string at = " at " + fixed2(a.slope_deg) + " deg (" + name + ")";
    draw_rose(dir_ + "/rose-" + name + ".png", scene_.name + ": contact normals" + at, a.fabric,
              a.region_sigma1_to_surface_deg);
    draw_stress_cells(dir_ + "/stress-cells-" + name + ".png", scene_.name + ": measurement cells" + at, a.cells,
                      frame.surface, {scene_.box.length, scene_.box.height});
    files_.push_back("analysis/rose-" + name + ".png");
    files_.push_back("analysis/stress-cells-" + name + ".png");
  }

  nlohmann::json summary = a.summary_json();
  summary["state"] = name;
  if (has_inclusions_) summary["reinforcement"] = record_inclusions(frame, contacts, name);
  states_.push_back(summary);
  KeptState kept{std::move(a), std::move(contacts), frame.now, std::move(before)};
  if (label == "start") start_ = kept;
  if (label == "failure") failure_ = kept;
  if (label == "end") end_ = kept;
  previous_name_ = name;
  previous_ = std::move(kept);
  wall_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

nlohmann::json AnalysisRecorder::finish(const TiltResult& result) {
  const auto wall_start = std::chrono::steady_clock::now();
  for (const auto* table : tables()) {
    if (*table) (*table)->close();
  }
  if (scene_.output.pictures) {
    const BoxOutline box{scene_.box.length, scene_.box.height};
    if (failure_) {
      draw_displacement_field(dir_ + "/displacement-failure.png",
                              scene_.name + ": displacement at failure (" + fixed2(failure_->analysis.slope_deg) + " deg)",
                              failure_->discs, start_discs_, box, surface_);
      files_.push_back("analysis/displacement-failure.png");
    }
    if (end_) {
      draw_displacement_field(dir_ + "/displacement-end.png",
                              scene_.name + ": displacement at the end of the run (" + fixed2(end_->analysis.slope_deg) +
                                  " deg), slip surface " + result.slip_surface.shape,
                              end_->discs, start_discs_, box, surface_, &result.slip_surface);
      files_.push_back("analysis/displacement-end.png");
    }
    draw_curve(dir_ + "/displacement-vs-angle.png", scene_.name + ": watched surface displacement while tilting",
               "slope angle (deg)", "watched displacement (m)", slope_deg_, displacement_m_, result.failure_angle_deg,
               scene_.failure.threshold_m);
    files_.push_back("analysis/displacement-vs-angle.png");
    std::vector<LabelledHistogram> n_theta;
    for (const auto* s : {&start_, &failure_, &end_}) {
      if (*s) n_theta.push_back({(*s)->analysis.label + " " + fixed2((*s)->analysis.slope_deg) + " deg",
                                 normalised_by_max((*s)->analysis.fabric.theta_counts)});
    }
    draw_theta_histograms(dir_ + "/n-theta.png", scene_.name + ": contacts by contact angle, N(theta)/N_max",
                          "N(theta) / N_max", scene_.analysis.bin_deg, n_theta);
    files_.push_back("analysis/n-theta.png");
    // Fig. 8 over the whole tilt to failure (or to the end): the turnover of one record
    // interval holds only a handful of contacts.
    const std::optional<KeptState>& later_kept = failure_ ? failure_ : end_;
    if (start_ && later_kept) {
      const StateAnalysis& first = start_->analysis;
      const StateAnalysis& later = later_kept->analysis;
      const ContactTurnover t = contact_turnover(first.region_contacts, later.region_contacts, scene_.analysis.bin_deg);
      draw_theta_histograms(dir_ + "/turnover.png",
                            scene_.name + ": contacts generated and lost from the start to " + later.label + " (" +
                                fixed2(first.slope_deg) + " to " + fixed2(later.slope_deg) + " deg)",
                            "contacts", scene_.analysis.bin_deg, {{"generated N_g", t.generated}, {"lost N_d", t.lost}});
      files_.push_back("analysis/turnover.png");
    }
  }
  wall_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::json out = {{"states", states_}, {"files", files_}, {"wall_time_s", wall_time_s_}};
  auto with_slid_layer = [&](const StateAnalysis& a) {
    nlohmann::json j = a.summary_json();
    j.update(slid_layer(a, result.slip_surface.max_depth_m, scene_.analysis.internal_friction_deg).to_json());
    return j;
  };
  if (failure_) out["at_failure"] = with_slid_layer(failure_->analysis);
  if (end_) out["at_end"] = with_slid_layer(end_->analysis);
  if (start_) out["at_start"] = start_->analysis.summary_json();
  if (has_inclusions_) {  // what the nails and strips carried, from the states' summaries
    for (const nlohmann::json& state : states_) {
      if (state.value("state", "") == "failure") out["reinforcement_at_failure"] = state.at("reinforcement");
      if (state.value("state", "") == "end") out["reinforcement_at_end"] = state.at("reinforcement");
    }
  }
  return out;
}

std::string AnalysisRecorder::save_state() const {
  BinaryWriter out;
  out.put_string(kStateTag);
  out.put(static_cast<std::uint8_t>(started_));
  if (!started_) return out.bytes();  // still settling: nothing analysed, no table open
  std::vector<std::size_t> rows;
  for (const auto* table : tables()) {
    if (*table) rows.push_back((*table)->rows());
  }
  out.put_vector(rows);
  out.put_string(nlohmann::json(states_).dump());
  out.put(static_cast<std::uint64_t>(files_.size()));
  for (const std::string& f : files_) out.put_string(f);
  out.put_string(previous_name_);
  out.put(next_analysis_box_deg_);
  out.put_vector(slope_deg_);
  out.put_vector(displacement_m_);
  put_snapshot(out, start_discs_);
  out.put(surface_.height_at_toe);
  out.put(surface_.inclination_deg);
  out.put(wall_time_s_);
  for (const auto* kept : {&previous_, &start_, &failure_, &end_}) {
    out.put(static_cast<std::uint8_t>(kept->has_value()));
    if (!*kept) continue;
    const StateAnalysis& a = (*kept)->analysis;
    out.put_string(a.label);
    out.put(a.slope_deg);
    out.put(a.box_deg);
    put_contacts(out, (*kept)->contacts);
    put_snapshot(out, (*kept)->discs);
    out.put(static_cast<std::uint8_t>((*kept)->before.has_value()));
    if ((*kept)->before) put_snapshot(out, *(*kept)->before);
  }
  return out.bytes();
}

void AnalysisRecorder::load_state(const std::string& bytes, const std::string& source) {
  BinaryReader in(bytes, source);
  if (in.get_string() != kStateTag) in.fail("no analysis recorder state of this version");
  if (in.get<std::uint8_t>() == 0) {
    if (!in.at_end()) in.fail("bytes after the analysis recorder's state");
    return;  // checkpointed while settling: the recorder starts with the tilt, as in a fresh run
  }
  const std::vector<std::size_t> rows = in.get_vector<std::size_t>();
  const std::size_t tables_open = 3u + (scene_.analysis.regions.empty() ? 0u : 1u) + (has_inclusions_ ? 2u : 0u);
  if (rows.size() != tables_open) in.fail("another set of analysis tables");
  try {
    states_ = nlohmann::json::parse(in.get_string()).get<std::vector<nlohmann::json>>();
  } catch (const nlohmann::json::exception&) {
    in.fail("an unreadable list of analysed states");
  }
  const auto file_count = in.get<std::uint64_t>();
  files_.clear();
  for (std::uint64_t k = 0; k < file_count; ++k) files_.push_back(in.get_string());
  previous_name_ = in.get_string();
  next_analysis_box_deg_ = in.get<double>();
  slope_deg_ = in.get_vector<double>();
  displacement_m_ = in.get_vector<double>();
  start_discs_ = get_snapshot(in);
  surface_.height_at_toe = in.get<double>();
  surface_.inclination_deg = in.get<double>();
  wall_time_s_ = in.get<double>();
  for (auto* kept : {&previous_, &start_, &failure_, &end_}) {
    kept->reset();
    if (in.get<std::uint8_t>() == 0) continue;
    const std::string label = in.get_string();
    const double slope_deg = in.get<double>();
    const double box_deg = in.get<double>();
    std::vector<Contact> contacts = get_contacts(in);
    DiscSnapshot discs = get_snapshot(in);
    if (discs.size() != start_discs_.size()) in.fail("an analysed state of another model");
    for (const Contact& c : contacts) {
      const std::size_t b = static_cast<std::size_t>(c.b.index);
      if (c.a < 0 || static_cast<std::size_t>(c.a) >= discs.size() || c.b.index < 0 ||
          (c.b.kind == BodyRef::Kind::Disc && b >= discs.size())) {
        in.fail("a contact of a disc the model does not have");
      }
    }
    std::optional<DiscSnapshot> before;
    if (in.get<std::uint8_t>() != 0) {
      before = get_snapshot(in);
      if (before->size() != discs.size()) in.fail("an analysed state of another model");
    }
    StateAnalysis a = analysed(contacts, discs, before ? &*before : nullptr, label, slope_deg, box_deg);
    *kept = KeptState{std::move(a), std::move(contacts), std::move(discs), std::move(before)};
  }
  if (!in.at_end()) in.fail("bytes after the analysis recorder's state");
  try {
    open_tables(&rows);
  } catch (const std::runtime_error& e) {
    throw InputError(source, "", e.what());
  }
}

}  // namespace tiltbox
