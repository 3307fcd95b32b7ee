#include "app/sweep_command.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "app/run_lock.h"
#include "core/errors.h"
#include "core/json_reader.h"
#include "core/outputs.h"
#include "core/scene.h"

namespace tiltbox {
namespace {

namespace fs = std::filesystem;

// A label is a folder name: keep it to characters every file system and shell takes.
std::string sanitize(const std::string& text) {
  std::string out;
  for (char c : text) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '=') ? c : '_';
  return out;
}

std::string last_token(const std::string& pointer) { return pointer.substr(pointer.rfind('/') + 1); }

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// (pointer, values) of one swept parameter.
struct Axis {
  std::string pointer;
  std::vector<std::string> values;  ///< each as JSON text
};

}  // namespace

Sweep read_sweep(const std::string& file) {
  const nlohmann::json doc = JsonReader::parse_file(file);
  JsonReader r(doc, file, "");
  Sweep sweep;
  sweep.file = file;
  sweep.name = r.string("name");
  if (sweep.name.empty() || sanitize(sweep.name) != sweep.name) {
    r.at("name").fail("must be a non-empty name of letters, digits, '.', '-', '_' (it names the output folder)");
  }
  r.string_or("description", "");
  const fs::path base = fs::path(file).parent_path();

  std::vector<std::pair<std::string, std::string>> scenes;  // (file, name)
  for (JsonReader s : r.at("scenes").as_array(1)) {
    fs::path p = s.as_string();
    if (p.is_relative()) p = (base / p).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) s.fail("scene file " + p.string() + " does not exist");
    scenes.emplace_back(p.string(), load_scene(p.string()).name);
  }
  std::vector<std::string> engines;
  if (auto e = r.find("engines")) {
    for (JsonReader x : e->as_array(1)) engines.push_back(x.as_choice({"box2d", "dem"}));
  } else {
    engines = {"box2d"};
  }
  std::vector<long long> seeds;
  for (JsonReader x : r.at("seeds").as_array(1, 10000)) seeds.push_back(x.as_integer(0, 2147483647));
  std::vector<Axis> axes;
  if (auto ps = r.find("parameters")) {
    for (JsonReader p : ps->as_array()) {
      Axis a;
      a.pointer = p.string("pointer");
      if (a.pointer.empty() || a.pointer[0] != '/') p.at("pointer").fail("must be a JSON pointer such as /tilt/rate_deg_per_s");
      for (JsonReader v : p.at("values").as_array(1, 100000)) {
        if (v.raw().is_object() || v.raw().is_array() || v.raw().is_null()) v.fail("must be a number, string or boolean");
        a.values.push_back(v.raw().dump());
      }
      p.finish();
      axes.push_back(std::move(a));
    }
  }
  std::vector<std::string> common;
  if (auto set = r.find("set")) {
    for (JsonReader x : set->as_array()) {
      const std::string text = x.as_string();
      if (text.find('=') == std::string::npos || text[0] != '/') x.fail("must read /json/pointer=value");
      common.push_back(text);
    }
  }
  std::optional<double> checkpoint_every;
  if (r.has("checkpoint_every_deg")) checkpoint_every = r.number("checkpoint_every_deg", Range::open_closed(0.0, 90.0));
  sweep.out_dir = r.string_or("out", "runs/sweeps/" + sweep.name);
  sweep.jobs = static_cast<int>(r.integer_or("jobs", 0, 0, 1024));
  r.finish();

  // Every combination, the last axis varying fastest; each checked as a scene up front so a
  // bad value stops the sweep before any run starts.
  std::size_t combos = 1;
  for (const Axis& a : axes) combos *= a.values.size();
  if (combos * scenes.size() * engines.size() * seeds.size() > 100000) r.fail("expands to more than 100000 runs");
  for (const auto& [scene_file, scene_name] : scenes) {
    for (std::size_t c = 0; c < combos; ++c) {
      std::vector<std::pair<std::string, std::string>> params;
      for (std::size_t k = 0, rest = c; k < axes.size(); ++k) {
        std::size_t stride = 1;
        for (std::size_t m = k + 1; m < axes.size(); ++m) stride *= axes[m].values.size();
        params.emplace_back(axes[k].pointer, axes[k].values[rest / stride]);
        rest %= stride;
      }
      for (const std::string& engine : engines) {
        for (long long seed : seeds) {
          SweepRun run;
          run.scene_file = scene_file;
          run.scene_name = scene_name;
          run.engine = engine;
          run.seed = seed;
          run.parameters = params;
          run.label = scene_name + "-" + engine + "-seed" + std::to_string(seed);
          for (const auto& [pointer, value] : params) {
            const nlohmann::json v = nlohmann::json::parse(value);  // a string names itself without its quotes
            run.label.append("-").append(last_token(pointer)).append("=").append(v.is_string() ? v.get<std::string>() : value);
          }
          run.label = sanitize(run.label);
          std::vector<SceneOverride> overrides{SceneOverride::parse("/packing/seed=" + std::to_string(seed))};
          run.run_arguments = {"run", scene_file, "--engine", engine, "--out", (fs::path(sweep.out_dir) / run.label).string(),
                               "--quiet", "--set", "/packing/seed=" + std::to_string(seed)};
          for (const std::string& s : common) {
            run.run_arguments.insert(run.run_arguments.end(), {"--set", s});
            overrides.push_back(SceneOverride::parse(s));
          }
          for (const auto& [pointer, value] : params) {
            run.run_arguments.insert(run.run_arguments.end(), {"--set", pointer + "=" + value});
            overrides.push_back(SceneOverride::parse(pointer + "=" + value));
          }
          if (checkpoint_every) {
            run.run_arguments.insert(run.run_arguments.end(), {"--checkpoint-every", exact(*checkpoint_every), "--resume"});
          }
          if (c == 0 || seed == seeds.front()) {  // each parameter combination once per scene is enough
            try {
              load_scene(scene_file, overrides);
            } catch (const InputError& e) {
              throw InputError(file, "/parameters", std::string("a run would get a bad scene: ") + e.what());
            }
          }
          sweep.runs.push_back(std::move(run));
        }
      }
    }
  }
  // Two runs in one folder would overwrite each other (two scenes of one name, say).
  std::set<std::string> labels;
  for (const SweepRun& run : sweep.runs) {
    if (!labels.insert(run.label).second) {
      r.at("scenes").fail("two runs would share the folder " + run.label +
                          " (two scenes with the same name, or a parameter value listed twice)");
    }
  }
  return sweep;
}

