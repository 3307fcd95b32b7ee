"""Tests of tools/bench_report.py's choice of an engine's default (ctest: BenchReport).

Synthetic studies, so each expectation follows from the numbers written here: the
default must be the cheapest engine setting within 0.5 deg of its study's reference on
every study of the engine, matched by the settings it ran, not by its label."""
import importlib.machinery
import importlib.util
import json
import pathlib
import tempfile
import unittest

TOOLS = pathlib.Path(__file__).resolve().parents[2] / "tools"
loader = importlib.machinery.SourceFileLoader("bench_report", str(TOOLS / "bench_report.py"))
spec = importlib.util.spec_from_loader("bench_report", loader)
bench_report = importlib.util.module_from_spec(spec)
loader.exec_module(bench_report)

FAST = {"velocity_iterations": 20, "position_iterations": 8, "time_step_s": 0.0005}
SLOW = {"velocity_iterations": 50, "position_iterations": 20, "time_step_s": 0.0005}
FINE = {"velocity_iterations": 100, "position_iterations": 40, "time_step_s": 0.00025}


def run(angle, cpu, settings, overrides=()):
    return {"failure_angle_deg": angle, "wall_time_s": cpu, "cpu_time_s": cpu, "steps": 1000, "_runaway": None,
            "overrides": ["/packing/seed=1", *overrides], "engine_settings": dict(settings),
            "reference": {"experiment_deg": [23.0, 25.0]}}


def study(name, setting_runs):
    """setting -> {seed: result}; returns what study_section hands to engine_defaults."""
    rows = bench_report.summarize(setting_runs)
    commands = [f'tools/bench-accuracy scenes/{name}.json --seeds "1" --settings "{" ".join(setting_runs)}"']
    lines, chosen = bench_report.study_section(name, commands, setting_runs, rows)
    return lines, chosen


class ReferenceTest(unittest.TestCase):
    def test_the_full_reference_wins_then_the_step_reference_then_the_engine_reference(self):
        self.assertEqual(bench_report.reference_of({"ref": {}, "engref": {}, "default": {}}), "ref")
        self.assertEqual(bench_report.reference_of({"engref": {}, "default": {}}), "engref")
        self.assertEqual(bench_report.reference_of({"default": {}}), "default")
        # A step study keeps its finest step as the reference when engref (a coarser step,
        # more iterations: finer on neither axis) has run beside it.
        self.assertEqual(bench_report.reference_of({"engref": {}, "dtref": {}, "default": {}}), "dtref")
        self.assertIsNone(bench_report.reference_of({"it20": {}}))

    def test_errors_are_paired_differences_to_the_engine_reference(self):
        runs = {"engref": {1: run(21.0, 900, FINE)}, "it20": {1: run(20.2, 100, FAST)},
                "default": {1: run(21.1, 200, SLOW)}}
        rows = {r["setting"]: r for r in bench_report.summarize(runs)}
        self.assertAlmostEqual(rows["it20"]["bias"], -0.8)
        self.assertAlmostEqual(rows["default"]["mean_abs"], 0.1)

    def test_a_protocol_setting_is_not_judged_against_the_engine_reference(self):
        runs = {"engref": {1: run(21.0, 900, FINE)}, "default": {1: run(21.1, 200, SLOW)},
                "rate2": {1: run(21.2, 100, SLOW, ["/tilt/rate_deg_per_s=2.0"])}}
        lines, (within, missing, ref_name) = study("B1", runs)
        self.assertEqual(ref_name, "engref")
        self.assertEqual(set(within), {"default", "engref"})  # the reference holds by definition
        self.assertFalse(any("Protocol settings" in line for line in lines))

    def test_a_study_on_another_material_still_judges_its_engine_settings(self):
        # Every run of the study carries the material; only the tilt rate makes a protocol setting.
        material = "/material=rods-calibrated-II"
        runs = {"engref": {1: run(22.9, 30000, FINE, [material, "/engines/dem/inertia_scale=1"])},
                "default": {1: run(22.6, 5000, SLOW, [material])},
                "rate2": {1: run(23.0, 2500, SLOW, [material, "/tilt/rate_deg_per_s=2.0"])}}
        rows = {r["setting"]: r for r in bench_report.summarize(runs)}
        self.assertTrue(rows["default"]["engine_setting"])
        self.assertFalse(rows["rate2"]["engine_setting"])
        _, (within, _, _) = study("B1", runs)
        self.assertEqual(set(within), {"default", "engref"})


