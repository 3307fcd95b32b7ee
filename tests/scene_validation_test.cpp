// Scene loading: the shipped scenes load; every kind of bad input is an InputError whose
// one-line message names the file and the JSON path; the CLI exits with code 2.
#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>
#include <sys/wait.h>

#include "core/errors.h"
#include "core/scene.h"
#include "engines/engine_factory.h"
#include "test_support.h"

namespace tiltbox {
namespace {

using nlohmann::json;

Scene load_and_validate(const std::string& file) {
  Scene s = load_scene(file);
  validate_engine_settings(s);
  return s;
}

TEST(SceneLoading, ShippedCaseScenesLoad) {
  for (const char* name : {"A1", "B1", "A2", "B2"}) {
    const Scene s = load_and_validate(std::string(TILTBOX_SCENES_DIR) + "/" + name + ".json");
    EXPECT_EQ(s.name, name);
    EXPECT_DOUBLE_EQ(s.rod_length, 0.05);
    EXPECT_DOUBLE_EQ(s.material.friction_deg, 16.0);  // the paper's preset
    EXPECT_DOUBLE_EQ(s.material.kn, 9.0e9);
    ASSERT_TRUE(s.reference.experiment_deg.has_value());
  }
  const Scene a1 = load_and_validate(std::string(TILTBOX_SCENES_DIR) + "/A1.json");
  EXPECT_DOUBLE_EQ(a1.reference.experiment_deg->first, 23.0);
  EXPECT_DOUBLE_EQ(a1.reference.experiment_deg->second, 25.0);
  EXPECT_DOUBLE_EQ(a1.largest_diameter(), 0.009);
  EXPECT_DOUBLE_EQ(a1.smallest_diameter(), 0.005);
  EXPECT_FALSE(a1.adhesion.enabled());
  const Scene a2 = load_and_validate(std::string(TILTBOX_SCENES_DIR) + "/A2.json");
  EXPECT_EQ(a2.adhesion.model, AdhesionLaw::Model::Constant);
  EXPECT_DOUBLE_EQ(a2.adhesion.force_N, 0.2);  // the paper's moist runs
}

// The bond in weights of the lightest disc, by hand: a 5 mm rod of aluminium (2700 kg/m^3,
// 0.05 m long) weighs 2700 pi 0.0025^2 0.05 9.81 = 0.026003 N, so A2's 0.2 N is 7.691 of
// them; a 1.6 mm rod weighs 2.6628e-3 N, so B2 at 0.0667 N is 25.05. Dry scenes: 0.
TEST(SceneLoading, BondToSmallestWeightIsTheContactForceOverTheLightestRodsWeight) {
  const std::string dir = TILTBOX_SCENES_DIR;
  EXPECT_DOUBLE_EQ(load_and_validate(dir + "/A1.json").bond_to_smallest_weight(), 0.0);
  EXPECT_NEAR(load_and_validate(dir + "/A2.json").bond_to_smallest_weight(), 7.691, 0.001);
  const Scene b2 = load_scene(dir + "/B2.json", {SceneOverride::parse("/adhesion/force_N=0.0667")});
  EXPECT_NEAR(b2.bond_to_smallest_weight(), 25.05, 0.01);
}

// The calibration fits mu_r and nothing else (issue 4): each calibrated preset is the
// paper's rods with a rolling resistance, the type I fit larger than the type II one
// (docs/calibration.md: 0.0545 on shear-I, 0.0157 on shear-II).
TEST(SceneLoading, CalibratedPresetsAreThePapersRodsPlusRollingResistanceOnly) {
  const std::string b1 = std::string(TILTBOX_SCENES_DIR) + "/B1.json";
  const Material paper = load_scene(b1).material;
  EXPECT_EQ(paper.rolling_friction, 0.0);
  double previous = 1.0;
  for (const char* preset : {"rods-calibrated", "rods-calibrated-II"}) {
    const Material m = load_scene(b1, {SceneOverride::parse(std::string("/material=\"") + preset + "\"")}).material;
    EXPECT_EQ(m.name, preset);
    EXPECT_GT(m.rolling_friction, 0.0) << preset;
    EXPECT_LT(m.rolling_friction, previous) << preset;
    previous = m.rolling_friction;
    for (auto [field, value, expected] : {std::tuple{"density", m.density, paper.density},
                                          {"friction_deg", m.friction_deg, paper.friction_deg},
                                          {"kn", m.kn, paper.kn},
                                          {"ks", m.ks, paper.ks},
                                          {"eta_n", m.eta_n, paper.eta_n},
                                          {"eta_s", m.eta_s, paper.eta_s},
                                          {"restitution", m.restitution, paper.restitution}}) {
      EXPECT_EQ(value, expected) << preset << " " << field;
    }
  }
}

TEST(SceneLoading, OverridesApplyBeforeValidation) {
  test::TempDir dir("override");
  const std::string f = test::write_scene(dir, test::small_scene());
  const Scene s = load_scene(f, {SceneOverride::parse("/tilt/rate_deg_per_s=0.5")});
  EXPECT_DOUBLE_EQ(s.tilt.rate_deg_per_s, 0.5);
  EXPECT_THROW(load_scene(f, {SceneOverride::parse("/tilt/rate_deg_per_s=-1")}), InputError);
  EXPECT_THROW(SceneOverride::parse("tilt/rate=1"), InputError);
}

struct BadScene {
  const char* label;
  const char* pointer;   ///< where to change the valid scene
  json value;            ///< new value; null together with remove = true deletes the key
  bool remove;
  const char* path;      ///< JSON path the message must name
  const char* message;   ///< fragment the message must contain
};

void PrintTo(const BadScene& b, std::ostream* os) { *os << b.label; }

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, IsRejectedWithFileAndPath) {
  const BadScene& bad = GetParam();
  json scene = test::small_scene();
  const json::json_pointer ptr(bad.pointer);
  if (bad.remove) {
    scene[ptr.parent_pointer()].erase(ptr.back());
  } else {
    scene[ptr] = bad.value;
  }
  test::TempDir dir(bad.label);
  const std::string file = test::write_scene(dir, scene);
  try {
    load_and_validate(file);
    FAIL() << "accepted a bad scene: " << bad.label;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file + ": " + bad.path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(bad.message), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, BadSceneTest,
    ::testing::Values(
        BadScene{"negative_diameter", "/packing/sizes/1/diameter", -0.003, false, "/packing/sizes/1/diameter",
                 "(got -0.003)"},
        BadScene{"string_for_number", "/rod_length", "long", false, "/rod_length", "must be a number"},
        BadScene{"unknown_wall_kind", "/box/floor/kind", "bumpy", false, "/box/floor/kind", "must be one of"},
        BadScene{"unknown_preset", "/material", "rods-x", false, "/material", "unknown material preset"},
        BadScene{"unknown_top_key", "/colour", "red", false, "/colour", "unknown key"},
        BadScene{"unknown_nested_key", "/tilt/speed", 2.0, false, "/tilt/speed", "unknown key"},
        BadScene{"missing_required", "/tilt/rate_deg_per_s", nullptr, true, "/tilt/rate_deg_per_s",
                 "required field is missing"},
        BadScene{"fractions_not_one", "/packing/sizes/0/weight_fraction", 0.7, false, "/packing/sizes",
                 "must sum to 1"},
        BadScene{"max_below_initial", "/tilt/max_box_angle_deg", -5.0, false, "/tilt/max_box_angle_deg",
                 "must exceed"},
        BadScene{"crest_above_box", "/packing/region/crest_height", 0.5, false, "/packing/region/crest_height",
                 "must not exceed the box height"},
        BadScene{"zero_threshold", "/failure/threshold_m", 0.0, false, "/failure/threshold_m", "(got 0)"},
        BadScene{"zero_creep_window", "/failure/creep_window_deg", 0.0, false, "/failure/creep_window_deg", "(got 0)"},
        BadScene{"window_reversed", "/failure/window_m", json::array({0.2, 0.1}), false, "/failure/window_m",
                 "beyond its start"},
        BadScene{"fractional_seed", "/packing/seed", 1.5, false, "/packing/seed", "must be an integer"},
        BadScene{"negative_deposition_friction", "/packing/deposition_friction", -0.1, false,
                 "/packing/deposition_friction", "(got -0.1)"},
        BadScene{"text_deposition_friction", "/packing/deposition_friction", "0.1", false,
                 "/packing/deposition_friction", "must be a number"},
        BadScene{"negative_time_step", "/engines/box2d/time_step_s", -1.0, false, "/engines/box2d/time_step_s",
                 "(got -1)"},
        BadScene{"inertia_scale_below_one", "/engines/dem/inertia_scale", 0.5, false, "/engines/dem/inertia_scale",
                 "(got 0.5)"},
        BadScene{"negative_rolling_damping", "/engines/dem/rolling_damping_ratio", -0.3, false,
                 "/engines/dem/rolling_damping_ratio", "(got -0.3)"},
        BadScene{"unknown_engine", "/engines/physx", json::object(), false, "/engines/physx", "unknown engine"},
        BadScene{"unknown_engine_key", "/engines/box2d/iterations", 3, false, "/engines/box2d/iterations",
                 "unknown key"},
        BadScene{"inline_material_incomplete", "/material", json{{"density", 2700}}, false, "/material/friction_deg",
                 "required field is missing"},
        BadScene{"friction_out_of_range", "/material",
                 json{{"density", 2700}, {"friction_deg", 95}, {"kn", 1e9}, {"ks", 1e8}, {"eta_n", 1}, {"eta_s", 1}},
                 false, "/material/friction_deg", "must be in [0, 90)"},
        BadScene{"missing_packing_file", "/packing/region", json{{"kind", "file"}, {"path", "nowhere.csv"}, {"crest_height", 0.08}},
                 false, "/packing/region/path", "no such file"},
        BadScene{"box_not_object", "/box", json::array(), false, "/box", "must be an object"},
        BadScene{"too_many_iterations", "/engines/box2d/velocity_iterations", 100000, false,
                 "/engines/box2d/velocity_iterations", "must be in [1, 1000]"},
        BadScene{"disc_too_large", "/packing/sizes/0/diameter", 0.05, false, "/packing/sizes",
                 "at most a quarter of the crest height"},
        BadScene{"unknown_adhesion_model", "/adhesion", json{{"model", "glue"}}, false, "/adhesion/model",
                 "must be one of"},
        BadScene{"negative_adhesion", "/adhesion", json{{"model", "constant"}, {"force_N", -0.2}}, false,
                 "/adhesion/force_N", "(got -0.2)"},
        BadScene{"willett_without_volume", "/adhesion", json{{"model", "willett"}, {"force_N", 0.2}}, false,
                 "/adhesion/bridge_volume_m3", "required field is missing"},
        BadScene{"negative_rolling_friction", "/material",
                 json{{"density", 2700}, {"friction_deg", 16}, {"kn", 1e9}, {"ks", 1e8}, {"eta_n", 1}, {"eta_s", 1},
                      {"rolling_friction", -0.1}},
                 false, "/material/rolling_friction", "(got -0.1)"},
        BadScene{"wrong_kind", "/kind", "biaxial", false, "/kind", "must be one of"},
        BadScene{"analysis_bins_not_dividing_180", "/analysis", json{{"bin_deg", 7.0}}, false, "/analysis/bin_deg",
                 "must divide 180"},
        BadScene{"analysis_no_rows", "/analysis", json{{"cells", {{"rows", 0}}}}, false, "/analysis/cells/rows",
                 "must be in [1, 200]"},
        BadScene{"analysis_cell_longer_than_band", "/analysis", json{{"cells", {{"along_m", 0.1}, {"length_m", 0.2}}}},
                 false, "/analysis/cells", "must not exceed along_m"},
        BadScene{"analysis_unknown_key", "/analysis", json{{"every", 1.0}}, false, "/analysis/every", "unknown key"},
        BadScene{"analysis_region_reversed", "/analysis",
                 json{{"regions", {{{"name", "toe"}, {"x_m", {0.2, 0.1}}, {"y_m", {0.0, 0.05}}}}}}, false,
                 "/analysis/regions/0/x_m", "beyond the start"},
        BadScene{"pictures_without_analysis", "/output", json{{"pictures", true}}, false, "/output",
                 "need an analysis block"}),
    [](const ::testing::TestParamInfo<BadScene>& param_info) { return std::string(param_info.param.label); });

TEST(SceneLoading, MalformedJsonNamesTheFile) {
  test::TempDir dir("malformed");
  const std::string f = dir.file("broken.json");
  test::write_text(f, "{ \"name\": \"x\", ");
  try {
    load_scene(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(f + ": malformed JSON", 0), 0u) << e.what();
  }
}

TEST(SceneLoading, MissingFileNamesTheFile) {
  try {
    load_scene("/nonexistent/scene.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scene.json: cannot open file");
  }
}

struct CommandResult {
  int exit_code;
  std::string output;
};

CommandResult run_command(const std::string& cmd) {
  CommandResult r{-1, ""};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(CommandLine, BadSceneExitsTwoWithOneMessage) {
  json scene = test::small_scene();
  scene["packing"]["sizes"][1]["diameter"] = -0.003;
  test::TempDir dir("cli");
  const std::string f = test::write_scene(dir, scene);
  for (const char* sub : {"check", "run"}) {
    const std::string extra = std::string(sub) == "run" ? " --out " + dir.file("out") : "";
    const auto r = run_command(std::string(TILTBOX_BINARY) + " " + sub + " " + f + extra);
    EXPECT_EQ(r.exit_code, 2) << sub << ": " << r.output;
    EXPECT_EQ(r.output, f + ": /packing/sizes/1/diameter: must be in (0, 0.1] (got -0.003)\n") << sub;
  }
}

TEST(CommandLine, CheckValidatesTheScenesOverridesAsARunWould) {
  // A value the scene file has right, broken by --set: check refuses it as run does.
  json scene = test::small_scene();
  test::TempDir dir("cli-check-set");
  const std::string f = test::write_scene(dir, scene);
  const std::string check = std::string(TILTBOX_BINARY) + " check " + f;
  EXPECT_EQ(run_command(check).exit_code, 0);
  EXPECT_EQ(run_command(check + " --set /tilt/rate_deg_per_s=2.0").exit_code, 0);
  const auto r = run_command(check + " --set /packing/sizes/1/diameter=-0.003");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, f + ": /packing/sizes/1/diameter: must be in (0, 0.1] (got -0.003)\n");
  EXPECT_EQ(run_command(check + " --set /tilt/speed=1").exit_code, 2);  // an unknown key
}

TEST(CommandLine, MissingFileAndUnknownEngineExitTwo) {
  EXPECT_EQ(run_command(std::string(TILTBOX_BINARY) + " run /nonexistent.json").exit_code, 2);
  const auto r = run_command(std::string(TILTBOX_BINARY) + " run " + TILTBOX_SCENES_DIR + "/A1.json --engine physx");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown engine \"physx\""), std::string::npos) << r.output;
  EXPECT_EQ(run_command(std::string(TILTBOX_BINARY) + " run").exit_code, 2);  // no scene given
}

}  // namespace
}  // namespace tiltbox
