#include "analysis/analysis_recorder.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "analysis/pictures.h"
#include "analysis/vtk_writer.h"

namespace tiltbox {
namespace {

std::string fixed2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string opt_csv(const std::optional<double>& v) { return v ? exact(*v) : ""; }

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

}  // namespace

AnalysisRecorder::AnalysisRecorder(const Scene& scene, const std::string& out_dir)
    : scene_(scene), dir_(out_dir + "/analysis") {
  std::filesystem::create_directories(dir_);
  cells_csv_ = std::make_unique<CsvWriter>(
      dir_ + "/cells.csv",
      "state,slope_deg,column,row,along0_m,along1_m,depth0_m,depth1_m,discs,contacts,sigma_xx_pa,sigma_yy_pa,"
      "sigma_xy_pa,sigma1_pa,sigma2_pa,sigma1_to_surface_deg,tau_over_sigma_surface_plane,mobilized_friction_deg,"
      "mean_displacement_m");
  fabric_csv_ = std::make_unique<CsvWriter>(
      dir_ + "/fabric.csv", "state,slope_deg,bin_deg,alpha_lo_deg,m_alpha,theta_lo_deg,n_theta,n_theta_over_max,tau_over_sigma_theta");
  turnover_csv_ = std::make_unique<CsvWriter>(
      dir_ + "/turnover.csv", "from_state,to_state,theta_lo_deg,theta_hi_deg,generated,lost");
  files_ = {"analysis/cells.csv", "analysis/fabric.csv", "analysis/turnover.csv"};
  if (!scene.analysis.regions.empty()) {
    regions_csv_ = std::make_unique<CsvWriter>(
        dir_ + "/regions.csv",
        "state,slope_deg,region,discs,sigma_xx_pa,sigma_yy_pa,sigma_xy_pa,sigma1_pa,sigma2_pa,sigma1_direction_deg,"
        "sigma1_to_surface_deg");
    files_.push_back("analysis/regions.csv");
  }
  next_analysis_box_deg_ = scene.tilt.initial_box_angle_deg + scene.analysis.every_deg;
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

void AnalysisRecorder::analyse(const TiltFrame& frame, const std::string& label) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<Contact> contacts;
  frame.engine.contacts(contacts);
  AnalysisInputs in{contacts, frame.now, frame.start, frame.surface, scene_.box.length, scene_.rod_length,
                    scene_.failure.threshold_m};
  StateAnalysis a = analyse_state(scene_.analysis, in);
  a.label = label;
  a.slope_deg = frame.record.slope_angle_deg;
  a.box_deg = frame.record.box_angle_deg;
  const std::string name = state_name(label, a.slope_deg);

  for (const CellMeasure& m : a.cells) {
    cells_csv_->row(name + "," + exact(a.slope_deg) + "," + std::to_string(m.cell.column) + "," +
                    std::to_string(m.cell.row) + "," + exact(m.cell.along0) + "," + exact(m.cell.along1) + "," +
                    exact(m.cell.depth0) + "," + exact(m.cell.depth1) + "," + std::to_string(m.stress.discs) + "," +
                    std::to_string(m.contacts) + "," + exact(m.stress.sigma(0, 0)) + "," +
                    exact(m.stress.sigma(1, 1)) + "," + exact(0.5 * (m.stress.sigma(0, 1) + m.stress.sigma(1, 0))) +
                    "," + exact(m.stress.sigma1) + "," + exact(m.stress.sigma2) + "," +
                    exact(m.sigma1_to_surface_deg) + "," + exact(m.stress_ratio_surface_plane) + "," +
                    opt_csv(m.mobilized_friction_deg) + "," + exact(m.mean_displacement_m));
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
    const ContactTurnover t = contact_turnover(previous_->region_contacts, a.region_contacts, a.fabric.bin_deg);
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
  states_.push_back(summary);
  if (label == "start") start_ = a;
  if (label == "failure") {
    failure_ = a;
    failure_discs_ = frame.now;
  }
  if (label == "end") {
    end_ = a;
    end_discs_ = frame.now;
  }
  previous_name_ = name;
  previous_ = std::move(a);
  wall_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

nlohmann::json AnalysisRecorder::finish(const TiltResult& result) {
  const auto wall_start = std::chrono::steady_clock::now();
  cells_csv_->close();
  fabric_csv_->close();
  turnover_csv_->close();
  if (regions_csv_) regions_csv_->close();
  if (scene_.output.pictures) {
    const BoxOutline box{scene_.box.length, scene_.box.height};
    if (failure_) {
      draw_displacement_field(dir_ + "/displacement-failure.png",
                              scene_.name + ": displacement at failure (" + fixed2(failure_->slope_deg) + " deg)",
                              failure_discs_, start_discs_, box, surface_);
      files_.push_back("analysis/displacement-failure.png");
    }
    if (end_) {
      draw_displacement_field(dir_ + "/displacement-end.png",
                              scene_.name + ": displacement at the end of the run (" + fixed2(end_->slope_deg) +
                                  " deg), slip surface " + result.slip_surface.shape,
                              end_discs_, start_discs_, box, surface_, &result.slip_surface);
      files_.push_back("analysis/displacement-end.png");
    }
    draw_curve(dir_ + "/displacement-vs-angle.png", scene_.name + ": watched surface displacement while tilting",
               "slope angle (deg)", "watched displacement (m)", slope_deg_, displacement_m_, result.failure_angle_deg,
               scene_.failure.threshold_m);
    files_.push_back("analysis/displacement-vs-angle.png");
    std::vector<LabelledHistogram> n_theta;
    for (const auto* s : {&start_, &failure_, &end_}) {
      if (*s) n_theta.push_back({(*s)->label + " " + fixed2((*s)->slope_deg) + " deg",
                                 normalised_by_max((*s)->fabric.theta_counts)});
    }
    draw_theta_histograms(dir_ + "/n-theta.png", scene_.name + ": contacts by contact angle, N(theta)/N_max",
                          "N(theta) / N_max", scene_.analysis.bin_deg, n_theta);
    files_.push_back("analysis/n-theta.png");
    // Fig. 8 over the whole tilt to failure (or to the end): the turnover of one record
    // interval holds only a handful of contacts.
    const std::optional<StateAnalysis>& later = failure_ ? failure_ : end_;
    if (start_ && later) {
      const ContactTurnover t = contact_turnover(start_->region_contacts, later->region_contacts, scene_.analysis.bin_deg);
      draw_theta_histograms(dir_ + "/turnover.png",
                            scene_.name + ": contacts generated and lost from the start to " + later->label + " (" +
                                fixed2(start_->slope_deg) + " to " + fixed2(later->slope_deg) + " deg)",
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
  if (failure_) out["at_failure"] = with_slid_layer(*failure_);
  if (end_) out["at_end"] = with_slid_layer(*end_);
  if (start_) out["at_start"] = start_->summary_json();
  return out;
}

}  // namespace tiltbox
