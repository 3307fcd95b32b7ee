"""Tests of tools/nail_angle_report.py (ctest: NailAngleReport).

docs/nail-angle.md is made from a sweep's results.csv, runs without nails and one analysed
run's principal stress: synthetic ones here, so each expected figure follows from the numbers
written below."""
import csv
import json
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "tools" / "nail_angle_report.py"
POINTER = "/reinforcement/nails/angle_to_surface_deg"
FIELDS = ["label", "scene", "engine", "seed", POINTER, "status", "failure_angle_deg", "held_to_slope_deg",
          "failed_as_tilt_began"]


def row(angle, seed, failure, began=False):
    return {"label": f"D1-box2d-seed{seed}-angle_to_surface_deg={angle}", "scene": "D1", "engine": "box2d",
            "seed": seed, POINTER: angle, "status": "completed", "failure_angle_deg": failure,
            "held_to_slope_deg": "", "failed_as_tilt_began": "true" if began else "false"}


def write_rows(folder, rows):
    with open(folder / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)


def read_rows(folder):
    with open(folder / "results.csv") as f:
        return list(csv.DictReader(f))


def add_row(folder, r):
    with open(folder / "results.csv", "a", newline="") as f:
        csv.DictWriter(f, fieldnames=FIELDS).writerow(r)


