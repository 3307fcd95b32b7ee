#pragma once
// Runs the micromechanics of a scene's `analysis` block during a tilt test (through
// TiltHooks::on_frame) and writes its tables, ParaView files and pictures into
// OUT/analysis/. States analysed: the start of tilting, every `every_deg` of box tilt,
// the failure record, and the last record.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/micromechanics.h"
#include "core/outputs.h"
#include "core/tilt_test.h"

namespace tiltbox {

class AnalysisRecorder {
 public:
  AnalysisRecorder(const Scene& scene, const std::string& out_dir);

  void on_frame(const TiltFrame& frame);
  /// Closes the tables and draws the pictures that need the whole run; returns the
  /// summary for result.json's "analysis".
  nlohmann::json finish(const TiltResult& result);

 private:
  void analyse(const TiltFrame& frame, const std::string& label);
  std::string state_name(const std::string& label, double slope_deg) const;

  const Scene& scene_;
  std::string dir_;
  std::unique_ptr<CsvWriter> cells_csv_, fabric_csv_, turnover_csv_, regions_csv_;
  std::vector<nlohmann::json> states_;
  std::vector<std::string> files_;
  std::optional<StateAnalysis> previous_, start_, failure_, end_;
  std::string previous_name_;
  double next_analysis_box_deg_ = 0.0;
  std::vector<double> slope_deg_, displacement_m_;  ///< the watched displacement curve
  DiscSnapshot start_discs_, failure_discs_, end_discs_;
  SurfaceLine surface_;
  double wall_time_s_ = 0.0;  ///< spent analysing and writing, reported so its cost is seen
};

}  // namespace tiltbox
