// tiltbox: the command line. `run` performs one tilting-box test, `check` only validates,
// `bench` times bare engine steps, `pack` prepares a packing, `export` writes a scene for LAMMPS.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <memory>
#include <string>
#include <vector>

#include "analysis/analysis_recorder.h"
#include "app/progress.h"
#include "app/run_lock.h"
#include "app/shear_command.h"
#include "app/sweep_command.h"
#include "core/direct_shear.h"
#include "core/errors.h"
#include "core/hash.h"
#include "core/lammps_export.h"
#include "core/outputs.h"
#include "core/packing_cache.h"
#include "core/tilt_checkpoint.h"
#include "core/tilt_test.h"
#include "engines/engine_factory.h"

namespace tiltbox {
namespace {

struct RunArgs {
  std::string scene_file;
  std::string engine = "box2d";
  std::string out_dir;
  std::string cache_dir;
  bool no_cache = false;
  bool quiet = false;
  std::vector<std::string> overrides;
  double checkpoint_every_deg = 0.0;  ///< run: 0 = no checkpoints
  bool resume = false;                ///< run: continue from OUT/checkpoint.bin if present
};

std::vector<SceneOverride> parse_overrides(const std::vector<std::string>& texts) {
  std::vector<SceneOverride> out;
  for (const auto& t : texts) out.push_back(SceneOverride::parse(t));
  return out;
}

// A fingerprint of this very executable (FNV-1a of its bytes): a checkpoint resumes only on
// the build that wrote it, the one build on which resumption is bitwise exact.
std::string build_fingerprint() {
  std::ifstream in("/proc/self/exe", std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return fnv1a_hex(bytes.str());
}

// FNV-1a of the discs' positions and velocities, bit for bit: runs that claim the same
// results (other thread counts, another neighbour skin) must print the same digest after
// the same steps.
std::string state_digest(const Engine& engine) {
  DiscSnapshot s;
  engine.snapshot(s);
  std::string bytes;
  const auto append = [&bytes](const auto& values) {
    bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof values[0]);
  };
  append(s.position);
  append(s.velocity);
  append(s.angular_velocity);
  return fnv1a_hex(bytes);
}

std::string format_angle(const std::optional<double>& a) {
  if (!a) return "none";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f deg", *a);
  return buf;
}

EngineMaker deposition_engine_for(const Scene& scene) {
  return [&scene] { return make_deposition_engine(scene); };
}

nlohmann::json reference_json(const Scene& scene, const std::optional<double>& failure) {
  nlohmann::json ref = {{"case", scene.reference.case_id}};
  ref["experiment_deg"] = scene.reference.experiment_deg
                              ? nlohmann::json{scene.reference.experiment_deg->first, scene.reference.experiment_deg->second}
                              : nlohmann::json();
  ref["paper_dem_deg"] = scene.reference.paper_dem_deg ? nlohmann::json(*scene.reference.paper_dem_deg) : nlohmann::json();
  if (failure && scene.reference.experiment_deg) {
    ref["within_experiment"] = *failure >= scene.reference.experiment_deg->first &&
                               *failure <= scene.reference.experiment_deg->second;
  } else {
    ref["within_experiment"] = nullptr;
  }
  return ref;
}

Packing packing_for(const Scene& scene, const RunArgs& args, PackingReport& report, ProgressLine& progress) {
  const std::string cache = args.no_cache ? "" : (args.cache_dir.empty() ? default_cache_dir() : args.cache_dir);
  return prepare_packing(scene, deposition_engine_for(scene), cache, report,
                         [&](const std::string& s) { progress.status(s); });
}

// The scene with its tilt protocol on the engine's clock: an engine that slows its own
// dynamics (dem inertia scaling with restore_time_scale) is tilted as much slower.
Scene on_engine_clock(const Scene& given, const Engine& engine) {
  Scene scene = given;
  scene.tilt = given.tilt.slowed_by(engine.time_dilation());
  return scene;
}

// `tiltbox bench`: the engine's bare step rate on the scene's settled packing.
int bench(const RunArgs& args, long long steps) {
  const Scene scene = load_scene(args.scene_file, parse_overrides(args.overrides));
  validate_engine_settings(scene);
  ProgressLine progress(!args.quiet, 0.0, 1.0);
  PackingReport report;
  const Packing packing = packing_for(scene, args, report, progress);
  auto engine = make_engine(args.engine, scene);
  build_tilt_model(scene, *engine, packing);
  engine->step();  // first neighbour search and contacts outside the timing
  const auto start = std::chrono::steady_clock::now();
  for (long long i = 0; i < steps; ++i) engine->step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json out = {{"scene", scene.name},
                              {"engine", engine->name()},
                              {"engine_settings", engine->settings()},
                              {"discs", packing.size()},
                              {"steps", steps},
                              {"wall_time_s", wall},
                              {"particle_steps_per_s", static_cast<double>(packing.size()) * static_cast<double>(steps) / wall},
                              {"contacts", engine->touching_contact_count()},
                              {"state_digest", state_digest(*engine)}};
  std::cout << out.dump() << std::endl;
  return 0;
}

// `tiltbox pack`: the scene's settled packing (from the cache, or deposited and cached),
// and one JSON line of what the preparation reached: the cheap step of a void-ratio study
// (tools/packing-density).
int pack(const RunArgs& args) {
  const Scene scene = load_scene(args.scene_file, parse_overrides(args.overrides));
  ProgressLine progress(!args.quiet, 0.0, 1.0);
  PackingReport report;
  const Packing packing = packing_for(scene, args, report, progress);
  progress.finish();
  std::cout << nlohmann::json{{"scene", scene.name}, {"discs", packing.size()}, {"packing", report.to_json()}}.dump()
            << std::endl;
  return 0;
}

// `tiltbox export --format lammps`: the settled packing and protocol for LAMMPS, with the
// dem engine's contact law (after its stiffness scaling and time step).
int export_scene(const RunArgs& args, const std::string& format, long long steps) {
  if (format != "lammps") throw InputError("--format", "", "unknown export format \"" + format + "\" (known: lammps)");
  const Scene given = load_scene(args.scene_file, parse_overrides(args.overrides));
  validate_engine_settings(given);
  const auto dem = make_engine("dem", given);
  const Scene scene = on_engine_clock(given, *dem);  // as `tiltbox run` runs it
  ProgressLine progress(!args.quiet, 0.0, 1.0);
  PackingReport report;
  const Packing packing = packing_for(scene, args, report, progress);
  const nlohmann::json s = dem->settings();
  LammpsContactLaw law;
  law.time_step_s = dem->time_step();
  law.kn = s.at("kn_per_rod_N_per_m").get<double>();
  law.ks = s.at("ks_per_rod_N_per_m").get<double>();
  law.eta_n = s.at("eta_n_per_rod_Ns_per_m").get<double>();
  law.eta_s = s.at("eta_s_per_rod_Ns_per_m").get<double>();
  law.mu = scene.material.friction_coefficient();
  law.inertia_scale = s.at("inertia_scale").get<double>();
  law.skin_m = s.at("skin_fraction").get<double>() * scene.smallest_diameter();
  const std::string dir = args.out_dir.empty() ? "runs/" + scene.name + "-lammps" : args.out_dir;
  std::filesystem::create_directories(dir);
  const LammpsExport e = export_lammps(scene, packing, law, dir, steps);
  std::cout << "wrote " << e.data_file << " (" << e.mobile_discs << " discs, " << e.wall_discs << " wall discs) and "
            << e.input_file << "; run it in that folder: lmp -in in.tilt\n";
  return 0;
}

int run(const RunArgs& args) {
  const nlohmann::json document = load_document(args.scene_file, parse_overrides(args.overrides));
  if (is_direct_shear_document(document)) {
    return run_direct_shear_scene(document, args.scene_file, args.overrides, args.engine, args.out_dir, args.quiet);
  }
  const Scene given = read_scene(document, args.scene_file);
  validate_engine_settings(given);
  auto engine = make_engine(args.engine, given);
  const Scene scene = on_engine_clock(given, *engine);  // everything below sees the tilt that is run
  const std::string out_dir = args.out_dir.empty() ? "runs/" + scene.name + "-" + args.engine : args.out_dir;
  std::filesystem::create_directories(out_dir);
  const RunLock lock(out_dir);  // held to the end of the run (run_lock.h)
  if (!lock.held()) {
    throw InputError(out_dir, "", "another tiltbox run is writing into this folder (it holds " + run_lock_file(out_dir) +
                                      "): wait for it to end, or give this run another --out");
  }

  const std::vector<std::string> caveats = engine->caveats();
  for (const std::string& caveat : caveats) std::cerr << "tiltbox: caveat: " << caveat << "\n";
  ProgressLine progress(!args.quiet, scene.tilt.max_box_angle_deg, scene.tilt.rate_deg_per_s);
  PackingReport packing_report;
  const Packing packing = packing_for(scene, args, packing_report, progress);

  nlohmann::json result = {{"scene", scene.name},
                           {"scene_file", scene.file},
                           {"overrides", args.overrides},
                           {"engine", engine->name()},
                           {"engine_settings", engine->settings()},
                           {"caveats", caveats},
                           {"material", scene.material.to_json()},
                           {"adhesion", scene.adhesion.to_json()},
                           {"packing", packing_report.to_json()},
                           {"failure_criterion",
                            {{"threshold_m", scene.failure.threshold_m},
                             {"statistic", to_string(scene.failure.statistic)},
                             {"watch_depth_m", scene.failure.watch_depth_m > 0 ? scene.failure.watch_depth_m
                                                                               : scene.largest_diameter()},
                             {"window_m", {scene.failure.window_start_m, scene.failure.window_end_m}},
                             {"runaway_m_per_deg", scene.failure.runaway_m_per_deg},
                             {"runaway_window_deg", scene.failure.runaway_window_deg},
                             {"creep_window_deg", scene.failure.creep_window_deg}}},
                           {"tilt",
                            {{"initial_box_angle_deg", scene.tilt.initial_box_angle_deg},
                             {"rate_deg_per_s", scene.tilt.rate_deg_per_s},
                             {"max_box_angle_deg", scene.tilt.max_box_angle_deg},
                             {"settle_time_s", scene.tilt.settle_time_s},
                             {"time_dilation", engine->time_dilation()}}}};

  // Checkpoints: OUT/checkpoint.bin, tied to this exact run (scene after overrides,
  // engine and its settings, interval); removed once the run has completed.
  CheckpointPlan plan;
  const std::string checkpoint_file = out_dir + "/checkpoint.bin";
  if (args.checkpoint_every_deg > 0.0 || args.resume) {
    if (args.resume && args.checkpoint_every_deg <= 0.0) {
      throw InputError(scene.file, "", "--resume needs the --checkpoint-every of the run it continues");
    }
    plan.every_deg = args.checkpoint_every_deg;
    plan.file = checkpoint_file;
    plan.identity = document.dump() + "\nengine " + engine->name() + " " + engine->settings().dump() +
                    "\ncheckpoint every " + exact(plan.every_deg) + " deg\nbuild " + build_fingerprint();
  }
  std::size_t resumed_rows = 0;
  if (args.resume && std::filesystem::exists(checkpoint_file)) {
    std::ifstream in(checkpoint_file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    plan.resume = CheckpointPlan::Source{bytes.str(), checkpoint_file};
    resumed_rows = decode_checkpoint(plan.resume->bytes, checkpoint_file).state.angles.size();
  }
  const std::string series_header =
      "time_s,box_angle_deg,slope_angle_deg,watched_displacement_m,watched_max_displacement_m,kinetic_energy_j,"
      "contacts,active_discs,removed_discs,steps";
  std::unique_ptr<CsvWriter> series;
  if (scene.output.series) {
    try {
      series = plan.resume ? std::make_unique<CsvWriter>(out_dir + "/series.csv", series_header, resumed_rows)
                           : std::make_unique<CsvWriter>(out_dir + "/series.csv", series_header);
    } catch (const std::runtime_error& e) {
      throw InputError(checkpoint_file, "", e.what());
    }
  }
  TiltHooks hooks;
  hooks.status = [&](const std::string& s) { progress.status(s); };
  hooks.on_record = [&](const TiltRecord& r) {
    progress.record(r);
    if (series) {
      series->row(exact(r.time_s) + "," + exact(r.box_angle_deg) + "," + exact(r.slope_angle_deg) + "," +
                  exact(r.watched_displacement_m) + "," + exact(r.watched_max_displacement_m) + "," +
                  exact(r.kinetic_energy_j) + "," + std::to_string(r.contacts) + "," + std::to_string(r.active_discs) +
                  "," + std::to_string(r.removed_discs) + "," + std::to_string(r.steps));
    }
  };

  std::unique_ptr<AnalysisRecorder> analysis;
  if (scene.analysis.enabled) {
    analysis = std::make_unique<AnalysisRecorder>(scene, out_dir);
    hooks.on_frame = [&](const TiltFrame& f) { analysis->on_frame(f); };
    hooks.save_observer = [&] { return analysis->save_state(); };
    hooks.load_observer = [&](const std::string& bytes, const std::string& source) { analysis->load_state(bytes, source); };
  }

  DiscSnapshot final_state;
  try {
    const EngineMaker make = [&] { return make_engine(args.engine, scene); };
    const TiltResult tilt = plan.file.empty() ? run_tilt_test(scene, *engine, packing, hooks, &final_state)
                                              : run_tilt_test(scene, make, packing, hooks, plan, &final_state);
    progress.finish();
    if (series) series->close();
    result.update(tilt.to_json());
    result["status"] = "completed";
    result["reference"] = reference_json(scene, tilt.failure_angle_deg);
    if (analysis) result["analysis"] = analysis->finish(tilt);
    if (scene.output.final_packing) {
      std::string rows = "x,y,r\n";
      for (std::size_t i = 0; i < final_state.size(); ++i) {
        if (!final_state.active[i] || final_state.fixed[i]) continue;
        rows += exact(final_state.position[i].x()) + "," + exact(final_state.position[i].y()) + "," +
                exact(final_state.radius[i]) + "\n";
      }
      write_file_atomically(out_dir + "/final_packing.csv", rows);
    }
    write_json_atomically(out_dir + "/result.json", result);
    if (!plan.file.empty()) std::filesystem::remove(checkpoint_file);  // the result supersedes it

    std::string line = scene.name + " (" + engine->name() + "): failure angle " + format_angle(tilt.failure_angle_deg);
    if (scene.reference.experiment_deg) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "; experiment %.1f-%.1f deg", scene.reference.experiment_deg->first,
                    scene.reference.experiment_deg->second);
      line += buf;
    }
    if (scene.reference.paper_dem_deg) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "; paper DEM %.1f deg", *scene.reference.paper_dem_deg);
      line += buf;
    }
    char tail[160];
    std::snprintf(tail, sizeof tail, "\n  initial slope %.2f deg (nominal %.2f), %zu discs, void ratio %.3f, %.1f s wall -> %s",
                  tilt.initial_slope_deg, tilt.nominal_slope_deg, tilt.particles, tilt.void_ratio_at_start,
                  tilt.wall_time_s, (out_dir + "/result.json").c_str());
    if (tilt.failed_as_tilt_began) {
      char began[200];
      std::snprintf(began, sizeof began,
                    "\n  the slope was already sliding as the tilt began (failure within its first %.2f deg): "
                    "%.2f deg is the slope it settled at, an upper bound",
                    scene.failure.creep_window_deg, tilt.failure_angle_deg.value_or(0.0));
      line += began;
    }
    std::cout << line << tail << std::endl;
    return 0;
  } catch (const SimulationError& e) {
    progress.finish();
    result["status"] = "unstable";
    result["diagnosis"] = e.what();
    write_json_atomically(out_dir + "/result.json", result);
    std::cerr << "tiltbox: simulation failed: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace
}  // namespace tiltbox

