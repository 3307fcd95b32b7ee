#pragma once
// `tiltbox sweep SWEEP.json`: a study as independent runs (scenes x engines x packing seeds
// x parameter values), run in parallel on the local cores, resumable, collected in one
// table. For a cluster it writes the same runs as a command list (GNU parallel) and a
// Slurm job array instead of scheduling anything itself.
#include <string>
#include <vector>

namespace tiltbox {

/// One run of a sweep: where it goes and the `tiltbox run` arguments that make it.
struct SweepRun {
  std::string label;                  ///< also its folder under the sweep's out
  std::string scene_file;
  std::string scene_name;
  std::string engine;
  long long seed = 0;
  std::vector<std::pair<std::string, std::string>> parameters;  ///< (JSON pointer, value as JSON)
  std::vector<std::string> run_arguments;  ///< after `tiltbox`
};

struct Sweep {
  std::string file;
  std::string name;
  std::string out_dir;
  int jobs = 0;  ///< 0: one per core
  std::vector<SweepRun> runs;
};

/// Reads and expands a sweep file; InputError (exit code 2) for any bad value, naming the
/// file and JSON path.
Sweep read_sweep(const std::string& file);

enum class SweepMode { Run, Collect, EmitOnly };

/// Runs (or only collects, or only writes the cluster scripts of) a sweep. `tiltbox` is
/// the program to run for each run. Returns the exit code: 0 when every run completed.
int run_sweep(const Sweep& sweep, SweepMode mode, int jobs, const std::string& tiltbox, bool quiet);

}  // namespace tiltbox
