#include "app/run_lock.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "core/errors.h"

namespace tiltbox {

std::string run_lock_file(const std::string& dir) { return dir + "/.tiltbox.lock"; }

RunLock::RunLock(const std::string& dir) {
  const std::string file = run_lock_file(dir);
  fd_ = open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  // A folder the run cannot write into is the user's to fix: bad input, exit 2.
  if (fd_ < 0) throw InputError(dir, "", "cannot create the run's lock file " + file + ": " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw InputError(dir, "", "cannot lock " + file + ": " + std::strerror(err));
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) close(fd_);  // closing the only descriptor releases the lock
}

bool run_folder_in_use(const std::string& dir) {
  const std::string file = run_lock_file(dir);
  const int fd = open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // never run, or run by a build without locks
  const bool in_use = flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  close(fd);  // a probe that got the lock gives it back at once
  return in_use;
}

}  // namespace tiltbox
