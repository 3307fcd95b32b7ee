// A small wedge from JSON to failure angle: through the library, then through the CLI with
// its result.json and series.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "core/packing_cache.h"
#include "core/tilt_test.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

int run_cli(const std::string& args) {
  const int status = std::system((std::string(TILTBOX_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EndToEnd, SmallWedgeFailsBetweenItsInitialAngleAndTheMaximum) {
  test::TempDir dir("e2e");
  const Scene scene = load_scene(test::write_scene(dir, test::small_scene()));
  PackingReport report;
  const Packing packing =
      prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), report);
  auto engine = make_engine("box2d", scene);
  std::vector<TiltRecord> records;
  TiltHooks hooks;
  hooks.on_record = [&](const TiltRecord& r) { records.push_back(r); };
  const TiltResult result = run_tilt_test(scene, *engine, packing, hooks);

  ASSERT_TRUE(result.failure_angle_deg.has_value());
  // Frictional discs (mu = tan 16 deg) fail past the settled inclination; the box tilts
  // only a few degrees before that (the full-size wedge: about 20 deg, MODEL.md).
  EXPECT_GT(*result.failure_angle_deg, result.initial_slope_deg);
  EXPECT_FALSE(result.failed_as_tilt_began);
  EXPECT_GT(*result.failure_angle_deg, 17.0);
  EXPECT_LT(*result.failure_angle_deg, 28.0);
  EXPECT_NEAR(result.initial_slope_deg, result.nominal_slope_deg, 2.0);
  // Stops past failure and past the largest threshold, well before the maximum.
  EXPECT_GE(result.final_box_angle_deg, *result.failure_box_angle_deg + scene.failure.stop_after_deg);
  EXPECT_LT(result.final_box_angle_deg, scene.tilt.max_box_angle_deg);
  ASSERT_FALSE(records.empty());
  EXPECT_GE(records.back().watched_displacement_m, 0.005);
  for (const auto& [threshold, angle] : result.failure_angle_by_threshold) {
    EXPECT_TRUE(angle.has_value()) << threshold;
  }
  // A larger threshold never gives an earlier failure.
  std::optional<double> previous;
  for (const auto& [threshold, angle] : result.failure_angle_by_threshold) {
    if (previous && angle) {
      EXPECT_GE(*angle, *previous) << threshold;
    }
    if (angle) previous = angle;
  }
  ASSERT_FALSE(records.empty());
  EXPECT_NEAR(records.front().slope_angle_deg - records.front().box_angle_deg, result.initial_slope_deg, 1e-12);
  EXPECT_GT(result.watched, 10u);
  // A dense 2D packing of frictional discs: mean coordination between the isostatic 3
  // (frictional) and 4 (frictionless), a little lower for rattlers and the free surface;
  // Box2D keeps overlaps near its 5 um linear slop (0.2 % of the smallest radius).
  const ContactStatistics& c = result.contacts_at_start;
  EXPECT_GT(c.coordination, 2.5);
  EXPECT_LT(c.coordination, 4.5);
  EXPECT_GE(c.sliding_fraction, 0.0);
  EXPECT_LT(c.sliding_fraction, 0.5);
  EXPECT_GT(c.mean_overlap_m, 0.0);
  EXPECT_LT(c.max_overlap_m, 0.05 * 0.0025);
  EXPECT_LE(result.particles, packing.size());
}

TEST(EndToEnd, ASlopeAlreadySlidingWhenTheTiltBeginsIsFlagged) {
  // Started 10 deg past its settled inclination (about 28 deg, against failure near 21) with
  // no settling, the wedge slides from the first step: the threshold is crossed within the
  // creep window, and the result says its failure angle is only the slope it started at.
  test::TempDir dir("began");
  nlohmann::json doc = test::small_scene();
  doc["tilt"]["initial_box_angle_deg"] = 10.0;
  doc["tilt"]["settle_time_s"] = 0.0;
  const Scene scene = load_scene(test::write_scene(dir, doc));
  PackingReport report;
  const Packing packing =
      prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), report);
  auto engine = make_engine("box2d", scene);
  const TiltResult result = run_tilt_test(scene, *engine, packing, {});
  ASSERT_TRUE(result.failure_angle_deg.has_value());
  EXPECT_TRUE(result.failed_as_tilt_began);
  const double start_slope = result.initial_slope_deg + 10.0;
  EXPECT_GE(*result.failure_angle_deg, start_slope);
  EXPECT_LE(*result.failure_angle_deg, start_slope + scene.failure.creep_window_deg);
  EXPECT_TRUE(result.to_json()["failed_as_tilt_began"].get<bool>());
}