int main(int argc, char** argv) {
  using namespace tiltbox;
  CLI::App app{"tiltbox: tilting-box slope-failure tests of rod assemblies (DEM)"};
  app.require_subcommand(1);

  // Options shared by the subcommands that read a scene and its packing.
  auto scene_options = [](CLI::App* cmd, RunArgs& a) {
    cmd->add_option("scene", a.scene_file, "scene file (JSON)")->required();
    cmd->add_option("--engine", a.engine, "physics engine: box2d or dem")->default_str("box2d");
    cmd->add_option("--out", a.out_dir, "output folder (run: default runs/NAME-ENGINE)");
    cmd->add_option("--cache-dir", a.cache_dir,
                    "packing cache folder (default $TILTBOX_CACHE_DIR, else ~/.cache/tiltbox)");
    cmd->add_flag("--no-cache", a.no_cache, "always regenerate the packing, never store it");
    cmd->add_flag("--quiet", a.quiet, "no progress line on stderr");
    cmd->add_option("--set", a.overrides, "override a scene value: /json/pointer=value (repeatable)");
  };
  RunArgs run_args;
  auto* run_cmd = app.add_subcommand("run", "run one tilting-box test and report its failure angle");
  scene_options(run_cmd, run_args);
  run_cmd->add_option("--checkpoint-every", run_args.checkpoint_every_deg,
                      "write OUT/checkpoint.bin every DEG of box tilt (whole records); removed when the run completes")
      ->check(CLI::PositiveNumber);
  run_cmd->add_flag("--resume", run_args.resume,
                    "continue from OUT/checkpoint.bin if it exists (same scene, --set, engine and "
                    "--checkpoint-every), else start afresh");

  RunArgs bench_args;
  long long bench_steps = 1000;
  auto* bench_cmd = app.add_subcommand("bench", "time the engine's bare steps on the scene's settled packing");
  scene_options(bench_cmd, bench_args);
  bench_cmd->add_option("--steps", bench_steps, "steps to time")->check(CLI::PositiveNumber);

  RunArgs pack_args;
  auto* pack_cmd = app.add_subcommand(
      "pack", "prepare the scene's packing (or read it from the cache) and print what it reached as JSON");
  pack_cmd->add_option("scene", pack_args.scene_file, "scene file (JSON)")->required();
  pack_cmd->add_option("--cache-dir", pack_args.cache_dir, "packing cache folder (default as for run)");
  pack_cmd->add_flag("--no-cache", pack_args.no_cache, "always regenerate the packing, never store it");
  pack_cmd->add_flag("--quiet", pack_args.quiet, "no progress line on stderr");
  pack_cmd->add_option("--set", pack_args.overrides, "override a scene value: /json/pointer=value (repeatable)");

  RunArgs export_args;
  std::string export_format = "lammps";
  long long export_steps = 0;
  auto* export_cmd = app.add_subcommand("export", "write the scene's packing and protocol for another code");
  scene_options(export_cmd, export_args);
  export_cmd->add_option("--format", export_format, "lammps")->default_str("lammps");
  export_cmd->add_option("--steps", export_steps, "a fixed number of steps instead of the tilt protocol (benchmarks)");

  std::string sweep_file;
  int sweep_jobs = 0;
  bool sweep_collect = false, sweep_emit_only = false, sweep_quiet = false;
  auto* sweep_cmd = app.add_subcommand(
      "sweep", "run a study (scenes x engines x seeds x parameters) in parallel, resumable, into one table");
  sweep_cmd->add_option("sweep", sweep_file, "sweep file (JSON, docs/sweeps.md)")->required();
  sweep_cmd->add_option("--jobs", sweep_jobs, "runs at a time (default: the file's jobs, else one per core)")
      ->check(CLI::PositiveNumber);
  sweep_cmd->add_flag("--collect", sweep_collect, "only collect the finished runs into results.csv and results.md");
  sweep_cmd->add_flag("--emit-only", sweep_emit_only,
                      "only write commands.txt (GNU parallel) and sweep.sbatch (Slurm job array), run nothing");
  sweep_cmd->add_flag("--quiet", sweep_quiet, "no progress lines");

  std::string check_file;
  std::vector<std::string> check_overrides;
  auto* check_cmd = app.add_subcommand("check", "validate a scene file (with the run's --set overrides) and exit");
  check_cmd->add_option("scene", check_file, "scene file (JSON)")->required();
  check_cmd->add_option("--set", check_overrides, "override a scene value: /json/pointer=value (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*run_cmd) return run(run_args);
    if (*bench_cmd) return bench(bench_args, bench_steps);
    if (*pack_cmd) return pack(pack_args);
    if (*export_cmd) return export_scene(export_args, export_format, export_steps);
    if (*sweep_cmd) {
      const Sweep sweep = read_sweep(sweep_file);
      const SweepMode mode = sweep_emit_only ? SweepMode::EmitOnly : sweep_collect ? SweepMode::Collect : SweepMode::Run;
      return run_sweep(sweep, mode, sweep_jobs, std::filesystem::read_symlink("/proc/self/exe").string(), sweep_quiet);
    }
    if (*check_cmd) {
      const nlohmann::json document = load_document(check_file, parse_overrides(check_overrides));
      const Scene scene = is_direct_shear_document(document) ? read_direct_shear_scene(document, check_file).base
                                                              : read_scene(document, check_file);
      validate_engine_settings(scene);
      std::cout << check_file << ": ok (" << scene.name << ")\n";
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const SimulationError& e) {
    std::cerr << "tiltbox: simulation failed: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "tiltbox: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
