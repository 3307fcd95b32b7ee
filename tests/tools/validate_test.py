"""Tests of tools/validate (ctest: Validate.ReportOnlyKeepsTheFoldersSweep).

`tools/validate --report-only --out DIR` tabulates the sweep DIR already holds. Until
session 30 it rewrote DIR/sweep.json with the default cases, engines, seeds and presets
first, so a folder that had run one seed of one case read "1/3 seeds done" in the table.
The script runs here as a user runs it, with the tiltbox binary of this build (TILTBOX_BIN)
and the page written into a temporary folder (--page), on one synthetic archived run."""
import csv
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


if __name__ == "__main__":
    unittest.main()
