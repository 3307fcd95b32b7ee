#pragma once
// Runs the micromechanics of a scene's `analysis` block during a tilt test (through
// TiltHooks::on_frame) and writes its tables, ParaView files and pictures into
// OUT/analysis/ (with nails or tape strips, also what they carry: reinforcement.csv and
// reinforcement-sections.csv). States analysed: the start of tilting, every `every_deg` of box tilt,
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

  /// Its state for a checkpoint (TiltHooks::save_observer): the tables' row counts, the
  /// curve so far, and the states that later ones are compared with, kept as the contacts
  /// and discs they were analysed from, so a resumed run re-analyses them to the same bits.
  std::string save_state() const;
  /// Continues from save_state's bytes (TiltHooks::load_observer): each table keeps the
  /// rows written up to the checkpoint. An InputError naming `source` if they do not fit.
  void load_state(const std::string& bytes, const std::string& source);

 private:
  // A state kept for later comparison (turnover, pictures, the summary), with what it
  // was analysed from.
  struct KeptState {
    StateAnalysis analysis;
    std::vector<Contact> contacts;
    DiscSnapshot discs;
    std::optional<DiscSnapshot> before;  ///< the state analysed before it: its strain increment
  };

  void open_tables(const std::vector<std::size_t>* keep_rows);
  StateAnalysis analysed(const std::vector<Contact>& contacts, const DiscSnapshot& now, const DiscSnapshot* before,
                         const std::string& label, double slope_deg, double box_deg) const;
  void analyse(const TiltFrame& frame, const std::string& label);
  /// The loads on the nails and strips (reinforcement_loads.h): table rows, and the
  /// state's summary.
  nlohmann::json record_inclusions(const TiltFrame& frame, const std::vector<Contact>& contacts,
                                   const std::string& name);
  std::vector<const std::unique_ptr<CsvWriter>*> tables() const;
  std::string state_name(const std::string& label, double slope_deg) const;

  const Scene& scene_;
  std::string dir_;
  bool started_ = false;  ///< tilting has begun: the tables are open
  bool has_inclusions_ = false;  ///< nails or tape strips: their loads are tabled
  std::unique_ptr<CsvWriter> cells_csv_, fabric_csv_, turnover_csv_, regions_csv_;
  std::unique_ptr<CsvWriter> reinforcement_csv_, sections_csv_;
  std::vector<nlohmann::json> states_;
  std::vector<std::string> files_;
  std::optional<KeptState> previous_, start_, failure_, end_;
  std::string previous_name_;
  double next_analysis_box_deg_ = 0.0;
  std::vector<double> slope_deg_, displacement_m_;  ///< the watched displacement curve
  DiscSnapshot start_discs_;                        ///< displacements are measured from it
  SurfaceLine surface_;
  double wall_time_s_ = 0.0;  ///< spent analysing and writing, reported so its cost is seen
};

}  // namespace tiltbox