namespace {

enum class RunState { Missing, Completed, Unstable, Failed };

struct Outcome {
  RunState state = RunState::Missing;
  nlohmann::json result;
};

Outcome outcome_of(const SweepRun& run, const std::string& out_dir) {
  Outcome o;
  const fs::path file = fs::path(out_dir) / run.label / "result.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return o;
  std::ifstream in(file);
  o.result = nlohmann::json::parse(in, nullptr, false);
  if (o.result.is_discarded() || !o.result.is_object()) return o;  // written atomically, so only by hand
  const std::string status = o.result.value("status", "");
  o.state = status == "completed" ? RunState::Completed : status == "unstable" ? RunState::Unstable : RunState::Failed;
  return o;
}

void write_cluster_scripts(const Sweep& sweep, const std::string& tiltbox) {
  const std::string bin = fs::absolute(tiltbox).string();
  std::string commands;
  for (const SweepRun& run : sweep.runs) {
    std::string line = shell_quote(bin);
    for (const std::string& a : run.run_arguments) line.append(" ").append(shell_quote(a));  // (GCC 12 -Wrestrict misfires on " " + s)
    // A finished run (completed, or stopped as unstable) is skipped, here as in the local sweep.
    const std::string dir = shell_quote((fs::path(sweep.out_dir) / run.label).string());
    const std::string result = shell_quote((fs::path(sweep.out_dir) / run.label / "result.json").string());
    const std::string log = shell_quote((fs::path(sweep.out_dir) / run.label / "run.log").string());
    commands += "grep -qsE '\"status\": \"(completed|unstable)\"' " + result + " || { mkdir -p " + dir + " && " + line +
                " > " + log + " 2>&1; }\n";
  }
  write_file_atomically(sweep.out_dir + "/commands.txt", commands);
  const std::string list = fs::absolute(sweep.out_dir + "/commands.txt").string();
  std::ostringstream sbatch;
  sbatch << "#!/bin/bash\n"
         << "# Slurm job array of sweep " << sweep.name << " (" << sweep.runs.size() << " runs), written by tiltbox sweep.\n"
         << "# Submit from the folder the sweep ran from: sbatch " << sweep.out_dir << "/sweep.sbatch\n"
         << "# Each task runs one line of commands.txt: a finished run is skipped, a killed one resumes from\n"
         << "# its checkpoint (if the sweep sets checkpoint_every_deg). Collect: tiltbox sweep " << sweep.file << " --collect\n"
         << "#SBATCH --job-name=" << sweep.name << "\n"
         << "#SBATCH --array=1-" << sweep.runs.size() << "\n"
         << "#SBATCH --cpus-per-task=1\n"
         << "#SBATCH --output=" << fs::absolute(sweep.out_dir).string() << "/slurm-%A_%a.log\n"
         << "set -euo pipefail\n"
         << "cd " << shell_quote(fs::current_path().string()) << "\n"
         << "eval \"$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" " << shell_quote(list) << ")\"\n";
  write_file_atomically(sweep.out_dir + "/sweep.sbatch", sbatch.str());
}