class DemUnscaledDefaultTest(unittest.TestCase):
    def test_the_cheapest_setting_at_the_papers_masses_is_named_beside_a_scaled_one(self):
        # With what the engine derives (different per scene), which is neither shown nor matched.
        dem = {"stiffness_scale": 0.01, "inertia_scale": 1.0, "time_step_used_s": 2.7e-7}
        runs = {"ref": {1: run(33.4, 3200, dict(dem, time_step_fraction=0.1))},
                "S10": {1: run(33.3, 120, dict(dem, inertia_scale=10.0), ["/engines/dem/inertia_scale=10"])},
                "k0.001": {1: run(33.0, 280, dict(dem, stiffness_scale=0.001), ["/engines/dem/stiffness_scale=0.001"])},
                "default": {1: run(33.0, 840, dem)}}
        _, a2 = study("A2-dem", runs)
        lines = bench_report.engine_defaults({"A2-dem": a2}, {}, [])
        self.assertIn("**inertia_scale=10.0, stiffness_scale=0.01**", lines[2])
        self.assertIn("paper's masses", lines[3])
        self.assertIn("**inertia_scale=1.0, stiffness_scale=0.001**", lines[3])

    def test_a_setting_only_the_rolling_resisted_study_reports_does_not_split_the_match(self):
        # The rolling-resisted study cannot run S10 (refused) and its runs report the rolling
        # damping ratio, which the frictional study's do not: both studies still share
        # k0.001 and the default, and the cheaper in total (k0.001: 280 + 150 s) is chosen.
        dem = {"stiffness_scale": 0.01, "inertia_scale": 1.0}
        _, a2 = study("A2-dem", {"ref": {1: run(33.4, 3200, dict(dem, time_step_fraction=0.1))},
                                 "S10": {1: run(33.3, 120, dict(dem, inertia_scale=10.0))},
                                 "k0.001": {1: run(33.0, 280, dict(dem, stiffness_scale=0.001))},
                                 "default": {1: run(33.0, 840, dem)}})
        rolling = dict(dem, rolling_damping_ratio=0.3)
        _, a1 = study("A1-rods-calibrated-dem", {"ref": {1: run(25.6, 1700, dict(rolling, time_step_fraction=0.1))},
                                                 "k0.001": {1: run(25.3, 150, dict(rolling, stiffness_scale=0.001))},
                                                 "default": {1: run(25.7, 480, rolling)}})
        lines = bench_report.engine_defaults({"A2-dem": a2, "A1-rods-calibrated-dem": a1}, {}, [])
        chosen = next(line for line in lines if line.startswith("- dem"))
        self.assertIn("**inertia_scale=1.0, stiffness_scale=0.001**", chosen)
        self.assertIn("A1-rods-calibrated-dem (k0.001)", chosen)
        self.assertIn("A2-dem (k0.001)", chosen)
        self.assertFalse(any("paper's masses" in line for line in lines))

    def test_where_only_the_engine_reference_holds_the_default_is_the_setting_it_ran(self):
        # B1 with rolling resistance: the scene's inertia shortcut reads 0.73 deg low, so only
        # engref (the paper's masses at stiffness x0.01) holds there. k0.001, cheaper on A1,
        # was never run on B1, so the default across both is the setting engref ran, which is
        # A1's default: not the cheaper one a study without B1 would choose.
        rolling = {"stiffness_scale": 0.01, "inertia_scale": 1.0, "rolling_damping_ratio": 0.3}
        _, a1 = study("A1-rods-calibrated-dem", {"ref": {1: run(25.6, 1700, dict(rolling, time_step_fraction=0.1))},
                                                 "k0.001": {1: run(25.3, 150, dict(rolling, stiffness_scale=0.001))},
                                                 "default": {1: run(25.7, 480, rolling)}})
        b1_lines, b1 = study("B1-rods-calibrated-II-dem", {
            "engref": {1: run(22.9, 30000, rolling, ["/engines/dem/inertia_scale=1"])},
            "biased": {1: run(22.2, 3800, dict(rolling, inertia_scale=100.0), ["/engines/dem/allow_biased_inertia_scaling=true"])}})
        self.assertEqual(set(b1[0]), {"engref"})
        self.assertTrue(any("the reference itself, **engref**" in line for line in b1_lines))
        lines = bench_report.engine_defaults({"A1-rods-calibrated-dem": a1, "B1-rods-calibrated-II-dem": b1}, {}, [])
        chosen = next(line for line in lines if line.startswith("- dem"))
        self.assertIn("**inertia_scale=1.0, rolling_damping_ratio=0.3, stiffness_scale=0.01**", chosen)
        self.assertIn("A1-rods-calibrated-dem (default)", chosen)
        self.assertIn("B1-rods-calibrated-II-dem (engref)", chosen)


