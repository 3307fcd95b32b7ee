"""Tests of tools/validation_report.py (ctest: ValidationReport).

The validation table is made from the runs on this machine and those archived in
docs/data/validation/: a machine that runs a few cases must add them to the table, never
erase the rows measured elsewhere. Synthetic runs, so each expectation follows from the
numbers written here."""
import csv
import pathlib
import subprocess
import sys
import tempfile
import unittest

TOOLS = pathlib.Path(__file__).resolve().parents[2] / "tools"
SCRIPT = TOOLS / "validation_report.py"  # run as the tools run it, on files


def row(case, engine, preset, seed, angle, wall="", group_wall="", status="completed"):
    r = {"label": f"{case}-{engine}-seed{seed}-material={preset}", "scene": case, "engine": engine,
         "seed": str(seed), "/material": preset, "status": status,
         "failure_angle_deg": "" if angle is None else str(angle), "experiment_low_deg": "23.0",
         "experiment_high_deg": "25.0", "within_experiment": "", "slip_shape": "planar",
         "slip_max_depth_m": "0.03", "wall_time_s": wall}
    if group_wall:
        r["group_median_wall_s"] = group_wall
    return r


def write_csv(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(f for r in rows for f in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)


def table_row(page, case, engine, preset):
    for line in page.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 13 and cells[:3] == [case, engine, preset]:
            return cells
    return None


class ReportTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        root = pathlib.Path(self.tmp.name)
        self.runs, self.page = root / "runs", root / "docs" / "validation.md"
        self.archive = root / "docs" / "data" / "validation" / "results.csv"
        self.runs.mkdir()
        self.page.parent.mkdir(parents=True)

    def tearDown(self):
        self.tmp.cleanup()

    def report(self, *extra):
        return subprocess.run([sys.executable, str(SCRIPT), str(self.runs), str(self.page), *extra],
                              capture_output=True, text=True)

    def test_a_new_run_joins_the_archived_rows(self):
        write_csv(self.archive, [row("A1", "dem", "rods-paper", 1, 22.0, wall="400")])
        write_csv(self.runs / "results.csv", [row("A1", "box2d", "rods-paper", 1, 21.0, wall="100")])
        self.assertEqual(self.report().returncode, 0)
        self.assertEqual(table_row(self.page, "A1", "dem", "rods-paper")[4], "22.00")
        self.assertEqual(table_row(self.page, "A1", "box2d", "rods-paper")[4], "21.00")
        with open(self.archive) as f:
            archived = {r["label"] for r in csv.DictReader(f)}
        self.assertEqual(archived, {"A1-dem-seed1-material=rods-paper", "A1-box2d-seed1-material=rods-paper"})
        self.assertIn("dem - box2d +1.00 deg", self.page.read_text())
        self.assertNotIn("value in brackets", self.page.read_text())  # said only where a case is varied

    def test_an_invocation_lists_itself_only_once_a_run_of_it_has_finished(self):
        commands = self.archive.parent / "commands.txt"
        write_csv(self.archive, [row("A1", "dem", "rods-paper", 1, 22.0, wall="400")])
        write_csv(self.runs / "results.csv", [row("B1", "box2d", "rods-paper", 1, "", status="failed")])
        (self.runs / "command.txt").write_text("tools/validate --cases B1\n")
        (self.runs / "commit.txt").write_text("abc1234\n")
        self.assertEqual(self.report().returncode, 0)
        self.assertNotIn("--cases B1", commands.read_text())
        self.assertNotIn("--cases B1", self.page.read_text())
        write_csv(self.runs / "results.csv", [row("B1", "box2d", "rods-paper", 1, 21.0, wall="100")])
        self.assertEqual(self.report().returncode, 0)
        self.assertIn("tools/validate --cases B1  # at commit abc1234", commands.read_text())
        self.assertIn("tools/validate --cases B1  # at commit abc1234", self.page.read_text())

    def test_a_measured_row_without_runs_is_not_dropped_unless_asked(self):
        write_csv(self.runs / "results.csv", [row("A1", "box2d", "rods-paper", 1, 21.0, wall="100")])
        self.assertEqual(self.report().returncode, 0)
        (self.runs / "results.csv").unlink()
        write_csv(self.runs / "results.csv", [row("A2", "box2d", "rods-paper", 1, 30.0, wall="100")])
        self.archive.unlink()  # as on a machine where neither the runs nor the archive exist
        before = self.page.read_text()
        result = self.report()
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("A1 box2d rods-paper", result.stderr)
        self.assertEqual(self.page.read_text(), before)
        self.assertEqual(self.report("--replace").returncode, 0)
        self.assertIsNone(table_row(self.page, "A1", "box2d", "rods-paper"))

    def test_a_finished_run_here_replaces_its_archived_copy_an_unfinished_one_does_not(self):
        write_csv(self.archive, [row("A1", "box2d", "rods-paper", 1, 21.0, wall="100"),
                                 row("A1", "box2d", "rods-paper", 2, 22.0, wall="100")])
        write_csv(self.runs / "results.csv", [row("A1", "box2d", "rods-paper", 1, 21.5, wall="120"),
                                              row("A1", "box2d", "rods-paper", 2, None, status="missing")])
        self.assertEqual(self.report().returncode, 0)
        cells = table_row(self.page, "A1", "box2d", "rods-paper")
        self.assertEqual(cells[3], "2/2")
        self.assertEqual(cells[5], "21.50-22.00")

    def test_an_archived_group_median_stands_in_for_a_run_time_not_kept(self):
        write_csv(self.archive, [row("A1", "dem", "rods-paper", s, 22.0 + s, group_wall="483") for s in (1, 2, 3)])
        write_csv(self.runs / "results.csv", [row("A2", "dem", "rods-paper", 1, 30.0, wall="1000")])
        self.assertEqual(self.report().returncode, 0)
        self.assertEqual(table_row(self.page, "A1", "dem", "rods-paper")[12], "483")
        self.assertEqual(table_row(self.page, "A2", "dem", "rods-paper")[12], "1000")

    def test_a_varied_case_stands_beside_the_shipped_one_and_rises_from_its_dry_case(self):
        moist = [row("B2", "box2d", "rods-paper", 1, 31.6, wall="3000"), row("B2", "box2d", "rods-paper", 1, 40.0, wall="5000")]
        moist[0]["/adhesion/force_N"] = "0.0667"
        moist[0]["label"] += "-force_N=0.0667"
        write_csv(self.runs / "results.csv", [row("B1", "box2d", "rods-paper", 1, 21.2, wall="2000")] + moist)
        self.assertEqual(self.report().returncode, 0)
        self.assertEqual(table_row(self.page, "B2 (force_N = 0.0667)", "box2d", "rods-paper")[4], "31.60")
        self.assertEqual(table_row(self.page, "B2", "box2d", "rods-paper")[4], "40.00")
        text = self.page.read_text()
        self.assertIn("value in brackets", text)
        self.assertIn("B1 -> B2 (force_N = 0.0667), seed 1: 21.20 -> 31.60 deg, +10.40 deg", text)
        self.assertIn("B1 -> B2, seed 1: 21.20 -> 40.00 deg, +18.80 deg", text)
        # The archive keeps the varied run apart, and a machine without the runs keeps its row.
        (self.runs / "results.csv").unlink()
        write_csv(self.runs / "results.csv", [row("B1", "box2d", "rods-paper", 1, 21.2, wall="2000")])
        self.assertEqual(self.report().returncode, 0)
        self.assertEqual(table_row(self.page, "B2 (force_N = 0.0667)", "box2d", "rods-paper")[4], "31.60")

    def test_the_rise_from_dry_to_moist_pairs_the_seeds_both_have_run(self):
        # B1 has two seeds, B2 one: the rise compares seed 1 with seed 1 (33.0 - 21.0 = +12.0),
        # not B2's seed 1 with B1's two-seed mean (33.0 - 20.5 = +12.5), which says it beside.
        write_csv(self.runs / "results.csv", [row("B1", "box2d", "rods-paper", 1, 21.0), row("B1", "box2d", "rods-paper", 2, 20.0),
                                              row("B2", "box2d", "rods-paper", 1, 33.0), row("A1", "dem", "rods-paper", 2, 22.0),
                                              row("A2", "dem", "rods-paper", 1, 32.0)])
        self.assertEqual(self.report().returncode, 0)
        text = self.page.read_text()
        self.assertIn("- box2d, rods-paper, B1 -> B2, seed 1: 21.00 -> 33.00 deg, +12.00 deg (B1 over all its 2 seeds: 20.50).", text)
        self.assertIn("- dem, rods-paper, A1 -> A2: no packing seed run on both yet.", text)

    def test_a_reinforced_case_is_paired_with_b1_frozen_as_deep(self):
        # The scenes freeze C1 below 10 cm as B1, D1 below 13 cm: D1 must be paired with the B1
        # frozen below 13 cm (20.0), not with the B1 of the table (21.0).
        def ranged(r, low, high):
            r["experiment_low_deg"], r["experiment_high_deg"] = str(low), str(high)
            return r
        deep = ranged(row("B1", "box2d", "rods-paper", 1, 20.0), 24.0, 26.5)
        deep["/tilt/freeze_below_depth_m"] = "0.13"
        deep["label"] += "-freeze_below_depth_m=0.13"
        freed = ranged(row("C1", "box2d", "rods-paper", 1, 24.0), 27.0, 29.0)
        freed["/tilt/freeze_below_depth_m"] = "0.15"
        freed["label"] += "-freeze_below_depth_m=0.15"
        deep["runaway_angle_deg"] = "22.5"  # the freed bed creeps: 1 mm at 20.0, run-away 2.5 deg later
        stiffer = ranged(row("C2", "box2d", "rods-paper", 1, 26.0), 31.0, 32.0)
        stiffer["source"] = "docs/data/long-runs/C2 (tools/long-run, stiffness x0.001)"
        write_csv(self.runs / "results.csv", [
            ranged(row("B1", "box2d", "rods-paper", 1, 21.0), 24.0, 26.5), deep, freed, stiffer,
            dict(ranged(row("C1", "box2d", "rods-paper", 1, 25.0), 27.0, 29.0), runaway_angle_deg="25.5"),
            dict(ranged(row("D1", "box2d", "rods-paper", 1, 20.5), 27.0, 29.0), runaway_angle_deg="21.25"),
            ranged(row("D2", "box2d", "rods-paper", 2, 21.0), 29.0, 32.0)])
        self.assertEqual(self.report().returncode, 0)
        text = self.page.read_text()
        # Lab gains between range midpoints: C1 28.0 - 25.25, D1 the same.
        self.assertIn("- box2d, rods-paper, C1 over B1, seed 1: 21.00 -> 25.00 deg, +4.00 (lab +2.75).", text)
        # Read at run-away as well where both runs recorded it: there D1 lies below its control.
        self.assertIn("- box2d, rods-paper, D1 over B1 (freeze_below_depth_m = 0.13), seed 1: "
                      "20.00 -> 20.50 deg, +0.50 (lab +2.75); at run-away 22.50 -> 21.25, -1.25.", text)
        # C1 has a run-away angle but the table's B1 has none: no run-away reading is made up.
        self.assertIn("- box2d, rods-paper, C1 over B1, seed 1: 21.00 -> 25.00 deg, +4.00 (lab +2.75).\n", text)
        self.assertIn("- box2d, rods-paper, D2 over B1 (freeze_below_depth_m = 0.13): no packing seed failed on both yet.", text)
        self.assertIn("- box2d, rods-paper, C1 (freeze_below_depth_m = 0.15): no B1 frozen below 15 cm run yet.", text)
        self.assertIn("+5.00 (lab +6.25); not a clean pair: B1 ran at the scene's stiffness, C2 at stiffness x0.001.", text)
        # The ordering of the five cases says so too: its cases are not all one model.
        self.assertIn("the ordering does not hold; not one model's order: C2 at stiffness x0.001; "
                      "B1, C1, D1, D2 at the scene's stiffness.", text)

    def test_a_seed_that_never_failed_gives_the_slope_it_held_to(self):
        held = row("C2", "box2d", "rods-paper", 1, None, wall="8000")
        held["held_to_slope_deg"] = "47.094"  # the box's limit, far past the 23-25 deg range
        write_csv(self.runs / "results.csv", [held, row("C2", "box2d", "rods-paper", 2, 24.0, wall="4000")])
        self.assertEqual(self.report().returncode, 0)
        cells = table_row(self.page, "C2", "box2d", "rods-paper")
        self.assertEqual(cells[3], "2/2")  # both seeds done
        self.assertEqual(cells[4], "24.00")  # the mean of the seed that failed
        self.assertIn("no failure by 47.09 deg (seed 1)", cells[10])
        self.assertEqual(cells[12], "6000")
        # With no seed failed and every one held past the range, the angles lie above it.
        self.archive.unlink()
        write_csv(self.runs / "results.csv", [held])
        self.assertEqual(self.report("--replace").returncode, 0)
        cells = table_row(self.page, "C2", "box2d", "rods-paper")
        self.assertEqual(cells[3:6], ["1/1", "", ""])
        self.assertEqual(cells[8:10], ["no", "no"])
        self.assertIn("held_to_slope_deg", (self.archive).read_text().splitlines()[0])


if __name__ == "__main__":
    unittest.main()