TEST(EndToEnd, AHeldSlopeStopsTiltingThereAndReportsItsDisplacement) {
  // Tilted to a slope below failure and held: the box stops turning at the held slope, the
  // run ends after the hold, and the displacement there is reported; the slide that did
  // not happen leaves no slip surface below 2 mm of motion.
  test::TempDir dir("hold");
  nlohmann::json doc = test::small_scene();
  doc["tilt"]["hold_slope_deg"] = 18.5;
  doc["tilt"]["hold_time_s"] = 0.5;
  const Scene scene = load_scene(test::write_scene(dir, doc));
  PackingReport report;
  const Packing packing =
      prepare_packing(scene, [&] { return make_deposition_engine(scene); }, dir.file("cache"), report);
  auto engine = make_engine("box2d", scene);
  double largest_box_angle = 0.0;
  TiltHooks hooks;
  hooks.on_record = [&](const TiltRecord& r) { largest_box_angle = std::max(largest_box_angle, r.box_angle_deg); };
  const TiltResult result = run_tilt_test(scene, *engine, packing, hooks);
  ASSERT_TRUE(result.hold_slope_deg.has_value());
  EXPECT_NEAR(*result.hold_slope_deg, 18.5, 1e-9);
  EXPECT_NEAR(largest_box_angle, 18.5 - result.initial_slope_deg, 1e-9);
  ASSERT_TRUE(result.hold_displacement_m.has_value());
  EXPECT_LT(*result.hold_displacement_m, scene.failure.threshold_m);  // below the ~22 deg failure
  EXPECT_FALSE(result.failure_angle_deg.has_value());
  // Tilting time to the held slope plus the hold, to within one record interval.
  const double tilt_time = (18.5 - result.initial_slope_deg) / scene.tilt.rate_deg_per_s + 0.5;
  EXPECT_NEAR(result.sim_time_s - scene.tilt.settle_time_s, tilt_time, 0.02 / scene.tilt.rate_deg_per_s + 1e-3);
}

TEST(EndToEnd, CheckAcceptsEveryShippedSceneAndRefusesABrokenOne) {
  for (const char* name : {"A1", "A2", "B1", "B2", "C1", "C2", "D1", "D2", "shear-I", "shear-II"}) {
    // One append at a time: GCC 12 at -O1 reports a false -Warray-bounds on a chain of
    // string concatenations starting from a macro literal.
    std::string command = "check ";
    command.append(TILTBOX_SCENES_DIR).append("/").append(name).append(".json");
    EXPECT_EQ(run_cli(command), 0) << name;
  }
  test::TempDir dir("check");
  test::write_text(dir.file("bad.json"), R"({"kind": "direct_shear", "name": "x"})");
  EXPECT_EQ(run_cli("check " + dir.file("bad.json")), 2);
}

