"""Tests of tools/validate (ctest: Validate.ReportOnlyKeepsTheFoldersSweep): --report-only,
and --long-run (LongRunTest, below).

`tools/validate --report-only --out DIR` tabulates the sweep DIR already holds. Until
session 30 it rewrote DIR/sweep.json with the default cases, engines, seeds and presets
first, so a folder that had run one seed of one case read "1/3 seeds done" in the table.
The script runs here as a user runs it, with the tiltbox binary of this build (TILTBOX_BIN)
and the page written into a temporary folder (--page), on one synthetic archived run."""
import csv
import json
import os
import pathlib
import subprocess
import tempfile
import unittest

from validation_report_test import table_row  # the table's row parser, shared with the report's tests

ROOT = pathlib.Path(__file__).resolve().parents[2]
VALIDATE = ROOT / "tools" / "validate"
LABEL = "C1-box2d-seed2-material=rods-paper"


def seeds_done(page, case, engine, preset):
    """The "seeds done" cell of the table row (case, engine, preset), or None."""
    cells = table_row(page, case, engine, preset)
    return cells[3] if cells else None


class ReportOnlyTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        root = pathlib.Path(self.tmp.name)
        self.out, self.page = root / "out", root / "docs" / "validation.md"
        archive = root / "docs" / "data" / "validation" / "results.csv"
        archive.parent.mkdir(parents=True)
        # One finished run, archived by an earlier machine: C1, seed 2, 24.0 deg.
        fields = ["label", "scene", "engine", "seed", "/material", "status", "failure_angle_deg",
                  "experiment_low_deg", "experiment_high_deg", "within_experiment", "slip_shape",
                  "slip_max_depth_m", "wall_time_s"]
        with open(archive, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(fields)
            w.writerow([LABEL, "C1", "box2d", "2", "rods-paper", "completed", "24.0", "27.0", "29.0",
                        "false", "circular", "0.09", "2000"])
        self.assertIn("TILTBOX_BIN", os.environ, "ctest names the binary of this build in TILTBOX_BIN")

    def tearDown(self):
        self.tmp.cleanup()

    def validate(self, *args):
        return subprocess.run([str(VALIDATE), "--out", str(self.out), "--page", str(self.page), *args],
                              capture_output=True, text=True)

    def test_report_only_keeps_the_folders_sweep(self):
        # The folder's sweep as a one-case, one-seed invocation writes it (--emit-only runs nothing).
        made = self.validate("--cases", "C1", "--engines", "box2d", "--seeds", "2",
                             "--presets", "rods-paper", "--emit-only")
        self.assertEqual(made.returncode, 0, made.stderr)
        sweep = (self.out / "sweep.json").read_bytes()
        self.assertEqual(seeds_done(self.page, "C1", "box2d", "rods-paper"), "1/1")

        self.page.unlink()
        report = self.validate("--report-only")
        self.assertEqual(report.returncode, 0, report.stderr)
        self.assertEqual((self.out / "sweep.json").read_bytes(), sweep,
                         "--report-only rewrote the folder's sweep.json")
        # One seed planned, one done: the defaults (seeds 1 2 3) would read 1/3.
        self.assertEqual(seeds_done(self.page, "C1", "box2d", "rods-paper"), "1/1")

    def test_report_only_on_an_empty_folder_tabulates_the_default_sweep(self):
        # No sweep.json yet: the report plans the defaults, so the archived seed reads 1 of 3.
        report = self.validate("--report-only")
        self.assertEqual(report.returncode, 0, report.stderr)
        self.assertEqual(seeds_done(self.page, "C1", "box2d", "rods-paper"), "1/3")


def archived_rows(page):
    with open(page.parent / "data" / "validation" / "results.csv") as f:
        return list(csv.DictReader(f))


class LongRunTest(unittest.TestCase):
    """tools/validate --long-run NAME: a completed long run (tools/long-run) into the table,
    as the sweep would have tabulated it; before session 38 such rows were written by hand."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        root = pathlib.Path(self.tmp.name)
        self.store, self.page = root / "long-runs", root / "docs" / "validation.md"
        self.assertIn("TILTBOX_BIN", os.environ, "ctest names the binary of this build in TILTBOX_BIN")

    def tearDown(self):
        self.tmp.cleanup()

    def long_run(self, name, args, angle, completed=True):
        """A long run's folder as tools/long-run leaves it: run.json, and out/result.json once done."""
        folder = self.store / name
        (folder / "out").mkdir(parents=True)
        (folder / "run.json").write_text(json.dumps({
            "commit": "0123456789abcdef0123456789abcdef01234567", "checkpoint_every_deg": 0.1, "args": args,
            "segments": [{"wall_s": 100, "exit": 137}, {"wall_s": 50, "exit": 0}]}))
        if completed:
            (folder / "out" / "result.json").write_text(json.dumps({
                "status": "completed", "failure_angle_deg": angle, "failed_as_tilt_began": False,
                "reference": {"experiment_deg": [27.0, 29.0], "within_experiment": 27.0 <= angle <= 29.0},
                "slip_surface": {"shape": "circular", "max_depth_m": 0.092},
                "initial_slope_deg": 17.5, "final_box_angle_deg": 12.0,
                "wall_time_s": 15364.7, "cpu_time_s": 12539.2}))

    def validate(self, *args):
        env = dict(os.environ, TILTBOX_LONG_RUN_STORE=str(self.store))
        return subprocess.run([str(VALIDATE), "--page", str(self.page), *args], capture_output=True, text=True, env=env)

    DEM_C1 = ["scenes/C1.json", "--engine", "dem", "--set", "/material=rods-calibrated-II",
              "--set", "/engines/dem/stiffness_scale=0.001", "--set", "/engines/dem/threads=1"]

    def test_a_completed_long_run_becomes_its_row(self):
        self.long_run("C1-dem-test", self.DEM_C1, 27.83)
        done = self.validate("--long-run", "C1-dem-test")
        self.assertEqual(done.returncode, 0, done.stderr)
        # Seed 1 is scenes/C1.json's own packing seed; the engine settings go to the source.
        [row] = archived_rows(self.page)
        self.assertEqual(row["label"], "C1-dem-seed1-material=rods-calibrated-II")
        self.assertEqual((row["status"], float(row["failure_angle_deg"]), row["within_experiment"]),
                         ("completed", 27.83, "true"))
        self.assertIn("long-runs/C1-dem-test (tools/long-run at 0123456, stiffness_scale 0.001, threads 1; "
                      "12,539 s of CPU over 2 segments)", row["source"])
        commands = (self.page.parent / "data" / "validation" / "commands.txt").read_text()
        self.assertIn("tools/validate --long-run C1-dem-test  # at commit 0123456", commands)
        cells = table_row(self.page, "C1", "dem", "rods-calibrated-II")
        self.assertEqual((cells[3], cells[4], cells[8]), ("1/1", "27.83", "yes"))

    def test_a_scene_value_it_changed_names_its_case(self):
        self.long_run("C2-long-block", ["scenes/C2.json", "--engine", "dem", "--set", "/packing/seed=2",
                                        "--set", "/reinforcement/toe_block/length_m=0.1"], 28.0)
        done = self.validate("--long-run", "C2-long-block")
        self.assertEqual(done.returncode, 0, done.stderr)
        [row] = archived_rows(self.page)
        self.assertEqual((row["label"], row["seed"]), ("C2-dem-seed2-material=rods-paper-length_m=0.1", "2"))
        self.assertIsNotNone(table_row(self.page, "C2 (length_m = 0.1)", "dem", "rods-paper"))

    def test_a_long_run_that_has_not_completed_is_refused(self):
        self.long_run("C1-dem-test", self.DEM_C1, 27.83, completed=False)
        refused = self.validate("--long-run", "C1-dem-test")
        self.assertEqual(refused.returncode, 2)
        self.assertIn("C1-dem-test has not completed: no " + str(self.store / "C1-dem-test" / "out" / "result.json"),
                      refused.stderr)
        self.assertFalse(self.page.exists())

    def test_a_second_long_run_of_the_same_row_needs_replace(self):
        self.long_run("C1-dem-test", self.DEM_C1, 27.83)
        self.long_run("C1-dem-other", self.DEM_C1[:-4], 26.0)  # the same case at the scene's own stiffness
        self.assertEqual(self.validate("--long-run", "C1-dem-test").returncode, 0)
        refused = self.validate("--long-run", "C1-dem-other")
        self.assertEqual(refused.returncode, 2)
        self.assertIn("already holds C1-dem-seed1-material=rods-calibrated-II from", refused.stderr)
        self.assertEqual(float(archived_rows(self.page)[0]["failure_angle_deg"]), 27.83)
        # Archiving the same run again is not a second run: it replaces itself.
        self.assertEqual(self.validate("--long-run", "C1-dem-test").returncode, 0)
        replaced = self.validate("--long-run", "C1-dem-other", "--replace")
        self.assertEqual(replaced.returncode, 0, replaced.stderr)
        [row] = archived_rows(self.page)
        self.assertEqual(float(row["failure_angle_deg"]), 26.0)


if __name__ == "__main__":
    unittest.main()