def a1_and_b1_defaults(a1_slow_angle, b1_slow_label):
    """engine_defaults over two studies: A1 against ref (the fast setting passes, 0.1 deg
    off; the slow one at a1_slow_angle against 22.0), B1 against engref (the fast setting
    0.8 deg low, the slow one 0.1 deg off, in the row b1_slow_label)."""
    _, a1 = study("A1-box2d", {"ref": {1: run(22.0, 900, FINE)}, "it20": {1: run(22.1, 80, FAST)},
                               "default": {1: run(a1_slow_angle, 150, SLOW)}})
    _, b1 = study("B1-box2d", {"engref": {1: run(21.0, 5000, FINE)}, "it20": {1: run(20.2, 500, FAST)},
                               b1_slow_label: {1: run(21.1, 1200, SLOW)}})
    return bench_report.engine_defaults({"A1-box2d": a1, "B1-box2d": b1}, {}, [])


class DefaultChoiceTest(unittest.TestCase):
    def test_the_default_holds_on_every_study_matched_by_the_settings_it_ran(self):
        # A1: both pass, the fast one is cheaper. B1: only the slow one passes. The row the
        # slow one is in is called "default" on A1 and "scene50" on B1.
        lines = a1_and_b1_defaults(22.2, "scene50")
        chosen = next(line for line in lines if line.startswith("- box2d:"))
        self.assertIn(bench_report.settings_text(tuple(sorted(SLOW.items()))), chosen)
        self.assertIn("A1-box2d (default)", chosen)
        self.assertIn("B1-box2d (scene50)", chosen)
        self.assertIn("against engref", chosen)

    def test_seeds_that_ran_different_settings_are_not_a_setting(self):
        runs = {"ref": {1: run(22.0, 900, FINE), 2: run(23.0, 900, FINE)},
                "default": {1: run(22.1, 150, SLOW), 2: run(23.1, 80, FAST)}}
        lines, (within, _, _) = study("A1-box2d", runs)
        self.assertIsNone(within["default"]["engine_settings_ran"])
        self.assertTrue(any("Not comparable" in line for line in lines))
        defaults = bench_report.engine_defaults({"A1-box2d": (within, [], "ref")}, {}, [])
        self.assertTrue(any("no engine setting is within" in line for line in defaults))

    def test_no_setting_common_to_every_study_is_said_so(self):
        # The slow setting now misses on A1 (1.2 deg), the fast one on B1.
        lines = a1_and_b1_defaults(23.2, "default")
        self.assertTrue(any("no engine setting is within 0.5 deg on all of them" in line for line in lines))