class NailAngleReportTest(unittest.TestCase):
    def make(self, root):
        folder = root / "sweep"
        folder.mkdir()
        write_rows(folder, [row(0.0, 1, 17.0, began=True), row(0.0, 2, 19.0),
                            row(45.0, 1, 21.5), row(45.0, 2, 22.5),
                            row(90.0, 1, 21.0), row(90.0, 2, 21.0)])
        (root / "sweep.json").write_text(json.dumps({"description": "synthetic study"}))
        for seed, angle in ((1, 21.25), (2, 21.75)):
            (root / f"none{seed}.json").write_text(json.dumps(
                {"failure_angle_deg": angle, "overrides": [f"/packing/seed={seed}"]}))
        # sigma_1 at 37.5 deg to the surface in a band of two 5 cm rows: sigma_3 at 52.5.
        (root / "stress.json").write_text(json.dumps({"overrides": ["/packing/seed=1"], "analysis": {"at_failure": {
            "region_sigma1_to_surface_deg": 37.5, "rows": [{"depth_m": [0.0, 0.05]}, {"depth_m": [0.05, 0.1]}]}}}))
        return folder

    def report(self, root, folder, *options):
        """The page the report writes for `folder` with the synthetic sweep file and `options`."""
        page = root / "page.md"
        r = subprocess.run([sys.executable, str(SCRIPT), str(folder), str(page), "--sweep", str(root / "sweep.json"),
                            *map(str, options)], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        return page.read_text()

    @staticmethod
    def baselines(root):
        return ["--baseline", root / "none1.json", root / "none2.json"]

    def test_table_optimum_change_and_sigma3(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            text = self.report(root, folder, *self.baselines(root), "--stress", root / "stress.json")
            self.assertIn("synthetic study", text)
            # Means over seeds, ranges, and the change paired by seed against 21.25 / 21.75.
            self.assertIn("| 45 | 2 | 1: 21.50, 2: 22.50 | 22.00 | 21.50-22.50 | +0.50; +0.25 to +0.75 |", text)
            self.assertIn("| 90 | 2 | 1: 21.00, 2: 21.00 | 21.00 | 21.00-21.00 | -0.50; -0.75 to -0.25 |", text)
            # The seed whose slope slid as the tilt began is marked and explained.
            self.assertIn("| 0 | 2 | 1: 17.00*, 2: 19.00 | 18.00 |", text)
            self.assertIn("already sliding as the tilt began", text)
            self.assertIn("Optimum: **45 deg** to the surface (mean failure angle 22.00 deg, +0.50 deg against no nails; "
                          "seeds 1, 2), ranked by the change against no nails, paired by seed.", text)
            self.assertIn("sigma_3 lies at 52.5 deg to the surface at failure in the cells' band down to 10.0 cm", text)
            self.assertIn("the optimum is -7.5 deg from it", text)
            # Two seeds per angle: no warning that one seed cannot resolve the scatter; the seeds
            # differ by at most 1.50 deg at one angle, the angles' means by 4.00: resolved.
            self.assertNotIn("One packing seed per angle", text)
            self.assertNotIn("Not resolved", text)

    def test_angles_on_different_seeds_are_ranked_by_the_paired_change(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            # 60 deg ran on seed 2 alone, whose packing fails later with no nails (21.75 against
            # 21.25): its mean, 22.10, beats 45 deg's 22.00, but its change, +0.35, loses to +0.50.
            add_row(folder, row(60.0, 2, 22.1))
            # The second seed's stress: sigma_1 at 35.5 deg, sigma_3 at 54.5; the mean is 53.5.
            (root / "stress2.json").write_text(json.dumps({"overrides": ["/packing/seed=2"], "analysis": {
                "at_failure": {"region_sigma1_to_surface_deg": 35.5, "rows": [{"depth_m": [0.0, 0.1]}]}}}))
            text = self.report(root, folder, *self.baselines(root),
                               "--stress", root / "stress.json", root / "stress2.json")
            self.assertIn("| 60 | 1 | 2: 22.10 | 22.10 | 22.10-22.10 | +0.35; +0.35 to +0.35 |", text)
            self.assertIn("Optimum: **45 deg** to the surface (mean failure angle 22.00 deg, +0.50 deg against no nails; "
                          "seeds 1, 2), the best of the angles run on every seed (0, 45, 90), ranked by the change "
                          "against no nails, paired by seed.", text)
            self.assertNotIn("Of all angles", text)  # 60 deg's +0.35 does not beat it either
            self.assertIn("sigma_3 lies at 53.5 deg to the surface at failure in the cells' band down to 10.0 cm on "
                          "average (seed 1: 52.5, seed 2: 54.5; from ", text)
            self.assertIn("the optimum is -8.5 deg from it", text)
            self.assertNotIn("greatest extension", text)  # these runs measured no strain

    def test_the_greatest_extension_stands_beside_sigma3(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            stress = json.loads((root / "stress.json").read_text())
            # As it fails the band stretches along 47 deg (dilating at 4 deg); over the whole run along 51.
            stress["analysis"]["at_failure"]["region_strain_increment"] = {"extension_nail_angle_deg": 47.0,
                                                                           "dilatancy_deg": 4.0}
            stress["analysis"]["at_end"] = {"region_strain_since_start": {"extension_nail_angle_deg": 51.0,
                                                                          "dilatancy_deg": None}}
            (root / "stress.json").write_text(json.dumps(stress))
            text = self.report(root, folder, *self.baselines(root), "--stress", root / "stress.json")
            self.assertIn("lies at a nail angle of 47.0 (dilatancy 4.0) deg as the slope fails (the last analysed span "
                          "up to failure) and 51.0 deg over the whole run (since tilting began, the slide included): "
                          "the optimum is -2.0 deg from the first.", text)

    def test_seeds_disagreeing_more_than_the_angles_is_said(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            # 0 deg made to fail at 21.0 and 23.5 deg: changes -0.25 and +1.75 against 21.25 / 21.75.
            rows = read_rows(folder)
            for r in rows:
                if r[POINTER] == "0.0":
                    r["failure_angle_deg"] = "21.0" if r["seed"] == "1" else "23.5"
            write_rows(folder, rows)
            text = self.report(root, folder, *self.baselines(root))
            # 0 deg: -0.25 and +1.75, 2.00 apart; the means run from -0.50 (90) to +0.75 (0): 1.25.
            self.assertIn("Not resolved: the change at one angle differs between seeds by up to 2.00 deg, more than "
                          "the mean changes of any two of these angles (1.25 deg apart).", text)

    def test_without_baselines_the_mean_ranks(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            add_row(folder, row(60.0, 2, 22.1))
            text = self.report(root, folder)
            # Seed 2's packing alone fails later: its one angle must not win over angles both seeds ran.
            self.assertIn("Optimum: **45 deg** to the surface (mean failure angle 22.00 deg; seeds 1, 2), the best of "
                          "the angles run on every seed (0, 45, 90).", text)
            self.assertIn("Of all angles, some run on fewer seeds: 60 deg (mean failure angle 22.10 deg; seed 2).", text)

    def test_validation_runs_fill_the_scenes_angles(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            fields = ["label", "scene", "engine", "seed", "/material", "status", "failure_angle_deg",
                      "/reinforcement/nails/insertion"]
            validation = [
                # D2 ships at 57.5 deg with rods-paper: the sweep has no 57.5, so these two stand in.
                {"label": "D2-box2d-seed1-material=rods-paper", "scene": "D2", "engine": "box2d", "seed": 1,
                 "/material": "rods-paper", "status": "completed", "failure_angle_deg": 21.75},
                {"label": "D2-box2d-seed2-material=rods-paper", "scene": "D2", "engine": "box2d", "seed": 2,
                 "/material": "rods-paper", "status": "completed", "failure_angle_deg": 22.75},
                # Not the study's runs: another material, a varied value, another engine.
                {"label": "D2-box2d-seed1-material=rods-calibrated-II", "scene": "D2", "engine": "box2d", "seed": 1,
                 "/material": "rods-calibrated-II", "status": "completed", "failure_angle_deg": 30.0},
                {"label": "D2-box2d-seed2-material=rods-paper-insertion=push", "scene": "D2", "engine": "box2d",
                 "seed": 2, "/material": "rods-paper", "status": "completed", "failure_angle_deg": 30.0,
                 "/reinforcement/nails/insertion": "push"},
                {"label": "D2-dem-seed2-material=rods-paper", "scene": "D2", "engine": "dem", "seed": 2,
                 "/material": "rods-paper", "status": "completed", "failure_angle_deg": 30.0},
                # D1 (90 deg) on seed 1: the sweep's own run (21.00) is kept.
                {"label": "D1-box2d-seed1-material=rods-paper", "scene": "D1", "engine": "box2d", "seed": 1,
                 "/material": "rods-paper", "status": "completed", "failure_angle_deg": 30.0},
                # B1 has no nails.
                {"label": "B1-box2d-seed1-material=rods-paper", "scene": "B1", "engine": "box2d", "seed": 1,
                 "/material": "rods-paper", "status": "completed", "failure_angle_deg": 30.0}]
            with open(root / "validation.csv", "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=fields)
                w.writeheader()
                w.writerows(validation)
            text = self.report(root, folder, *self.baselines(root), "--validation", root / "validation.csv")
            # Against 21.25 / 21.75 without nails: +0.50 and +1.00.
            self.assertIn("| 57.5 | 2 | 1: 21.75†, 2: 22.75† | 22.25 | 21.75-22.75 | +0.75; +0.50 to +1.00 |", text)
            self.assertIn("| 90 | 2 | 1: 21.00, 2: 21.00 |", text)
            self.assertIn("`D2-box2d-seed1-material=rods-paper`, `D2-box2d-seed2-material=rods-paper` (", text)
            self.assertIn("Optimum: **57.5 deg**", text)
            self.assertNotIn("30.00", text)

    def test_no_mark_without_a_run_that_slid_at_the_start(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            folder = self.make(root)
            rows = read_rows(folder)
            for r in rows:
                r["failed_as_tilt_began"] = ""  # runs written before the field existed
            write_rows(folder, rows)
            text = self.report(root, folder)
            self.assertIn("| 0 | 2 | 1: 17.00, 2: 19.00 |", text)
            self.assertNotIn("as the tilt began", text)


if __name__ == "__main__":
    unittest.main()
