// `tiltbox sweep` (src/app/sweep_command.h): the expansion of a sweep file, its refusal of
// bad files (exit code 2), the cluster scripts, the rows of a run that never fails and of one
// that fails as the tilt begins, a sweep killed mid-way that resumes without redoing or
// losing a finished run, and one writer per run folder (src/app/run_lock.h).
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <thread>
#include <utility>
#include <vector>
#include <unistd.h>

#include "test_support.h"

namespace tiltbox {
namespace {

namespace fs = std::filesystem;

int run_cli(const std::string& args) {
  const int status = std::system((std::string(TILTBOX_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count_lines(const std::string& text, const std::string& containing = "") {
  std::istringstream in(text);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += line.find(containing) != std::string::npos ? 1 : 0;
  return n;
}

// The cell of `column` in one results.csv row, found by the header's names.
std::string csv_cell(const std::string& header, const std::string& row, const std::string& column) {
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();  // a blank last cell
    return cells;
  };
  const std::vector<std::string> names = split(header), cells = split(row);
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == column) return k < cells.size() ? cells[k] : "";
  }
  ADD_FAILURE() << "results.csv has no column " << column << ": " << header;
  return "";
}

// Two seeds x two tilt rates of the fast test wedge; the sweep file sits beside the scene.
nlohmann::json sweep_of(const std::string& out, int jobs) {
  return {{"name", "test-sweep"},
          {"scenes", {"scene.json"}},
          {"engines", {"box2d"}},
          {"seeds", {1, 2}},
          {"parameters", {{{"pointer", "/tilt/rate_deg_per_s"}, {"values", {6.0, 8.0}}}}},
          {"set", {"/output/record_every_deg=0.05"}},
          {"checkpoint_every_deg", 1.0},
          {"out", out},
          {"jobs", jobs}};
}

// Sweeps `scene` (written into `dir`) as one run, seed 1 at 6 deg/s, into dir/out; returns
// the sweep's exit code. The run's folder is dir/out/small-box2d-seed1-rate_deg_per_s=6.0.
int sweep_one_run(const test::TempDir& dir, const nlohmann::json& scene) {
  test::write_scene(dir, scene);
  nlohmann::json sweep = sweep_of(dir.file("out"), 1);
  sweep["seeds"] = {1};
  sweep["parameters"][0]["values"] = {6.0};
  test::write_text(dir.file("sweep.json"), sweep.dump());
  return run_cli("sweep " + dir.file("sweep.json") + " --quiet");
}

// results.csv's header and its first row.
std::pair<std::string, std::string> first_csv_row(const std::string& out) {
  std::istringstream csv(read_text(out + "/results.csv"));
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  return {header, row};
}

TEST(Sweep, WritesOneCommandPerRunForGnuParallelAndASlurmArray) {
  test::TempDir dir("sweep-emit");
  test::write_scene(dir, test::small_scene());
  const std::string out = dir.file("out");
  test::write_text(dir.file("sweep.json"), sweep_of(out, 1).dump());
  ASSERT_EQ(run_cli("sweep " + dir.file("sweep.json") + " --emit-only"), 0);
  const std::string commands = read_text(out + "/commands.txt");
  EXPECT_EQ(count_lines(commands), 4u);  // 2 seeds x 2 rates
  EXPECT_EQ(count_lines(commands, "--resume"), 4u);
  EXPECT_EQ(count_lines(commands, "/tilt/rate_deg_per_s=8.0"), 2u);
  EXPECT_EQ(count_lines(commands, "/packing/seed=2"), 2u);
  EXPECT_NE(read_text(out + "/sweep.sbatch").find("#SBATCH --array=1-4"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/results.csv"));  // nothing ran
}

TEST(Sweep, BadSweepFilesExitWithCode2) {
  test::TempDir dir("sweep-bad");
  test::write_scene(dir, test::small_scene());
  auto refused = [&](nlohmann::json j) {
    test::write_text(dir.file("bad.json"), j.dump());
    return run_cli("sweep " + dir.file("bad.json") + " --emit-only") == 2;
  };
  const std::string out = dir.file("out");
  nlohmann::json j = sweep_of(out, 1);
  j["unknown_key"] = 1;
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["scenes"] = {"missing.json"};
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["parameters"][0]["values"] = {-1.0};  // a negative tilt rate: the scene itself refuses it
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["engines"] = {"bullet"};
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["seeds"] = nlohmann::json::array();
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["name"] = "has space";
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["scenes"] = {"scene.json", "scene.json"};  // the same run twice, in one folder
  EXPECT_TRUE(refused(j));
  j = sweep_of(out, 1);
  j["parameters"][0]["values"] = {6.0, 6.0};
  EXPECT_TRUE(refused(j));
  test::write_text(dir.file("bad.json"), "{ not json");
  EXPECT_EQ(run_cli("sweep " + dir.file("bad.json")), 2);
}

// A run that reaches the box's limit without failing has no failure angle; its table row
// gives the slope it held to (the initial slope plus the box's limit), a lower bound.
TEST(Sweep, ARunThatNeverFailsReportsTheSlopeItHeldTo) {
  test::TempDir dir("sweep-held");
  nlohmann::json scene = test::small_scene();
  scene["tilt"]["max_box_angle_deg"] = 1.0;  // far below the wedge's failure angle (about 20 deg)
  ASSERT_EQ(sweep_one_run(dir, scene), 0);
  const std::string out = dir.file("out");

  const nlohmann::json result = nlohmann::json::parse(read_text(out + "/small-box2d-seed1-rate_deg_per_s=6.0/result.json"));
  ASSERT_EQ(result["status"], "completed");
  ASSERT_TRUE(result["failure_angle_deg"].is_null());
  const double held = result["initial_slope_deg"].get<double>() + 1.0;

  const auto [header, row] = first_csv_row(out);
  EXPECT_EQ(csv_cell(header, row, "status"), "completed") << row;
  EXPECT_EQ(csv_cell(header, row, "failure_angle_deg"), "") << row;
  EXPECT_EQ(csv_cell(header, row, "failed_as_tilt_began"), "") << row;  // it did not fail at all
  EXPECT_EQ(csv_cell(header, row, "runaway_angle_deg"), "") << row;     // nor run away
  EXPECT_NEAR(std::stod(csv_cell(header, row, "held_to_slope_deg")), held, 1e-9) << row;
  char text[32];
  std::snprintf(text, sizeof text, "none by %.2f", held);
  EXPECT_NE(read_text(out + "/results.md").find(text), std::string::npos) << read_text(out + "/results.md");
}

TEST(Sweep, ARunWhoseSlopeSlidesAsTheTiltBeginsIsMarked) {
  // The wedge (about 18 deg, failing near 21) starts 10 deg up with no settling: it is
  // sliding from the first step, so its "failure angle" is only the slope it started at.
  test::TempDir dir("sweep-began");
  nlohmann::json scene = test::small_scene();
  scene["tilt"]["initial_box_angle_deg"] = 10.0;
  scene["tilt"]["settle_time_s"] = 0.0;
  ASSERT_EQ(sweep_one_run(dir, scene), 0);
  const std::string out = dir.file("out");

  const nlohmann::json result = nlohmann::json::parse(read_text(out + "/small-box2d-seed1-rate_deg_per_s=6.0/result.json"));
  ASSERT_TRUE(result["failure_angle_deg"].is_number());
  EXPECT_TRUE(result["failed_as_tilt_began"].get<bool>());
  const auto [header, row] = first_csv_row(out);
  EXPECT_EQ(csv_cell(header, row, "failed_as_tilt_began"), "true") << row;
  // A slope sliding from the first step runs away too; the table carries result.json's angle.
  ASSERT_TRUE(result["runaway_angle_deg"].is_number());
  EXPECT_EQ(std::stod(csv_cell(header, row, "runaway_angle_deg")), result["runaway_angle_deg"].get<double>()) << row;
  const std::string md = read_text(out + "/results.md");
  EXPECT_NE(md.find("(as the tilt began)"), std::string::npos) << md;      // the run's row
  EXPECT_NE(md.find("1/1 (1 as the tilt began)"), std::string::npos) << md;  // its group's
}

TEST(Sweep, AKilledSweepResumesWithoutRedoingOrLosingFinishedRuns) {
  test::TempDir dir("sweep-kill");
  test::write_scene(dir, test::small_scene());
  const std::string out = dir.file("out");
  test::write_text(dir.file("sweep.json"), sweep_of(out, 1).dump());

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + TILTBOX_BINARY + " sweep " + dir.file("sweep.json") + " --quiet > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill the sweep (and with it its running child) once the first run has finished.
  const std::string first = out + "/small-box2d-seed1-rate_deg_per_s=6.0/result.json";
  bool finished = false;
  for (int i = 0; i < 1800 && !finished; ++i) {  // at most 3 minutes
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    finished = read_text(first).find("\"status\": \"completed\"") != std::string::npos;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(finished) << "the first run did not finish within 3 minutes";
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep ended before it could be killed";
  const std::string first_bytes = read_text(first);
  const auto first_time = fs::last_write_time(first);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the orphaned child is gone too

  ASSERT_EQ(run_cli("sweep " + dir.file("sweep.json") + " --quiet"), 0);
  EXPECT_EQ(fs::last_write_time(first), first_time) << "a finished run was redone";
  EXPECT_EQ(read_text(first), first_bytes);
  const std::string table = read_text(out + "/results.csv");
  EXPECT_EQ(count_lines(table, ",completed,"), 4u) << table;
  // Collecting again reads the same runs and runs nothing.
  ASSERT_EQ(run_cli("sweep " + dir.file("sweep.json") + " --collect"), 0);
  EXPECT_EQ(read_text(out + "/results.csv"), table);
}

// Holds a run folder's lock as another tiltbox run would (flock on OUT/.tiltbox.lock).
class HeldFolder {
 public:
  explicit HeldFolder(const std::string& dir) {
    fs::create_directories(dir);
    fd_ = open((dir + "/.tiltbox.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);  // not handed to the runs it tests
    locked_ = fd_ >= 0 && flock(fd_, LOCK_EX | LOCK_NB) == 0;
  }
  ~HeldFolder() { release(); }
  bool locked() const { return locked_; }
  void release() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  bool locked_ = false;
};

TEST(RunFolderLock, ASecondRunIntoAFolderInUseIsRefusedBeforeItWritesAnything) {
  test::TempDir dir("lock-run");
  const std::string scene = test::write_scene(dir, test::small_scene());
  const std::string out = dir.file("out");
  HeldFolder other(out);
  ASSERT_TRUE(other.locked());
  const std::string log = dir.file("refused.log");
  const int status = std::system((std::string(TILTBOX_BINARY) + " run " + scene + " --out " + out + " --cache-dir " +
                                  dir.file("cache") + " --quiet > " + log + " 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string message = read_text(log);
  EXPECT_NE(message.find(out + ": another tiltbox run is writing into this folder"), std::string::npos) << message;
  EXPECT_EQ(count_lines(message), 1u) << message;
  for (const char* f : {"series.csv", "series.csv.partial", "result.json"}) EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
  // Once the other run has ended (its lock gone with it), the folder is free again.
  other.release();
  EXPECT_EQ(run_cli("run " + scene + " --out " + out + " --cache-dir " + dir.file("cache") + " --quiet"), 0);
  EXPECT_TRUE(fs::exists(out + "/result.json"));
}

TEST(RunFolderLock, ASweepSkipsARunThatAnotherProcessIsRunning) {
  test::TempDir dir("lock-sweep");
  const std::string run_dir = dir.file("out") + "/small-box2d-seed1-rate_deg_per_s=6.0";
  HeldFolder other(run_dir);
  ASSERT_TRUE(other.locked());
  // Not started: no run.log, no result; the sweep ends unfinished (exit 1), not in error.
  EXPECT_EQ(sweep_one_run(dir, test::small_scene()), 1);
  EXPECT_FALSE(fs::exists(run_dir + "/run.log"));
  EXPECT_FALSE(fs::exists(run_dir + "/result.json"));
  other.release();
  EXPECT_EQ(run_cli("sweep " + dir.file("sweep.json") + " --quiet"), 0);
  EXPECT_NE(read_text(run_dir + "/result.json").find("\"status\": \"completed\""), std::string::npos);
}

}  // namespace
}  // namespace tiltbox