// Starts `tiltbox run ...` for `run`, its output in the run's run.log. The child dies with
// the sweep (a killed sweep leaves no orphan writing into a folder the next sweep resumes).
pid_t start_run(const SweepRun& run, const std::string& out_dir, const std::string& tiltbox) {
  const fs::path dir = fs::path(out_dir) / run.label;
  fs::create_directories(dir);
  const std::string log = (dir / "run.log").string();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(125);  // the sweep died before prctl took hold
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  std::vector<char*> argv;
  std::string prog = tiltbox;
  argv.push_back(prog.data());
  std::vector<std::string> args = run.run_arguments;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(prog.c_str(), argv.data());
  _exit(127);
}

std::string angle_text(const nlohmann::json& v) {
  if (!v.is_number()) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v.get<double>());
  return buf;
}

// The slope a completed run held to without failing (it reached the box's limit, or its
// hold angle): a lower bound on its failure angle, which a blank cell would hide. Null for a
// run that failed or did not finish.
nlohmann::json held_to_slope_deg(const Outcome& o) {
  const nlohmann::json& r = o.result;
  if (o.state != RunState::Completed || r.value("failure_angle_deg", nlohmann::json()).is_number()) return nullptr;
  const nlohmann::json start = r.value("initial_slope_deg", nlohmann::json());
  const nlohmann::json box = r.value("final_box_angle_deg", nlohmann::json());
  if (!start.is_number() || !box.is_number()) return nullptr;
  return start.get<double>() + box.get<double>();
}

// A completed run that failed within the first degrees of tilting: its slope was sliding
// when the tilt began, so its failure angle is only an upper bound (TiltResult).
bool failed_as_tilt_began(const Outcome& o) {
  return o.state == RunState::Completed && o.result.value("failed_as_tilt_began", false);
}

// A completed run's outcome in words: its failure angle, or the slope it held to.
std::string outcome_text(const Outcome& o) {
  const nlohmann::json held = held_to_slope_deg(o);
  return held.is_number() ? "no failure by " + angle_text(held) + " deg"
                          : "failure angle " + angle_text(o.result.value("failure_angle_deg", nlohmann::json())) +
                                (failed_as_tilt_began(o) ? ", as the tilt began" : "");
}

