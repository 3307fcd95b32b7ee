"""Tests of tools/reinforcement_report.py (ctest: ReinforcementReport).

The page that says what the nails carried is made from one run's analysis tables: synthetic
tables here, so each expected cell follows from the numbers written below."""
import csv
import json
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "tools" / "reinforcement_report.py"

LOAD_FIELDS = ["state", "slope_deg", "kind", "index", "contacts", "sliding_fraction", "contact_force_x_n",
               "contact_force_y_n", "axial_n", "normal_n", "weight_n", "net_force_n", "max_tension_n",
               "max_compression_n", "max_abs_shear_n", "max_abs_moment_nm", "max_moment_s_m",
               "max_moment_depth_m", "displacement_m", "rotation_deg"]
SECTION_FIELDS = ["state", "slope_deg", "kind", "index", "s_m", "depth_m", "axial_n", "shear_n", "moment_nm"]


def write(path, fields, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)


def run_folder(root, states=("start", "failure", "end")):
    out = root / "run"
    (out / "analysis").mkdir(parents=True)
    loads, sections = [], []
    for k, state in enumerate(states):
        for nail in (0, 1):
            loads.append({"state": state, "slope_deg": 18.0 + 2 * k, "kind": "nail", "index": nail,
                          "contacts": 40 + nail, "sliding_fraction": 0.25, "contact_force_x_n": 0.0,
                          "contact_force_y_n": 0.0, "axial_n": -0.5, "normal_n": 0.125, "weight_n": 0.0025,
                          "net_force_n": 0.0, "max_tension_n": 0.0, "max_compression_n": 0.75,
                          "max_abs_shear_n": 0.375, "max_abs_moment_nm": 0.0042, "max_moment_s_m": 0.05,
                          "max_moment_depth_m": 0.035, "displacement_m": 0.0015, "rotation_deg": 1.5 * nail})
            for i in range(1, 5):
                sections.append({"state": state, "slope_deg": 18.0 + 2 * k, "kind": "nail", "index": nail,
                                 "s_m": 0.01 * i, "depth_m": 0.01 * i, "axial_n": 0.0, "shear_n": 0.0,
                                 "moment_nm": 0.001 * i * (nail + 1)})
    write(out / "analysis" / "reinforcement.csv", LOAD_FIELDS, loads)
    write(out / "analysis" / "reinforcement-sections.csv", SECTION_FIELDS, sections)
    (out / "result.json").write_text(json.dumps({"scene": "D1", "failure_angle_deg": 20.64, "slip_surface": {
        "shape": "planar", "mean_depth_m": 0.021, "max_depth_m": 0.035}}))
    return out


class ReinforcementReportTest(unittest.TestCase):
    def test_tables_each_state_and_the_moment_profile(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = run_folder(pathlib.Path(tmp))
            page = pathlib.Path(tmp) / "page.md"
            r = subprocess.run([sys.executable, str(SCRIPT), str(out), str(page), "--command", "tiltbox run D1"],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            text = page.read_text()
            self.assertIn("Run: `tiltbox run D1`", text)
            self.assertIn("Failure angle 20.64 deg; slip surface planar, mean depth 2.1 cm, deepest 3.5 cm", text)
            self.assertIn("## failure (20.00 deg)", text)
            # nail 1 at failure: 41 contacts, a quarter sliding, moment peak 3.5 cm deep, turned 1.5 deg
            self.assertIn("| nail 1 | 41 | 25 % | -0.500 | 0.125 | 0.0025 | 0.000 | 0.750 | 0.375 | 4.20e-03 | 3.5 "
                          "| 1.50 | 1.50 |", text)
            # the profile takes every second section: depths 1 and 3 cm, nail 1 twice nail 0
            self.assertIn("| 1.0 | 1.00e-03 | 2.00e-03 |", text)
            self.assertIn("| 3.0 | 3.00e-03 | 6.00e-03 |", text)
            self.assertNotIn("| 2.0 |", text)

    def test_refuses_a_run_without_tables_or_the_state_asked(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            page = root / "page.md"
            r = subprocess.run([sys.executable, str(SCRIPT), str(root / "nothing"), str(page)],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("reinforcement.csv", r.stderr)
            out = run_folder(root, states=("start", "end"))  # a run that did not fail
            r = subprocess.run([sys.executable, str(SCRIPT), str(out), str(page)], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("no state failure", r.stderr)
            self.assertFalse(page.exists())


if __name__ == "__main__":
    unittest.main()