TEST(EndToEnd, CommandLineWritesResultAndSeries) {
  test::TempDir dir("cli-run");
  const std::string scene = test::write_scene(dir, test::small_scene());
  const std::string out = dir.file("out");
  ASSERT_EQ(run_cli("run " + scene + " --out " + out + " --cache-dir " + dir.file("cache") + " --quiet"), 0);
  std::ifstream in(out + "/result.json");
  ASSERT_TRUE(in.good());
  const auto r = nlohmann::json::parse(in);
  for (const char* key : {"scene", "engine", "failure_angle_deg", "initial_slope_deg", "particles", "void_ratio",
                          "steps", "sim_time_s", "wall_time_s", "engine_settings", "reference", "packing"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  EXPECT_EQ(r["status"], "completed");
  EXPECT_EQ(r["engine"], "box2d");
  EXPECT_TRUE(r["failure_angle_deg"].is_number());
  EXPECT_EQ(r["reference"]["experiment_deg"][0], 18.0);
  EXPECT_EQ(r["caveats"], nlohmann::json::array());  // Box2D's defaults on frictional discs
  // The creep at the start: per second = per degree x the tilt rate, and far below a
  // run-away slide (5 mm/deg) in the first 0.5 deg of a wedge that fails degrees later.
  ASSERT_TRUE(r["creep_at_start_m_per_deg"].is_number());
  const double rate = test::small_scene()["tilt"]["rate_deg_per_s"].get<double>();
  EXPECT_DOUBLE_EQ(r["creep_at_start_m_per_s"].get<double>(), r["creep_at_start_m_per_deg"].get<double>() * rate);
  EXPECT_LT(std::abs(r["creep_at_start_m_per_deg"].get<double>()), 0.005);

  std::ifstream series(out + "/series.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(series, header));
  EXPECT_EQ(header.rfind("time_s,box_angle_deg,slope_angle_deg,watched_displacement_m", 0), 0u);
  ASSERT_TRUE(std::getline(series, row));

  // The second run takes the packing from the cache.
  ASSERT_EQ(run_cli("run " + scene + " --out " + out + " --cache-dir " + dir.file("cache") + " --quiet"), 0);
  std::ifstream again(out + "/result.json");
  EXPECT_TRUE(nlohmann::json::parse(again)["packing"]["from_cache"].get<bool>());
}

TEST(EndToEnd, RestoringTheTimeScaleIsTheSlowerTiltSpelledOut) {
  // A scene that ships inertia scaling with restore_time_scale runs exactly the run of the
  // same scaling with the tilt rate divided and the settling multiplied by hand (S100eq).
  test::TempDir dir("dilation");
  nlohmann::json doc = test::small_scene();
  doc["engines"]["dem"] = {{"stiffness_scale", 0.001}, {"inertia_scale", 100.0}, {"threads", 1}};
  nlohmann::json restored = doc;
  restored["engines"]["dem"]["restore_time_scale"] = true;
  nlohmann::json by_hand = doc;
  by_hand["tilt"]["rate_deg_per_s"] = 0.4;
  by_hand["tilt"]["settle_time_s"] = 5.0;
  const std::string cache = " --engine dem --quiet --cache-dir " + dir.file("cache");
  ASSERT_EQ(run_cli("run " + test::write_scene(dir, restored, "a.json") + cache + " --out " + dir.file("a")), 0);
  ASSERT_EQ(run_cli("run " + test::write_scene(dir, by_hand, "b.json") + cache + " --out " + dir.file("b")), 0);
  auto read = [&](const std::string& out) { return nlohmann::json::parse(std::ifstream(dir.file(out + "/result.json"))); };
  const nlohmann::json a = read("a"), b = read("b");
  ASSERT_TRUE(a["failure_angle_deg"].is_number());
  EXPECT_EQ(a["failure_angle_deg"], b["failure_angle_deg"]);
  EXPECT_EQ(a["steps"], b["steps"]);
  EXPECT_EQ(a["tilt"]["rate_deg_per_s"], 0.4);  // result.json states the tilt that was run
  EXPECT_EQ(a["tilt"]["settle_time_s"], 5.0);
  EXPECT_EQ(a["tilt"]["time_dilation"], 10.0);
  EXPECT_EQ(b["tilt"]["time_dilation"], 1.0);
}

// The analysis observes and never steers: the same run with it gives the same angle, and
// writes its tables, pictures and ParaView files; without it nothing of it is written.
TEST(EndToEnd, AnalysisWritesItsFilesAndLeavesTheRunUnchanged) {
  test::TempDir dir("cli-analysis");
  nlohmann::json plain = test::small_scene();
  nlohmann::json analysed = plain;
  analysed["analysis"] = {{"every_deg", 2.0},
                          {"cells", {{"along_m", 0.1}, {"length_m", 0.05}, {"rows", 3}}},
                          {"regions", {{{"name", "toe"}, {"x_m", {0.0, 0.08}}, {"y_m", {0.0, 0.03}}}}}};
  analysed["output"] = {{"pictures", true}, {"vtk", true}, {"contacts_csv", true}};
  const std::string cache = " --cache-dir " + dir.file("cache") + " --quiet";
  ASSERT_EQ(run_cli("run " + test::write_scene(dir, plain, "plain.json") + " --out " + dir.file("plain") + cache), 0);
  ASSERT_EQ(run_cli("run " + test::write_scene(dir, analysed, "analysed.json") + " --out " + dir.file("an") + cache), 0);
  const auto p = nlohmann::json::parse(std::ifstream(dir.file("plain") + "/result.json"));
  const auto a = nlohmann::json::parse(std::ifstream(dir.file("an") + "/result.json"));
  EXPECT_FALSE(p.contains("analysis"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("plain") + "/analysis"));
  ASSERT_TRUE(a["failure_angle_deg"].is_number());
  EXPECT_EQ(a["failure_angle_deg"], p["failure_angle_deg"]);
  EXPECT_EQ(a["steps"], p["steps"]);

  const auto& an = a["analysis"];
  ASSERT_TRUE(an.contains("at_failure"));
  EXPECT_EQ(an["at_failure"]["cells"], 6);
  EXPECT_EQ(an["at_failure"]["rows"].size(), 3u);
  EXPECT_GE(an["states"].size(), 3u);  // start, failure, end (and every 2 deg)
  // Equilibrium of a slope: on planes parallel to its surface tau / sigma_n = tan(slope), so
  // the stress-based friction of the slid layer sits at the slope angle (A runs: within
  // 1.8 deg, docs/micromechanics.md); this small wedge's cells are short, hence 3 deg.
  EXPECT_NEAR(an["at_failure"]["stress_ratio_friction_slid_layer_deg"].get<double>(),
              a["failure_angle_deg"].get<double>(), 3.0);
  for (const auto& f : an["files"]) EXPECT_TRUE(std::filesystem::exists(dir.file("an") + "/" + f.get<std::string>())) << f;
  for (const char* f : {"cells.csv", "regions.csv", "fabric.csv", "turnover.csv", "displacement-failure.png", "n-theta.png",
                        "rose-failure.png", "stress-cells-failure.png", "displacement-vs-angle.png",
                        "discs-failure.vtp", "contacts-failure.vtp", "contacts-failure.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file("an") + "/analysis/" + f)) << f;
  }
  // The slide from failure to the end shears the band downhill: the upper discs move
  // downslope over the lower, so the greatest extension leans upslope into the slope, a
  // nail angle between 0 and 90 deg (45 deg plus half the dilatancy angle for simple shear
  // parallel to the surface, strain_test.cpp), and the band's shear strain is positive.
  const auto& slide = an["at_end"]["region_strain_increment"];
  ASSERT_TRUE(slide.is_object()) << an["at_end"].dump();
  EXPECT_GT(slide["shear_strain"].get<double>(), 0.0);
  EXPECT_GT(slide["extension_nail_angle_deg"].get<double>(), 0.0);
  EXPECT_LT(slide["extension_nail_angle_deg"].get<double>(), 90.0);
  EXPECT_TRUE(an["at_start"]["region_strain_increment"].is_null()) << "no state is analysed before the start";
  std::ifstream cells(dir.file("an") + "/analysis/cells.csv");
  std::size_t lines = 0;
  std::string header;
  ASSERT_TRUE(std::getline(cells, header));
  const auto columns = std::count(header.begin(), header.end(), ',');
  EXPECT_NE(header.find("increment_extension_nail_angle_deg"), std::string::npos) << header;
  for (std::string line; std::getline(cells, line); ++lines) EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns);
  EXPECT_EQ(lines, 6 * an["states"].size());
}

TEST(EndToEnd, AnUnstableRunStopsWithADiagnosisAndKeepsWhatItWrote) {
  // The dem engine forced to three times its critical step blows up: exit 1, result.json
  // says "unstable" with the reason, and the series rows written before are intact.
  test::TempDir dir("unstable");
  nlohmann::json s = test::small_scene();
  s["engines"]["dem"] = {{"time_step_fraction", 3.0}, {"allow_unstable_time_step", true}, {"stiffness_scale", 1e-4}};
  s["tilt"]["settle_time_s"] = 0.05;
  const std::string scene = test::write_scene(dir, s);
  const std::string out = dir.file("out");
  ASSERT_EQ(run_cli("run " + scene + " --engine dem --out " + out + " --cache-dir " + dir.file("cache") + " --quiet"), 1);
  std::ifstream in(out + "/result.json");
  ASSERT_TRUE(in.good());
  const auto r = nlohmann::json::parse(in);
  EXPECT_EQ(r["status"], "unstable");
  const std::string why = r["diagnosis"];
  EXPECT_TRUE(why.find("non-finite") != std::string::npos || why.find("escaped") != std::string::npos ||
              why.find("kinetic energy") != std::string::npos || why.find("fell through") != std::string::npos ||
              why.find("flew to") != std::string::npos)
      << why;
  EXPECT_NE(why.find("step"), std::string::npos) << why;  // says when
  EXPECT_NE(why.find("step"), std::string::npos) << why;
  // Left as .partial (the run did not finish); every row has all ten columns.
  std::ifstream series(out + "/series.csv.partial");
  std::string line;
  ASSERT_TRUE(std::getline(series, line));
  while (std::getline(series, line)) EXPECT_EQ(std::count(line.begin(), line.end(), ','), 9) << line;
}

TEST(EndToEnd, NoFailureBelowTheMaximumIsAValidResult) {
  test::TempDir dir("no-failure");
  nlohmann::json s = test::small_scene();
  s["tilt"]["max_box_angle_deg"] = 0.2;  // far below failure
  const std::string scene = test::write_scene(dir, s);
  const std::string out = dir.file("out");
  ASSERT_EQ(run_cli("run " + scene + " --out " + out + " --cache-dir " + dir.file("cache") + " --quiet"), 0);
  std::ifstream in(out + "/result.json");
  const auto r = nlohmann::json::parse(in);
  EXPECT_TRUE(r["failure_angle_deg"].is_null());
  EXPECT_EQ(r["status"], "completed");
}

}  // namespace
}  // namespace tiltbox