// results.csv (every run) and results.md (every run, then mean and range over seeds).
int collect(const Sweep& sweep, bool quiet) {
  std::string csv = "label,scene,engine,seed";
  std::vector<std::string> pointers;
  if (!sweep.runs.empty()) {
    for (const auto& [p, v] : sweep.runs.front().parameters) pointers.push_back(p);
  }
  for (const std::string& p : pointers) csv += "," + p;
  csv += ",status,failure_angle_deg,experiment_low_deg,experiment_high_deg,within_experiment,slip_shape,slip_max_depth_m,wall_time_s,"
         "held_to_slope_deg,failed_as_tilt_began,runaway_angle_deg\n";
  struct Group {
    std::vector<double> angles;
    std::vector<double> held;  // slopes held to by runs that never failed
    std::size_t runs = 0, done = 0, as_tilt_began = 0;
    nlohmann::json experiment;
  };
  std::map<std::string, Group> groups;
  std::vector<std::string> group_order;
  std::size_t completed = 0, unstable = 0, missing = 0;
  std::string md_runs;
  for (const SweepRun& run : sweep.runs) {
    const Outcome o = outcome_of(run, sweep.out_dir);
    const nlohmann::json& r = o.result;
    const char* status = o.state == RunState::Completed ? "completed"
                         : o.state == RunState::Unstable ? "unstable"
                         : o.state == RunState::Failed   ? "failed"
                                                         : "missing";
    completed += o.state == RunState::Completed;
    unstable += o.state == RunState::Unstable;
    missing += o.state == RunState::Missing || o.state == RunState::Failed;
    const nlohmann::json angle = o.state == RunState::Completed ? r.value("failure_angle_deg", nlohmann::json()) : nlohmann::json();
    const nlohmann::json exp = r.is_object() && r.contains("reference") ? r["reference"].value("experiment_deg", nlohmann::json())
                                                                         : nlohmann::json();
    const nlohmann::json within = r.is_object() && r.contains("reference") ? r["reference"].value("within_experiment", nlohmann::json())
                                                                            : nlohmann::json();
    const nlohmann::json slip = r.is_object() ? r.value("slip_surface", nlohmann::json::object()) : nlohmann::json::object();
    const nlohmann::json runaway = o.state == RunState::Completed ? r.value("runaway_angle_deg", nlohmann::json()) : nlohmann::json();
    const nlohmann::json held = held_to_slope_deg(o);
    const bool began = failed_as_tilt_began(o);
    csv += run.label + "," + run.scene_name + "," + run.engine + "," + std::to_string(run.seed);
    for (const auto& [p, v] : run.parameters) csv += "," + v;
    csv += std::string(",") + status + "," + (angle.is_number() ? exact(angle.get<double>()) : "") + "," +
           (exp.is_array() ? exact(exp[0].get<double>()) + "," + exact(exp[1].get<double>()) : std::string(",")) + "," +
           (within.is_boolean() ? (within.get<bool>() ? "true" : "false") : "") + "," + slip.value("shape", "") + "," +
           (slip.contains("max_depth_m") && slip["max_depth_m"].is_number() ? exact(slip["max_depth_m"].get<double>()) : "") +
           "," + (r.is_object() && r.contains("wall_time_s") ? exact(r["wall_time_s"].get<double>()) : "") + "," +
           (held.is_number() ? exact(held.get<double>()) : "") + "," +
           // Blank for a run that did not fail, or whose result.json predates the field.
           (angle.is_number() && r.contains("failed_as_tilt_began") ? (began ? "true" : "false") : "") + "," +
           // The slope at run-away, the failure criterion a creeping slope cannot read early.
           (runaway.is_number() ? exact(runaway.get<double>()) : "") + "\n";
    std::string params;
    for (const auto& [p, v] : run.parameters) params += (params.empty() ? "" : ", ") + last_token(p) + " = " + v;
    md_runs += "| " + run.label + " | " + status + " | " + (held.is_number() ? "none by " + angle_text(held) : angle_text(angle) + (began ? " (as the tilt began)" : "")) +
               " | " + params + " |\n";
    const std::string key = run.scene_name + " | " + run.engine + " | " + (params.empty() ? "-" : params);
    if (!groups.count(key)) group_order.push_back(key);
    Group& g = groups[key];
    ++g.runs;
    if (angle.is_number()) {
      g.angles.push_back(angle.get<double>());
      ++g.done;
      g.as_tilt_began += began;
    }
    if (held.is_number()) g.held.push_back(held.get<double>());
    if (exp.is_array()) g.experiment = exp;
  }
  write_file_atomically(sweep.out_dir + "/results.csv", csv);
  std::ostringstream md;
  md << "# Sweep " << sweep.name << "\n\n"
     << "`tiltbox sweep " << sweep.file << "`: " << sweep.runs.size() << " runs, " << completed << " completed, " << unstable
     << " unstable, " << missing << " not finished.\n\n"
     << "| scene | engine | parameters | seeds failed | mean failure angle (deg) | range (deg) | experiment (deg) | "
        "seeds that held, lowest slope held to (deg) |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& key : group_order) {
    const Group& g = groups[key];
    std::string mean, range;
    if (!g.angles.empty()) {
      const double m = std::accumulate(g.angles.begin(), g.angles.end(), 0.0) / static_cast<double>(g.angles.size());
      const auto [lo, hi] = std::minmax_element(g.angles.begin(), g.angles.end());
      mean = angle_text(m);
      range = angle_text(*lo) + "-" + angle_text(*hi);
    }
    const std::string exp = g.experiment.is_array() ? angle_text(g.experiment[0]) + "-" + angle_text(g.experiment[1]) : "";
    const std::string held =
        g.held.empty() ? "" : std::to_string(g.held.size()) + ", " + angle_text(*std::min_element(g.held.begin(), g.held.end()));
    const std::string began = g.as_tilt_began ? " (" + std::to_string(g.as_tilt_began) + " as the tilt began)" : "";
    md << "| " << key << " | " << g.done << "/" << g.runs << began << " | " << mean << " | " << range << " | " << exp << " | " << held
       << " |\n";
  }
  md << "\n| run | status | failure angle (deg) | parameters |\n|---|---|---|---|\n" << md_runs;
  write_file_atomically(sweep.out_dir + "/results.md", md.str());
  if (!quiet) {
    std::cout << "sweep " << sweep.name << ": " << completed << "/" << sweep.runs.size() << " completed, " << unstable
              << " unstable, " << missing << " not finished -> " << sweep.out_dir << "/results.md" << std::endl;
  }
  return completed + unstable == sweep.runs.size() && unstable == 0 ? 0 : 1;
}

}  // namespace

