"""Tests of tools/convergence's handling of bad input (ctest: Convergence.RefusesBadInput).

Until session 38 a missing scene file ended the script in a Python traceback (exit 1), and a
bad value surfaced only in each run's log. It now checks the scene, with the study's --set
overrides, by `tiltbox check` before it starts anything: exit 2 and one message naming the
file and the JSON path, as everywhere in tiltbox. Run with the tiltbox binary of this build
(TILTBOX_BIN)."""
import os
import pathlib
import subprocess
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONVERGENCE = ROOT / "tools" / "convergence"


def convergence(*args):
    return subprocess.run([str(CONVERGENCE), *args], capture_output=True, text=True)


class BadInputTest(unittest.TestCase):
    def setUp(self):
        self.assertIn("TILTBOX_BIN", os.environ, "ctest names the binary of this build in TILTBOX_BIN")

    def test_a_missing_scene_file_is_named(self):
        with tempfile.TemporaryDirectory() as tmp:
            missing = pathlib.Path(tmp) / "no-such-scene.json"
            done = convergence(str(missing), "--variants", "")
        self.assertEqual(done.returncode, 2)
        self.assertIn(str(missing), done.stderr)
        self.assertNotIn("Traceback", done.stderr)

    def test_a_bad_override_is_named_by_its_json_path(self):
        done = convergence(str(ROOT / "scenes" / "A1.json"), "--variants", "", "--set", "/tilt/rate_deg_per_s=-1")
        self.assertEqual(done.returncode, 2)
        self.assertIn("scenes/A1.json: /tilt/rate_deg_per_s: must be in (0, 90]", done.stderr)

    def test_no_scene_prints_the_usage(self):
        done = convergence()
        self.assertEqual(done.returncode, 2)
        self.assertIn("tools/convergence scenes/A1.json", done.stderr)


if __name__ == "__main__":
    unittest.main()