class SceneVariantTest(unittest.TestCase):
    """A study of a scene changed by --set (bench-accuracy --study): the changes are the
    study's, its steps are judged against Box2D's finest step, and it chooses for itself."""
    SCENE = ["/box/length=0.25", "/adhesion/force_N=0.0667"]
    COMMANDS = ['tools/bench-accuracy scenes/B2.json --engine box2d --seeds "1" --settings "default dt025 dtref" '
                '--set /box/length=0.25 --set /adhesion/force_N=0.0667 --study mini-B2  # at commit abc1234']

    def variant_runs(self):
        step = lambda dt: dict(SLOW, time_step_s=dt)
        return {"default": {1: run(51.5, 600, SLOW, self.SCENE)},
                "dt025": {1: run(55.2, 1250, step(0.00025), [*self.SCENE, "/engines/box2d/time_step_s=0.00025"])},
                "dtref": {1: run(55.5, 5000, step(6.25e-5), [*self.SCENE, "/engines/box2d/time_step_s=0.0000625"])}}

    def test_the_invocations_name_the_scene_overrides_and_the_study(self):
        self.assertEqual(bench_report.scene_overrides_of(self.COMMANDS), set(self.SCENE))
        self.assertEqual(bench_report.variant_of(self.COMMANDS), "mini-B2")
        self.assertIsNone(bench_report.variant_of(['tools/bench-accuracy scenes/A1.json --seeds "1" --settings "ref"']))
        # A comment that quotes a --set is not an override.
        self.assertEqual(bench_report.scene_overrides_of(["tools/bench-accuracy x  # --set /a=1"]), set())

    def test_its_steps_are_engine_settings_judged_against_the_finest_step(self):
        runs = self.variant_runs()
        rows = {r["setting"]: r for r in bench_report.summarize(runs, bench_report.scene_overrides_of(self.COMMANDS))}
        self.assertTrue(rows["dt025"]["engine_setting"])
        self.assertEqual(rows["dt025"]["overrides"], "/engines/box2d/time_step_s=0.00025")
        self.assertAlmostEqual(rows["default"]["bias"], -4.0)
        lines, (within, missing, ref_name) = bench_report.study_section(
            "mini-B2-box2d", self.COMMANDS, runs, sorted(rows.values(), key=lambda r: r["cost"]))
        self.assertEqual(ref_name, "dtref")
        self.assertEqual(set(within), {"dt025", "dtref"})  # 0.3 deg off, and the reference itself
        self.assertTrue(any(line.startswith("A variant of the scene") for line in lines))
        choice = bench_report.variant_choices({"mini-B2-box2d": (within, missing, ref_name)})
        self.assertTrue(any(line.startswith("- mini-B2-box2d: **dt025**") for line in choice))

    def test_the_last_halving_of_the_step_says_whether_the_reference_has_converged(self):
        runs = self.variant_runs()
        runs["dt0125"] = {1: run(54.7, 2500, dict(SLOW, time_step_s=0.000125),
                                 [*self.SCENE, "/engines/box2d/time_step_s=0.000125"])}
        rows = bench_report.summarize(runs, set(self.SCENE))
        coarser = bench_report.last_halving(rows)
        self.assertEqual(coarser["setting"], "dt0125")
        self.assertIn("moved the angle by +0.80 deg, more than 0.5 deg", bench_report.last_halving_text(rows))
        lines, _ = bench_report.study_section("mini-B2-box2d", self.COMMANDS, runs, rows)
        self.assertTrue(any("more than 0.5 deg" in line for line in lines))
        self.assertTrue(any(line.startswith("Experiment: none for a variant") for line in lines))

    def test_more_iterations_at_one_step_are_reported_beside_the_step_reference(self):
        runs = self.variant_runs()
        more = dict(SLOW, velocity_iterations=100, position_iterations=40)
        runs["it100"] = {1: run(54.1, 1200, more, [*self.SCENE, "/engines/box2d/velocity_iterations=100",
                                                    "/engines/box2d/position_iterations=40"])}
        runs["engref"] = {1: run(55.9, 2600, dict(more, time_step_s=0.00025),
                                 [*self.SCENE, "/engines/box2d/time_step_s=0.00025",
                                  "/engines/box2d/velocity_iterations=100", "/engines/box2d/position_iterations=40"])}
        rows = bench_report.summarize(runs, set(self.SCENE))
        pairs = {(a["setting"], b["setting"]) for a, b in bench_report.iteration_pairs(rows)}
        # Same step, more of both counts: it100 over default at 0.5 ms, engref over dt025 at
        # 0.25 ms; never across steps (engref against default) nor the reverse.
        self.assertEqual(pairs, {("it100", "default"), ("engref", "dt025")})
        text = bench_report.iterations_text(rows)
        self.assertIn("100/40 against 50/20 iterations at 0.5 ms moved the angle by +2.60 deg", text)
        self.assertIn("at 0.25 ms moved the angle by +0.70 deg", text)
        # Judged at the finest step where they were raised: 0.7 deg at 0.25 ms is past 0.5 deg.
        self.assertIn("not in the iterations", text)
        lines, (within, missing, ref_name) = bench_report.study_section("mini-B2-box2d", self.COMMANDS, runs, rows)
        self.assertEqual(ref_name, "dtref")
        self.assertIn("engref", within)  # 0.4 deg from dtref: one more setting, not the reference
        # Within the tolerance at 0.25 ms, the iterations are not called unconverged, however
        # much they moved the coarser step; a third count pairs with the next one below it.
        runs["engref"][1]["failure_angle_deg"] = 55.0
        runs["it200"] = {1: run(54.5, 2400, dict(SLOW, velocity_iterations=200, position_iterations=80),
                                [*self.SCENE, "/engines/box2d/velocity_iterations=200",
                                 "/engines/box2d/position_iterations=80"])}
        rows = bench_report.summarize(runs, set(self.SCENE))
        pairs = {(a["setting"], b["setting"]) for a, b in bench_report.iteration_pairs(rows)}
        self.assertEqual(pairs, {("it100", "default"), ("it200", "it100"), ("engref", "dt025")})
        text = bench_report.iterations_text(rows)
        self.assertIn("200/80 against 100/40 iterations at 0.5 ms moved the angle by +0.40 deg", text)
        self.assertIn("(0.25 ms) that is within 0.5 deg", text)
        self.assertNotIn("not in the iterations", text)
        self.assertEqual(bench_report.iterations_text(bench_report.summarize(self.variant_runs(), set(self.SCENE))), "")

    def test_a_variant_whose_reference_has_not_run_is_listed_with_the_variants_choosing_nothing(self):
        choice = bench_report.variant_choices({}, ["mini-B2-rup-box2d"])
        self.assertEqual(choice[0].split(" (")[0], "Studies of scene variants")
        self.assertTrue(any(line.startswith("- mini-B2-rup-box2d: its reference has not run, so it chooses nothing")
                            for line in choice))
        self.assertFalse(any("**" in line for line in choice))
        self.assertEqual(bench_report.variant_choices({}, []), [])

    def test_without_the_study_overrides_its_steps_would_not_be_engine_settings(self):
        rows = {r["setting"]: r for r in bench_report.summarize(self.variant_runs())}
        self.assertFalse(rows["dt025"]["engine_setting"])


