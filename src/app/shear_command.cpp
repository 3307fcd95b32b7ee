#include "app/shear_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/progress.h"
#include "core/direct_shear.h"
#include "core/errors.h"
#include "core/outputs.h"
#include "engines/engine_factory.h"

namespace tiltbox {

int run_direct_shear_scene(const nlohmann::json& document, const std::string& scene_file,
                           const std::vector<std::string>& overrides, const std::string& engine,
                           const std::string& out_dir_arg, bool quiet) {
  const DirectShearScene scene = read_direct_shear_scene(document, scene_file);
  validate_engine_settings(scene.base);
  make_engine(engine, scene.base);  // bad engine settings are input errors, before any work
  const std::string out_dir = out_dir_arg.empty() ? "runs/" + scene.base.name + "-" + engine : out_dir_arg;
  std::filesystem::create_directories(out_dir);
  ProgressLine progress(!quiet, 0.0, 1.0);

  nlohmann::json result = {{"scene", scene.base.name},
                           {"kind", "direct_shear"},
                           {"scene_file", scene_file},
                           {"overrides", overrides},
                           {"engine", engine},
                           {"engine_settings", make_engine(engine, scene.base)->settings()},
                           {"material", scene.base.material.to_json()},
                           {"shear_box",
                            {{"width_m", scene.box.width},
                             {"half_height_m", scene.box.half_height},
                             {"side_wall_friction_deg", scene.box.side_wall_friction_deg},
                             {"floor_friction_deg", scene.box.floor_friction_deg}}},
                           {"loading",
                            {{"normal_stress_Pa", scene.loading.normal_stress_Pa},
                             {"consolidation_time_s", scene.loading.consolidation_time_s},
                             {"shear_velocity_m_per_s", scene.loading.shear_velocity_m_per_s},
                             {"max_displacement_m", scene.loading.max_displacement_m}}},
                           {"curve", {{"record_every_m", scene.record_every_m}, {"peak_window_m", scene.peak_window_m}}}};
  try {
    const DirectShearResult r = run_direct_shear(
        scene, [&] { return make_engine(engine, scene.base); }, [&] { return make_deposition_engine(scene.base); },
        [&](const std::string& s) { progress.status(s); });
    nlohmann::json tests = nlohmann::json::array();
    for (const ShearTestResult& t : r.tests) {
      char name[64];
      std::snprintf(name, sizeof name, "/shear-%.0f-Pa.csv", t.applied_normal_stress_Pa);
      CsvWriter csv(out_dir + name,
                    "displacement_m,shear_stress_Pa,normal_stress_Pa,mobilized_friction_deg,boundary_shear_stress_Pa,"
                    "dilation_m");
      for (const ShearRecord& rec : t.curve) {
        csv.row(exact(rec.displacement_m) + "," + exact(rec.shear_stress_Pa) + "," + exact(rec.normal_stress_Pa) + "," +
                exact(rec.mobilized_friction_deg()) + "," + exact(rec.boundary_shear_stress_Pa) + "," +
                exact(rec.dilation_m));
      }
      csv.close();
      nlohmann::json j = t.to_json();
      j["curve_file"] = std::string(name + 1);
      tests.push_back(j);
    }
    result["packing"] = r.packing_report.to_json();
    result["void_ratio"] = r.void_ratio;
    result["tests"] = tests;
    result["envelope_peak_friction_deg"] = r.envelope_peak_deg;
    result["envelope_residual_friction_deg"] = r.envelope_residual_deg;
    if (scene.reference_friction_deg) {
      const auto [lo, hi] = *scene.reference_friction_deg;
      result["reference"] = {{"friction_angle_deg", {lo, hi}},
                             {"within_reference", r.envelope_peak_deg >= lo && r.envelope_peak_deg <= hi}};
    }
    result["status"] = "completed";
    write_json_atomically(out_dir + "/result.json", result);

    char line[200];
    std::snprintf(line, sizeof line, "%s (%s, %s): peak friction angle %.2f deg, residual %.2f deg", scene.base.name.c_str(),
                  engine.c_str(), scene.base.material.name.c_str(), r.envelope_peak_deg, r.envelope_residual_deg);
    std::cout << line;
    if (scene.reference_friction_deg) {
      std::snprintf(line, sizeof line, "; rods' direct shear %.0f-%.0f deg", scene.reference_friction_deg->first,
                    scene.reference_friction_deg->second);
      std::cout << line;
    }
    std::snprintf(line, sizeof line, "\n  %zu discs, void ratio %.3f -> %s", r.packing.size(), r.void_ratio,
                  (out_dir + "/result.json").c_str());
    std::cout << line << "\n";
    for (const ShearTestResult& t : r.tests) {
      std::snprintf(line, sizeof line, "  sigma_n %6.0f Pa: peak %.2f deg at %.1f mm%s, residual %.2f deg, dilation %.2f mm, %.0f s\n",
                    t.applied_normal_stress_Pa, t.peak_friction_deg, t.peak_displacement_m * 1e3,
                    t.peak_at_end_of_travel ? " (end of travel: a lower bound)" : "", t.residual_friction_deg,
                    t.max_dilation_m * 1e3, t.wall_time_s);
      std::cout << line;
    }
    return 0;
  } catch (const SimulationError& e) {
    result["status"] = "unstable";
    result["diagnosis"] = e.what();
    write_json_atomically(out_dir + "/result.json", result);
    std::cerr << "tiltbox: simulation failed: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace tiltbox
