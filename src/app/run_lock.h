#pragma once
// One writer per output folder. `tiltbox run` holds an exclusive lock on OUT/.tiltbox.lock
// for as long as it runs (flock(2): the kernel drops it when the process ends, however it
// ends, so a killed run leaves no stale lock behind). A second run into the same folder -
// two sweeps sharing a study's folder, a sweep and a run started by hand, a Slurm task
// requeued while the first still runs - is refused before it writes anything, and a sweep
// skips a run whose folder is held instead of starting it twice.
#include <string>

namespace tiltbox {

class RunLock {
 public:
  /// Takes the lock of folder `dir` (which must exist). Not `held()` if another process has
  /// it; an InputError if the lock file cannot be made (a folder the run cannot write into).
  explicit RunLock(const std::string& dir);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

/// The lock file of an output folder.
std::string run_lock_file(const std::string& dir);

/// Whether a run holds `dir` now (a folder without a lock file is free).
bool run_folder_in_use(const std::string& dir);

}  // namespace tiltbox