class ExperimentColumnTest(unittest.TestCase):
    def test_a_mean_is_set_against_the_experiment_range(self):
        self.assertEqual(bench_report.off_range(24.0, [23.0, 25.0]), 0.0)
        self.assertAlmostEqual(bench_report.off_range(21.5, [23.0, 25.0]), -1.5)
        self.assertAlmostEqual(bench_report.off_range(25.75, [23.0, 25.0]), 0.75)
        self.assertIsNone(bench_report.off_range(None, [23.0, 25.0]))
        self.assertIsNone(bench_report.off_range(24.0, None))

    def test_the_table_s_last_cell_is_the_distance_and_a_variant_leaves_it_empty(self):
        setting_runs = {"ref": {1: run(21.0, 100.0, FINE)}, "default": {1: run(22.0, 10.0, SLOW)}}
        rows = bench_report.summarize(setting_runs)
        cells = lambda line: [c.strip() for c in line.strip().strip("|").split("|")]
        case = [cells(l) for l in bench_report.table_lines(rows, "ref", [23.0, 25.0])[2:]]
        self.assertEqual({c[0].split()[0]: c[-1] for c in case}, {"ref": "-2.00", "default": "-1.00"})
        variant = [cells(l) for l in bench_report.table_lines(rows, "ref", None)[2:]]
        self.assertEqual({c[-1] for c in variant}, {""})


class ShippedSettingsTest(unittest.TestCase):
    def test_each_tilt_scene_s_engines_block_is_listed_and_a_direct_shear_scene_is_not(self):
        with tempfile.TemporaryDirectory() as d:
            scenes = pathlib.Path(d)
            (scenes / "A2.json").write_text(json.dumps({"engines": {"dem": {"stiffness_scale": 0.001},
                                                                    "box2d": {"velocity_iterations": 20}}}))
            (scenes / "B1.json").write_text(json.dumps({"box": {}}))
            (scenes / "shear-I.json").write_text(json.dumps({"kind": "direct_shear"}))
            lines = bench_report.shipped_settings(scenes)
        rows = [line for line in lines if line.startswith("| ") and not line.startswith("| scene")]
        self.assertEqual(rows, ["| A2 | velocity_iterations=20 | stiffness_scale=0.001 |",
                                "| B1 | the engine's defaults | the engine's defaults |"])

    def test_the_section_is_remade_each_time_not_kept_as_a_study(self):
        with tempfile.TemporaryDirectory() as d:
            page = pathlib.Path(d) / "benchmarks.md"
            page.write_text("# Run time against error\n\n## What the scenes ship\n\n| A1 | x | y |\n\n"
                            "## A1-box2d\n\nMade by:\n")
            self.assertEqual(sorted(bench_report.previous_sections(page)), ["A1-box2d"])

    def test_no_scenes_no_section(self):
        with tempfile.TemporaryDirectory() as d:
            self.assertEqual(bench_report.shipped_settings(pathlib.Path(d) / "missing"), [])

    def test_the_repository_s_a2_ships_the_softer_dem_contacts(self):
        rows = [line for line in bench_report.shipped_settings() if line.startswith("| A2 |")]
        self.assertEqual(len(rows), 1)
        self.assertIn("stiffness_scale=0.001", rows[0])


if __name__ == "__main__":
    unittest.main()