int run_sweep(const Sweep& sweep, SweepMode mode, int jobs, const std::string& tiltbox, bool quiet) {
  fs::create_directories(sweep.out_dir);
  write_cluster_scripts(sweep, tiltbox);
  if (mode == SweepMode::EmitOnly) {
    if (!quiet) {
      std::cout << "wrote " << sweep.out_dir << "/commands.txt (GNU parallel: parallel -j N < commands.txt) and "
                << sweep.out_dir << "/sweep.sbatch (Slurm: sbatch " << sweep.out_dir << "/sweep.sbatch)" << std::endl;
    }
    return 0;
  }
  if (mode == SweepMode::Run) {
    if (jobs <= 0) jobs = sweep.jobs > 0 ? sweep.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    // A finished run (completed, or stopped as unstable: the same run would stop again) is
    // never redone; a killed one is started again and resumes from its checkpoint if it has one.
    std::vector<const SweepRun*> todo;
    for (const SweepRun& run : sweep.runs) {
      const RunState s = outcome_of(run, sweep.out_dir).state;
      if (s != RunState::Completed && s != RunState::Unstable) todo.push_back(&run);
    }
    if (!quiet) {
      std::cout << "sweep " << sweep.name << ": " << sweep.runs.size() - todo.size() << " of " << sweep.runs.size()
                << " runs already finished, " << todo.size() << " to run, " << jobs << " at a time" << std::endl;
    }
    std::map<pid_t, const SweepRun*> running;
    std::size_t next = 0, finished = 0;
    while (next < todo.size() || !running.empty()) {
      while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
        const SweepRun& run = *todo[next++];
        // Looked at again as it comes up: another sweep sharing the folder (or a cluster
        // task) may have finished this run meanwhile, or be running it now.
        const RunState now = outcome_of(run, sweep.out_dir).state;
        const bool elsewhere = run_folder_in_use((fs::path(sweep.out_dir) / run.label).string());
        if (now == RunState::Completed || now == RunState::Unstable || elsewhere) {
          ++finished;
          if (!quiet) {
            std::cout << "[" << finished << "/" << todo.size() << "] " << run.label << ": "
                      << (elsewhere ? "running in another process, skipped (collect once it ends)"
                                    : "finished by another process meanwhile, not redone")
                      << std::endl;
          }
          continue;
        }
        const pid_t pid = start_run(run, sweep.out_dir, tiltbox);
        if (pid < 0) throw std::runtime_error("sweep: cannot start a run (fork failed)");
        running[pid] = &run;
      }
      if (running.empty()) break;  // the rest were finished or taken elsewhere
      int status = 0;
      const pid_t done = waitpid(-1, &status, 0);
      if (done < 0) break;
      const auto it = running.find(done);
      if (it == running.end()) continue;
      ++finished;
      if (!quiet) {
        const Outcome o = outcome_of(*it->second, sweep.out_dir);
        std::cout << "[" << finished << "/" << todo.size() << "] " << it->second->label << ": "
                  << (o.state == RunState::Completed ? outcome_text(o)
                                                     : std::string("exit ") + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                                                           ", see " + sweep.out_dir + "/" + it->second->label + "/run.log")
                  << std::endl;
      }
      running.erase(it);
    }
  }
  return collect(sweep, quiet);
}

}  // namespace tiltbox
