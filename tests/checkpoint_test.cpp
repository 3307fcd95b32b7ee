// Checkpoints and resumption (tilt_test.h): a run resumed from any checkpoint, in this
// process or after a SIGKILL of another, ends bitwise as the uninterrupted run; the dem
// engine's checkpoints do not change its run at all; a checkpoint of another run, a
// corrupt one and unsupported combinations are refused with exit code 2. And repeated
// runs are bitwise reproducible.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "analysis/analysis_recorder.h"
#include "core/binary_io.h"
#include "core/errors.h"
#include "core/packing_cache.h"
#include "core/tilt_checkpoint.h"
#include "core/tilt_test.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

std::string read_bytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The test wedge, with the dem engine's stiffness scaled down so it runs in seconds.
nlohmann::json checkpoint_scene() {
  nlohmann::json j = test::small_scene();
  j["engines"]["dem"] = {{"stiffness_scale", 0.01}, {"threads", 1}};
  return j;
}

struct Fixture {
  test::TempDir dir{"checkpoint"};
  Scene scene;
  Packing packing;
  explicit Fixture(const nlohmann::json& j = checkpoint_scene()) : scene(load_scene(test::write_scene(dir, j))) {
    PackingReport report;
    packing = prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), report);
  }
};

void expect_same_run(const TiltResult& a, const TiltResult& b, const DiscSnapshot& fa, const DiscSnapshot& fb) {
  ASSERT_TRUE(a.failure_angle_deg.has_value());
  ASSERT_TRUE(b.failure_angle_deg.has_value());
  EXPECT_EQ(*a.failure_angle_deg, *b.failure_angle_deg);  // bitwise
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.final_box_angle_deg, b.final_box_angle_deg);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    ASSERT_EQ(fa.active[i], fb.active[i]) << i;
    if (!fa.active[i]) continue;
    ASSERT_EQ(fa.position[i].x(), fb.position[i].x()) << i;
    ASSERT_EQ(fa.position[i].y(), fb.position[i].y()) << i;
  }
}

class Checkpoints : public ::testing::TestWithParam<const char*> {};

TEST_P(Checkpoints, ResumingFromASettlingOrATiltingCheckpointEndsBitwiseAsTheUninterruptedRun) {
  Fixture f;
  const std::string engine = GetParam();
  const EngineMaker make = [&] { return make_engine(engine, f.scene); };
  CheckpointPlan plan;
  plan.every_deg = 1.0;  // at 4 deg/s: every 0.25 s, so once in the 0.5 s of settling
  plan.file = f.dir.file("checkpoint.bin");
  plan.identity = "test run";
  // Keep copies: the run goes on and overwrites the file. Checkpoint 1 falls in the
  // settling, checkpoint 3 after 2 deg of tilt.
  std::string settling, tilting;
  TiltHooks hooks;
  hooks.status = [&](const std::string& s) {
    if (s == "checkpoint 1 written") settling = read_bytes(plan.file);
    if (s == "checkpoint 3 written") tilting = read_bytes(plan.file);
  };
  DiscSnapshot end_whole;
  const TiltResult whole = run_tilt_test(f.scene, make, f.packing, hooks, plan, &end_whole);
  ASSERT_FALSE(settling.empty());
  ASSERT_FALSE(tilting.empty()) << "the run wrote fewer than three checkpoints";
  EXPECT_TRUE(decode_checkpoint(settling, "1").state.settling);
  EXPECT_FALSE(decode_checkpoint(tilting, "3").state.settling);

  for (const auto& [bytes, records] : {std::pair{settling, std::size_t{0}},
                                       std::pair{tilting, static_cast<std::size_t>(std::llround(2.0 / f.scene.output.record_every_deg))}}) {
    CheckpointPlan resume = plan;
    resume.resume = CheckpointPlan::Source{bytes, "a checkpoint"};
    DiscSnapshot end_resumed;
    const TiltResult resumed = run_tilt_test(f.scene, make, f.packing, {}, resume, &end_resumed);
    ASSERT_TRUE(resumed.resumed_at_record.has_value());
    EXPECT_EQ(*resumed.resumed_at_record, records);
    expect_same_run(whole, resumed, end_whole, end_resumed);
    EXPECT_EQ(resumed.checkpoints_written, whole.checkpoints_written);
    EXPECT_EQ(resumed.particles, whole.particles);
    EXPECT_EQ(resumed.initial_slope_deg, whole.initial_slope_deg);
  }
}

