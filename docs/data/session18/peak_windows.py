#!/usr/bin/env python3
"""Re-read a direct shear run's curves with other peak windows (session 18).

The peak of src/core/direct_shear.cpp (summarize_shear_curve): the mobilized angle of the
rows i-h..i+h taken together, atan(sum tau / sum sigma), h = max(1, round(w / 2 / record));
the envelope through the origin over the tests' peaks, each at its curve's mean sigma.
Usage: peak_windows.py RUN_DIR [WINDOW_M ...]   (prints one row per window)
"""
import csv, json, math, os, sys

run = sys.argv[1]
windows = [float(w) for w in sys.argv[2:]] or [0.002, 0.000667]
result = json.load(open(os.path.join(run, "result.json")))

def curve(test):
    with open(os.path.join(run, test["curve_file"])) as f:
        return [(float(r["displacement_m"]), float(r["shear_stress_Pa"]), float(r["normal_stress_Pa"]))
                for r in csv.DictReader(f)]

for w in windows:
    ts = ss = 0.0
    cells = []
    for test in result["tests"]:
        rows = curve(test)
        n = len(rows)
        record = (rows[-1][0] - rows[0][0]) / (n - 1)  # the row spacing (older result.json do not state it)
        h = max(1, round(w / 2 / record))
        best, at, end = 0.0, 0.0, False
        for i in range(n):
            lo, hi = max(0, i - h), min(n, i + h + 1)
            tau = sum(r[1] for r in rows[lo:hi]); sig = sum(r[2] for r in rows[lo:hi])
            phi = math.degrees(math.atan(tau / sig)) if sig > 0 else 0.0
            if phi > best:
                best, at, end = phi, rows[i][0], i + h >= n - 1
        sigma = sum(r[2] for r in rows) / n
        tau = sigma * math.tan(math.radians(best))
        ts += tau * sigma; ss += sigma * sigma
        cells.append(f"{test['normal_stress_Pa']:.0f} Pa {best:.2f} at {at*1e3:.1f} mm{' (end)' if end else ''}")
    print(f"window {w*1e3:.3f} mm: envelope {math.degrees(math.atan(ts/ss)):.2f} deg; " + "; ".join(cells))