TEST_P(Checkpoints, ACheckpointOfAnotherRunOrOfAnotherPackingIsRefused) {
  Fixture f;
  const std::string engine = GetParam();
  const EngineMaker make = [&] { return make_engine(engine, f.scene); };
  CheckpointPlan plan;
  plan.every_deg = 1.0;
  plan.file = f.dir.file("checkpoint.bin");
  plan.identity = "run A";
  // Only the first checkpoint is needed: the run is abandoned as soon as it is written.
  struct Abandon {};
  std::string first;
  TiltHooks hooks;
  hooks.status = [&](const std::string& s) {
    if (s != "checkpoint 1 written") return;
    first = read_bytes(plan.file);
    throw Abandon{};
  };
  EXPECT_THROW(run_tilt_test(f.scene, make, f.packing, hooks, plan), Abandon);
  ASSERT_FALSE(first.empty());

  CheckpointPlan other = plan;
  other.identity = "run B";
  other.resume = CheckpointPlan::Source{first, "first.bin"};
  EXPECT_THROW(run_tilt_test(f.scene, make, f.packing, {}, other), InputError);

  Packing moved = f.packing;
  moved.centre[0].x() += 1e-9;
  CheckpointPlan same = plan;
  same.resume = CheckpointPlan::Source{first, "first.bin"};
  EXPECT_THROW(run_tilt_test(f.scene, make, moved, {}, same), InputError);

  // Cut anywhere, the file is reported, never misread.
  for (std::size_t cut : {std::size_t{0}, std::size_t{10}, first.size() / 2, first.size() - 1}) {
    try {
      decode_checkpoint(first.substr(0, cut), "cut.bin");
      ADD_FAILURE() << "a checkpoint cut at byte " << cut << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.bin"), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothEngines, Checkpoints, ::testing::Values("box2d", "dem"));

// Frozen discs (tilt.freeze_below_depth_m) are chosen before the settling, while the tilt's
// start snapshot exists only after it: a settling checkpoint of a frozen bed lists disc ids
// that only the rebuilt model can check. It once failed to load ("a frozen disc id out of
// range") and cost a 0.25 ms run of scene B1 its first hour.
TEST(FrozenBedCheckpoints, ASettlingCheckpointResumesBitwiseAndAForeignDiscIdIsRefused) {
  nlohmann::json j = checkpoint_scene();
  j["tilt"]["freeze_below_depth_m"] = 0.02;
  Fixture f(j);
  const EngineMaker make = [&] { return make_engine("box2d", f.scene); };
  CheckpointPlan plan;
  plan.every_deg = 1.0;  // the first checkpoint falls in the settling (as above)
  plan.file = f.dir.file("checkpoint.bin");
  plan.identity = "frozen run";
  std::string settling;
  TiltHooks hooks;
  hooks.status = [&](const std::string& s) {
    if (s == "checkpoint 1 written") settling = read_bytes(plan.file);
  };
  DiscSnapshot end_whole;
  const TiltResult whole = run_tilt_test(f.scene, make, f.packing, hooks, plan, &end_whole);
  ASSERT_GT(whole.frozen, 0u);
  ASSERT_FALSE(settling.empty());
  Checkpoint decoded = decode_checkpoint(settling, "settling.bin");
  ASSERT_TRUE(decoded.state.settling);
  ASSERT_EQ(decoded.state.frozen.size(), whole.frozen);

  CheckpointPlan resume = plan;
  resume.resume = CheckpointPlan::Source{settling, "settling.bin"};
  DiscSnapshot end_resumed;
  const TiltResult resumed = run_tilt_test(f.scene, make, f.packing, {}, resume, &end_resumed);
  expect_same_run(whole, resumed, end_whole, end_resumed);
  EXPECT_EQ(resumed.frozen, whole.frozen);

  // The same checkpoint naming one disc more than the model has.
  decoded.state.frozen.push_back(static_cast<int>(end_whole.size()));
  const auto engine = make();
  CheckpointPlan foreign = plan;
  foreign.resume = CheckpointPlan::Source{encode_checkpoint(plan.identity, f.packing, decoded.state, *engine), "foreign.bin"};
  try {
    run_tilt_test(f.scene, make, f.packing, {}, foreign);
    ADD_FAILURE() << "a frozen disc id beyond the model was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("foreign.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frozen disc id out of range"), std::string::npos) << e.what();
  }
}

// The analysis recorder rides in the checkpoint (TiltHooks::save_observer): a run resumed
// from a tilting checkpoint, with its tables holding rows written after that checkpoint
// (as a killed run's would), writes the same tables and the same summary as the whole run,
// the loads on a nail included.
TEST(AnalysisCheckpoints, AResumedRunWritesTheSameTablesAndSummaryAsTheWholeRun) {
  nlohmann::json j = checkpoint_scene();
  j["analysis"] = {{"every_deg", 0.5}, {"regions", {{{"name", "toe"}, {"x_m", {0.0, 0.08}}, {"y_m", {0.0, 0.03}}}}}};
  j["reinforcement"] = {{"nails", {{"count", 1}, {"length_m", 0.03}, {"embedment_m", 0.025}, {"thickness_m", 0.005}}}};
  Fixture f(j);
  const EngineMaker make = [&] { return make_engine("box2d", f.scene); };
  CheckpointPlan plan;
  plan.every_deg = 1.0;  // checkpoint 1 in the settling, 2 after 1 deg of tilt, 3 after 2 deg
  plan.file = f.dir.file("checkpoint.bin");
  plan.identity = "analysed run";
  const std::string whole_dir = f.dir.file("whole"), resumed_dir = f.dir.file("resumed");
  const std::vector<std::string> tables = {"cells.csv",     "fabric.csv",        "turnover.csv",
                                           "regions.csv",   "reinforcement.csv", "reinforcement-sections.csv"};
  std::string tilting;
  AnalysisRecorder whole_recorder(f.scene, whole_dir);
  TiltHooks hooks;
  hooks.on_frame = [&](const TiltFrame& frame) { whole_recorder.on_frame(frame); };
  hooks.save_observer = [&] { return whole_recorder.save_state(); };
  hooks.status = [&](const std::string& s) {
    if (s == "checkpoint 2 written") tilting = read_bytes(plan.file);
    if (s == "checkpoint 3 written") {  // the tables of a run killed one checkpoint later
      std::filesystem::create_directories(resumed_dir + "/analysis");
      for (const std::string& t : tables) {
        std::filesystem::copy_file(whole_dir + "/analysis/" + t + ".partial", resumed_dir + "/analysis/" + t + ".partial");
      }
    }
  };
  const TiltResult whole = run_tilt_test(f.scene, make, f.packing, hooks, plan);
  nlohmann::json whole_summary = whole_recorder.finish(whole);
  ASSERT_FALSE(tilting.empty());
  ASSERT_TRUE(std::filesystem::exists(resumed_dir + "/analysis/cells.csv.partial")) << "fewer than three checkpoints";

  AnalysisRecorder resumed_recorder(f.scene, resumed_dir);
  TiltHooks resumed_hooks;
  resumed_hooks.on_frame = [&](const TiltFrame& frame) { resumed_recorder.on_frame(frame); };
  resumed_hooks.save_observer = [&] { return resumed_recorder.save_state(); };
  resumed_hooks.load_observer = [&](const std::string& bytes, const std::string& source) {
    resumed_recorder.load_state(bytes, source);
  };
  CheckpointPlan resume = plan;
  resume.resume = CheckpointPlan::Source{tilting, "tilting.bin"};
  const TiltResult resumed = run_tilt_test(f.scene, make, f.packing, resumed_hooks, resume);
  nlohmann::json resumed_summary = resumed_recorder.finish(resumed);
  ASSERT_TRUE(whole.failure_angle_deg.has_value());
  EXPECT_EQ(resumed.failure_angle_deg, whole.failure_angle_deg);

  ASSERT_GE(whole_summary["states"].size(), 4u);  // start, every 0.5 deg, failure, end
  ASSERT_EQ(whole_summary["reinforcement_at_failure"].size(), 1u) << "the nail's loads at failure";
  EXPECT_GT(whole_summary["reinforcement_at_failure"][0]["contacts"].get<int>(), 0);
  for (const std::string& t : tables) {
    EXPECT_EQ(read_bytes(resumed_dir + "/analysis/" + t), read_bytes(whole_dir + "/analysis/" + t)) << t;
  }
  whole_summary.erase("wall_time_s");  // the one number that depends on the processes
  resumed_summary.erase("wall_time_s");
  EXPECT_EQ(resumed_summary, whole_summary);

  // The recorder's bytes of another scene's recorder (no regions table) are refused.
  nlohmann::json no_regions = j;
  no_regions["analysis"].erase("regions");
  const Scene other = load_scene(test::write_scene(f.dir, no_regions, "other.json"));
  AnalysisRecorder other_recorder(other, f.dir.file("other"));
  const std::string recorder_bytes = decode_checkpoint(tilting, "tilting.bin").state.observer_state;
  EXPECT_THROW(other_recorder.load_state(recorder_bytes, "tilting.bin"), InputError);
  EXPECT_THROW(other_recorder.load_state(recorder_bytes.substr(0, recorder_bytes.size() / 2), "tilting.bin"), InputError);
}

TEST(DemCheckpoints, DoNotChangeTheRunAtAll) {
  // The dem engine sums each disc's contacts in (i, j) order whatever its neighbour list
  // holds, so continuing on a rebuilt engine is bitwise continuing on the same one.
  Fixture f;
  const EngineMaker make = [&] { return make_engine("dem", f.scene); };
  auto engine = make();
  DiscSnapshot end_plain, end_checkpointed;
  const TiltResult plain = run_tilt_test(f.scene, *engine, f.packing, {}, &end_plain);
  CheckpointPlan plan;
  plan.every_deg = 0.5;
  plan.file = f.dir.file("checkpoint.bin");
  plan.identity = "dem";
  const TiltResult checkpointed = run_tilt_test(f.scene, make, f.packing, {}, plan, &end_checkpointed);
  EXPECT_GT(checkpointed.checkpoints_written, 3u);
  expect_same_run(plain, checkpointed, end_plain, end_checkpointed);
}

// Pushed nails are driven in through the first steps of the settling; a checkpoint taken
// during the drive (the first, here) is resumed driving them on, one taken later with them
// free. On both engines a resumed run is bitwise the whole one; on the dem engine, whose
// rebuilds change nothing, the checkpointed run is also bitwise the plain one.
nlohmann::json pushed_nail_scene() {
  nlohmann::json j = checkpoint_scene();
  j["reinforcement"] = {{"nails",
                         {{"count", 1}, {"length_m", 0.03}, {"embedment_m", 0.025}, {"thickness_m", 0.005},
                          {"angle_to_surface_deg", 57.5}, {"insertion", "push"}, {"insertion_speed_m_s", 0.1}}}};
  return j;
}

TEST_P(Checkpoints, PushedNailsResumeBitwiseFromADrivingOrALaterCheckpoint) {
  Fixture f(pushed_nail_scene());
  const std::string engine = GetParam();
  const EngineMaker make = [&] { return make_engine(engine, f.scene); };
  CheckpointPlan plan;
  plan.every_deg = 1.0;
  plan.file = f.dir.file("checkpoint.bin");
  plan.identity = "pushed";
  std::string driving, tilting;  // the first checkpoint and the last
  TiltHooks hooks;
  hooks.status = [&](const std::string& s) {
    if (s == "checkpoint 1 written") driving = read_bytes(plan.file);
    if (s.starts_with("checkpoint ") && s.ends_with(" written")) tilting = read_bytes(plan.file);
  };
  DiscSnapshot end_whole;
  const TiltResult whole = run_tilt_test(f.scene, make, f.packing, hooks, plan, &end_whole);
  ASSERT_FALSE(driving.empty());
  const auto drive_steps = whole.reinforcement["nail_drive"]["steps"].get<std::uint64_t>();
  ASSERT_LT(decode_checkpoint(driving, "first").state.settle_done, drive_steps) << "checkpoint 1 falls in the drive";
  ASSERT_FALSE(decode_checkpoint(tilting, "last").state.settling) << "the last checkpoint falls in the tilt";
  for (const std::string& bytes : {driving, tilting}) {
    CheckpointPlan resume = plan;
    resume.resume = CheckpointPlan::Source{bytes, "a checkpoint"};
    DiscSnapshot end_resumed;
    const TiltResult resumed = run_tilt_test(f.scene, make, f.packing, {}, resume, &end_resumed);
    expect_same_run(whole, resumed, end_whole, end_resumed);
  }
  if (engine == "dem") {
    auto plain_engine = make();
    DiscSnapshot end_plain;
    const TiltResult plain = run_tilt_test(f.scene, *plain_engine, f.packing, {}, &end_plain);
    expect_same_run(plain, whole, end_plain, end_whole);
  }
}

// --- the command line: SIGKILL and --resume

// A shell command's exit status, its output discarded (-1 if it did not exit).
int run_shell(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_cli(const std::string& args) { return run_shell(std::string(TILTBOX_BINARY) + " " + args); }

// tools/long-run on the tests' binary, parking in store and working in work, up to NAME.
std::string long_run_tool(const std::string& store, const std::string& work) {
  return std::string("TILTBOX_LONG_RUN_BIN=") + TILTBOX_BINARY + " TILTBOX_LONG_RUN_STORE=" + store +
         " TILTBOX_LONG_RUN_WORK=" + work + " " + TILTBOX_TOOLS_DIR + "/long-run ";
}

nlohmann::json read_json(const std::string& file) { return nlohmann::json::parse(read_bytes(file)); }

TEST(KillAndResume, ARunKilledWithSigkillAndResumedGivesTheSameFailureAngleAndSeries) {
  test::TempDir dir("kill");
  nlohmann::json analysed = checkpoint_scene();  // with an analysis block: its tables resume too
  analysed["analysis"] = {{"every_deg", 1.0}};
  const std::string scene = test::write_scene(dir, analysed);
  const std::string common = scene + " --engine box2d --quiet --cache-dir " + dir.file("cache") + " --checkpoint-every 0.5";
  ASSERT_EQ(run_cli("run " + common + " --out " + dir.file("whole")), 0);
  EXPECT_FALSE(std::filesystem::exists(dir.file("whole/checkpoint.bin")));  // removed once completed

  // Start the same run, kill it hard once it has written a checkpoint and moved on a bit.
  const std::string out = dir.file("killed");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + TILTBOX_BINARY + " run " + common + " --out " + out + " > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  bool checkpointed = false;
  for (int i = 0; i < 1200 && !checkpointed; ++i) {  // at most 2 minutes
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    checkpointed = std::filesystem::exists(out + "/checkpoint.bin");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(checkpointed) << "no checkpoint within 2 minutes";
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(std::filesystem::exists(out + "/result.json"));  // killed: no result, no half file

  ASSERT_EQ(run_cli("run " + common + " --out " + out + " --resume"), 0);
  const nlohmann::json whole = read_json(dir.file("whole/result.json"));
  const nlohmann::json resumed = read_json(out + "/result.json");
  EXPECT_EQ(resumed.at("status"), "completed");
  EXPECT_TRUE(resumed.at("resumed_at_record").is_number());
  EXPECT_EQ(resumed.at("failure_angle_deg").get<double>(), whole.at("failure_angle_deg").get<double>());
  EXPECT_EQ(resumed.at("steps"), whole.at("steps"));
  EXPECT_EQ(read_bytes(out + "/series.csv"), read_bytes(dir.file("whole/series.csv")));
  for (const char* table : {"cells.csv", "fabric.csv", "turnover.csv"}) {
    EXPECT_EQ(read_bytes(out + "/analysis/" + table), read_bytes(dir.file("whole/analysis/") + table)) << table;
  }
  EXPECT_EQ(resumed.at("analysis").at("states"), whole.at("analysis").at("states"));
}

TEST(KillAndResume, UnsupportedOrMismatchedResumesExitWithCode2) {
  test::TempDir dir("resume-refusals");
  const std::string scene = test::write_scene(dir, checkpoint_scene());
  const std::string common = scene + " --quiet --cache-dir " + dir.file("cache");
  // --resume needs the interval of the run it continues.
  EXPECT_EQ(run_cli("run " + common + " --out " + dir.file("a") + " --resume"), 2);
  // A corrupt checkpoint and a checkpoint of another run.
  std::filesystem::create_directories(dir.file("c"));
  test::write_text(dir.file("c/checkpoint.bin"), "not a checkpoint");
  EXPECT_EQ(run_cli("run " + common + " --out " + dir.file("c") + " --checkpoint-every 1 --resume"), 2);
  EXPECT_EQ(run_cli("run " + common + " --out " + dir.file("d") + " --checkpoint-every 5"), 0);  // writes and removes
  Fixture f(checkpoint_scene());
  CheckpointPlan plan;
  plan.every_deg = 1.0;
  plan.file = dir.file("d/checkpoint.bin");
  plan.identity = "written by the library, not by this command line";
  std::string first;
  TiltHooks hooks;
  hooks.status = [&](const std::string& s) {
    if (s == "checkpoint 1 written") first = read_bytes(plan.file);
  };
  const EngineMaker make = [&] { return make_engine("box2d", f.scene); };
  run_tilt_test(f.scene, make, f.packing, hooks, plan);
  test::write_text(dir.file("d/checkpoint.bin"), first);
  EXPECT_EQ(run_cli("run " + common + " --out " + dir.file("d") + " --checkpoint-every 1 --resume"), 2);
}

// tools/long-run carries a run across machines in segments: each one resumes from the
// parked folder, runs a few seconds, is killed, and parks it again. On the dem engine the
// result is that of the run without checkpoints, bitwise (checkpoints cost it nothing).
TEST(LongRun, SegmentsKilledAndParkedEndAsTheUninterruptedRun) {
  test::TempDir dir("long-run");
  const std::string scene = test::write_scene(dir, checkpoint_scene());
  // The uninterrupted run, whose packing also seeds the parked cache: the packing is not
  // checkpointed, so a segment must not end inside the deposition.
  const std::string store = dir.file("store"), cache = store + "/small/cache";
  ASSERT_EQ(run_cli("run " + scene + " --engine dem --quiet --cache-dir " + cache + " --out " +
                    dir.file("whole")),
            0);
  const std::string tool = long_run_tool(store, dir.file("work")) + "small";
  // A segment of s seconds. Each one goes back to the last checkpoint, so on a loaded
  // machine a fixed short segment might never reach the next: they grow by a second each.
  const auto segment = [&tool](int seconds) { return tool + " --hours " + std::to_string(seconds / 3600.0); };
  ASSERT_EQ(run_shell(segment(2) + " --every 0.1 -- " + scene + " --engine dem"), 0);
  // Starting it twice is an error; so is a later call without the start's command.
  EXPECT_EQ(run_shell(segment(2) + " -- " + scene), 2);
  for (int i = 0; i < 30 && !std::filesystem::exists(store + "/small/out/result.json"); ++i) {
    ASSERT_EQ(run_shell(segment(2 + i)), 0) << "segment " << i;
  }
  const nlohmann::json run = read_json(store + "/small/run.json");
  const auto& segments = run.at("segments");
  ASSERT_GE(segments.size(), 2u) << "the run finished in its first segment: nothing was carried";
  EXPECT_EQ(segments.front().at("exit"), 137);  // killed
  EXPECT_EQ(segments.back().at("exit"), 0);
  const nlohmann::json whole = read_json(dir.file("whole/result.json"));
  const nlohmann::json carried = read_json(store + "/small/out/result.json");
  EXPECT_EQ(carried.at("status"), "completed");
  EXPECT_EQ(carried.at("failure_angle_deg").get<double>(), whole.at("failure_angle_deg").get<double>());
  EXPECT_EQ(carried.at("steps"), whole.at("steps"));
  EXPECT_EQ(read_bytes(store + "/small/out/series.csv"), read_bytes(dir.file("whole/series.csv")));
  EXPECT_FALSE(std::filesystem::exists(store + "/small/out/checkpoint.bin"));
  EXPECT_FALSE(std::filesystem::exists(store + "/small/out/.tiltbox.lock"));  // not parked in git
  // Once completed, a further call only says so.
  EXPECT_EQ(run_shell(segment(2)), 0);
  EXPECT_EQ(read_json(store + "/small/run.json").at("segments").size(), segments.size());
}

// A long run meant to be compared with another can share its executable: --at names the
// commit it is built at, in the first call only, and must be a commit.
TEST(LongRun, AtNamesTheCommitTheRunIsBuiltAtAndIsCheckedFirst) {
  test::TempDir dir("long-run-at");
  const std::string scene = test::write_scene(dir, checkpoint_scene());
  const std::string store = dir.file("store");
  const std::string tool = long_run_tool(store, dir.file("work"));
  EXPECT_EQ(run_shell(tool + "bad --hours 0.0003 --at no-such-commit -- " + scene + " --engine dem"), 2);
  EXPECT_FALSE(std::filesystem::exists(store + "/bad/run.json"));

  // The repository's first commit: never HEAD once a second exists, so the test sees --at obeyed.
  std::string first;
  {
    FILE* git = popen(("git -C " + std::string(TILTBOX_TOOLS_DIR) + " rev-list --max-parents=0 HEAD").c_str(), "r");
    ASSERT_NE(git, nullptr);
    char line[64] = {};
    if (std::fgets(line, sizeof line, git) != nullptr) first = std::string(line, 40);
    pclose(git);
  }
  ASSERT_EQ(first.size(), 40u);
  ASSERT_EQ(run_shell(tool + "old --hours 0.0003 --at " + first + " -- " + scene + " --engine dem"), 0);
  EXPECT_EQ(read_json(store + "/old/run.json").at("commit"), first);
  // Only the first call chooses the commit.
  EXPECT_EQ(run_shell(tool + "old --hours 0.0003 --at " + first), 2);
}

TEST(Reproducibility, TheSameRunTwiceGivesBitwiseTheSameResultNumbers) {
  test::TempDir dir("repro");
  const std::string scene = test::write_scene(dir, checkpoint_scene());
  for (const std::string engine : {"box2d", "dem"}) {
    const std::string common = scene + " --engine " + engine + " --quiet --cache-dir " + dir.file("cache");
    ASSERT_EQ(run_cli("run " + common + " --out " + dir.file(engine + "1")), 0);
    ASSERT_EQ(run_cli("run " + common + " --out " + dir.file(engine + "2")), 0);
    nlohmann::json a = read_json(dir.file(engine + "1/result.json"));
    nlohmann::json b = read_json(dir.file(engine + "2/result.json"));
    for (auto* r : {&a, &b}) {  // the clock is the one thing allowed to differ
      r->erase("wall_time_s");
      r->erase("cpu_time_s");
      (*r)["packing"].erase("generation_wall_time_s");
      (*r)["packing"].erase("from_cache");
    }
    EXPECT_EQ(a.dump(), b.dump()) << engine;
    EXPECT_EQ(read_bytes(dir.file(engine + "1/series.csv")), read_bytes(dir.file(engine + "2/series.csv"))) << engine;
  }
}

}  // namespace
}  // namespace tiltbox
